//! Time `Field::fill_grid` of any recipe on one thread, for A/B comparisons of two builds.
//!
//! `cargo run --release -p noisefield --example bench_recipe -- RECIPE_JSON [SIDE] [RUNS] [points|gradient]`
//!
//! Fills a grid of `SIDE` samples per axis (default 1024; the recipe's `dims` axes) `RUNS`
//! times (default 5) after one warm-up, and prints the median and the fastest run in ns per
//! sample, and the sum of the samples (a checksum: two builds that agree to the bit print the
//! same sum). With `points`, the same samples are given as a point array to
//! `Field::fill_points` (the per-point path, which never uses row tables); with `gradient`, the
//! grid's values and gradients (`Field::fill_grid_gradient`; the sum adds the gradients). The project machine drifts from minute to minute, so compare two builds by
//! running their binaries alternately, several times each (docs/PERFORMANCE.md, Method).

use noisefield::{Field, Grid};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: bench_recipe RECIPE_JSON [SIDE] [RUNS] [points|gradient]";
    let (points, gradient) = match args.get(3).map(String::as_str) {
        None => (false, false),
        Some("points") => (true, false),
        Some("gradient") => (false, true),
        Some(other) => {
            eprintln!(
                "bench_recipe: the fourth argument must be `points` or `gradient`, got {other:?}\n{usage}"
            );
            return ExitCode::from(2);
        }
    };
    let Some(recipe) = args.first() else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let number = |i: usize, name: &str, default: usize| -> Result<usize, String> {
        match args.get(i) {
            None => Ok(default),
            Some(s) => match s.parse::<usize>() {
                Ok(n) if n >= 1 => Ok(n),
                _ => Err(format!(
                    "{name} must be a whole number >= 1, got {s:?}\n{usage}"
                )),
            },
        }
    };
    let (side, runs) = match (number(1, "SIDE", 1024), number(2, "RUNS", 5)) {
        (Ok(s), Ok(r)) => (s, r),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("bench_recipe: {e}");
            return ExitCode::from(2);
        }
    };
    let field = match Field::from_json(recipe) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("bench_recipe: {e}");
            return ExitCode::from(2);
        }
    };
    let grid = match Grid::new(&vec![side; field.dims()]) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("bench_recipe: {e}");
            return ExitCode::from(2);
        }
    };
    let mut out = vec![0.0f32; grid.len()];
    let mut grad = vec![
        0.0f32;
        if gradient {
            grid.len() * field.dims()
        } else {
            0
        }
    ];
    // The grid's coordinates, axis 0 fastest, as one point array (only for `points`).
    let d = field.dims();
    let mut pts = Vec::new();
    if points {
        pts.reserve(grid.len() * d);
        for i in 0..grid.len() {
            let mut rest = i;
            for a in 0..d {
                pts.push(grid.coord(a, rest % side));
                rest /= side;
            }
        }
    }
    let mut ns = Vec::with_capacity(runs);
    for run in 0..=runs {
        let t = Instant::now();
        let filled = if points {
            field.fill_points(&pts, &mut out)
        } else if gradient {
            field.fill_grid_gradient(&grid, &mut out, &mut grad)
        } else {
            field.fill_grid(&grid, &mut out)
        };
        if let Err(e) = filled {
            eprintln!("bench_recipe: {e}");
            return ExitCode::FAILURE;
        }
        if run > 0 {
            ns.push(t.elapsed().as_secs_f64() * 1e9 / grid.len() as f64);
        }
    }
    ns.sort_by(f64::total_cmp);
    let sum: f64 = out.iter().chain(&grad).map(|&v| v as f64).sum();
    println!(
        "median {:.3} ns/sample  min {:.3}  sum {sum}",
        ns[ns.len() / 2],
        ns[0]
    );
    ExitCode::SUCCESS
}
