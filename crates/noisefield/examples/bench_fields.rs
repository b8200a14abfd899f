//! Whole-field benchmark: `Field::fill_grid_with` on the issue's workloads, per backend and
//! thread count, as JSON lines for `bench/peers.py` (which adds the peers and the ratios).
//!
//! `cargo run --release -p noisefield --example bench_fields -- [--quick] [--runs N] [WORKLOAD...]`
//!
//! Workloads (frequency 0.01 cycles per sample, seed 1, default interpolation = quintic):
//! `value2d perlin2d simplex2d cellular2d` (2048 x 2048, one octave), `fbm8-perlin2d
//! fbm8-simplex2d` (8 octaves, lacunarity 2, gain 0.5), `perlin3d simplex3d` (256^3).
//! `--quick` shrinks the grids to 512 x 512 and 64^3 (for checking the harness, not for figures).
//!
//! Method: for each (workload, backend, threads) one warm-up fill, then `--runs` (default 5)
//! timed fills; the median and every run are printed as ns/sample. Threads: the grid is cut
//! into equal bands of its outermost axis (`Grid::region`), one `std::thread::scope` thread per
//! band, each calling `fill_grid_with` on its band. Every output is checked bit-identical to the
//! scalar, 1-thread output before it is timed again.

use noisefield::simd::Backend;
use noisefield::{Field, Grid};
use std::time::Instant;

struct Workload {
    name: &'static str,
    recipe: String,
    shape: Vec<usize>,
}

fn workloads(quick: bool) -> Vec<Workload> {
    let (n2, n3) = if quick { (512, 64) } else { (2048, 256) };
    let one = |kind: &str, dims: u32| {
        format!(r#"{{"kind": "{kind}", "dims": {dims}, "seed": 1, "frequency": 0.01}}"#)
    };
    let fbm = |kind: &str| {
        format!(
            r#"{{"kind": "{kind}", "dims": 2, "seed": 1, "frequency": 0.01,
                "fractal": {{"type": "fbm", "octaves": 8, "lacunarity": 2, "gain": 0.5}}}}"#
        )
    };
    let w = |name, recipe, shape| Workload {
        name,
        recipe,
        shape,
    };
    vec![
        w("value2d", one("value", 2), vec![n2, n2]),
        w("perlin2d", one("perlin", 2), vec![n2, n2]),
        w("simplex2d", one("simplex", 2), vec![n2, n2]),
        w("cellular2d", one("cellular", 2), vec![n2, n2]),
        w("fbm8-perlin2d", fbm("perlin"), vec![n2, n2]),
        w("fbm8-simplex2d", fbm("simplex"), vec![n2, n2]),
        w("perlin3d", one("perlin", 3), vec![n3, n3, n3]),
        w("simplex3d", one("simplex", 3), vec![n3, n3, n3]),
    ]
}

/// Fill `grid` with `threads` bands of its outermost axis.
fn fill(field: &Field, backend: Backend, grid: &Grid, threads: usize, out: &mut [f32]) {
    let shape = grid.shape().to_vec();
    let outer = shape.len() - 1;
    let rows = shape[outer];
    let per_row: usize = shape[..outer].iter().product();
    let band = rows.div_ceil(threads);
    std::thread::scope(|s| {
        for (k, chunk) in out.chunks_mut(band * per_row).enumerate() {
            let mut start = vec![0; shape.len()];
            start[outer] = k * band;
            let mut sub = shape.clone();
            sub[outer] = chunk.len() / per_row;
            let region = grid.region(&start, &sub).expect("region");
            s.spawn(move || {
                field
                    .fill_grid_with(backend, &region, chunk)
                    .expect("fill_grid_with")
            });
        }
    });
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let runs: usize = args
        .iter()
        .position(|a| a == "--runs")
        .map_or(5, |i| args[i + 1].parse().expect("--runs N"));
    let only: Vec<&String> = args
        .iter()
        .enumerate()
        .filter(|(i, a)| !a.starts_with("--") && (*i == 0 || args[i - 1] != "--runs"))
        .map(|(_, a)| a)
        .collect();
    eprintln!(
        "# noisefield {} bench_fields: backends {:?}, detect {}, {runs} runs after a warm-up",
        noisefield::VERSION,
        Backend::available(),
        Backend::detect()
    );
    for w in workloads(quick) {
        if !only.is_empty() && !only.iter().any(|o| *o == w.name) {
            continue;
        }
        let field = Field::from_json(&w.recipe).unwrap_or_else(|e| panic!("{}: {e}", w.name));
        let grid = Grid::new(&w.shape).expect("grid");
        let n = grid.len();
        let mut reference = vec![0.0f32; n];
        fill(&field, Backend::Scalar, &grid, 1, &mut reference);
        let mut out = vec![0.0f32; n];
        for backend in Backend::available() {
            for threads in [1usize, 2] {
                fill(&field, backend, &grid, threads, &mut out); // warm-up
                let same = out
                    .iter()
                    .zip(&reference)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "{} {backend} {threads} threads differs", w.name);
                let mut times = Vec::new();
                for _ in 0..runs {
                    let t = Instant::now();
                    fill(&field, backend, &grid, threads, &mut out);
                    times.push(t.elapsed().as_secs_f64() * 1e9 / n as f64);
                }
                let runs_s: Vec<String> = times.iter().map(|t| format!("{t:.3}")).collect();
                println!(
                    r#"{{"lib": "noisefield", "path": "Field::fill_grid_with({})", "workload": "{}", "threads": {threads}, "samples": {n}, "ns": {:.3}, "runs": [{}]}}"#,
                    backend.name(),
                    w.name,
                    median(times),
                    runs_s.join(", ")
                );
            }
        }
    }
}
