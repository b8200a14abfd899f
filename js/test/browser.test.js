// The package in a real browser: headless Chromium (Debian's `chromium`, driven by playwright-core;
// no browser is downloaded) opens test/browser/index.html from a static server on 127.0.0.1
// that serves js/ as a web server would (the .wasm as application/wasm). The page imports the
// package's ESM source, which fetches the module and runs its simd128 lanes after its feature test; it fills the
// recipes of test/browser/recipes.js with it, with its scalar lanes and with a pool of two Web
// Workers, and the digests of the float32 bytes must equal Node's for the same recipes; the
// workers' grid must equal one fill; a bad recipe must throw the RangeError Node throws.
// Skipped where no Chromium is installed, except in CI (js/test.sh installs it there).
import { createHash } from 'node:crypto';
import { existsSync, readFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { extname, join, normalize, sep } from 'node:path';
import { afterAll, beforeAll, expect, test } from 'vitest';
import { Field, colorize } from '../src/index.js';
import { BAD_RECIPE, RECIPES, SHAPE } from './browser/recipes.js';
import { BUILDS, REPO } from './helpers.js';

const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
const have = existsSync(CHROMIUM);
if (!have && process.env.CI === 'true') {
  throw new Error(`no Chromium at ${CHROMIUM}: js/test.sh installs Debian's chromium in CI (apt-get install chromium)`);
}

const ROOT = join(REPO, 'js');
const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm', '.json': 'application/json' };

let server;
let base;
const requested = [];

beforeAll(async () => {
  if (!have) return;
  server = createServer((req, res) => {
    const path = normalize(decodeURIComponent(new URL(req.url, 'http://x').pathname));
    const file = join(ROOT, path);
    requested.push(path);
    if (!file.startsWith(ROOT + sep) || !existsSync(file)) {
      res.writeHead(404).end();
      return;
    }
    res.writeHead(200, { 'content-type': TYPES[extname(file)] ?? 'application/octet-stream' });
    res.end(readFileSync(file));
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  base = `http://127.0.0.1:${server.address().port}`;
});

afterAll(async () => {
  if (server) await new Promise((resolve) => server.close(resolve));
});

const sha256 = (a) => createHash('sha256').update(new Uint8Array(a.buffer, a.byteOffset, a.byteLength)).digest('hex');

test.skipIf(!have)('headless Chromium: the same bits as Node, workers, errors', async () => {
  const { chromium } = await import('playwright-core');
  // No sandbox: Chromium's refuses to start as root, and in containers without user namespaces
  // (CI runners) as any user; the page is this test's own, served on 127.0.0.1.
  const browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: ['--no-sandbox'] });
  const log = [];
  try {
    const page = await browser.newPage();
    page.on('console', (m) => log.push(`console.${m.type()}: ${m.text()}`));
    page.on('pageerror', (e) => log.push(`pageerror: ${e.message}`));
    await page.goto(`${base}/test/browser/index.html`);
    await page.waitForFunction(() => window.__result !== undefined, null, { timeout: 90_000 });
    const r = await page.evaluate(() => window.__result);
    expect(r.fatal, log.join('\n')).toBeUndefined();

    // Loaded as a browser loads it: the module fetched over HTTP, its simd128 lanes chosen by the
    // feature test; and stripped of its SIMD functions, its scalar lanes.
    expect(r.simd).toBe(true);
    expect(r.backend).toBe('simd128');
    expect(r.scalarBackend).toBe('scalar');
    expect(requested).toContain(normalize('/src/index.js'));
    expect(requested).toContain(normalize('/src/worker.js'));
    expect(new Set(requested.filter((u) => u.endsWith('.wasm')))).toEqual(new Set([normalize('/dist/noisefield.wasm')]));

    for (const [name, recipe] of Object.entries(RECIPES)) {
      const want = sha256(Field.fromRecipe(recipe, { module: BUILDS.simd128 }).grid(SHAPE));
      expect(sha256(Field.fromRecipe(recipe, { module: BUILDS.scalar }).grid(SHAPE)), name).toBe(want);
      expect(r.hashes[name], `${name}: browser simd128`).toBe(want);
      expect(r.scalar[name], `${name}: browser scalar`).toBe(want);
      expect(r.workers[name].sameAsOneFill, `${name}: browser workers`).toBe(true);
      expect(r.workers[name].hash, `${name}: browser workers`).toBe(want);
    }
    const [first, recipe] = Object.entries(RECIPES)[0];
    const f = Field.fromRecipe(recipe);
    expect(r.colour, `${first}: colorize`).toBe(sha256(colorize(f.grid(SHAPE), { gradient: 'terrain', range: f })));

    let nodeError;
    try {
      Field.fromRecipe(BAD_RECIPE);
    } catch (e) {
      nodeError = e;
    }
    expect(nodeError).toBeInstanceOf(RangeError);
    expect(r.error).toEqual({ name: 'RangeError', isRangeError: true, message: nodeError.message });
    expect(r.error.message).toMatch(/fractal\.octaves.*40.*allowed 1 to 32/);
  } finally {
    await browser.close();
  }
});
