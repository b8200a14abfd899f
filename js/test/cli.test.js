// The package's fills and encoders against the CLI's files, byte for byte: the `.npy` of a
// 512x512 render (float32 bits, header and all) and an 8-bit PNG through a colour preset.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, expect, test } from 'vitest';
import { Field, colorize, encodeNpy, encodePng } from '../src/index.js';
import { BUILDS, cliPath } from './helpers.js';

const dir = mkdtempSync(join(tmpdir(), 'noisefield-js-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));

const RECIPES = {
  'perlin fbm': { kind: 'perlin', dims: 2, seed: 7, wavelength: 64, fractal: { type: 'fbm', octaves: 6 } },
  'simplex ridged, far origin seed': { kind: 'simplex', dims: 2, seed: 18446744073709551615n, wavelength: 40, fractal: { type: 'ridged', octaves: 5 } },
  'value table hash': { kind: 'value', dims: 2, seed: 3, hash: 'table', interp: 'smerp', wavelength: 16 },
  'cellular F2-F1': { kind: 'cellular', dims: 2, seed: 11, wavelength: 32, cellular: { return: 'f2-f1' } },
  'warped tiling perlin': { kind: 'perlin', dims: 2, seed: 5, frequency: 0.03125, period: 16, fractal: { type: 'fbm', octaves: 3 }, warp: { amplitude: 12 } },
};

/** The CLI's render of `recipe` to `name` with `args`; returns the file's bytes. */
function render(field, name, args) {
  const recipe = join(dir, `${name}.json`);
  writeFileSync(recipe, field.json);
  const out = join(dir, name);
  execFileSync(cliPath(), ['render', recipe, '-q', '-o', out, ...args]);
  return readFileSync(out);
}

for (const [name, r] of Object.entries(RECIPES)) {
  test(`512x512 ${name}: the CLI's .npy, byte for byte, on both backends`, () => {
    const file = render(Field.fromRecipe(r), `${name.replace(/\W+/g, '-')}.npy`, ['-s', '512x512']);
    for (const module of Object.values(BUILDS)) {
      const f = Field.fromRecipe(r, { module });
      const values = f.grid([512, 512]);
      // The data section: the file's last 512 * 512 * 4 bytes are the float32 samples, x fastest.
      const data = file.subarray(file.length - values.byteLength);
      expect(Buffer.from(values.buffer).equals(data)).toBe(true);
      expect(Buffer.from(encodeNpy(values, [512, 512], { module })).equals(file)).toBe(true);
      f.free();
    }
  });
}

test("an 8-bit terrain PNG: the CLI's file, byte for byte", () => {
  const f = Field.fromRecipe(RECIPES['perlin fbm']);
  const file = render(f, 'terrain.png', ['-s', '200x120', '-c', 'terrain', '--range', 'fixed']);
  const rgba = colorize(f.grid([200, 120]), { gradient: 'terrain', range: f });
  expect(Buffer.from(encodePng(rgba, 200, 120)).equals(file)).toBe(true);
});
