//! Kernel micro-benchmark: ns/sample of each kind's octave, per lane backend.
//!
//! `cargo run --release -p noisefield --example bench_kernels [-- --quick]`
//!
//! What is timed: one octave of each registered kind ([`Field::octave_lanes`], the dispatch
//! every fill uses: the split of the lattice coordinates and the kernel) over 4096 points of
//! a grid patch made beforehand, `L::N` points per step, writing one f32 per point. Not timed:
//! octave sums, range mapping, warp and the grid row tables (the driver's work; see
//! `bench/README.md` for whole-field figures). Each figure is the median of 7 timed runs after
//! one warm-up run; each run repeats the 4096 points until about 20 ms have passed (5 ms with
//! `--quick`). Every backend's output is checked bit-identical to the scalar one before timing.
//! Output: one line per kind and hash, tab-separated, then `ratio` = scalar / backend.

use noisefield::hash::SplitMix64;
use noisefield::lanes::Lane;
use noisefield::simd::{Backend, LaneFn};
use noisefield::{Field, Kind};
use serde_json::json;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Points per pass.
const M: usize = 4096;

/// Coordinates of a 64x64 (2D) or 16^3 (3D) patch of a grid, 0.37 cells per step from a
/// random origin, axis by axis (`x[a][i]`).
fn points<const D: usize>() -> Vec<Vec<f64>> {
    let side = (M as f64).powf(1.0 / D as f64).round() as usize;
    let mut rng = SplitMix64::new(9);
    let origin: Vec<f64> = (0..D).map(|_| rng.unit_f64() * 1000.0).collect();
    let mut x = vec![vec![0.0; M]; D];
    for (a, (xa, &o0)) in x.iter_mut().zip(&origin).enumerate() {
        let stride = side.pow(a as u32);
        for (i, v) in xa.iter_mut().enumerate() {
            *v = o0 + (i / stride % side) as f64 * 0.37;
        }
    }
    x
}

struct Run<'a, const D: usize> {
    field: &'a Field,
    x: &'a [Vec<f64>],
    out: &'a mut [f32],
    until: Duration,
}

impl<const D: usize> LaneFn for Run<'_, D> {
    /// (passes over the M points, elapsed)
    type Output = (usize, Duration);
    #[inline(always)]
    fn call<L: Lane>(self) -> (usize, Duration) {
        let t0 = Instant::now();
        let mut passes = 0;
        loop {
            for i in (0..M).step_by(L::N) {
                let mut x = [L::scratch(0.0f64); D];
                for (xa, all) in x.iter_mut().zip(self.x) {
                    xa.as_mut().copy_from_slice(&all[i..i + L::N]);
                }
                let (v, _, _) = self.field.octave_lanes::<L, D, false>(0, &x).unwrap();
                L::store(v, &mut self.out[i..]);
            }
            black_box(&mut *self.out);
            passes += 1;
            let e = t0.elapsed();
            if e >= self.until {
                return (passes, e);
            }
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Print one line: median ns/sample per backend and scalar / backend. The backends' runs are
/// interleaved (scalar, avx2, scalar, avx2, ...) so machine load drifts hit them alike.
fn row<const D: usize>(name: &str, field: &Field, x: &[Vec<f64>], until: Duration) {
    let backends = Backend::available();
    let mut outs = vec![vec![0.0f32; M]; backends.len()];
    let mut runs = vec![Vec::new(); backends.len()];
    for r in 0..8 {
        for (k, b) in backends.iter().enumerate() {
            let (passes, e) = b.run(Run::<D> {
                field,
                x,
                out: &mut outs[k],
                until,
            });
            if r > 0 {
                runs[k].push(e.as_secs_f64() * 1e9 / (passes * M) as f64);
            }
        }
    }
    for (k, b) in backends.iter().enumerate().skip(1) {
        let same = outs[k]
            .iter()
            .zip(&outs[0])
            .all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same, "{name} {D}D: {b} output differs from scalar");
    }
    let best: Vec<f64> = runs
        .iter()
        .map(|r| r.iter().copied().fold(f64::INFINITY, f64::min))
        .collect();
    let med: Vec<f64> = runs.into_iter().map(median).collect();
    let mut line = format!("{name}\t{D}D");
    for ((b, ns), lo) in backends.iter().zip(&med).zip(&best) {
        line += &format!("\t{}\t{ns:.2}\t(min {lo:.2})", b.name());
    }
    for (b, ns) in backends.iter().zip(&med).skip(1) {
        line += &format!("\tscalar/{}\t{:.2}", b.name(), med[0] / ns);
    }
    println!("{line}");
}

/// Every registered kind with the prime hash (its defaults, wavelength 1 so that the
/// coordinates are lattice coordinates), and the hashed kinds with the lecture's 256-entry
/// tables.
fn dims<const D: usize>(until: Duration) {
    let x = points::<D>();
    for kind in Kind::ALL {
        for hash in ["prime", "table"] {
            if hash == "table" && matches!(kind, Kind::Sines) {
                continue; // sines reads no hash
            }
            let recipe = json!({"kind": kind.name(), "dims": D, "seed": 1, "wavelength": 1,
                                "hash": hash});
            let field = Field::from_json(&recipe.to_string()).expect("a valid recipe");
            row::<D>(&format!("{}/{hash}", kind.name()), &field, &x, until);
        }
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let until = Duration::from_millis(if quick { 5 } else { 20 });
    println!(
        "# noisefield kernel micro-benchmark: ns/sample of one octave, median of 7 runs after a \
         warm-up, {M} points per pass, 1 thread; backends on this CPU: {:?} (detect: {})",
        Backend::available()
            .iter()
            .map(|b| b.name())
            .collect::<Vec<_>>(),
        Backend::detect()
    );
    println!("# kind/hash\tdims\tbackend\tmedian ns/sample\t(min)\t...\tscalar/backend (medians)");
    dims::<2>(until);
    dims::<3>(until);
}
