// The module for engines without WebAssembly SIMD (src/strip.js): the shipped module with its
// SIMD functions' bodies replaced by `unreachable`. Node's V8 always runs SIMD, so the test of
// "valid without SIMD" is wabt's validator with SIMD disabled (CI installs wabt, and js/build.sh
// needs it); the scalar lanes' bits are tested by the vectors (test/vectors.test.js), which
// replay every case on the stripped module.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, test } from 'vitest';
import { info, load } from '../src/index.js';
import { SIMD_SECTION, leb, sections, simdList, withoutSimd } from '../src/strip.js';
import { BUILDS, REPO } from './helpers.js';

const SHIPPED = readFileSync(join(REPO, 'js', 'dist', 'noisefield.wasm'));

/** The code section's bodies as byte arrays. */
function bodies(bytes) {
  const code = sections(bytes).find((s) => s.id === 10);
  let [n, i] = leb(bytes, code.start);
  const out = [];
  for (; n > 0; n--) {
    const [size, at] = leb(bytes, i);
    out.push(bytes.subarray(at, at + size));
    i = at + size;
  }
  return out;
}

/** The first and count the shipped module lists. */
function listed() {
  const [section] = WebAssembly.Module.customSections(new WebAssembly.Module(SHIPPED), SIMD_SECTION);
  const b = new Uint8Array(section);
  const [first, i] = leb(b, 0);
  const [count] = leb(b, i);
  return { first, count };
}

const HAVE_VALIDATE = (() => {
  try {
    execFileSync('wasm-validate', ['--version'], { stdio: 'ignore' });
    return true;
  } catch {
    if (process.env.CI === 'true') throw new Error('CI needs wabt (js/test.sh installs it)');
    return false;
  }
})();

/** Whether wabt's validator accepts `bytes` with SIMD disabled. */
function validWithoutSimd(bytes) {
  const dir = mkdtempSync(join(tmpdir(), 'noisefield-strip-'));
  try {
    writeFileSync(join(dir, 'm.wasm'), bytes);
    execFileSync('wasm-validate', ['--disable-simd', join(dir, 'm.wasm')], { stdio: 'pipe' });
    return true;
  } catch {
    return false;
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

describe('the module without its SIMD functions', () => {
  const stripped = withoutSimd(SHIPPED);

  test('lists its SIMD functions, the last ones of the code section', () => {
    const { first, count } = listed();
    const all = bodies(SHIPPED);
    expect(count).toBeGreaterThan(50);
    expect(first + count).toBe(all.length);
    // 0xfd is the SIMD prefix; every listed body holds one somewhere, kept bodies are checked by
    // the validator below.
    for (const body of all.slice(first)) expect(body.includes(0xfd)).toBe(true);
  });

  test('changes only the listed bodies, the types and the list', () => {
    const { first } = listed();
    const [a, b] = [bodies(SHIPPED), bodies(stripped)];
    expect(b.length).toBe(a.length);
    for (let i = 0; i < first; i++) expect(Buffer.from(b[i]).equals(Buffer.from(a[i])), `body ${i}`).toBe(true);
    for (let i = first; i < a.length; i++) expect([...b[i]]).toEqual([0, 0x00, 0x0b]);
    const mod = new WebAssembly.Module(stripped);
    expect(WebAssembly.Module.customSections(mod, SIMD_SECTION)).toEqual([]);
    expect(WebAssembly.Module.exports(mod)).toEqual(WebAssembly.Module.exports(new WebAssembly.Module(SHIPPED)));
  });

  test('is valid WebAssembly without SIMD (wabt: wasm-validate --disable-simd)', (ctx) => {
    if (!HAVE_VALIDATE) {
      ctx.skip('wasm-validate not found (Debian: apt-get install wabt)');
      return;
    }
    expect(validWithoutSimd(stripped)).toBe(true);
    // And the check can fail: the shipped module is not valid without SIMD.
    expect(validWithoutSimd(SHIPPED)).toBe(false);
  });

  test('writes i32 for v128 in the types, on a module that has such a type', (ctx) => {
    // Two functions: `one` () -> i32, and a SIMD one, (v128) -> v128, listed as the last.
    const name = [...new TextEncoder().encode(SIMD_SECTION)];
    const custom = [name.length, ...name, 1, 1];
    const tiny = new Uint8Array([
      0, 0x61, 0x73, 0x6d, 1, 0, 0, 0,
      1, 10, 2, 0x60, 0, 1, 0x7f, 0x60, 1, 0x7b, 1, 0x7b, // types
      3, 3, 2, 0, 1, // functions
      7, 7, 1, 3, 0x6f, 0x6e, 0x65, 0, 0, // export "one"
      10, 11, 2, 4, 0, 0x41, 1, 0x0b, 4, 0, 0x20, 0, 0x0b, // i32.const 1; local.get 0
      0, custom.length, ...custom,
    ]);
    const out = withoutSimd(tiny);
    expect([...out.subarray(8, 20)]).toEqual([1, 10, 2, 0x60, 0, 1, 0x7f, 0x60, 1, 0x7f, 1, 0x7f]);
    const { exports } = new WebAssembly.Instance(new WebAssembly.Module(out), {});
    expect(exports.one()).toBe(1);
    if (!HAVE_VALIDATE) {
      ctx.skip('wasm-validate not found (Debian: apt-get install wabt)');
      return;
    }
    expect(validWithoutSimd(tiny)).toBe(false);
    expect(validWithoutSimd(out)).toBe(true);
  });

  test('runs the scalar lanes, the shipped module the simd128 ones', () => {
    expect(info(BUILDS.scalar).backend).toBe('scalar');
    expect(info(BUILDS.simd128).backend).toBe('simd128');
  });

  test('cannot be stripped twice, and a compiled module must match `simd`', async () => {
    expect(() => withoutSimd(stripped)).toThrow(/no `noisefield.simd` section/);
    const compiled = new WebAssembly.Module(SHIPPED);
    await expect(load({ simd: false, wasm: compiled })).rejects.toThrow(TypeError);
    await expect(load({ simd: false, wasm: compiled })).rejects.toThrow(/compiled module with its SIMD functions/);
    expect(info(await load({ simd: true, wasm: compiled })).backend).toBe('simd128');
    expect(info(await load({ simd: false, wasm: new WebAssembly.Module(stripped) })).backend).toBe('scalar');
    // Bytes that cannot be stripped: a TypeError naming the option.
    await expect(load({ simd: false, wasm: new Uint8Array([1, 2, 3]) })).rejects.toThrow(
      /option `wasm` is a Uint8Array of 3, whose bytes are not a module/,
    );
    await expect(load({ simd: false, wasm: stripped })).rejects.toThrow(TypeError);
    await expect(load({ simd: false, wasm: stripped })).rejects.toThrow(/without the list of its SIMD functions/);
    expect(simdList(stripped)).toBe(null);
    expect(simdList(SHIPPED)).toEqual(listed());
  });
});
