// A worker of a noisefield Pool (src/index.js), in Node (worker_threads) or a browser (a module
// Web Worker). It gets the compiled module once, instantiates it, and fills regions of grids:
// each job is a recipe (its JSON, compiled once and kept while the next job has the same one)
// and a region of a grid, answered with the region's values, or written into the job's `out`
// (a view of a SharedArrayBuffer) and answered with none.

import { Field, Native } from './core.js';

let native = null;
let field = null;

async function setup(module) {
  native = new Native(await WebAssembly.instantiate(module, {}), module);
}

function fill(m) {
  if (field === null || field.json !== m.json) {
    if (field) field.free();
    field = Field.fromRecipe(m.json, { module: native });
  }
  return field.grid(m.shape, { origin: m.origin, step: m.step, start: m.start, size: m.size, out: m.out });
}

function answer(post, m) {
  try {
    const values = fill(m);
    if (m.out) post({ id: m.id, values: null });
    else post({ id: m.id, values }, [values.buffer]);
  } catch (e) {
    post({ id: m.id, error: { name: e.name, message: e.message } });
  }
}

const isNode = typeof process !== 'undefined' && !!process.versions && !!process.versions.node;

// No top-level await: bundlers build workers as classic scripts (Vite's default is iife).
if (isNode) {
  // A computed specifier, so that browser bundles do not try to resolve Node's modules.
  const name = 'node:worker_threads';
  import(/* @vite-ignore */ /* webpackIgnore: true */ name).then(({ parentPort, workerData }) => {
    const ready = setup(workerData.module);
    parentPort.on('message', async (m) => {
      await ready;
      answer((msg, transfer) => parentPort.postMessage(msg, transfer), m);
    });
  });
} else {
  let ready = null;
  self.onmessage = async (e) => {
    const m = e.data;
    if (m.module) {
      ready = setup(m.module);
      return;
    }
    await ready;
    answer((msg, transfer) => self.postMessage(msg, transfer), m);
  };
}
