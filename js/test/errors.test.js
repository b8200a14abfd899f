// Bad recipes and bad arguments throw TypeError / RangeError / SyntaxError with the core's
// messages (key, value, allowed range), never a WebAssembly trap.
import { readFileSync } from 'node:fs';
import { describe, expect, test } from 'vitest';
import { Field, colorize, encodePng, info, init, normalMap } from '../src/index.js';

await init();

/** `f()` throws exactly `type` with a message containing every one of `parts`. */
function throwsWith(f, type, ...parts) {
  let err = null;
  try {
    f();
  } catch (e) {
    err = e;
  }
  expect(err, 'no error was thrown').not.toBeNull();
  expect(err.constructor).toBe(type);
  for (const p of parts) expect(err.message).toContain(p);
  return err;
}

describe('recipes', () => {
  test('a value out of range is a RangeError with the core message', () => {
    const e = throwsWith(() => new Field({ kind: 'perlin', octaves: 40 }), RangeError);
    expect(e.message).toBe('recipe key `fractal.octaves` is 40; allowed 1 to 32');
    throwsWith(() => Field.fromRecipe({ kind: 'perlin', fractal: { octaves: 40 } }), RangeError, 'fractal.octaves', '40', '1 to 32');
    throwsWith(() => Field.fromRecipe('{"kind": "perlin", "wavelength": -3}'), RangeError, '`wavelength`', '-3', 'allowed');
    throwsWith(() => new Field({ kind: 'plasma' }), RangeError, '`kind`', '"plasma"', '"perlin"');
    throwsWith(() => new Field({ kind: 'perlin', dims: 2, period: [4, 0] }), RangeError, '`period[1]`', 'is 0');
  });

  test('a wrong type, an unknown or missing key is a TypeError', () => {
    throwsWith(() => new Field({ kind: 'perlin', octaves: 'six' }), TypeError, '`fractal.octaves`', '"six"', 'a whole number');
    throwsWith(() => new Field({ kind: 'perlin', octavs: 3 }), TypeError, '`octavs` is not a recipe key', 'allowed recipe keys');
    throwsWith(() => Field.fromRecipe({ seed: 3 }), TypeError, '`kind` is missing');
    throwsWith(() => Field.fromRecipe([1, 2]), TypeError, 'argument `recipe`');
    throwsWith(() => new Field({ kind: 'perlin', warp: () => 1 }), TypeError, '`warp`', 'a function');
  });

  test('JSON that is not JSON is a SyntaxError', () => {
    throwsWith(() => Field.fromRecipe('{"kind": "perlin",'), SyntaxError, 'not valid JSON');
  });

  test('NaN, infinity and inexact whole numbers are refused before the core sees them', () => {
    throwsWith(() => new Field({ kind: 'perlin', wavelength: NaN }), RangeError, '`wavelength` is NaN', 'no NaN or infinity');
    throwsWith(() => new Field({ kind: 'perlin', gain: Infinity }), RangeError, '`fractal.gain` is Infinity');
    throwsWith(() => new Field({ kind: 'perlin', seed: 2 ** 60 }), RangeError, '`seed`', 'past 2^53', 'BigInt');
    // A BigInt is exact.
    const f = new Field({ kind: 'perlin', seed: 2n ** 64n - 1n });
    expect(f.json).toContain('18446744073709551615');
  });

  test('the message of keywords carries no line and column of JSON the caller never wrote', () => {
    const e = throwsWith(() => new Field({ kind: 'perlin', fractal: 'fbm', octaves: 40 }), RangeError);
    expect(e.message).not.toMatch(/line \d+ column/);
  });

  test('a flat fractal key that disagrees with `fractal` is refused', () => {
    throwsWith(() => new Field({ kind: 'perlin', fractal: { type: 'fbm', octaves: 3 }, octaves: 4 }), RangeError, '`octaves` is 4', 'give one');
  });
});

describe('arguments', () => {
  const f = new Field({ kind: 'perlin', seed: 1, wavelength: 8 });
  test('shapes, origins, steps, outputs', () => {
    throwsWith(() => f.grid([4]), RangeError, 'argument `shape` has 1 axes', 'needs 2');
    throwsWith(() => f.grid([4, -1]), RangeError, 'argument `shape[1]` is -1', '0 or more');
    throwsWith(() => f.grid([4, 2.5]), RangeError, 'argument `shape[1]` is 2.5');
    throwsWith(() => f.grid('4x4'), TypeError, 'argument `shape`');
    throwsWith(() => f.grid([4, 4], { origin: [0, NaN] }), RangeError, 'argument `origin[1]` is NaN', 'finite');
    throwsWith(() => f.grid([4, 4], { step: ['1', 1] }), TypeError, 'argument `step[0]`');
    throwsWith(() => f.grid([4, 4], { out: new Float32Array(15) }), RangeError, 'argument `out` has 15 values', 'needs 16');
    throwsWith(() => f.grid([4, 4], { out: new Float64Array(16) }), TypeError, 'argument `out`');
    throwsWith(() => f.grid([4, 4], { orign: [1, 1] }), TypeError, 'unknown option `orign`');
    throwsWith(() => f.grid([4, 4], { start: [3, 0], size: [2, 4] }), RangeError, 'start[0]');
  });
  test('points', () => {
    throwsWith(() => f.sample([1, 2, 3]), RangeError, 'argument `points` has 3 numbers', 'multiple of 2');
    throwsWith(() => f.sample([[1, 2], [3]]), RangeError, 'argument `points[1]` has 1 coordinates');
    throwsWith(() => f.sample([[1, 'a']]), TypeError, 'argument `points[0][1]`');
    throwsWith(() => f.sample(7), TypeError, 'argument `points`');
    // Non-finite coordinates are not errors: NaN, as everywhere.
    expect(Number.isNaN(f.sample([[NaN, 0]])[0])).toBe(true);
  });
  test('a gradient the recipe does not offer names why', () => {
    const ridged = new Field({ kind: 'perlin', fractal: 'ridged' });
    expect(ridged.hasGradient).toBe(false);
    throwsWith(() => ridged.gradient([[0, 0]]), TypeError, 'gradient', 'ridged');
    throwsWith(() => new Field({ kind: 'cellular' }).gridGradient([2, 2]), TypeError, 'cellular');
  });
  test('a freed field', () => {
    const g = new Field({ kind: 'value' });
    g.free();
    g.free(); // twice is fine
    throwsWith(() => g.grid([2, 2]), TypeError, 'freed');
  });
  test('colour', () => {
    const v = new Float32Array(4);
    throwsWith(() => colorize(v, { gradient: 'mauve' }), RangeError, 'argument `gradient`', 'neither a preset');
    throwsWith(() => colorize(v, { gradient: [[0, '#000'], [0.5, '#fff']] }), RangeError, 'first stop must be at 0 and the last at 1');
    throwsWith(() => colorize(v, { gradient: [[0, [0, 0, 300]], [1, '#fff']] }), RangeError, 'three integers 0 to 255');
    throwsWith(() => colorize(v, { range: [1, 1] }), RangeError, 'lo < hi');
    throwsWith(() => colorize('abc'), TypeError, 'argument `values`');
    throwsWith(() => normalMap(new Float32Array(5), { dims: 2 }), RangeError, 'multiple of dims');
    throwsWith(() => encodePng(new Uint8ClampedArray(7), 1, 2), RangeError, 'need 8');
  });
});

test('the TypeScript keywords of new Field({...}) are the table keys', () => {
  // src/index.d.ts lists them for the types; the table is the one source, so they must agree.
  const dts = readFileSync(new URL('../src/index.d.ts', import.meta.url), 'utf8');
  const body = dts.slice(dts.indexOf('export interface FieldParams {'), dts.indexOf('export interface ModuleOption'));
  const typed = [...body.matchAll(/^  (\w+)\?:/gm)].map((m) => m[1]).sort();
  const i = info();
  expect(typed).toEqual([...i.recipeKeys, ...i.fractalKeys].sort());
});

test('the keys come from the core parameter table', () => {
  const i = info();
  expect(i.recipeKeys).toContain('kind');
  expect(i.recipeKeys).toContain('warp');
  expect(i.fractalKeys).toContain('octaves');
  expect(i.params.find((p) => p.key === 'fractal.octaves').allowed).toBe('1 to 32');
  expect(i.presets).toContain('terrain');
  // Every flat fractal key works as a keyword.
  const f = new Field({ kind: 'perlin', octaves: 3, lacunarity: 2, gain: 0.5 });
  expect(f.recipe.fractal).toMatchObject({ type: 'fbm', octaves: 3 });
});
