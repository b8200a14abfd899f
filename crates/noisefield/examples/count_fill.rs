//! Instruction-count harness for whole grid fills: fill one workload's grid `REPS` times through
//! `Field::fill_grid_with(BACKEND, ...)`, so that an instruction counter that sees the whole
//! process (callgrind on x86_64, QEMU's per-instruction exec log on aarch64) gives
//! instructions per sample as `(count(REPS = 2) - count(REPS = 1)) / samples`: the set-up
//! (parsing, tables, the output buffer, the first fill's one-time work) cancels out. Used by
//! `bench/arm_counts.sh` (docs/PERFORMANCE.md, "ARM (NEON), instruction counts").
//!
//! `cargo run --release -p noisefield --example count_fill -- WORKLOAD BACKEND REPS [SHAPE]`
//! with WORKLOAD one of `value2d perlin2d simplex2d cellular2d fbm8-simplex2d fbm8-perlin2d
//! fbm4-simplex2d tiled-fbm4-simplex2d tiled-simplex2d simplex3d tiled-simplex3d perlin3d
//! cellular3d`, or a recipe in JSON (its grid then from SHAPE, which it needs)
//! (the tiled ones with `bench_fields`' periods: 8 cells at the base frequency, 4 in 3D)
//! (`list` prints them with their sample counts), BACKEND a name of `Backend::name`.
//! The grids are small (256 x 256, and 64 x 64 x 16 for 3D) so that QEMU's log stays short
//! (`SHAPE`, as `2048x512`, x first, gives another grid of the same dimensions); the
//! recipes are bench/peers.sh's (frequency 0.01, seed 1; fBm: 8 octaves, lacunarity 2, gain 0.5).

use noisefield::simd::Backend;
use noisefield::{Field, Grid};

/// `(name, recipe, grid shape)` of every workload.
fn workloads() -> Vec<(&'static str, String, Vec<usize>)> {
    let one = |kind: &str, dims: u32| {
        format!(r#"{{"kind": "{kind}", "dims": {dims}, "seed": 1, "frequency": 0.01}}"#)
    };
    let fbm = |kind: &str| {
        format!(
            r#"{{"kind": "{kind}", "dims": 2, "seed": 1, "frequency": 0.01,
                 "fractal": {{"type": "fbm", "octaves": 8, "lacunarity": 2, "gain": 0.5}}}}"#
        )
    };
    // bench_fields' tiled forms: period 8 cells at the base frequency (3D: 4), fBm with 4
    // octaves.
    let tiled = |octaves: u32| {
        format!(
            r#"{{"kind": "simplex", "dims": 2, "seed": 1, "frequency": 0.01, "period": 8,
                 "fractal": {{"type": "fbm", "octaves": {octaves}, "lacunarity": 2, "gain": 0.5}}}}"#
        )
    };
    let tiled_one = |dims: u32, period: u32| {
        format!(
            r#"{{"kind": "simplex", "dims": {dims}, "seed": 1, "frequency": 0.01, "period": {period}}}"#
        )
    };
    let fbm4 = r#"{"kind": "simplex", "dims": 2, "seed": 1, "frequency": 0.01,
                   "fractal": {"type": "fbm", "octaves": 4, "lacunarity": 2, "gain": 0.5}}"#;
    let (n2, n3) = (vec![256, 256], vec![64, 64, 16]);
    vec![
        ("value2d", one("value", 2), n2.clone()),
        ("perlin2d", one("perlin", 2), n2.clone()),
        ("simplex2d", one("simplex", 2), n2.clone()),
        ("cellular2d", one("cellular", 2), n2.clone()),
        ("fbm8-simplex2d", fbm("simplex"), n2.clone()),
        ("fbm8-perlin2d", fbm("perlin"), n2.clone()),
        ("fbm4-simplex2d", fbm4.to_string(), n2.clone()),
        ("tiled-fbm4-simplex2d", tiled(4), n2.clone()),
        ("tiled-simplex2d", tiled_one(2, 8), n2),
        ("simplex3d", one("simplex", 3), n3.clone()),
        ("tiled-simplex3d", tiled_one(3, 4), n3.clone()),
        ("perlin3d", one("perlin", 3), n3.clone()),
        ("cellular3d", one("cellular", 3), n3),
    ]
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.first().is_none_or(|w| w == "list") {
        for (name, _, shape) in workloads() {
            println!("{name} {}", shape.iter().product::<usize>());
        }
        return;
    }
    let (name, recipe, shape) = if a[0].starts_with('{') {
        // A recipe of its own: the grid's dimensions are the recipe's.
        let dims = match Field::from_json(&a[0]) {
            Ok(f) => f.dims(),
            Err(e) => {
                eprintln!("count_fill: WORKLOAD is not a valid recipe: {e}");
                std::process::exit(2);
            }
        };
        if a.get(3).is_none() {
            eprintln!("count_fill: a recipe needs SHAPE ({dims} sizes joined by 'x', as 256x256)");
            std::process::exit(2);
        }
        ("recipe", a[0].clone(), vec![0; dims])
    } else {
        workloads()
            .into_iter()
            .find(|w| w.0 == a[0])
            .unwrap_or_else(|| panic!("unknown workload {:?} (try `list`)", a[0]))
    };
    let backend: Backend = a.get(1).map_or("scalar", |s| s.as_str()).parse().unwrap();
    assert!(backend.is_available(), "{backend} is not available here");
    let reps: usize = a.get(2).map_or(1, |s| s.parse().expect("REPS"));
    // An optional grid of the workload's dimensions, `2048x512` (x first).
    let shape: Vec<usize> = match a.get(3) {
        None => shape,
        Some(s) => {
            let given: Option<Vec<usize>> = s.split('x').map(|n| n.parse().ok()).collect();
            match given {
                Some(g) if g.len() == shape.len() => g,
                _ => {
                    let d = shape.len();
                    eprintln!(
                        "count_fill: SHAPE {s:?} must be {d} sizes joined by 'x' (as 2048x512) for {name}"
                    );
                    std::process::exit(2);
                }
            }
        }
    };
    let field = Field::from_json(&recipe).expect("recipe");
    let grid = Grid::new(&shape).expect("grid");
    let mut out = vec![0.0f32; grid.len()];
    for _ in 0..reps {
        field
            .fill_grid_with(backend, &grid, &mut out)
            .expect("fill");
    }
    // Once, after the fills, so that it cancels out of the difference of two counts.
    let sum: f64 = out.iter().map(|&v| f64::from(v)).sum();
    println!(
        "{name} {backend} reps={reps} samples={} checksum {sum}",
        grid.len()
    );
}
