// Types of the noisefield npm package (src/index.js, src/core.js). Conventions: shapes, origins
// and steps are x first ([width, height, depth, time]); grids are row-major with x fastest
// (out[y * width + x]); gradients are interleaved (grad[s * dims + a] = d value / d x_a).

/** A loaded WebAssembly module (from `load` or `init`), for the `module` options. */
export interface NoisefieldModule {
  /** The lane backend fills run on: `"simd128"` or `"scalar"`. */
  readonly backend: 'simd128' | 'scalar';
  /** The Rust core's version. */
  readonly version: string;
  /** The module's memory (its byte length grows to the largest fill band once, then stays). */
  readonly memory: WebAssembly.Memory;
  /** The compiled code, as workers receive it. */
  readonly module: WebAssembly.Module;
  /** The core's parameter table: every recipe key. */
  readonly params: readonly RecipeParam[];
}

/** One entry of the core's parameter table (`noisefield::params::PARAMS`). */
export interface RecipeParam {
  /** The dotted key: `seed`, `fractal.octaves`. */
  readonly key: string;
  readonly type: 'integer' | 'number' | 'choice' | 'object' | 'per-axis' | 'integer-list' | 'number-list';
  /** A choice's names (empty for other types). */
  readonly choices: readonly string[];
  /** What is allowed, in the words of the error messages: `1 to 32`. */
  readonly allowed: string;
  /** What the key means, with its default. */
  readonly description: string;
}

export interface LoadOptions {
  /** The simd128 lanes (true), the scalar lanes with the SIMD functions stripped as on an engine
   * without SIMD (false), or whichever the engine runs (default). */
  simd?: boolean;
  /** Where the module's code comes from, instead of the shipped `dist/noisefield.wasm`. A
   * compiled `WebAssembly.Module` is used as it is, so it must match `simd` (a `TypeError`
   * otherwise). */
  wasm?: URL | string | ArrayBuffer | ArrayBufferView | Response | WebAssembly.Module;
}

/** Load the module (not made the default; pass it as `{ module }`). */
export function load(options?: LoadOptions): Promise<NoisefieldModule>;
/** Load the default module, once; every call without options returns the same promise. */
export function init(options?: LoadOptions): Promise<NoisefieldModule>;
/** Instantiate a module from compiled code. */
export function instantiate(module: WebAssembly.Module): Promise<NoisefieldModule>;
/** Whether this engine runs WebAssembly SIMD (validates a tiny simd128 module). */
export function simdSupported(): boolean;

export interface Info {
  backend: 'simd128' | 'scalar';
  version: string;
  params: readonly RecipeParam[];
  /** Top-level recipe keys. */
  recipeKeys: string[];
  /** Fractal keys that `new Field({...})` also takes at the top level (`octaves`, `gain`, ...). */
  fractalKeys: string[];
  /** The colour presets. */
  presets: readonly string[];
  /** The default light of `hillshade` / `shade`: from the upper left, 45 degrees up. */
  defaultLight: readonly [number, number, number];
}
/** Facts about a loaded module (the default one unless given). */
export function info(module?: NoisefieldModule): Info;

/** A JSON recipe value; BigInt for whole numbers past 2^53 (64-bit seeds). */
export type RecipeValue = number | bigint | string | boolean | null | RecipeValue[] | { [key: string]: RecipeValue | undefined };
/** A recipe (spec/recipe.schema.json). */
export interface Recipe {
  kind: string;
  [key: string]: RecipeValue | undefined;
}

/** The keywords of `new Field({...})`: the recipe's keys, and the fractal's keys at the top level. */
export interface FieldParams {
  kind?: 'white' | 'value' | 'value-cubic' | 'perlin' | 'simplex' | 'cellular' | 'sines' | (string & {});
  dims?: 1 | 2 | 3 | 4;
  seed?: number | bigint;
  hash?: 'prime' | 'table';
  table?: { [key: string]: RecipeValue };
  interp?: 'lerp' | 'smerp' | 'quintic' | 'cosine';
  frequency?: number;
  wavelength?: number;
  range?: 'signed' | 'unit';
  /** A type name (`fbm`, `ridged`, `billow`, `turbulence`, `hybrid`) or the whole object. */
  fractal?: string | { [key: string]: RecipeValue };
  octaves?: number;
  lacunarity?: number;
  gain?: number;
  hurst?: number;
  seed_offset?: number | bigint;
  jitter?: number;
  offset?: number;
  warp?: { [key: string]: RecipeValue };
  period?: number | number[];
  cellular?: { [key: string]: RecipeValue };
  sines?: { [key: string]: RecipeValue };
  compat?: 'perlin2002' | 'gustavson2005';
  [key: string]: RecipeValue | undefined;
}

export interface ModuleOption {
  /** The module to use instead of the default one (`init`). */
  module?: NoisefieldModule;
}

/** A number for every axis, or one per axis, x first. */
export type Coords = number | ArrayLike<number>;

export interface GridOptions {
  /** The coordinate of sample 0 (default 0). */
  origin?: Coords;
  /** The distance between samples (default 1; negative flips an axis). */
  step?: Coords;
  /** Fill only the block of `size` samples starting at sample `start` of the grid (tiles). */
  start?: ArrayLike<number>;
  size?: ArrayLike<number>;
}

export interface ValuesAndGradient {
  /** The values. */
  values: Float32Array;
  /** d value / d x_a at sample s in `gradient[s * dims + a]`. */
  gradient: Float32Array;
}

/** Points: `[[x, y], ...]`, or a flat array of `dims` numbers per point (Float64Array). */
export type Points = ArrayLike<number> | ArrayLike<ArrayLike<number>>;

/**
 * A noise field compiled from a recipe. Immutable; its WebAssembly memory is freed by `free()`
 * or, failing that, when the object is collected.
 *
 * Bad recipes throw `RangeError` (a value of the right type outside what is allowed: the
 * message names the key, the value and the range, as the CLI and Python do), `TypeError` (a
 * wrong type, a missing or unknown key) or `SyntaxError` (JSON text that is not JSON).
 */
export class Field {
  /** `new Field({ kind: 'perlin', seed: 7, wavelength: 64, octaves: 6 })`; `kind` defaults to perlin. */
  constructor(params?: FieldParams, options?: ModuleOption);
  /** A field from a recipe object or JSON text (the files the CLI reads). */
  static fromRecipe(recipe: Recipe | string, options?: ModuleOption): Field;
  /** Coordinates per point, 1 to 4. */
  readonly dims: number;
  /** The guaranteed output range: [-1, 1] or [0, 1]. */
  readonly range: readonly [number, number];
  /** Whether analytic gradients are offered (`gradient`, `gridGradient`). */
  readonly hasGradient: boolean;
  /** The recipe as JSON text, defaults filled in (exact for 64-bit seeds). */
  readonly json: string;
  /** The recipe as an object (seeds past 2^53 lose digits here: read `json`). */
  readonly recipe: Recipe;
  /** The module the field lives in. */
  readonly module: NoisefieldModule;
  toJSON(): Recipe;
  /**
   * Sample a regular grid of `shape` samples (x first; a number for 1D): row-major with x
   * fastest, `out[y * shape[0] + x]`, the CLI's `.npy` bytes. Cost: one evaluation per sample.
   */
  grid(shape: number | ArrayLike<number>, options?: GridOptions & { out?: Float32Array }): Float32Array;
  /** Values and gradients of a grid (fields with `hasGradient`). */
  gridGradient(shape: number | ArrayLike<number>, options?: GridOptions): ValuesAndGradient;
  /**
   * `grid` on workers (worker_threads in Node, Web Workers in browsers): the same bits. With an
   * `out` over a `SharedArrayBuffer` the workers write into it and nothing is copied back.
   */
  gridParallel(
    shape: number | ArrayLike<number>,
    options?: GridOptions & { out?: Float32Array; pool?: Pool; pieces?: number },
  ): Promise<Float32Array>;
  /** Values at points; NaN where a coordinate is not finite or beyond the lattice's 2^52 cells. */
  sample(points: Points): Float32Array;
  /** Values and gradients at points. */
  gradient(points: Points): ValuesAndGradient;
  /** Free the field's WebAssembly memory now (later calls throw a TypeError). */
  free(): void;
}

/** A pool of workers for parallel fills. */
export class Pool {
  constructor(options?: ModuleOption & { workers?: number });
  /** The number of workers: the machine's cores unless given (known once started). */
  readonly size: number | undefined;
  /**
   * `field.grid(shape, options)` cut into `pieces` regions (default 4 per worker); with an `out`
   * over a `SharedArrayBuffer` the workers write their regions into it in place.
   */
  grid(
    field: Field,
    shape: number | ArrayLike<number>,
    options?: GridOptions & { out?: Float32Array; pieces?: number },
  ): Promise<Float32Array>;
  /** End the workers. */
  close(): Promise<void>;
}

/** `field.gridParallel(shape, options)`. */
export function gridParallel(
  field: Field,
  shape: number | ArrayLike<number>,
  options?: GridOptions & { out?: Float32Array; pool?: Pool; pieces?: number },
): Promise<Float32Array>;

/** A colour: `[r, g, b]` (0 to 255) or `'#rrggbb'` / `'#rgb'`. */
export type Colour = readonly [number, number, number] | string;
/** A preset name, a stop string `'0:#001040,0.5:#2080ff,1:#ffffff'`, or `[position, colour]` stops. */
export type GradientSpec = string | ReadonlyArray<readonly [number, Colour]>;

/**
 * Values mapped from `range` (default [-1, 1]; a Field gives its own) through a colour gradient
 * (default `terrain`) to RGBA bytes, alpha 255: `ImageData` layout, the CLI's PNG pixels.
 */
export function colorize(
  values: ArrayLike<number>,
  options?: ModuleOption & { gradient?: GradientSpec; range?: readonly [number, number] | Field; out?: Uint8ClampedArray },
): Uint8ClampedArray;
/** The stops of a gradient: `[[position, [r, g, b]], ...]`. */
export function gradientStops(gradient: GradientSpec, options?: ModuleOption): Array<[number, [number, number, number]]>;

export interface ShadeOptions extends ModuleOption {
  /** Coordinates per sample in `grad` (the field's dims; default 2). */
  dims?: number;
  /** Height is `zScale * value` (default 1; larger is steeper). */
  zScale?: number;
  /** A light direction (normalised here), default `info().defaultLight`. */
  light?: ArrayLike<number>;
}
/** Lambert shading `max(0, n . light)` in [0, 1] from a gradient (`gridGradient`). */
export function hillshade(grad: ArrayLike<number>, options?: ShadeOptions): Float32Array;
/** Colours lit by `ambient + (1 - ambient) * hillshade` (ambient default 0.35). */
export function shade(rgba: Uint8ClampedArray | Uint8Array, grad: ArrayLike<number>, options?: ShadeOptions & { ambient?: number }): Uint8ClampedArray;
/** A tangent-space normal map (OpenGL: red +x, green +y up, blue +z), RGBA. */
export function normalMap(grad: ArrayLike<number>, options?: ModuleOption & { dims?: number; zScale?: number }): Uint8ClampedArray;

/** An 8-bit RGB PNG of RGBA pixels (alpha dropped), the CLI's encoder and bytes. */
export function encodePng(rgba: Uint8ClampedArray | Uint8Array, width: number, height: number, options?: ModuleOption): Uint8Array;
/** A `.npy` file of float32 values with an x-first shape (stored in numpy order), as the CLI writes. */
export function encodeNpy(values: ArrayLike<number>, shape: number | number[], options?: ModuleOption): Uint8Array;
