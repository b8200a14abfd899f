import { defineConfig } from 'vitest/config';

export default defineConfig({
  test: {
    include: ['test/**/*.test.js'],
    testTimeout: 120_000,
    hookTimeout: 120_000,
    // The machine this runs on in CI has 2 cores.
    maxWorkers: 2,
  },
});
