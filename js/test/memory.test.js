// WebAssembly memory never shrinks, so a leak shows as growth: 50 fills of 4096 x 4096 must
// leave the module's memory as it was after the first (fills run in bands of a reused scratch
// block), and freeing fields must return their memory.
import { expect, test } from 'vitest';
import { Field } from '../src/index.js';
import { BUILDS } from './helpers.js';

test('50 fills of 4096 x 4096 leave the module memory flat', () => {
  const module = BUILDS.simd128;
  const f = new Field({ kind: 'perlin', seed: 1, wavelength: 64 }, { module });
  const out = new Float32Array(4096 * 4096);
  f.grid([4096, 4096], { out });
  const first = module.memory.buffer.byteLength;
  for (let i = 0; i < 49; i++) {
    f.grid([4096, 4096], { out });
  }
  expect(module.memory.buffer.byteLength).toBe(first);
  // A band, not the grid, lives in module memory.
  expect(first).toBeLessThan(64 * 1024 * 1024);
  f.free();
}, 120_000);

test('making and freeing fields leaves the module memory flat', () => {
  const module = BUILDS.scalar;
  const once = () => {
    for (let i = 0; i < 200; i++) {
      const f = new Field({ kind: 'simplex', seed: i, octaves: 8, warp: { amplitude: 2 } }, { module });
      f.grid([64, 64]);
      f.free();
    }
  };
  once();
  const after = module.memory.buffer.byteLength;
  once();
  once();
  expect(module.memory.buffer.byteLength).toBe(after);
});
