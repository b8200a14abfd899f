// The JavaScript side of the noisefield WebAssembly module (crates/noisefield-wasm): fields,
// fills, colour. Environment-neutral: it is handed an instantiated module and never loads files,
// so the main thread (src/index.js) and the workers (src/worker.js) share it.
//
// Conventions, as everywhere in noisefield:
// * shapes, origins and steps are x first: [width], [width, height], [w, h, depth], [w, h, d, t];
// * grids are row-major with x fastest: out[((t * d + z) * h + y) * w + x];
// * gradients are interleaved: grad[s * dims + a] = d value / d x_a at sample s.
//
// Every number comes from the Rust core; this file only checks arguments (so that a mistake is
// a TypeError or RangeError naming the argument, never a WebAssembly trap), moves bytes and
// cuts large fills into bands (regions of the same grid, which the core fills with the very same
// float64 coordinates, so the bits never depend on the banding).

import { SIMD_SECTION } from './strip.js';

const ERROR_CLASSES = [Error, TypeError, RangeError, SyntaxError];

/** Grid fills are cut into bands of about this many samples, so that the module's memory stays
 * a few MiB whatever the grid's size (4 MiB of values, 16 MiB of gradients in 4D). */
const BAND_SAMPLES = 1 << 20;
/** Point fills likewise. */
const POINT_BATCH = 1 << 18;
/** Recipes nest a few levels deep (warp.fractal.octaves); deeper is refused by name. */
const MAX_DEPTH = 64;

const encoder = new TextEncoder();
const decoder = new TextDecoder();

/** A value as a message shows it: short, with its type where that helps. */
export function show(v) {
  if (v === null) return 'null';
  if (v === undefined) return 'undefined';
  if (typeof v === 'bigint') return `${v}n`;
  if (typeof v === 'number') return Object.is(v, -0) ? '-0' : String(v);
  if (typeof v === 'string') {
    const s = JSON.stringify(v);
    return s.length > 60 ? `a string of ${v.length} characters` : s;
  }
  if (typeof v === 'boolean') return String(v);
  if (typeof v === 'function') return 'a function';
  if (typeof v === 'symbol') return 'a symbol';
  if (Array.isArray(v)) return `an array of ${v.length}`;
  if (ArrayBuffer.isView(v)) return `a ${v.constructor.name} of ${v.length}`;
  const name = v.constructor && v.constructor.name;
  return name && name !== 'Object' ? `a ${name}` : 'an object';
}

/**
 * One loaded WebAssembly module: its exports and memory, and the scratch space reused by every
 * call (so memory grows to the largest band once and then stays).
 */
export class Native {
  /**
   * @param {WebAssembly.Instance} instance
   * @param {WebAssembly.Module} module
   */
  constructor(instance, module) {
    this.x = instance.exports;
    this.module = module;
    this.memory = /** @type {WebAssembly.Memory} */ (this.x.memory);
    this.scratch = 0;
    this.scratchSize = 0;
    // The module as shipped lists its SIMD functions; stripped of them (src/strip.js, on an
    // engine without SIMD or with `simd: false`) it does not, and fills run on the scalar lanes.
    this.x.nf_set_simd(WebAssembly.Module.customSections(module, SIMD_SECTION).length > 0 ? 1 : 0);
    this.backend = this.text(this.call('nf_info', 1));
    this.version = this.text(this.call('nf_info', 0));
    const params = JSON.parse(this.text(this.call('nf_info', 2)));
    const colour = JSON.parse(this.text(this.call('nf_info', 3)));
    this.params = Object.freeze(params.map((p) => Object.freeze(p)));
    this.presets = Object.freeze(colour.presets);
    this.defaultLight = Object.freeze(colour.defaultLight);
    this.paramByKey = new Map(params.map((p) => [p.key, p]));
    // Fields are freed when collected, unless free() came first.
    this.registry = new FinalizationRegistry((handle) => this.x.nf_field_free(handle));
  }

  /** Call an export; a trap (a bug, never bad input) becomes an Error saying so. */
  call(name, ...args) {
    try {
      return this.x[name](...args);
    } catch (e) {
      if (e instanceof WebAssembly.RuntimeError) {
        throw new Error(
          `noisefield: internal error in the WebAssembly module (${e.message}) during ${name}; ` +
            'please report it with the recipe',
        );
      }
      throw e;
    }
  }

  /** The last failure as the error to throw. */
  error() {
    const kind = this.x.nf_error_kind();
    const msg = decoder.decode(
      new Uint8Array(this.memory.buffer, this.x.nf_error_ptr(), this.x.nf_error_len()),
    );
    return new (ERROR_CLASSES[kind] ?? Error)(msg);
  }

  /** Throw the last failure when `status` says a call failed. */
  check(status) {
    if (status !== 0) throw this.error();
  }

  /** The text result of the last call that left one (`len` bytes). */
  text(len) {
    return decoder.decode(this.bytes(len));
  }

  /** A copy of the bytes result of the last call that left one. */
  bytes(len) {
    return new Uint8Array(this.memory.buffer, this.x.nf_text_ptr(), len).slice();
  }

  /** `size` bytes of module memory (8-aligned); free with `dealloc`. */
  alloc(size, what) {
    const p = this.call('nf_alloc', size);
    if (p === 0 && size > 0) {
      throw new RangeError(
        `${what} needs ${size} bytes of WebAssembly memory, more than the module can grow to ` +
          '(4 GiB in all); fill it in regions (the `start` and `size` options of grid)',
      );
    }
    return p;
  }

  dealloc(p, size) {
    if (p !== 0) this.x.nf_dealloc(p, size);
  }

  /** The scratch block, at least `size` bytes, kept between calls. */
  scratchOf(size, what) {
    if (size > this.scratchSize) {
      this.dealloc(this.scratch, this.scratchSize);
      this.scratch = 0;
      this.scratchSize = 0;
      const want = Math.max(size, 4096);
      this.scratch = this.alloc(want, what);
      this.scratchSize = want;
    }
    return this.scratch;
  }

  /** Run `f(ptr, len)` with `s` as UTF-8 in module memory. */
  withText(s, f) {
    const b = encoder.encode(s);
    const p = this.alloc(Math.max(b.length, 1), 'the text');
    try {
      new Uint8Array(this.memory.buffer, p, b.length).set(b);
      return f(p, b.length);
    } finally {
      this.dealloc(p, Math.max(b.length, 1));
    }
  }
}

/** `allowed ...` for the recipe key at `path` (`period[1]` is an entry of `period`). */
function allowed(native, path, fallback) {
  const key = path.replace(/\[\d+\]/g, '');
  const p = native.paramByKey.get(key);
  if (!p) return fallback ? `; allowed ${fallback}` : '';
  return key === path ? `; allowed ${p.allowed}` : `; \`${key}\` allows ${p.allowed}`;
}

/** Whether the table's key at `path` holds whole numbers (an integer, or entries of one). */
function wholeKey(native, path) {
  const p = native.paramByKey.get(path.replace(/\[\d+\]/g, ''));
  return !!p && ['integer', 'per-axis', 'integer-list'].includes(p.type);
}

/**
 * A recipe value as JSON text, refusing by its key path what JSON cannot carry to the core:
 * NaN and infinity (JSON.stringify would write null), whole numbers past 2^53 (a JavaScript
 * number is not exact there: give a BigInt, which is written in full), and values that are not
 * JSON data.
 */
function toJson(native, v, path, depth) {
  if (depth > MAX_DEPTH) {
    const top = path.split(/[.[]/)[0];
    throw new RangeError(
      `recipe key \`${top}\` is nested too deeply (more than ${MAX_DEPTH} levels); allowed the ` +
        "recipe's own keys, whose objects hold numbers, strings and lists (spec/recipe.schema.json)",
    );
  }
  if (v === null || typeof v === 'string' || typeof v === 'boolean') return JSON.stringify(v);
  if (typeof v === 'bigint') return v.toString();
  if (typeof v === 'number') {
    if (!Number.isFinite(v)) {
      throw new RangeError(
        `recipe key \`${path}\` is ${v}${allowed(native, path, 'finite numbers')} (a recipe ` +
          'holds finite numbers only: no NaN or infinity)',
      );
    }
    if (Number.isInteger(v) && !Number.isSafeInteger(v) && wholeKey(native, path)) {
      throw new RangeError(
        `recipe key \`${path}\` is ${v}, a JavaScript number past 2^53, where numbers are no ` +
          `longer exact whole numbers${allowed(native, path)}; give it as a BigInt ` +
          '(e.g. 18446744073709551615n) or in JSON text',
      );
    }
    return JSON.stringify(v);
  }
  if (Array.isArray(v) || (ArrayBuffer.isView(v) && !(v instanceof DataView))) {
    const parts = [];
    for (let i = 0; i < v.length; i++) parts.push(toJson(native, v[i], `${path}[${i}]`, depth + 1));
    return `[${parts.join(',')}]`;
  }
  if (typeof v === 'object' && (Object.getPrototypeOf(v) === Object.prototype || Object.getPrototypeOf(v) === null)) {
    const parts = [];
    for (const [k, x] of Object.entries(v)) {
      if (x === undefined) continue;
      parts.push(`${JSON.stringify(k)}:${toJson(native, x, `${path}.${k}`, depth + 1)}`);
    }
    return `{${parts.join(',')}}`;
  }
  throw new TypeError(
    `recipe key \`${path}\` is ${show(v)}; allowed numbers, BigInts, strings, true/false, null, ` +
      'arrays and plain objects (JSON values)',
  );
}

/** JSON text of a recipe object (top-level keys checked by `toJson`). */
function recipeJson(native, recipe) {
  const parts = [];
  for (const [k, x] of Object.entries(recipe)) {
    if (x === undefined) continue;
    parts.push(`${JSON.stringify(k)}:${toJson(native, x, k, 0)}`);
  }
  return `{${parts.join(',')}}`;
}

/** The recipe text of `recipe` (JSON text or a plain object), for `Field.fromRecipe`. */
function recipeText(native, recipe, name) {
  if (typeof recipe === 'string') return recipe;
  if (recipe !== null && typeof recipe === 'object' && !Array.isArray(recipe) && !ArrayBuffer.isView(recipe)) {
    return recipeJson(native, recipe);
  }
  throw new TypeError(`argument \`${name}\` is ${show(recipe)}; allowed a recipe object or JSON text`);
}

function axesNames(dims) {
  return ['x', 'y', 'z', 'w'].slice(0, dims).join(', ');
}

/** A whole number of samples (>= 0) from argument `name`. */
function count(name, v, allowedWords = '0 or more samples') {
  if (typeof v !== 'number' || Number.isNaN(v)) {
    throw new TypeError(`argument \`${name}\` is ${show(v)}; allowed a whole number (${allowedWords})`);
  }
  if (!Number.isSafeInteger(v) || v < 0) {
    throw new RangeError(`argument \`${name}\` is ${show(v)}; allowed ${allowedWords}`);
  }
  return v;
}

/** A shape (or start) of `dims` counts, x first; a number is a 1D shape. */
function counts(name, v, dims, allowedWords) {
  const items = typeof v === 'number' ? [v] : v;
  if (!(Array.isArray(items) || ArrayBuffer.isView(items))) {
    throw new TypeError(
      `argument \`${name}\` is ${show(v)}; allowed an array of ${dims} whole numbers, x first (${axesNames(dims)})`,
    );
  }
  if (items.length !== dims) {
    throw new RangeError(
      `argument \`${name}\` has ${items.length} axes; this field is ${dims}D and needs ${dims} ` +
        `(${axesNames(dims)}; use 1 on an axis to take a slice)`,
    );
  }
  return Array.from(items, (x, i) => count(`${name}[${i}]`, x, allowedWords));
}

/** Coordinates (origin, step): a number for every axis, or one per axis, x first. */
function coords(name, v, dims, dflt) {
  if (v === undefined || v === null) return new Array(dims).fill(dflt);
  const one = typeof v === 'number';
  const items = one ? new Array(dims).fill(v) : v;
  if (!(Array.isArray(items) || ArrayBuffer.isView(items))) {
    throw new TypeError(
      `argument \`${name}\` is ${show(v)}; allowed a number or an array of ${dims} numbers, x first (${axesNames(dims)})`,
    );
  }
  if (items.length !== dims) {
    throw new RangeError(
      `argument \`${name}\` has ${items.length} values; this field is ${dims}D and needs ${dims} (${axesNames(dims)})`,
    );
  }
  return Array.from(items, (x, i) => {
    const at = one ? name : `${name}[${i}]`;
    if (typeof x !== 'number') throw new TypeError(`argument \`${at}\` is ${show(x)}; allowed a finite number`);
    if (!Number.isFinite(x)) throw new RangeError(`argument \`${at}\` is ${show(x)}; allowed a finite number`);
    return x;
  });
}

function options(name, v) {
  if (v === undefined || v === null) return {};
  if (typeof v !== 'object' || Array.isArray(v)) {
    throw new TypeError(`argument \`${name}\` is ${show(v)}; allowed an object of options`);
  }
  return v;
}

function unknownOptions(name, o, known) {
  for (const k of Object.keys(o)) {
    if (!known.includes(k)) {
      throw new TypeError(
        `argument \`${name}\` has the unknown option \`${k}\`; allowed ${known.map((x) => `\`${x}\``).join(', ')}`,
      );
    }
  }
}

/** A Float32Array `out` of `n` values, or a new one. */
function outArray(name, out, n) {
  if (out === undefined || out === null) return new Float32Array(n);
  if (!(out instanceof Float32Array)) {
    throw new TypeError(`argument \`${name}\` is ${show(out)}; allowed a Float32Array of ${n} values`);
  }
  if (out.length !== n) {
    throw new RangeError(`argument \`${name}\` has ${out.length} values; this call needs ${n}`);
  }
  return out;
}

/** Flat float64 points from a flat array (N * dims numbers) or an array of points. */
function flatPoints(points, dims) {
  if (points instanceof Float64Array) {
    if (points.length % dims !== 0) {
      throw new RangeError(
        `argument \`points\` has ${points.length} numbers, not a multiple of ${dims}; a ${dims}D field ` +
          `needs ${dims} per point (${axesNames(dims)})`,
      );
    }
    return points;
  }
  if (!(Array.isArray(points) || ArrayBuffer.isView(points))) {
    throw new TypeError(
      `argument \`points\` is ${show(points)}; allowed an array of points ([[x, y], ...]) or a flat ` +
        `array of ${dims} numbers per point (Float64Array)`,
    );
  }
  const nested = points.length > 0 && typeof points[0] !== 'number';
  const n = nested ? points.length : points.length / dims;
  if (!Number.isInteger(n)) {
    throw new RangeError(
      `argument \`points\` has ${points.length} numbers, not a multiple of ${dims}; a ${dims}D field ` +
        `needs ${dims} per point (${axesNames(dims)})`,
    );
  }
  const flat = new Float64Array(n * dims);
  if (nested) {
    for (let i = 0; i < n; i++) {
      const p = points[i];
      if (!(Array.isArray(p) || ArrayBuffer.isView(p))) {
        throw new TypeError(`argument \`points[${i}]\` is ${show(p)}; allowed an array of ${dims} numbers`);
      }
      if (p.length !== dims) {
        throw new RangeError(
          `argument \`points[${i}]\` has ${p.length} coordinates; a ${dims}D field needs ${dims} (${axesNames(dims)})`,
        );
      }
      for (let a = 0; a < dims; a++) {
        const x = p[a];
        if (typeof x !== 'number') {
          throw new TypeError(`argument \`points[${i}][${a}]\` is ${show(x)}; allowed a number`);
        }
        flat[i * dims + a] = x;
      }
    }
  } else {
    for (let i = 0; i < points.length; i++) {
      const x = points[i];
      if (typeof x !== 'number') throw new TypeError(`argument \`points[${i}]\` is ${show(x)}; allowed a number`);
      flat[i] = x;
    }
  }
  return flat;
}

let defaultNative = null;

/** The module `new Field(...)` and the colour functions use unless given one. */
export function setDefaultNative(native) {
  defaultNative = native;
}

export function getNative(given) {
  if (given !== undefined && given !== null) {
    if (!(given instanceof Native)) {
      throw new TypeError(`option \`module\` is ${show(given)}; allowed a module from load()`);
    }
    return given;
  }
  if (defaultNative === null) {
    throw new Error(
      "noisefield: the WebAssembly module is not loaded yet; `await init()` first (import { init } from 'noisefield')",
    );
  }
  return defaultNative;
}

const HANDLE = Symbol('handle');

/**
 * A noise field compiled from a recipe (see index.d.ts for the documentation of each member).
 */
export class Field {
  /** @param {Record<string, unknown>} [params] @param {{module?: Native}} [opts] */
  constructor(params = {}, opts = {}) {
    const native = getNative(options('options', opts).module);
    if (params === null || typeof params !== 'object' || Array.isArray(params)) {
      throw new TypeError(
        `argument \`params\` is ${show(params)}; allowed an object of recipe keys ({kind, seed, wavelength, octaves, ...})`,
      );
    }
    if (params[HANDLE]) {
      this.#init(native, params[HANDLE]);
      return;
    }
    this.#init(native, native.withText(recipeFromKeywords(native, params), (p, n) => compile(native, p, n, null)));
  }

  /** @type {Native} */ #native;
  /** @type {number} */ #handle = 0;
  #token = {};

  #init(native, handle) {
    this.#native = native;
    this.#handle = handle;
    native.registry.register(this, handle, this.#token);
    const x = native.x;
    this.dims = x.nf_field_dims(handle);
    this.range = Object.freeze([x.nf_field_lo(handle), x.nf_field_hi(handle)]);
    this.hasGradient = x.nf_field_has_gradient(handle) === 1;
    this.json = native.text(native.call('nf_field_recipe', handle));
    Object.freeze(this);
  }

  static fromRecipe(recipe, opts = {}) {
    const native = getNative(options('options', opts).module);
    const text = recipeText(native, recipe, 'recipe');
    const handle = native.withText(text, (p, n) => compile(native, p, n, text));
    return new Field({ [HANDLE]: handle }, { module: native });
  }

  get recipe() {
    return JSON.parse(this.json);
  }

  toJSON() {
    return this.recipe;
  }

  /** The module this field lives in. */
  get module() {
    return this.#native;
  }

  #live() {
    if (this.#handle === 0) throw new TypeError('this Field has been freed (free() was called)');
    return this.#handle;
  }

  free() {
    if (this.#handle !== 0) {
      this.#native.registry.unregister(this.#token);
      this.#native.x.nf_field_free(this.#handle);
      this.#handle = 0;
    }
  }

  /** The checked grid arguments of `grid` / `gridGradient` / workers. */
  gridArgs(shape, opts, known) {
    const o = options('options', opts);
    unknownOptions('options', o, known);
    const d = this.dims;
    const full = counts('shape', shape, d);
    const origin = coords('origin', o.origin, d, 0);
    const step = coords('step', o.step, d, 1);
    const start = o.start === undefined ? new Array(d).fill(0) : counts('start', o.start, d, '0 or more');
    const size = o.size === undefined ? full.map((s, a) => s - start[a]) : counts('size', o.size, d);
    for (let a = 0; a < d; a++) {
      if (start[a] + size[a] > full[a]) {
        throw new RangeError(
          `argument \`start[${a}]\` + \`size[${a}]\` is ${start[a] + size[a]}; the grid has ${full[a]} samples on axis ${a}`,
        );
      }
    }
    const n = size.reduce((p, s) => p * s, 1);
    return { o, full, origin, step, start, size, n };
  }

  grid(shape, opts) {
    const g = this.gridArgs(shape, opts, ['origin', 'step', 'out', 'start', 'size']);
    const out = outArray('out', g.o.out, g.n);
    this.#fillBands(g, out, null);
    return out;
  }

  gridGradient(shape, opts) {
    const g = this.gridArgs(shape, opts, ['origin', 'step', 'start', 'size']);
    this.#gradientOffered();
    const values = new Float32Array(g.n);
    const gradient = new Float32Array(g.n * this.dims);
    this.#fillBands(g, values, gradient);
    return { values, gradient };
  }

  #gradientOffered() {
    if (!this.hasGradient) {
      // The core's message says why (cellular, compat, ridged or hybrid fractal).
      const probe = this.#native;
      const h = this.#live();
      const p = probe.scratchOf(48, 'a point');
      const status = probe.call('nf_fill_points', h, p, this.dims, p + 32, 1, p + 36, this.dims);
      probe.check(status);
    }
  }

  /** Fill `g`'s region into `values` (and `grad`) band by band along its outermost long axis. */
  #fillBands(g, values, grad) {
    const h = this.#live();
    const native = this.#native;
    const d = this.dims;
    const { size } = g;
    if (g.n === 0) return;
    let k = d - 1;
    while (k > 0 && size[k] === 1) k--;
    const inner = size.slice(0, k).reduce((p, s) => p * s, 1);
    const rows = Math.max(1, Math.floor(BAND_SAMPLES / inner));
    const bandMax = Math.min(rows, size[k]) * inner;
    const gradPer = grad ? d : 0;
    const argsBytes = 5 * d * 8;
    const valuesBytes = bandMax * 4;
    const bytes = argsBytes + valuesBytes + bandMax * gradPer * 4;
    const base = native.scratchOf(bytes, `a grid band of ${bandMax} samples`);
    const pv = base + argsBytes;
    const pg = pv + valuesBytes;
    for (let r0 = 0; r0 < size[k]; r0 += rows) {
      const r1 = Math.min(size[k], r0 + rows);
      const start = g.start.slice();
      const sub = size.slice();
      start[k] += r0;
      sub[k] = r1 - r0;
      const m = (r1 - r0) * inner;
      new Float64Array(native.memory.buffer, base, 5 * d).set([...g.full, ...g.origin, ...g.step, ...start, ...sub]);
      const status = native.call('nf_fill_grid', h, d, base, pv, m, grad ? pg : 0, m * gradPer);
      native.check(status);
      const mem = native.memory.buffer;
      values.set(new Float32Array(mem, pv, m), r0 * inner);
      if (grad) grad.set(new Float32Array(mem, pg, m * d), r0 * inner * d);
    }
  }

  sample(points) {
    const flat = flatPoints(points, this.dims);
    const values = new Float32Array(flat.length / this.dims);
    this.#fillPoints(flat, values, null);
    return values;
  }

  gradient(points) {
    const flat = flatPoints(points, this.dims);
    this.#gradientOffered();
    const values = new Float32Array(flat.length / this.dims);
    const gradient = new Float32Array(flat.length);
    this.#fillPoints(flat, values, gradient);
    return { values, gradient };
  }

  #fillPoints(flat, values, grad) {
    const h = this.#live();
    const native = this.#native;
    const d = this.dims;
    const n = values.length;
    if (n === 0) return;
    const batch = Math.min(n, POINT_BATCH);
    const gd = grad ? d : 0;
    const base = native.scratchOf(batch * d * 8 + batch * 4 + batch * gd * 4, `${batch} points`);
    const pv = base + batch * d * 8;
    const pg = pv + batch * 4;
    for (let i0 = 0; i0 < n; i0 += batch) {
      const m = Math.min(batch, n - i0);
      new Float64Array(native.memory.buffer, base, m * d).set(flat.subarray(i0 * d, (i0 + m) * d));
      const status = native.call('nf_fill_points', h, base, m * d, pv, m, grad ? pg : 0, m * gd);
      native.check(status);
      const mem = native.memory.buffer;
      values.set(new Float32Array(mem, pv, m), i0);
      if (grad) grad.set(new Float32Array(mem, pg, m * d), i0 * d);
    }
  }

  toString() {
    return `Field(${this.json.replace(/\s+/g, '')})`;
  }
}

function compile(native, p, n, text) {
  const h = native.call('nf_field_new', p, n);
  if (h === 0) {
    const e = native.error();
    // The JSON was written here from keywords: its line and column say nothing to the caller.
    if (text === null) e.message = e.message.replace(/ at line \d+ column \d+$/, '');
    throw e;
  }
  return h;
}

/** The recipe JSON of `new Field({...})`: the table's keys, the fractal's keys also at the top. */
function recipeFromKeywords(native, params) {
  const fractalKeys = native.params
    .filter((p) => p.key.startsWith('fractal.') && p.key !== 'fractal.type')
    .map((p) => p.key.slice('fractal.'.length));
  const recipe = { kind: 'perlin' };
  const flat = {};
  for (const [k, v] of Object.entries(params)) {
    if (v === undefined) continue;
    if (fractalKeys.includes(k) && !native.paramByKey.has(k)) flat[k] = v;
    else recipe[k] = v;
  }
  if (recipe.fractal !== undefined || Object.keys(flat).length > 0) {
    let fr;
    const given = recipe.fractal;
    if (given === undefined) fr = { type: 'fbm' };
    else if (typeof given === 'string') fr = { type: given };
    else if (given !== null && typeof given === 'object' && !Array.isArray(given)) fr = { ...given };
    else {
      throw new TypeError(
        `argument \`fractal\` is ${show(given)}; allowed a type name (fbm, ridged, billow, turbulence, hybrid) or an object`,
      );
    }
    for (const [k, v] of Object.entries(flat)) {
      if (k in fr && fr[k] !== v) {
        throw new RangeError(`argument \`${k}\` is ${show(v)} but \`fractal\` has ${k} = ${show(fr[k])}; give one`);
      }
      fr[k] = v;
    }
    recipe.fractal = fr;
  }
  return recipeJson(native, recipe);
}

// ---- colour ------------------------------------------------------------------------------

function finite(name, v, words = 'a finite number') {
  if (typeof v !== 'number') throw new TypeError(`argument \`${name}\` is ${show(v)}; allowed ${words}`);
  if (!Number.isFinite(v)) throw new RangeError(`argument \`${name}\` is ${show(v)}; allowed ${words}`);
  return v;
}

function parseColour(i, c) {
  if (typeof c === 'string') {
    let h = c.trim().replace(/^#/, '');
    if (h.length === 3) h = [...h].map((ch) => ch + ch).join('');
    if (!/^[0-9a-fA-F]{6}$/.test(h)) {
      throw new RangeError(`argument \`gradient\` stop ${i}: colour ${show(c)} is not #RRGGBB or #RGB`);
    }
    const v = parseInt(h, 16);
    return [(v >> 16) & 255, (v >> 8) & 255, v & 255];
  }
  if ((Array.isArray(c) || ArrayBuffer.isView(c)) && c.length === 3) {
    return Array.from(c, (x) => {
      if (typeof x !== 'number' || !Number.isInteger(x) || x < 0 || x > 255) {
        throw new RangeError(`argument \`gradient\` stop ${i}: colour [${Array.from(c).join(', ')}]; allowed three integers 0 to 255`);
      }
      return x;
    });
  }
  throw new TypeError(`argument \`gradient\` stop ${i}: colour ${show(c)}; allowed [r, g, b] or '#rrggbb'`);
}

/** Run `f(handle)` with the gradient `spec` compiled in `native`. */
function withGradient(native, spec, f) {
  let h;
  if (typeof spec === 'string') {
    h = native.withText(spec, (p, n) => native.call('nf_gradient_new', p, n));
  } else if (Array.isArray(spec)) {
    const buf = new Float64Array(spec.length * 4);
    spec.forEach((s, i) => {
      if (!Array.isArray(s) || s.length !== 2) {
        throw new TypeError(`argument \`gradient\` stop ${i} is ${show(s)}; allowed [position, colour] pairs`);
      }
      buf[4 * i] = finite(`gradient[${i}][0]`, s[0], 'a position from 0 to 1');
      buf.set(parseColour(i, s[1]), 4 * i + 1);
    });
    const p = native.alloc(Math.max(buf.byteLength, 8), 'the gradient');
    try {
      new Float64Array(native.memory.buffer, p, buf.length).set(buf);
      h = native.call('nf_gradient_from_stops', p, spec.length);
    } finally {
      native.dealloc(p, Math.max(buf.byteLength, 8));
    }
  } else {
    throw new TypeError(
      `argument \`gradient\` is ${show(spec)}; allowed a preset name (${native.presets.join(', ')}), ` +
        "a stop string like '0:#001040,1:#ffffff', or an array of [position, colour] pairs",
    );
  }
  if (h === 0) throw native.error();
  try {
    return f(h);
  } finally {
    native.x.nf_gradient_free(h);
  }
}

function float32Values(name, v) {
  if (v instanceof Float32Array) return v;
  if (Array.isArray(v) || ArrayBuffer.isView(v)) return Float32Array.from(v);
  throw new TypeError(`argument \`${name}\` is ${show(v)}; allowed a Float32Array (or an array of numbers)`);
}

function rangeOf(r) {
  if (r instanceof Field) return r.range;
  if ((Array.isArray(r) || ArrayBuffer.isView(r)) && r.length === 2) {
    const lo = finite('range[0]', r[0]);
    const hi = finite('range[1]', r[1]);
    if (!(lo < hi)) throw new RangeError(`argument \`range\` is [${lo}, ${hi}]; allowed [lo, hi] with lo < hi`);
    return [lo, hi];
  }
  throw new TypeError(`argument \`range\` is ${show(r)}; allowed [lo, hi] or a Field (its range)`);
}

/** Process `n` items in pieces of at most `per` through module scratch. */
function pieces(n, per, f) {
  for (let i0 = 0; i0 < n; i0 += per) f(i0, Math.min(per, n - i0));
}

export function colorize(values, opts = {}) {
  const o = options('options', opts);
  unknownOptions('options', o, ['gradient', 'range', 'out', 'module']);
  const native = getNative(o.module);
  const v = float32Values('values', values);
  const [lo, hi] = rangeOf(o.range ?? [-1, 1]);
  const n = v.length;
  let out = o.out;
  if (out === undefined) out = new Uint8ClampedArray(4 * n);
  else if (!(out instanceof Uint8ClampedArray || out instanceof Uint8Array) || out.length !== 4 * n) {
    throw new TypeError(`argument \`out\` is ${show(out)}; allowed a Uint8ClampedArray of ${4 * n} bytes`);
  }
  withGradient(native, o.gradient ?? 'terrain', (g) => {
    const per = Math.min(n, BAND_SAMPLES);
    const base = native.scratchOf(per * 8, 'colours');
    pieces(n, per, (i0, m) => {
      new Float32Array(native.memory.buffer, base, m).set(v.subarray(i0, i0 + m));
      native.call('nf_colorize', g, base, m, lo, hi, base + per * 4);
      out.set(new Uint8Array(native.memory.buffer, base + per * 4, 4 * m), 4 * i0);
    });
  });
  return out;
}

export function gradientStops(spec, opts = {}) {
  const native = getNative(options('options', opts).module);
  return withGradient(native, spec, (g) => JSON.parse(native.text(native.call('nf_gradient_stops', g))));
}

function gradArgs(grad, dims) {
  const g = float32Values('grad', grad);
  if (!Number.isInteger(dims) || dims < 1 || dims > 4) {
    throw new RangeError(`option \`dims\` is ${show(dims)}; allowed 1 to 4 (the field's dims)`);
  }
  if (g.length % dims !== 0) {
    throw new RangeError(`argument \`grad\` has ${g.length} values, not a multiple of dims = ${dims}`);
  }
  return g;
}

function lightOf(light, native) {
  if (light === undefined) return native.defaultLight;
  if (!(Array.isArray(light) || ArrayBuffer.isView(light)) || light.length !== 3) {
    throw new TypeError(`option \`light\` is ${show(light)}; allowed a non-zero 3-vector, e.g. [-1, -1, 1.4]`);
  }
  const l = Array.from(light, (x, i) => finite(`light[${i}]`, x));
  const len = Math.hypot(...l);
  if (!(len > 0)) throw new RangeError('option `light` is [0, 0, 0]; allowed a non-zero 3-vector');
  return l.map((x) => x / len);
}

export function hillshade(grad, opts = {}) {
  const o = options('options', opts);
  unknownOptions('options', o, ['dims', 'zScale', 'light', 'module']);
  const native = getNative(o.module);
  const dims = o.dims ?? 2;
  const g = gradArgs(grad, dims);
  const z = finite('zScale', o.zScale ?? 1);
  const [lx, ly, lz] = lightOf(o.light, native);
  const n = g.length / dims;
  const out = new Float32Array(n);
  const per = Math.min(n, BAND_SAMPLES);
  const base = native.scratchOf(per * (dims + 1) * 4, 'shading');
  pieces(n, per, (i0, m) => {
    new Float32Array(native.memory.buffer, base, m * dims).set(g.subarray(i0 * dims, (i0 + m) * dims));
    native.call('nf_hillshade', base, m, dims, z, lx, ly, lz, base + per * dims * 4);
    out.set(new Float32Array(native.memory.buffer, base + per * dims * 4, m), i0);
  });
  return out;
}

export function shade(rgba, grad, opts = {}) {
  const o = options('options', opts);
  unknownOptions('options', o, ['dims', 'zScale', 'light', 'ambient', 'module']);
  const native = getNative(o.module);
  const s = hillshade(grad, { dims: o.dims, zScale: o.zScale, light: o.light, module: o.module });
  if (!(rgba instanceof Uint8ClampedArray || rgba instanceof Uint8Array)) {
    throw new TypeError(`argument \`rgba\` is ${show(rgba)}; allowed a Uint8ClampedArray from colorize`);
  }
  if (rgba.length !== 4 * s.length) {
    throw new RangeError(`argument \`rgba\` has ${rgba.length} bytes; this gradient needs ${4 * s.length}`);
  }
  const ambient = finite('ambient', o.ambient ?? 0.35, '0 to 1');
  if (!(ambient >= 0 && ambient <= 1)) throw new RangeError(`option \`ambient\` is ${ambient}; allowed 0 to 1`);
  const n = s.length;
  const out = new Uint8ClampedArray(4 * n);
  const per = Math.min(n, BAND_SAMPLES);
  const base = native.scratchOf(per * 8, 'shading');
  pieces(n, per, (i0, m) => {
    new Uint8Array(native.memory.buffer, base, 4 * m).set(rgba.subarray(4 * i0, 4 * (i0 + m)));
    new Float32Array(native.memory.buffer, base + per * 4, m).set(s.subarray(i0, i0 + m));
    native.call('nf_shade_rgba', base, base + per * 4, m, ambient);
    out.set(new Uint8Array(native.memory.buffer, base, 4 * m), 4 * i0);
  });
  return out;
}

export function normalMap(grad, opts = {}) {
  const o = options('options', opts);
  unknownOptions('options', o, ['dims', 'zScale', 'module']);
  const native = getNative(o.module);
  const dims = o.dims ?? 2;
  const g = gradArgs(grad, dims);
  const z = finite('zScale', o.zScale ?? 1);
  const n = g.length / dims;
  const out = new Uint8ClampedArray(4 * n);
  const per = Math.min(n, BAND_SAMPLES);
  const base = native.scratchOf(per * (dims + 1) * 4, 'a normal map');
  pieces(n, per, (i0, m) => {
    new Float32Array(native.memory.buffer, base, m * dims).set(g.subarray(i0 * dims, (i0 + m) * dims));
    native.call('nf_normal_map', base, m, dims, z, base + per * dims * 4);
    out.set(new Uint8Array(native.memory.buffer, base + per * dims * 4, 4 * m), 4 * i0);
  });
  return out;
}

// ---- files -------------------------------------------------------------------------------

export function encodePng(rgba, width, height, opts = {}) {
  const native = getNative(options('options', opts).module);
  const w = count('width', width, '1 or more pixels');
  const h = count('height', height, '1 or more pixels');
  if (!(rgba instanceof Uint8ClampedArray || rgba instanceof Uint8Array)) {
    throw new TypeError(`argument \`rgba\` is ${show(rgba)}; allowed a Uint8ClampedArray (ImageData layout)`);
  }
  if (rgba.length !== 4 * w * h) {
    throw new RangeError(`argument \`rgba\` has ${rgba.length} bytes; ${w} x ${h} pixels need ${4 * w * h}`);
  }
  const p = native.alloc(Math.max(rgba.length, 1), `a ${w} x ${h} image`);
  try {
    new Uint8Array(native.memory.buffer, p, rgba.length).set(rgba);
    native.check(native.call('nf_png_rgba', p, w, h));
  } finally {
    native.dealloc(p, Math.max(rgba.length, 1));
  }
  return native.bytes(native.x.nf_text_len());
}

export function encodeNpy(values, shape, opts = {}) {
  const native = getNative(options('options', opts).module);
  const v = float32Values('values', values);
  const s = typeof shape === 'number' ? [shape] : shape;
  if (!Array.isArray(s) || s.length < 1) throw new TypeError(`argument \`shape\` is ${show(shape)}; allowed an array of whole numbers`);
  const dims = s.map((x, i) => count(`shape[${i}]`, x));
  const n = dims.reduce((a, b) => a * b, 1);
  if (n !== v.length) throw new RangeError(`argument \`shape\` [${dims.join(', ')}] has ${n} values; \`values\` has ${v.length}`);
  // numpy order (outermost first) is what .npy stores: the reverse of the x-first shape.
  const np = dims.slice().reverse();
  const valuesBytes = Math.ceil((v.length * 4) / 8) * 8;
  const bytes = valuesBytes + np.length * 8;
  const p = native.alloc(Math.max(bytes, 8), 'the .npy data');
  try {
    new Float32Array(native.memory.buffer, p, v.length).set(v);
    const ps = p + valuesBytes;
    new Float64Array(native.memory.buffer, ps, np.length).set(np);
    return native.bytes(native.call('nf_npy', p, v.length, ps, np.length));
  } finally {
    native.dealloc(p, Math.max(bytes, 8));
  }
}
