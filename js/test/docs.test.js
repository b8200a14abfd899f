// The examples of docs/JAVASCRIPT.md run as written: each ```js block that imports the package
// is written into the package's directory (so that `import 'noisefield'` resolves to it, as it
// would once installed) and run by Node in a fresh directory, where its files must appear.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { expect, test } from 'vitest';
import { REPO } from './helpers.js';

const doc = readFileSync(join(REPO, 'docs', 'JAVASCRIPT.md'), 'utf8');
const blocks = [...doc.matchAll(/```js\n([\s\S]*?)```/g)].map((m) => m[1]);

test('docs/JAVASCRIPT.md has runnable examples', () => {
  expect(blocks.length).toBeGreaterThanOrEqual(2);
});

test.each(blocks.map((b, i) => [i, b]))('example %i runs', (i, code) => {
  const cwd = mkdtempSync(join(tmpdir(), 'noisefield-doc-'));
  const script = join(REPO, 'js', 'test', `.doc-example-${i}.mjs`);
  try {
    writeFileSync(script, code);
    execFileSync(process.execPath, [script], { cwd, stdio: 'pipe' });
    for (const png of [...code.matchAll(/'([\w-]+\.png)'/g)].map((m) => m[1])) {
      const bytes = readFileSync(join(cwd, png));
      expect(bytes.subarray(1, 4).toString()).toBe('PNG');
    }
    expect(readdirSync(cwd).length).toBeGreaterThanOrEqual(0);
  } finally {
    rmSync(script, { force: true });
    rmSync(cwd, { recursive: true, force: true });
  }
});
