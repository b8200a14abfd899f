// noisefield's npm package against the JavaScript noise packages, in one Node process: grids of
// 2048^2 (value, perlin, simplex 2D, 8-octave simplex fBm) and 256^3 (simplex 3D), 1 thread and
// with workers (the values copied back to this thread, and written into a SharedArrayBuffer in
// place); prints ns per sample and the ratio to the fastest peer. Not a test: the numbers
// depend on the machine and its load.
//   cd bench/js && npm install && node bench.js [--quick]
// (`npm install` here installs the peers and ../../js, whose dist/noisefield.wasm `bash js/build.sh` builds.)
import { availableParallelism } from 'node:os';
import { gzipSync } from 'node:zlib';
import { readFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { createNoise2D, createNoise3D } from 'simplex-noise';
import { makeNoise2D, makeNoise3D } from 'open-simplex-noise';
import noisejs from 'noisejs';
import FastNoiseLite from 'fastnoise-lite';
import { init, Field, Pool } from 'noisefield';

const quick = process.argv.includes('--quick');
const N2 = quick ? 512 : 2048;
const N3 = quick ? 64 : 256;
const native = await init();
const cores = availableParallelism();
const pool = new Pool({ workers: cores });

/** Run `f` for `ms` milliseconds in all (at least once). V8 runs a WebAssembly function in its
 * baseline code first and swaps in the optimised code when its background compile ends, which
 * for the fill's large functions can take longer than a few short fills. */
function warm(f, ms = 300) {
  const t = performance.now();
  do f();
  while (performance.now() - t < ms);
}
function time(f, reps = 3) {
  let best = Infinity;
  for (let r = 0; r < reps; r++) {
    const t = performance.now();
    f();
    best = Math.min(best, performance.now() - t);
  }
  return best;
}
async function timeAsync(f, reps = 3) {
  let best = Infinity;
  for (let r = 0; r < reps; r++) {
    const t = performance.now();
    await f();
    best = Math.min(best, performance.now() - t);
  }
  return best;
}

/** A peer's grid: `f(x, y)` (or `f(x, y, z)`) per sample into a Float32Array, x fastest. */
function grid2(f, n, s) {
  const out = new Float32Array(n * n);
  for (let y = 0; y < n; y++) for (let x = 0; x < n; x++) out[y * n + x] = f(x * s, y * s);
  return out;
}
function grid3(f, n, s) {
  const out = new Float32Array(n * n * n);
  let i = 0;
  for (let z = 0; z < n; z++) for (let y = 0; y < n; y++) for (let x = 0; x < n; x++) out[i++] = f(x * s, y * s, z * s);
  return out;
}
function fbm(f, octaves) {
  return (x, y) => {
    let sum = 0;
    let amp = 1;
    let fr = 1;
    for (let o = 0; o < octaves; o++) {
      sum += amp * f(x * fr, y * fr);
      amp *= 0.5;
      fr *= 2;
    }
    return sum;
  };
}
function fnl(type, dims, octaves = 1) {
  const n = new FastNoiseLite(1);
  n.SetNoiseType(type);
  n.SetFrequency(1);
  if (octaves > 1) {
    n.SetFractalType(FastNoiseLite.FractalType.FBm);
    n.SetFractalOctaves(octaves);
  }
  return dims === 2 ? (x, y) => n.GetNoise(x, y) : (x, y, z) => n.GetNoise(x, y, z);
}

const nj = new noisejs.Noise(1);
const T = FastNoiseLite.NoiseType;
const s = 1 / 32; // 32 samples per lattice cell, as the recipes' wavelength 32
const workloads = [
  {
    name: `value 2D ${N2}^2`,
    recipe: { kind: 'value', dims: 2, seed: 1, wavelength: 32 },
    shape: [N2, N2],
    peers: { 'fastnoise-lite Value': () => grid2(fnl(T.Value, 2), N2, s) },
  },
  {
    name: `perlin 2D ${N2}^2`,
    recipe: { kind: 'perlin', dims: 2, seed: 1, wavelength: 32 },
    shape: [N2, N2],
    peers: {
      'noisejs perlin2': () => grid2((x, y) => nj.perlin2(x, y), N2, s),
      'fastnoise-lite Perlin': () => grid2(fnl(T.Perlin, 2), N2, s),
    },
  },
  {
    name: `simplex 2D ${N2}^2`,
    recipe: { kind: 'simplex', dims: 2, seed: 1, wavelength: 32 },
    shape: [N2, N2],
    peers: {
      'simplex-noise 4': () => grid2(createNoise2D(), N2, s),
      'open-simplex-noise 3': () => grid2(makeNoise2D(1), N2, s),
      'noisejs simplex2': () => grid2((x, y) => nj.simplex2(x, y), N2, s),
      'fastnoise-lite OpenSimplex2': () => grid2(fnl(T.OpenSimplex2, 2), N2, s),
    },
  },
  {
    name: `simplex fBm 8 octaves 2D ${N2}^2`,
    recipe: { kind: 'simplex', dims: 2, seed: 1, wavelength: 32, fractal: { type: 'fbm', octaves: 8 } },
    shape: [N2, N2],
    peers: {
      'simplex-noise 4 (8 calls)': () => grid2(fbm(createNoise2D(), 8), N2, s),
      'fastnoise-lite FBm': () => grid2(fnl(T.OpenSimplex2, 2, 8), N2, s),
    },
  },
  {
    name: `simplex 3D ${N3}^3`,
    recipe: { kind: 'simplex', dims: 3, seed: 1, wavelength: 32 },
    shape: [N3, N3, N3],
    peers: {
      'simplex-noise 4': () => grid3(createNoise3D(), N3, s),
      'open-simplex-noise 3': () => grid3(makeNoise3D(1), N3, s),
      'noisejs simplex3': () => grid3((x, y, z) => nj.simplex3(x, y, z), N3, s),
      'fastnoise-lite OpenSimplex2': () => grid3(fnl(T.OpenSimplex2, 3), N3, s),
    },
  },
];

const ns = (ms, n) => (ms * 1e6) / n;
console.log(`noisefield ${native.version} (${native.backend} lanes), Node ${process.versions.node}, ${cores} cores`);
for (const w of workloads) {
  const n = w.shape.reduce((a, b) => a * b, 1);
  const f = Field.fromRecipe(w.recipe);
  const out = new Float32Array(n);
  warm(() => f.grid(w.shape, { out }));
  const one = ns(time(() => f.grid(w.shape, { out }), 5), n);
  await pool.grid(f, w.shape, { out });
  const copied = ns(await timeAsync(() => pool.grid(f, w.shape, { out })), n);
  // Into a SharedArrayBuffer the workers write in place: no copy back on this thread.
  const shared = new Float32Array(new SharedArrayBuffer(n * 4));
  await pool.grid(f, w.shape, { out: shared });
  const par = ns(await timeAsync(() => pool.grid(f, w.shape, { out: shared })), n);
  console.log(`\n${w.name}`);
  console.log(`  noisefield, 1 thread            ${one.toFixed(2).padStart(8)} ns/sample`);
  console.log(`  noisefield, ${String(cores).padEnd(2)} workers, copied  ${copied.toFixed(2).padStart(8)} ns/sample`);
  console.log(`  noisefield, ${String(cores).padEnd(2)} workers, shared  ${par.toFixed(2).padStart(8)} ns/sample`);
  let fastest = Infinity;
  for (const [name, run] of Object.entries(w.peers)) {
    run(); // warm up (the JIT)
    const t = ns(time(run, quick ? 2 : 1), n);
    fastest = Math.min(fastest, t);
    console.log(`  ${name.padEnd(31)} ${t.toFixed(2).padStart(8)} ns/sample`);
  }
  console.log(`  fastest peer / noisefield: ${(fastest / one).toFixed(1)}x on 1 thread, ${(fastest / par).toFixed(1)}x with workers (shared out)`);
  f.free();
}
await pool.close();

// The package's size: gzip of what `npm pack` ships.
const files = JSON.parse(execFileSync('npm', ['pack', '--dry-run', '--json', '../../js'], { encoding: 'utf8' }))[0].files;
let raw = 0;
let gz = 0;
for (const { path } of files) {
  const b = readFileSync(new URL(`../../js/${path}`, import.meta.url));
  raw += b.length;
  gz += gzipSync(b, { level: 9 }).length;
}
console.log(`\npackage: ${files.length} files, ${(raw / 1024).toFixed(0)} KiB, ${(gz / 1024).toFixed(0)} KiB gzipped (each file gzipped)`);
