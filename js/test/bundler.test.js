// The package bundles with Vite and no plugin or configuration: `vite build` of a page that
// imports it emits the .wasm file and the worker as assets (the `new URL(..., import.meta.url)`
// and `new Worker(new URL(...))` forms), and no Node module is pulled into the browser bundle.
import { mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { build } from 'vite';
import { expect, test } from 'vitest';
import { REPO } from './helpers.js';

test('vite build emits the module and the worker', async () => {
  const root = mkdtempSync(join(tmpdir(), 'noisefield-vite-'));
  try {
    writeFileSync(join(root, 'index.html'), '<!doctype html><script type="module" src="./main.js"></script>');
    const entry = JSON.stringify(join(REPO, 'js', 'src', 'index.js'));
    writeFileSync(
      join(root, 'main.js'),
      `import { init, Field, colorize } from ${entry};\n` +
        'init().then(async () => {\n' +
        "  const f = new Field({ kind: 'perlin', seed: 1, octaves: 5 });\n" +
        "  document.body.append(String(colorize(await f.gridParallel([64, 64]), { range: f }).length));\n" +
        '});\n',
    );
    await build({ root, logLevel: 'silent', build: { outDir: join(root, 'out') }, configFile: false });
    const assets = readdirSync(join(root, 'out', 'assets'));
    expect(assets.filter((a) => a.endsWith('.wasm')).map((a) => a.replace(/-[\w-]+\.wasm$/, '.wasm'))).toEqual(['noisefield.wasm']);
    expect(assets.some((a) => /^worker-.*\.js$/.test(a))).toBe(true);
    const main = assets.find((a) => /^index-.*\.js$/.test(a));
    expect(readFileSync(join(root, 'out', 'assets', main), 'utf8')).not.toMatch(/from ?["']node:/);
  } finally {
    rmSync(root, { recursive: true, force: true });
  }
});
