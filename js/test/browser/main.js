// The browser test's page script: loads the package as a browser does (ESM import; the .wasm
// fetched over HTTP, its simd128 lanes picked by the feature test), fills the recipes of
// recipes.js with the default module, the module on its scalar lanes and a pool of Web Workers, and leaves
// SHA-256 digests of the float32 bytes, the worker-vs-one-fill comparison and the error a bad
// recipe throws in window.__result, for ../browser.test.js to compare with Node's.
import { Field, Pool, colorize, info, init, load, simdSupported } from '../../src/index.js';
import { BAD_RECIPE, RECIPES, SHAPE } from './recipes.js';

async function sha256(view) {
  const bytes = new Uint8Array(view.buffer, view.byteOffset, view.byteLength);
  const d = new Uint8Array(await crypto.subtle.digest('SHA-256', bytes));
  return Array.from(d, (b) => b.toString(16).padStart(2, '0')).join('');
}

function same(a, b) {
  const x = new Uint32Array(a.buffer, a.byteOffset, a.length);
  const y = new Uint32Array(b.buffer, b.byteOffset, b.length);
  return x.length === y.length && x.every((v, i) => v === y[i]);
}

async function run() {
  const r = { simd: simdSupported(), hashes: {}, scalar: {}, workers: {}, colour: null, error: null };
  await init();
  r.backend = info().backend;
  const scalar = await load({ simd: false });
  r.scalarBackend = info(scalar).backend;
  const pool = new Pool({ workers: 2 });
  for (const [name, recipe] of Object.entries(RECIPES)) {
    const f = Field.fromRecipe(recipe);
    const one = f.grid(SHAPE);
    r.hashes[name] = await sha256(one);
    const par = await pool.grid(f, SHAPE, { pieces: 7 });
    r.workers[name] = { hash: await sha256(par), sameAsOneFill: same(one, par) };
    const s = Field.fromRecipe(recipe, { module: scalar });
    r.scalar[name] = await sha256(s.grid(SHAPE));
    if (r.colour === null) r.colour = await sha256(colorize(one, { gradient: 'terrain', range: f }));
    s.free();
    f.free();
  }
  await pool.close();
  try {
    Field.fromRecipe(BAD_RECIPE);
  } catch (e) {
    r.error = { name: e.name, isRangeError: e instanceof RangeError, message: e.message };
  }
  return r;
}

run().then(
  (r) => {
    window.__result = r;
    document.getElementById('out').textContent = JSON.stringify(r, null, 1);
  },
  (e) => {
    window.__result = { fatal: String((e && e.stack) || e) };
    document.getElementById('out').textContent = window.__result.fatal;
  },
);
