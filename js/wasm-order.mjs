// The last step of js/build.sh: lays the functions of a freshly linked .wasm out in an order that
// gzip compresses well, puts the simd128 backend's functions last and lists them, and drops the
// function names.
//   node js/wasm-order.mjs IN.wasm OUT.wasm
//
// Why the order. The package ships each kernel once per kind, lane type, hash mode, dimension and
// gradient flag (crates/noisefield/src/field.rs, `eval_octave`): hundreds of functions of 5 to
// 30 KB, many of them near copies of each other (the two hash modes of one kind and dimension
// differ in a few instructions). gzip finds a repeat only within the last 32 KB, so what it saves
// depends on which function follows which, and the linker's order puts unrelated ones side by
// side. Sorting the outlined kernels by kind, job, dimension, hash mode and gradient flag, and
// the rest by name, puts the near copies next to each other: 13% less gzipped code, with the
// very same functions (docs/PERFORMANCE.md, "JavaScript package size").
//
// Why the SIMD functions last. An engine without WebAssembly SIMD refuses the whole module if one
// function holds a SIMD instruction; src/strip.js then replaces the bodies of the functions this
// script lists in the custom section `noisefield.simd` (the code-section index of the first and
// their count), which is only possible if every function with a SIMD instruction is one that
// only the simd128 backend runs. So each function's text is searched for a `v128` type or a SIMD
// instruction, and each one found must belong to the backend by its name (generic over `Simd128`,
// in `noisefield::simd::wasm`, or core's
// `wasm32::simd128` intrinsics): anything else fails the build, naming it. The stripped module
// is then checked with `wasm-validate --disable-simd`.
//
// How. The module goes to text and back with wabt (`wasm2wat`, `wat2wasm`, Debian's `wabt`), so
// that every call and table entry, which refer to functions by name in the text, follows its
// function to its new index; `c++filt` (binutils) demangles the names (Rust's v0 mangling, which
// js/build.sh asks for, spells out the generic arguments). The instructions and constants are
// the ones the linker wrote; the vectors (js/test/vectors.test.js) check both backends bit by bit.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { simdSection, withoutSimd } from './src/strip.js';

const [input, output] = process.argv.slice(2);
if (!input || !output) {
  console.error('usage: node js/wasm-order.mjs IN.wasm OUT.wasm');
  process.exit(2);
}

/** The sort key of a function from its demangled name: the SIMD functions last; within each
 * part the kernels first, grouped, then the rest by name. */
function sortKey(name, simd) {
  const d = name.replace(/\[[0-9a-f]{16}\]/g, '');
  const last = simd ? '1' : '0';
  const m = d.match(/::outline::<(.*)>$/);
  if (!m) return `${last}|1|${d}`;
  const job = m[1];
  const kind = (job.match(/kinds::(?:\w+::)*(\w+)/) ?? [null, '-'])[1];
  const jobName = job.split('<')[0].split('::').pop();
  const dims = (job.match(/(\d): usize/) ?? [null, '-'])[1];
  const hash = job.includes('TableHash') ? 't' : 'p';
  const grad = job.includes('true: bool') ? 'g' : 'v';
  const sink = job.includes('ToAcc') ? 'a' : 'r';
  return `${last}|0|${kind}|${jobName}|${dims}|${hash}|${grad}|${sink}|${d}`;
}

function reorder(bytes) {
  const dir = mkdtempSync(join(tmpdir(), 'noisefield-order-'));
  try {
    const inWasm = join(dir, 'in.wasm');
    const wat = join(dir, 'm.wat');
    const outWasm = join(dir, 'out.wasm');
    writeFileSync(inWasm, bytes);
    execFileSync('wasm2wat', [inWasm, '-o', wat]);
    const lines = readFileSync(wat, 'utf8').trimEnd().split('\n');
    // The module's closing parenthesis, on a line of its own or after the last field.
    if (lines.at(-1) === ')') lines.pop();
    else if (lines.at(-1).endsWith(')')) lines[lines.length - 1] = lines.at(-1).slice(0, -1);
    else throw new Error('wasm2wat wrote no closing parenthesis');
    // The module's fields are the lines indented by two spaces that open a parenthesis; a field
    // runs to the next such line. The first line is `(module`, the last `)`.
    const head = lines.slice(0, 1);
    const fields = [];
    for (const l of lines.slice(1)) {
      if (l.startsWith('  (')) fields.push([l]);
      else if (fields.length) fields.at(-1).push(l);
      else head.push(l);
    }
    const isFunc = (f) => f[0].startsWith('  (func ');
    const funcs = fields.filter(isFunc);
    const others = fields.filter((f) => !isFunc(f));
    if (funcs.some((f) => !f[0].startsWith('  (func $'))) throw new Error('a function without a name');
    const names = funcs.map((f) => f[0].slice('  (func $'.length).split(' ')[0]);
    const demangled = execFileSync('c++filt', { input: names.join('\n') + '\n', maxBuffer: 1 << 28 })
      .toString()
      .split('\n')
      .slice(0, names.length);
    // A `v128` type (a local, a parameter, a block's result) or an instruction of the SIMD
    // proposal's shapes. A function that may hold one names the backend: generic over
    // `Simd128`, in `noisefield::simd::wasm`, or one of core's `wasm32::simd128` intrinsics.
    const SIMD = /\bv128\b|\b[if](?:8x16|16x8|32x4|64x2)\./;
    const simd = funcs.map((f) => SIMD.test(f.join('\n')));
    const strays = demangled.filter((d, i) => simd[i] && !/Simd128|wasm32::simd128|::simd::wasm::/.test(d));
    if (strays.length > 0) {
      throw new Error(
        `${strays.length} function(s) outside the simd128 backend hold SIMD instructions, so an ` +
          `engine without SIMD could not run the module (js/build.sh's LLVM options): ${strays.slice(0, 5).join('; ')}`,
      );
    }
    const order = funcs.map((f, i) => ({ f, key: sortKey(demangled[i], simd[i]), i, simd: simd[i] }));
    order.sort((a, b) => (a.key < b.key ? -1 : a.key > b.key ? 1 : a.i - b.i));
    const first = order.findIndex((o) => o.simd);
    const count = simd.filter(Boolean).length;
    if (count === 0 || order.slice(first).some((o) => !o.simd)) throw new Error('no SIMD functions, or not all last');
    const text = [...head, ...order.flatMap((o) => o.f), ...others.flat(), ')'].join('\n');
    writeFileSync(wat, text);
    execFileSync('wat2wasm', [wat, '-o', outWasm]);
    const sorted = readFileSync(outWasm);
    const exportCount = (b) => WebAssembly.Module.exports(new WebAssembly.Module(b)).length;
    if (exportCount(sorted) !== exportCount(bytes)) throw new Error('the reordered module lost exports');
    // The functions' text order is the code section's (imported functions are not in it).
    const out = Buffer.concat([sorted, simdSection(first, count)]);
    const stripped = join(dir, 'stripped.wasm');
    writeFileSync(stripped, withoutSimd(out));
    execFileSync('wasm-validate', ['--disable-simd', stripped]);
    console.error(`js/wasm-order.mjs: ${count} SIMD functions of ${funcs.length} placed last and listed`);
    return out;
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

writeFileSync(output, reorder(readFileSync(input)));
