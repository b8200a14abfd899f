// Compiled by `tsc --noEmit --strict` (js/test.sh), never run: the declarations in
// src/index.d.ts accept the documented uses and refuse mistakes (@ts-expect-error lines).
import { Field, Pool, colorize, encodePng, gradientStops, info, init, load, shade } from 'noisefield';

async function main(): Promise<void> {
  const m = await init();
  const backend: 'simd128' | 'scalar' = m.backend;
  const scalar = await load({ simd: false });
  const f = new Field({ kind: 'perlin', seed: 7n, wavelength: 64, octaves: 6 });
  const g = Field.fromRecipe('{"kind": "simplex"}', { module: scalar });
  const v: Float32Array = f.grid([256, 128], { origin: [0, 0], step: 1 });
  const w: Float32Array = await f.gridParallel([256, 128], { pieces: 8 });
  const s: Float32Array = g.sample([[1, 2], [3, 4]]);
  const { values, gradient } = f.gradient(new Float64Array([1, 2]));
  const rgba: Uint8ClampedArray = colorize(v, { gradient: 'terrain', range: f });
  const lit: Uint8ClampedArray = shade(rgba, f.gridGradient([256, 128]).gradient, { zScale: 40 });
  const png: Uint8Array = encodePng(lit, 256, 128);
  const stops: Array<[number, [number, number, number]]> = gradientStops([[0, '#000'], [1, [255, 255, 255]]]);
  const keys: string[] = info().recipeKeys;
  const pool = new Pool({ workers: 2 });
  await pool.grid(f, [64, 64]);
  await pool.close();
  const range: readonly [number, number] = f.range;
  f.free();
  // @ts-expect-error: grid returns a Float32Array, not a number[]
  const bad: number[] = f.grid([4, 4]);
  // @ts-expect-error: interp is one of four names
  new Field({ interp: 'cubic' });
  // @ts-expect-error: dims is 1 to 4
  new Field({ dims: 5 });
  void [backend, w, s, values, gradient, png, stops, keys, range, bad];
}
void main;
