//! Whole-field benchmark: `Field::fill_grid_with` on the issue's workloads, per backend and
//! thread count, as JSON lines for `bench/peers.py` (which adds the peers and the ratios).
//!
//! `cargo run --release -p noisefield --example bench_fields -- [--quick] [--runs N] [WORKLOAD...]`
//!
//! Workloads (frequency 0.01 cycles per sample, seed 1, default interpolation = quintic):
//! `value2d perlin2d simplex2d cellular2d` (2048 x 2048, one octave), `fbm8-perlin2d
//! fbm8-simplex2d` (8 octaves, lacunarity 2, gain 0.5), `perlin3d simplex3d` (256^3); the
//! tiled forms `tiled-value2d tiled-perlin2d tiled-simplex2d tiled-cellular2d
//! tiled-fbm4-simplex2d` (period 8 cells, a tile of 800 samples; fBm with 4 octaves) and
//! `tiled-simplex3d` (period 4) to set beside the untiled ones (noisefield only: no peer
//! tiles); and `floor2d`, the machine's write floor for a 2048 x 2048 float32 grid: the same
//! bands filled with a constant by `slice::fill` (a `memset`), as `lib` "floor".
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
    let fbm4 = |kind: &str| {
        format!(
            r#"{{"kind": "{kind}", "dims": 2, "seed": 1, "frequency": 0.01,
                "fractal": {{"type": "fbm", "octaves": 4, "lacunarity": 2, "gain": 0.5}}}}"#
        )
    };
    let w = |name, recipe, shape| Workload {
        name,
        recipe,
        shape,
    };
    // One octave without a `fractal` object, as the untiled workloads: the tiled recipe is the
    // untiled one with a period.
    let tiled = |kind: &str, dims: u32, period: u32, octaves: u32| {
        let fractal = if octaves == 1 {
            String::new()
        } else {
            format!(
                r#", "fractal": {{"type": "fbm", "octaves": {octaves}, "lacunarity": 2, "gain": 0.5}}"#
            )
        };
        format!(
            r#"{{"kind": "{kind}", "dims": {dims}, "seed": 1, "frequency": 0.01, "period": {period}{fractal}}}"#
        )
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
        w("tiled-value2d", tiled("value", 2, 8, 1), vec![n2, n2]),
        w("tiled-perlin2d", tiled("perlin", 2, 8, 1), vec![n2, n2]),
        w("tiled-simplex2d", tiled("simplex", 2, 8, 1), vec![n2, n2]),
        w("tiled-cellular2d", tiled("cellular", 2, 8, 1), vec![n2, n2]),
        w(
            "tiled-fbm4-simplex2d",
            tiled("simplex", 2, 8, 4),
            vec![n2, n2],
        ),
        w("fbm4-simplex2d", fbm4("simplex"), vec![n2, n2]),
        w(
            "tiled-simplex3d",
            tiled("simplex", 3, 4, 1),
            vec![n3, n3, n3],
        ),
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

/// The write floor: an `n x n` float32 grid filled with a constant in the bands [`fill`] uses,
/// 1 and 2 threads, printed as the workload `floor2d`.
fn write_floor(n: usize, runs: usize) {
    let mut out = vec![0.0f32; n * n];
    for threads in [1usize, 2] {
        let band = n.div_ceil(threads) * n;
        let mut run = |value: f32| {
            std::thread::scope(|s| {
                for chunk in out.chunks_mut(band) {
                    s.spawn(move || chunk.fill(value));
                }
            });
        };
        run(0.5); // warm-up: the pages are touched
        let mut times = Vec::new();
        for r in 0..runs {
            let t = Instant::now();
            run(r as f32);
            times.push(t.elapsed().as_secs_f64() * 1e9 / (n * n) as f64);
        }
        std::hint::black_box(&out);
        let runs_s: Vec<String> = times.iter().map(|t| format!("{t:.3}")).collect();
        println!(
            r#"{{"lib": "floor", "path": "slice::fill (memset) in the same bands", "workload": "floor2d", "threads": {threads}, "samples": {}, "ns": {:.3}, "runs": [{}]}}"#,
            n * n,
            median(times),
            runs_s.join(", ")
        );
    }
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
    let n2 = if quick { 512 } else { 2048 };
    if only.is_empty() || only.iter().any(|o| *o == "floor2d") {
        write_floor(n2, runs);
    }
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
