// The last step of js/build.sh: lays the functions of a freshly linked .wasm out in an order that
// gzip compresses well, and drops the function names.
//   node js/wasm-order.mjs IN.wasm OUT.wasm
//
// Why. The package ships each kernel once per kind, lane type, hash mode, dimension and gradient
// flag (crates/noisefield/src/field.rs, `eval_octave`): hundreds of functions of 5 to 30 KB,
// many of them near copies of each other (the two hash modes of one kind and dimension differ in
// a few instructions). gzip finds a repeat only within the last 32 KB, so what it saves depends on
// which function follows which, and the linker's order (by mangled name, so by hash with Rust's
// legacy mangling) puts unrelated ones side by side. Sorting the outlined kernels by kind, job,
// dimension, hash mode and gradient flag, and the rest by name, puts the near copies next to
// each other: 13% less gzipped code, with the very same functions (docs/PERFORMANCE.md,
// "JavaScript package size").
//
// How. The module goes to text and back with wabt (`wasm2wat`, `wat2wasm`, Debian's `wabt`), so
// that every call and table entry, which refer to functions by name in the text, follows its
// function to its new index; `c++filt` (binutils) demangles the names (Rust's v0 mangling, which
// js/build.sh asks for, spells out the generic arguments). The instructions and constants are
// the ones the linker wrote; the vectors (js/test/vectors.test.js) check both builds bit by bit.
// Where wabt or c++filt is missing, the functions stay in the linker's order and only the names
// section is dropped (the package is then about 13% larger gzipped; js/test/package.test.js
// says so).
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const [input, output] = process.argv.slice(2);
if (!input || !output) {
  console.error('usage: node js/wasm-order.mjs IN.wasm OUT.wasm');
  process.exit(2);
}

function have(tool) {
  try {
    execFileSync(tool, ['--version'], { stdio: 'ignore' });
    return true;
  } catch {
    return false;
  }
}

/** `bytes` without its custom sections named `drop` (section id 0). */
function withoutCustom(bytes, drop) {
  const keep = [bytes.subarray(0, 8)];
  let i = 8;
  const leb = () => {
    let r = 0;
    let s = 0;
    for (;;) {
      const b = bytes[i++];
      r += (b & 0x7f) * 2 ** s;
      s += 7;
      if (b < 0x80) return r;
    }
  };
  while (i < bytes.length) {
    const start = i;
    const id = bytes[i++];
    const size = leb();
    const end = i + size;
    let name = null;
    if (id === 0) {
      const n = leb();
      name = new TextDecoder().decode(bytes.subarray(i, i + n));
    }
    if (!(id === 0 && drop.includes(name))) keep.push(bytes.subarray(start, end));
    i = end;
  }
  return Buffer.concat(keep);
}

/** The sort key of a function from its demangled name: kernels first, grouped, then the rest by name. */
function sortKey(name) {
  const d = name.replace(/\[[0-9a-f]{16}\]/g, '');
  const m = d.match(/::outline::<(.*)>$/);
  if (!m) return `1|${d}`;
  const job = m[1];
  const kind = (job.match(/kinds::(?:\w+::)*(\w+)/) ?? [null, '-'])[1];
  const jobName = job.split('<')[0].split('::').pop();
  const dims = (job.match(/(\d): usize/) ?? [null, '-'])[1];
  const hash = job.includes('TableHash') ? 't' : 'p';
  const grad = job.includes('true: bool') ? 'g' : 'v';
  const sink = job.includes('ToAcc') ? 'a' : 'r';
  return `0|${kind}|${jobName}|${dims}|${hash}|${grad}|${sink}|${d}`;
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
    const order = funcs.map((f, i) => ({ f, key: sortKey(demangled[i]), i }));
    order.sort((a, b) => (a.key < b.key ? -1 : a.key > b.key ? 1 : a.i - b.i));
    const text = [...head, ...order.flatMap((o) => o.f), ...others.flat(), ')'].join('\n');
    writeFileSync(wat, text);
    execFileSync('wat2wasm', [wat, '-o', outWasm]);
    const out = readFileSync(outWasm);
    const count = (b) => WebAssembly.Module.exports(new WebAssembly.Module(b)).length;
    if (count(out) !== count(bytes)) throw new Error('the reordered module lost exports');
    return out;
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

const bytes = readFileSync(input);
const tools = ['wasm2wat', 'wat2wasm', 'c++filt'].filter((t) => !have(t));
let out;
if (tools.length === 0) {
  out = reorder(bytes);
} else {
  console.error(
    `js/wasm-order.mjs: ${tools.join(', ')} not found (Debian: apt-get install wabt binutils); ` +
      'the functions stay in the linker\'s order (a larger package)',
  );
  out = withoutCustom(bytes, ['name']);
}
writeFileSync(output, out);
