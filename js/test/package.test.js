// What `npm pack` ships: the ESM source, the types, the module and package.json, and its size
// gzipped (the tarball npm writes), which must not grow past PACK_LIMIT. The issue's target is
// 400 KB; the one module holds both lane backends' kernels (the scalar reference and simd128)
// and, once, what they share (the recipe parser, serde_json, std, the PNG encoder, tables):
// docs/PERFORMANCE.md, "JavaScript package size", has the tables and what would cut further.
// The limit sits about 10% above what ships, so that a change that makes the package larger
// fails here and has to say why.
import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import { expect, test } from 'vitest';
import { REPO } from './helpers.js';

const TARGET = 400 * 1024;
const PACK_LIMIT = 570 * 1024;

test('npm pack ships the source, the types and the module, within the size limit', () => {
  const out = execFileSync('npm', ['pack', '--dry-run', '--json', '--loglevel=error'], {
    cwd: join(REPO, 'js'),
    encoding: 'utf8',
  });
  const [pack] = JSON.parse(out);
  const files = pack.files.map((f) => f.path).sort();
  expect(files).toEqual([
    'dist/noisefield.wasm',
    'package.json',
    'src/core.js',
    'src/index.d.ts',
    'src/index.js',
    'src/strip.js',
    'src/worker.js',
  ]);
  const kb = (n) => `${(n / 1024).toFixed(0)} KB`;
  console.log(
    `npm pack: ${kb(pack.size)} gzipped, ${kb(pack.unpackedSize)} unpacked ` +
      `(${pack.files.map((f) => `${f.path} ${kb(f.size)}`).join(', ')}); ` +
      `limit ${kb(PACK_LIMIT)}, the issue's target ${kb(TARGET)}: ${pack.size <= TARGET ? 'met' : 'not met'}`,
  );
  expect(pack.size).toBeLessThanOrEqual(PACK_LIMIT);
});
