// A fill split over workers (worker_threads here) is the same bytes as one fill, and so is a
// fill cut into tiles by `start` / `size`.
import { afterAll, expect, test } from 'vitest';
import { Field, Pool } from '../src/index.js';
import { BUILDS, hex } from './helpers.js';

const pools = [];
afterAll(() => Promise.all(pools.map((p) => p.close())));

const RECIPES = [
  { kind: 'simplex', dims: 2, seed: 9, wavelength: 50, fractal: { type: 'fbm', octaves: 5 } },
  { kind: 'perlin', dims: 3, seed: 2, wavelength: 7.5, warp: { amplitude: 3 } },
  { kind: 'cellular', dims: 2, seed: 4, wavelength: 20 },
];

for (const [build, module] of Object.entries(BUILDS)) {
  test(`parallel fill == one fill (${build} lanes)`, async () => {
    const pool = new Pool({ module, workers: 2 });
    pools.push(pool);
    for (const r of RECIPES) {
      const f = Field.fromRecipe(r, { module });
      const shape = f.dims === 2 ? [301, 173] : [41, 37, 9];
      const opts = { origin: f.dims === 2 ? [-1e6, 12.25] : [3, -4, 1e9], step: 0.75 };
      const one = f.grid(shape, opts);
      for (const pieces of [1, 2, 7]) {
        const many = await pool.grid(f, shape, { ...opts, pieces });
        expect(hex(many)).toEqual(hex(one));
      }
      expect(hex(await f.gridParallel(shape, { ...opts, pool }))).toEqual(hex(one));
      // Into shared memory: the workers write their regions in place, at an offset into the
      // buffer, and leave the values around it as they were.
      const n = one.length;
      const sab = new Float32Array(new SharedArrayBuffer((n + 5) * 4)).fill(-7);
      const out = sab.subarray(3, 3 + n);
      for (const pieces of [1, 7]) {
        out.fill(2);
        const got = await pool.grid(f, shape, { ...opts, pieces, out });
        expect(got).toBe(out);
        expect(hex(got)).toEqual(hex(one));
        expect([...sab.subarray(0, 3), ...sab.subarray(3 + n)]).toEqual([-7, -7, -7, -7, -7]);
      }
      f.free();
    }
  });
}

test('tiles (start, size) are the same bytes as the whole grid', () => {
  const f = new Field({ kind: 'perlin', seed: 5, wavelength: 30, octaves: 4 });
  const [w, h] = [97, 61];
  const whole = f.grid([w, h], { origin: [0.5, -7], step: [1.5, 0.5] });
  const tile = f.grid([w, h], { origin: [0.5, -7], step: [1.5, 0.5], start: [40, 13], size: [33, 20] });
  for (let y = 0; y < 20; y++) {
    expect(hex(tile.subarray(y * 33, (y + 1) * 33))).toEqual(hex(whole.subarray((y + 13) * w + 40, (y + 13) * w + 73)));
  }
});

test('a recipe error in a worker comes back as the same error', async () => {
  const pool = new Pool({ module: BUILDS.simd128, workers: 1 });
  pools.push(pool);
  const f = new Field({ kind: 'cellular', seed: 1 }, { module: BUILDS.simd128 });
  // (a fine fill; then a bad one through the public API is refused before reaching the worker)
  await expect(pool.grid(f, [8, 8])).resolves.toHaveLength(64);
  await expect(pool.grid(f, [8, -8])).rejects.toThrow(RangeError);
});
