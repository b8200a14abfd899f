// Replays every case of spec/vectors/*.json through the package, on the module's simd128 lanes and,
// stripped of its SIMD functions as on an engine without SIMD, its scalar lanes, comparing float32
// bits: the proof that the WebAssembly module is the Rust scalar reference on both. Then compares grids of every case's recipe between the two backends (the Simd128
// backend against Scalar on grid rows, tails and all).
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, test } from 'vitest';
import { Field } from '../src/index.js';
import { BUILDS, REPO, hex } from './helpers.js';

const dir = join(REPO, 'spec', 'vectors');
const files = readdirSync(dir).filter((f) => f.endsWith('.json')).sort();

/** Each case's recipe as the file writes it: JSON.parse would round whole numbers past 2^53
 * (64-bit seeds), so the recipes are cut from the text (they hold no strings with braces). */
function recipeTexts(text) {
  const out = [];
  const key = '"recipe":';
  for (let i = text.indexOf(key); i >= 0; i = text.indexOf(key, i + 1)) {
    const start = text.indexOf('{', i);
    let depth = 0;
    let j = start;
    for (; j < text.length; j++) {
      if (text[j] === '{') depth++;
      else if (text[j] === '}' && --depth === 0) break;
    }
    out.push(text.slice(start, j + 1));
  }
  return out;
}

const cases = files.flatMap((f) => {
  const text = readFileSync(join(dir, f), 'utf8');
  const raw = recipeTexts(text);
  const parsed = JSON.parse(text).cases;
  if (raw.length !== parsed.length) throw new Error(`${f}: ${raw.length} recipes cut, ${parsed.length} cases`);
  return parsed.map((c, i) => ({ ...c, file: f, recipeText: raw[i] }));
});

test('the vector files are there', () => {
  expect(files.length).toBeGreaterThan(5);
  expect(cases.length).toBeGreaterThan(200);
});

test('each load runs the backend it is named for', () => {
  expect(BUILDS.simd128.backend).toBe('simd128');
  expect(BUILDS.scalar.backend).toBe('scalar');
});

for (const [build, module] of Object.entries(BUILDS)) {
  describe(`vectors on the ${build} build`, () => {
    test.each(cases.map((c) => [`${c.file}: ${c.name}`, c]))('%s', (_, c) => {
      // The recipe as the file's text: exact for seeds past 2^53.
      const f = Field.fromRecipe(c.recipeText, { module });
      const points = Float64Array.from(c.points.flat());
      expect(hex(f.sample(points))).toEqual(c.expected);
      // The same points as an array of arrays.
      expect(hex(f.sample(c.points))).toEqual(c.expected);
      if (c.gradient) {
        const { values, gradient } = f.gradient(points);
        expect(hex(values)).toEqual(c.expected);
        expect(hex(gradient)).toEqual(c.gradient.flat());
      }
      f.free();
    });
  });
}

describe('grids: the simd128 lanes equal the scalar lanes', () => {
  // Widths that are not multiples of 4 lanes, a far origin, fractional steps.
  const shapes = { 1: [203], 2: [37, 11], 3: [13, 7, 5], 4: [9, 5, 3, 3] };
  test.each(cases.map((c) => [`${c.file}: ${c.name}`, c]))('%s', (_, c) => {
    const text = c.recipeText;
    const a = Field.fromRecipe(text, { module: BUILDS.simd128 });
    const b = Field.fromRecipe(text, { module: BUILDS.scalar });
    const shape = shapes[a.dims];
    const origin = c.points[0];
    const step = Array.from({ length: a.dims }, (_, i) => 0.37 + 0.11 * i);
    const opts = { origin, step };
    expect(hex(a.grid(shape, opts))).toEqual(hex(b.grid(shape, opts)));
    if (a.hasGradient) {
      const ga = a.gridGradient(shape, opts);
      const gb = b.gridGradient(shape, opts);
      expect(hex(ga.values)).toEqual(hex(gb.values));
      expect(hex(ga.gradient)).toEqual(hex(gb.gradient));
    }
    a.free();
    b.free();
  });
});
