// noisefield for JavaScript: the Rust core compiled to WebAssembly (see docs/JAVASCRIPT.md).
//
//   import { init, Field } from 'noisefield';
//   await init();                                   // loads the module (simd128 lanes where the engine has SIMD)
//   const f = new Field({ kind: 'perlin', seed: 7, wavelength: 64, octaves: 6 });
//   const v = f.grid([256, 128]);                   // Float32Array, v[y * 256 + x]
//
// This file loads the module (stripping its SIMD functions on an engine without SIMD, src/strip.js)
// and runs parallel fills on workers; everything else is in core.js, which the workers share.

import {
  Field,
  Native,
  colorize,
  encodeNpy,
  encodePng,
  getNative,
  gradientStops,
  hillshade,
  normalMap,
  setDefaultNative,
  shade,
  show,
} from './core.js';
import { SIMD_SECTION, simdList, withoutSimd } from './strip.js';

export { Field, colorize, encodeNpy, encodePng, gradientStops, hillshade, normalMap, shade };

/**
 * The smallest module that uses a SIMD instruction (a function returning `i8x16.popcnt` of a
 * splat, as the wasm-feature-detect project tests it): an engine that validates it runs simd128.
 */
const SIMD_PROBE = new Uint8Array([
  0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 10, 1, 8, 0, 65, 0, 253, 15, 253,
  98, 11,
]);

/** Whether this engine runs WebAssembly SIMD (simd128). */
export function simdSupported() {
  return WebAssembly.validate(SIMD_PROBE);
}

const isNode = typeof process !== 'undefined' && !!process.versions && !!process.versions.node;

/** The URL of the shipped module; `new URL(..., import.meta.url)` is what bundlers (Vite,
 * webpack 5, Parcel, Rollup with its URL plugin) recognise and emit as an asset. */
function wasmUrl() {
  return new URL('../dist/noisefield.wasm', import.meta.url);
}

async function nodeImport(name) {
  // A computed specifier, so that browser bundles do not try to resolve Node's modules.
  return import(/* @vite-ignore */ /* webpackIgnore: true */ name);
}

/** The module's bytes from a URL, bytes or a Response (a compiled module is returned as it is). */
async function bytesFrom(source) {
  if (source instanceof WebAssembly.Module) return source;
  if (source instanceof ArrayBuffer || ArrayBuffer.isView(source)) return source;
  if (typeof Response !== 'undefined' && source instanceof Response) return source.arrayBuffer();
  if (source instanceof URL || typeof source === 'string') {
    const url = source instanceof URL ? source : new URL(source, import.meta.url);
    if (isNode && url.protocol === 'file:') {
      const fs = await nodeImport('node:fs/promises');
      return fs.readFile(url);
    }
    const r = await fetch(url);
    if (!r.ok) throw new Error(`noisefield: cannot fetch ${url}: HTTP ${r.status}`);
    return r.arrayBuffer();
  }
  throw new TypeError(
    `option \`wasm\` is ${show(source)}; allowed a URL, bytes, a Response or a WebAssembly.Module`,
  );
}

/** A module from compiled code. */
export async function instantiate(module) {
  const instance = await WebAssembly.instantiate(module, {});
  return new Native(instance, module);
}

/**
 * Load the module: with `simd` true its simd128 lanes run, with false its scalar lanes (its SIMD
 * functions stripped first, as on an engine without SIMD), undefined picks by feature test;
 * `wasm` overrides where the bytes come from. Returns the module, for `{ module }` options;
 * `init` also makes it the default.
 */
export async function load(opts = {}) {
  if (opts === null || typeof opts !== 'object') {
    throw new TypeError(`argument \`options\` is ${show(opts)}; allowed { simd?, wasm? }`);
  }
  const simd = opts.simd ?? simdSupported();
  if (typeof simd !== 'boolean') throw new TypeError(`option \`simd\` is ${show(simd)}; allowed true or false`);
  if (simd && !simdSupported()) {
    throw new RangeError('option `simd` is true but this engine does not run WebAssembly SIMD (simd128)');
  }
  const source = await bytesFrom(opts.wasm ?? wasmUrl());
  if (source instanceof WebAssembly.Module) {
    const hasSimd = WebAssembly.Module.customSections(source, SIMD_SECTION).length > 0;
    if (hasSimd !== simd) {
      throw new TypeError(
        `option \`wasm\` is a compiled module ${hasSimd ? 'with' : 'without'} its SIMD functions, and ` +
          `option \`simd\` is ${simd}; pass the bytes (a URL, bytes or a Response) to choose`,
      );
    }
    return instantiate(source);
  }
  if (simd) return instantiate(await WebAssembly.compile(source));
  let list;
  try {
    list = simdList(source);
  } catch (e) {
    const why = e.message.replace(/^noisefield: /, '');
    throw new TypeError(`option \`wasm\` is ${show(opts.wasm)}, whose bytes are not a module: ${why}`);
  }
  if (!list) {
    throw new TypeError(
      'option `wasm` holds a module without the list of its SIMD functions (the `noisefield.simd` ' +
        'section of dist/noisefield.wasm); with `simd: false` give the module as shipped',
    );
  }
  return instantiate(await WebAssembly.compile(withoutSimd(source)));
}

let initPromise = null;

/** Load the default module (once; later calls return the same promise unless options differ). */
export function init(opts) {
  if (opts !== undefined || initPromise === null) {
    initPromise = load(opts ?? {}).then((native) => {
      setDefaultNative(native);
      return native;
    });
  }
  return initPromise;
}

/** Facts about a loaded module: the lane backend (`simd128` or `scalar`), the core's version, the
 * recipe keys (the core's parameter table), the colour presets and the default light. */
export function info(module) {
  const n = getNative(module);
  const params = n.params;
  return {
    backend: n.backend,
    version: n.version,
    params,
    recipeKeys: params.filter((p) => !p.key.includes('.')).map((p) => p.key),
    fractalKeys: params
      .filter((p) => p.key.startsWith('fractal.') && p.key !== 'fractal.type')
      .map((p) => p.key.slice('fractal.'.length)),
    presets: n.presets,
    defaultLight: n.defaultLight,
  };
}

// ---- parallel fills ------------------------------------------------------------------------

async function defaultWorkers() {
  if (isNode) return (await nodeImport('node:os')).availableParallelism();
  if (typeof navigator !== 'undefined' && navigator.hardwareConcurrency) return navigator.hardwareConcurrency;
  return 4;
}

/** One worker, the same in Node (worker_threads) and browsers (Web Workers). */
class Lane {
  constructor(w, node) {
    this.w = w;
    this.node = node;
    this.jobs = new Map();
    this.next = 1;
    const onMessage = (m) => {
      const job = this.jobs.get(m.id);
      if (!job) return;
      this.jobs.delete(m.id);
      if (this.node && this.jobs.size === 0) this.w.unref();
      if (m.error) {
        const E = { TypeError, RangeError, SyntaxError }[m.error.name] ?? Error;
        job.reject(new E(m.error.message));
      } else job.resolve(m.values);
    };
    const onError = (e) => {
      for (const job of this.jobs.values()) job.reject(e instanceof Error ? e : new Error(String(e.message ?? e)));
      this.jobs.clear();
    };
    if (node) {
      w.on('message', onMessage);
      w.on('error', onError);
      w.unref();
    } else {
      w.onmessage = (e) => onMessage(e.data);
      w.onerror = onError;
    }
  }
  run(msg) {
    const id = this.next++;
    return new Promise((resolve, reject) => {
      this.jobs.set(id, { resolve, reject });
      if (this.node) this.w.ref();
      this.w.postMessage({ ...msg, id });
    });
  }
  close() {
    return this.w.terminate();
  }
}

/**
 * A pool of workers, each with its own instance of the module (from the same compiled code), for
 * `field.gridParallel` / `pool.grid`. In Node the idle workers do not keep the process alive;
 * `close()` ends them.
 */
export class Pool {
  constructor(opts = {}) {
    this.native = getNative(opts.module);
    const n = opts.workers;
    if (n !== undefined && (!Number.isInteger(n) || n < 1 || n > 256)) {
      throw new RangeError(`option \`workers\` is ${show(n)}; allowed a whole number from 1 to 256`);
    }
    /** The number of workers (the machine's cores unless given), known once started. */
    this.size = n;
    this.lanes = null;
    this.starting = null;
  }

  async start() {
    if (this.lanes) return this.lanes;
    if (!this.starting) {
      this.starting = (async () => {
        const lanes = [];
        const module = this.native.module;
        this.size ??= await defaultWorkers();
        if (isNode) {
          const { Worker } = await nodeImport('node:worker_threads');
          for (let i = 0; i < this.size; i++) {
            lanes.push(new Lane(new Worker(new URL('./worker.js', import.meta.url), { workerData: { module } }), true));
          }
        } else {
          for (let i = 0; i < this.size; i++) {
            const w = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
            w.postMessage({ module });
            lanes.push(new Lane(w, false));
          }
        }
        this.lanes = lanes;
        return lanes;
      })();
    }
    return this.starting;
  }

  /**
   * Fill `field`'s grid as `field.grid` does, cut into up to `pieces` regions along the outermost
   * axis with more than one sample, filled by the workers; bit-identical to one fill. Each
   * worker sends its region's values back and this thread copies them into `out`, unless `out`
   * is a view of a `SharedArrayBuffer`: then the workers write their regions into it themselves
   * and this thread copies nothing (in browsers `SharedArrayBuffer` needs a cross-origin
   * isolated page).
   */
  async grid(field, shape, opts = {}) {
    if (!(field instanceof Field)) throw new TypeError(`argument \`field\` is ${show(field)}; allowed a Field`);
    const { o, full, origin, step, start, size, n } = field.gridArgs(shape, opts, [
      'origin',
      'step',
      'out',
      'start',
      'size',
      'pieces',
    ]);
    const out = o.out ?? new Float32Array(n);
    if (!(out instanceof Float32Array) || out.length !== n) {
      throw new TypeError(`argument \`out\` is ${show(out)}; allowed a Float32Array of ${n} values`);
    }
    const pieces = o.pieces;
    if (pieces !== undefined && (!Number.isInteger(pieces) || pieces < 1)) {
      throw new RangeError(`option \`pieces\` is ${show(pieces)}; allowed a whole number from 1`);
    }
    const shared = typeof SharedArrayBuffer !== 'undefined' && out.buffer instanceof SharedArrayBuffer;
    const lanes = await this.start();
    const d = field.dims;
    if (n === 0) return out;
    let k = d - 1;
    while (k > 0 && size[k] === 1) k--;
    const inner = size.slice(0, k).reduce((p, s) => p * s, 1);
    const parts = Math.min(o.pieces ?? 4 * lanes.length, size[k]);
    const jobs = [];
    let begin = 0;
    for (let p = 0; p < parts; p++) {
      const end = Math.floor((size[k] * (p + 1)) / parts);
      if (end > begin) {
        const s = start.slice();
        const z = size.slice();
        s[k] += begin;
        z[k] = end - begin;
        const offset = begin * inner;
        const lane = lanes[p % lanes.length];
        const job = { json: field.json, shape: full, origin, step, start: s, size: z };
        if (shared) {
          // A view of the shared memory: the worker fills it in place and answers no values.
          jobs.push(lane.run({ ...job, out: out.subarray(offset, offset + (end - begin) * inner) }));
        } else {
          jobs.push(lane.run(job).then((values) => out.set(values, offset)));
        }
      }
      begin = end;
    }
    await Promise.all(jobs);
    return out;
  }

  async close() {
    const lanes = this.lanes ?? (this.starting ? await this.starting : []);
    this.lanes = null;
    this.starting = null;
    await Promise.all(lanes.map((l) => l.close()));
  }
}

let sharedPool = null;

/**
 * `field.grid` on workers: the shared pool (the machine's core count) unless `pool` is given.
 * Resolves to the same Float32Array, bit for bit, as `field.grid(shape, opts)`.
 */
export function gridParallel(field, shape, opts = {}) {
  const { pool, ...rest } = opts ?? {};
  if (pool !== undefined && !(pool instanceof Pool)) {
    throw new TypeError(`option \`pool\` is ${show(pool)}; allowed a Pool`);
  }
  let p = pool;
  if (!p) {
    if (!sharedPool || sharedPool.native !== field.module) sharedPool = new Pool({ module: field.module });
    p = sharedPool;
  }
  return p.grid(field, shape, rest);
}

Field.prototype.gridParallel = function (shape, opts) {
  return gridParallel(this, shape, opts);
};
