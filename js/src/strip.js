// The module for an engine without WebAssembly SIMD: the shipped module (dist/noisefield.wasm)
// with the bodies of its SIMD functions replaced by `unreachable`.
//
// The module holds both lane backends of the core, and an engine without SIMD refuses it whole
// if one SIMD instruction is anywhere in it. js/wasm-order.mjs places every function that holds
// a SIMD instruction (the simd128 backend's fills and kernels, and nothing else: it checks
// their names) after all the others and lists them in the custom section `noisefield.simd` as
// two LEB128 numbers, the code-section index of the first and their count. Stripping:
//   * replaces each of those bodies by `unreachable` (no locals): valid for any signature;
//   * writes `i32` for every `v128` in the type section, whose function types would otherwise
//     name a type such an engine does not know (only stripped functions could have them; Rust
//     passes `v128` values by pointer, so today's module has none, and test/strip.test.js
//     checks the rewrite on a small module that has one);
//   * drops the custom section, which is how the module tells its loader (src/core.js,
//     `Native`) that its SIMD functions are gone and fills must run on the scalar lanes.
// Nothing else changes, so the scalar lanes run the very bytes the linker wrote.
// js/wasm-order.mjs checks the result with wabt's `wasm-validate --disable-simd` at build time.

/** The custom section that lists the SIMD functions. */
export const SIMD_SECTION = 'noisefield.simd';

const V128 = 0x7b;
const I32 = 0x7f;

/** An unsigned LEB128 number at `b[i]`: [value, next index]. */
export function leb(b, i) {
  let r = 0;
  let s = 0;
  for (;;) {
    if (i >= b.length) throw new RangeError('noisefield: the module ends inside a number');
    const x = b[i++];
    r += (x & 0x7f) * 2 ** s;
    s += 7;
    if (x < 0x80) return [r, i];
  }
}

/** `n` as unsigned LEB128 bytes. */
export function lebBytes(n) {
  const out = [];
  do {
    let x = n % 128;
    n = Math.floor(n / 128);
    if (n > 0) x |= 0x80;
    out.push(x);
  } while (n > 0);
  return out;
}

/** `bytes` as a Uint8Array over the same memory. */
function u8(bytes) {
  return ArrayBuffer.isView(bytes)
    ? new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength)
    : new Uint8Array(bytes);
}

/**
 * The sections of a module (a Uint8Array): [{ id, head, start, end, name?, payload? }], where
 * `head..end` is the whole section, `start..end` its contents and, for a custom section,
 * `payload..end` what follows its name.
 */
export function sections(bytes) {
  const magic = [0x00, 0x61, 0x73, 0x6d, 0x01, 0x00, 0x00, 0x00];
  if (bytes.length < 8 || magic.some((m, k) => bytes[k] !== m)) {
    throw new RangeError('noisefield: not a WebAssembly module (version 1)');
  }
  const out = [];
  let i = 8;
  while (i < bytes.length) {
    const id = bytes[i];
    const [size, start] = leb(bytes, i + 1);
    const s = { id, head: i, start, end: start + size };
    if (id === 0) {
      const [n, j] = leb(bytes, start);
      s.name = new TextDecoder().decode(bytes.subarray(j, j + n));
      s.payload = j + n;
    }
    out.push(s);
    i = s.end;
  }
  return out;
}

/** The custom section `noisefield.simd` that lists the SIMD functions: the code-section index of
 * the first and their count (js/wasm-order.mjs appends it). */
export function simdSection(first, count) {
  const name = new TextEncoder().encode(SIMD_SECTION);
  const payload = [...lebBytes(name.length), ...name, ...lebBytes(first), ...lebBytes(count)];
  return new Uint8Array([0, ...lebBytes(payload.length), ...payload]);
}

/** What the module's `noisefield.simd` section lists, `{ first, count }`, or null if it has none
 * (not the shipped module, or stripped already). Throws a RangeError if `bytes` is not a module. */
export function simdList(bytes) {
  const b = u8(bytes);
  const list = sections(b).find((s) => s.id === 0 && s.name === SIMD_SECTION);
  if (!list) return null;
  const [first, j] = leb(b, list.payload);
  const [count] = leb(b, j);
  return { first, count };
}

/** The type section's contents with `v128` written as `i32` (the same length). */
function typesWithoutV128(bytes, s) {
  const t = bytes.slice(s.start, s.end);
  let [count, i] = leb(t, 0);
  for (; count > 0; count--) {
    if (t[i] !== 0x60) throw new Error('noisefield: a type that is not a function type');
    i++;
    for (let vec = 0; vec < 2; vec++) {
      let n;
      [n, i] = leb(t, i);
      for (; n > 0; n--, i++) if (t[i] === V128) t[i] = I32;
    }
  }
  return t;
}

/** The code section's contents with bodies `first .. first + count - 1` replaced by `unreachable`. */
function codeWithoutSimd(bytes, s, first, count) {
  const parts = [];
  let [n, i] = leb(bytes, s.start);
  if (first + count !== n) throw new Error('noisefield: the SIMD functions are not the last ones');
  parts.push(lebBytes(n));
  for (let f = 0; f < n; f++) {
    const [size, body] = leb(bytes, i);
    // Locals: none; `unreachable`; `end`.
    parts.push(f < first ? bytes.subarray(i, body + size) : [3, 0, 0x00, 0x0b]);
    i = body + size;
  }
  return parts;
}

/** A section: id, size, contents. */
function section(id, parts) {
  const len = parts.reduce((a, p) => a + p.length, 0);
  return [[id], lebBytes(len), ...parts];
}

/**
 * The module without its SIMD functions (see the file's comment), as new bytes; `bytes` is the
 * shipped module. Throws if it has no `noisefield.simd` section (it is not that module, or was
 * stripped already).
 */
export function withoutSimd(bytes) {
  const b = u8(bytes);
  const list = simdList(b);
  if (!list) throw new Error(`noisefield: the module has no \`${SIMD_SECTION}\` section to strip by`);
  const { first, count } = list;
  const parts = [b.subarray(0, 8)];
  for (const s of sections(b)) {
    if (s.id === 0 && s.name === SIMD_SECTION) continue;
    if (s.id === 1) parts.push(...section(1, [typesWithoutV128(b, s)]));
    else if (s.id === 10) parts.push(...section(10, codeWithoutSimd(b, s, first, count)));
    else parts.push(b.subarray(s.head, s.end));
  }
  const out = new Uint8Array(parts.reduce((a, p) => a + p.length, 0));
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}
