// What `npm pack` ships: the ESM source, the types, the two .wasm builds and package.json, and
// its size gzipped (the tarball npm writes), which must not grow past PACK_LIMIT. The issue's
// target is 400 KB; the two builds are 767 KB gzipped today, half of it the parts both hold
// (the recipe parser, serde_json, std, the PNG encoder, tables) and half the kernels of each
// lane type (docs/PERFORMANCE.md, "JavaScript package size", has the tables and what would
// cut further). The limit sits about 10% above what ships, so that a change that makes the
// package larger fails here and has to say why. The limit holds for modules sorted by
// js/wasm-order.mjs with wabt (13% smaller); without wasm2wat the size is printed and not
// checked, except in CI, where js/test.sh installs wabt.
import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import { expect, test } from 'vitest';
import { REPO } from './helpers.js';

const TARGET = 400 * 1024;
const PACK_LIMIT = 840 * 1024;

function have(tool) {
  try {
    execFileSync(tool, ['--version'], { stdio: 'ignore' });
    return true;
  } catch {
    return false;
  }
}
const SORTED = have('wasm2wat') || process.env.CI === 'true';

test('npm pack ships the source, the types and both builds, within the size limit', () => {
  const out = execFileSync('npm', ['pack', '--dry-run', '--json', '--loglevel=error'], {
    cwd: join(REPO, 'js'),
    encoding: 'utf8',
  });
  const [pack] = JSON.parse(out);
  const files = pack.files.map((f) => f.path).sort();
  expect(files).toEqual([
    'dist/noisefield-scalar.wasm',
    'dist/noisefield-simd128.wasm',
    'package.json',
    'src/core.js',
    'src/index.d.ts',
    'src/index.js',
    'src/worker.js',
  ]);
  const kb = (n) => `${(n / 1024).toFixed(0)} KB`;
  console.log(
    `npm pack: ${kb(pack.size)} gzipped, ${kb(pack.unpackedSize)} unpacked ` +
      `(${pack.files.map((f) => `${f.path} ${kb(f.size)}`).join(', ')}); ` +
      `limit ${kb(PACK_LIMIT)}, the issue's target ${kb(TARGET)}: ${pack.size <= TARGET ? 'met' : 'not met'}`,
  );
  if (SORTED) expect(pack.size).toBeLessThanOrEqual(PACK_LIMIT);
  else console.log('npm pack: no wasm2wat (Debian: apt-get install wabt), so the modules are unsorted; the limit is not checked');
});
