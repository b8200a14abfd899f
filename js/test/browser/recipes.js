// The recipes the browser test fills, shared by the page (main.js) and the Node side
// (../browser.test.js), which fills the same ones and compares the bits.
export const SHAPE = [256, 256];

export const RECIPES = {
  'value fBm': { kind: 'value', dims: 2, seed: 11, wavelength: 32, fractal: { type: 'fbm', octaves: 5 } },
  'perlin fBm': { kind: 'perlin', dims: 2, seed: 12, wavelength: 48, fractal: { type: 'fbm', octaves: 6 } },
  'simplex fBm': { kind: 'simplex', dims: 2, seed: 13, wavelength: 40, fractal: { type: 'fbm', octaves: 6 } },
  'cellular table hash': { kind: 'cellular', dims: 2, seed: 14, wavelength: 24, hash: 'table' },
};

/** A recipe the core refuses, and what it says: a RangeError naming the key, the value and the range. */
export const BAD_RECIPE = { kind: 'perlin', dims: 2, fractal: { type: 'fbm', octaves: 40 } };
