//! Kernel micro-benchmark: ns/sample of each kernel on pre-split points, per lane backend.
//!
//! `cargo run --release -p noisefield --example bench_kernels [-- --quick]`
//!
//! What is timed: the kernel alone (`value::eval` etc.) over 4096 points whose fractions and
//! cell hash words were made beforehand, `L::N` points per step, writing one f32 per point. Not
//! timed: coordinate splitting, octaves, range mapping (the driver's work; see
//! `bench/README.md` for whole-field figures). Each figure is the median of 7 timed runs after
//! one warm-up run; each run repeats the 4096 points until about 20 ms have passed (5 ms with
//! `--quick`). Every backend's output is checked bit-identical to the scalar one before timing.
//! Output: one line per kernel, tab-separated, then `ratio` = scalar / backend.

use noisefield::hash::{Cell, LatticeHash, PrimeHash, SplitMix64, TableHash};
use noisefield::kinds::cellular::{self, CellularPlan};
use noisefield::kinds::perlin;
use noisefield::kinds::simplex::{self, Corners, SimplexPlan};
use noisefield::kinds::sines::{self, SinesPlan};
use noisefield::kinds::value;
use noisefield::kinds::white;
use noisefield::lanes::Lane;
use noisefield::lattice::{Axis, Gradients, corner_hashes};
use noisefield::simd::{Backend, LaneFn};
use noisefield::{CellularReturn, Interp, Metric, SinesOptions};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Points per pass.
const M: usize = 4096;

/// Pre-split points, structure of arrays: `frac[a][i]`, `lo[a][o][i]`, `hi[a][o][i]`.
struct Pts<const D: usize> {
    frac: Vec<Vec<f32>>,
    lo: Vec<[Vec<u32>; 3]>,
    hi: Vec<[Vec<u32>; 3]>,
}

/// Points on a 64x64 (2D) or 16^3 (3D) patch of a grid, 0.37 cells per step from a random
/// origin (the kernels reuse nothing between points, so the spacing does not change the work).
fn points<const D: usize>(table: Option<u32>) -> Pts<D> {
    let side = (M as f64).powf(1.0 / D as f64).round() as usize;
    let mut p = Pts::<D> {
        frac: vec![vec![0.0; M]; D],
        lo: (0..D)
            .map(|_| core::array::from_fn(|_| vec![0; M]))
            .collect(),
        hi: (0..D)
            .map(|_| core::array::from_fn(|_| vec![0; M]))
            .collect(),
    };
    let mut rng = SplitMix64::new(9);
    let origin: Vec<f64> = (0..D).map(|_| rng.unit_f64() * 1000.0).collect();
    for i in 0..M {
        let mut rest = i;
        for (a, &o0) in origin.iter().enumerate() {
            let k = rest % side;
            rest /= side;
            let u = o0 + k as f64 * 0.37;
            let c = u.floor();
            p.frac[a][i] = (u - c) as f32;
            for o in 0..3 {
                let co = c as i64 + o as i64 - 1;
                let (lo, hi) = match table {
                    Some(m) => (co.rem_euclid(m as i64) as u32, 0),
                    None => (co as u32, (co >> 32) as u32),
                };
                p.lo[a][o][i] = lo;
                p.hi[a][o][i] = hi;
            }
        }
    }
    p
}

enum Kernel {
    White,
    Value(Interp),
    Perlin(Interp, Gradients, f32),
    Simplex(SimplexPlan, f32, Gradients),
    Cellular(CellularPlan),
    Sines(SinesPlan),
}

struct Run<'a, H, const D: usize> {
    kernel: &'a Kernel,
    h: &'a H,
    p: &'a Pts<D>,
    out: &'a mut [f32],
    until: Duration,
}

impl<H: LatticeHash, const D: usize> LaneFn for Run<'_, H, D> {
    /// (passes over the M points, elapsed)
    type Output = (usize, Duration);
    #[inline(always)]
    fn call<L: Lane>(self) -> (usize, Duration) {
        let t0 = Instant::now();
        let mut passes = 0;
        loop {
            for i in (0..M).step_by(L::N) {
                // A loop, not `core::array::from_fn`: closures handed to library code may stay
                // out of line, outside the AVX2 context (see `noisefield::simd`).
                let zero = Cell {
                    lo: L::splat_u(0),
                    hi: L::splat_u(0),
                };
                let mut p = [Axis {
                    frac: L::splat(0.0),
                    cells: [zero; 3],
                }; D];
                for (a, pa) in p.iter_mut().enumerate() {
                    pa.frac = L::load(&self.p.frac[a][i..]);
                    for o in 0..3 {
                        pa.cells[o] = Cell {
                            lo: L::load_u(&self.p.lo[a][o][i..]),
                            hi: L::load_u(&self.p.hi[a][o][i..]),
                        };
                    }
                }
                let v = match self.kernel {
                    Kernel::White => white::eval::<L, H, D>(self.h, &p),
                    Kernel::Value(c) => value::eval::<L, H, D, false>(*c, self.h, &p).0,
                    Kernel::Perlin(c, g, s) => {
                        perlin::eval::<L, H, D, false>(*c, g, *s, self.h, &p).0
                    }
                    Kernel::Simplex(sp, skew, g) => {
                        let corners = corner_hashes::<L, H, D>(self.h, &p);
                        simplex::eval::<L, H, D, false>(
                            sp,
                            *skew,
                            g,
                            self.h,
                            Corners::Hashes(&corners),
                            &p,
                        )
                        .0
                    }
                    Kernel::Cellular(cp) => cellular::eval::<L, H, D>(cp, self.h, &p),
                    Kernel::Sines(sp) => sines::eval::<L, D, false>(sp, &p).0,
                };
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

/// One timed run of `kernel` on `backend`: ns/sample.
fn once<H: LatticeHash, const D: usize>(
    backend: Backend,
    kernel: &Kernel,
    h: &H,
    p: &Pts<D>,
    out: &mut [f32],
    until: Duration,
) -> f64 {
    let (passes, e) = backend.run(Run {
        kernel,
        h,
        p,
        out,
        until,
    });
    e.as_secs_f64() * 1e9 / (passes * M) as f64
}

/// Print one line: median ns/sample per backend and scalar / backend. The backends' runs are
/// interleaved (scalar, avx2, scalar, avx2, ...) so machine load drifts hit them alike.
fn row<H: LatticeHash, const D: usize>(
    name: &str,
    kernel: &Kernel,
    h: &H,
    p: &Pts<D>,
    until: Duration,
) {
    let backends = Backend::available();
    let mut outs = vec![vec![0.0f32; M]; backends.len()];
    let mut runs = vec![Vec::new(); backends.len()];
    for r in 0..8 {
        for (k, b) in backends.iter().enumerate() {
            let ns = once::<H, D>(*b, kernel, h, p, &mut outs[k], until);
            if r > 0 {
                runs[k].push(ns);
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

fn kernels(d: usize) -> Vec<(String, Kernel)> {
    let (f, g) = simplex::skew(d);
    vec![
        ("white".into(), Kernel::White),
        ("value-quintic".into(), Kernel::Value(Interp::Quintic)),
        (
            "perlin-quintic".into(),
            Kernel::Perlin(
                Interp::Quintic,
                Gradients::new(d),
                perlin::scale(d, Interp::Quintic),
            ),
        ),
        (
            "simplex".into(),
            Kernel::Simplex(
                SimplexPlan {
                    g: g as f32,
                    scale: simplex::scale(d),
                },
                f as f32,
                Gradients::new(d),
            ),
        ),
        (
            "cellular-f1-euclid".into(),
            Kernel::Cellular(CellularPlan::new(
                d,
                Metric::Euclidean,
                CellularReturn::F1,
                1.0,
            )),
        ),
        (
            "sines-8".into(),
            Kernel::Sines(SinesPlan::new(
                d,
                1,
                &SinesOptions {
                    waves: 8,
                    per_octave: 1,
                    exponent: 1.0,
                },
                None,
            )),
        ),
    ]
}

fn dims<const D: usize>(until: Duration) {
    let prime = PrimeHash::new(1);
    let p = points::<D>(None);
    for (name, k) in kernels(D) {
        row::<_, D>(&format!("{name}/prime"), &k, &prime, &p, until);
    }
    let table = TableHash::from_seed(1, 256, 256).unwrap();
    let pt = points::<D>(Some(256));
    for (name, k) in kernels(D).into_iter().take(3) {
        row::<_, D>(&format!("{name}/table256"), &k, &table, &pt, until);
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let until = Duration::from_millis(if quick { 5 } else { 20 });
    println!(
        "# noisefield kernel micro-benchmark: ns/sample, median of 7 runs after a warm-up, \
         {M} pre-split points per pass, 1 thread; backends on this CPU: {:?} (detect: {})",
        Backend::available()
            .iter()
            .map(|b| b.name())
            .collect::<Vec<_>>(),
        Backend::detect()
    );
    println!("# kernel\tdims\tbackend\tmedian ns/sample\t(min)\t...\tscalar/backend (medians)");
    dims::<2>(until);
    dims::<3>(until);
}
