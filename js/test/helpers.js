// Shared by the tests: the module loaded for each backend, once per test file, and the
// repository's paths.
import { existsSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { init, load } from '../src/index.js';

export const REPO = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');

/** The module twice: as shipped, on its simd128 lanes (engines with SIMD, as Node 20's V8 is), and
 * stripped of its SIMD functions as on an engine without SIMD (src/strip.js), on its scalar lanes. */
export const BUILDS = { simd128: await load({ simd: true }), scalar: await load({ simd: false }) };

// The default module, for calls without `{ module }`.
await init();

/** The float32 bit patterns of `a` as 8-digit hex words, as the vector files write them. */
export function hex(a) {
  const u = new Uint32Array(a.buffer, a.byteOffset, a.length);
  return Array.from(u, (w) => w.toString(16).padStart(8, '0'));
}

/** The debug CLI that `cargo test --workspace` builds (js/test.sh builds it where missing). */
export function cliPath() {
  const p =
    process.env.NOISEFIELD_BIN ?? join(process.env.CARGO_TARGET_DIR ?? join(REPO, 'target'), 'debug', 'noisefield');
  if (!existsSync(p)) {
    throw new Error(`the noisefield CLI is not at ${p}: run \`cargo build -p noisefield-cli\` (js/test.sh does)`);
  }
  return p;
}
