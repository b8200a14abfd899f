//! Instruction counting harness: evaluate one 2D kernel on `n` pre-split points, once, so that
//! `valgrind --tool=callgrind` (or `perf stat -e instructions` where the CPU exposes counters)
//! gives instructions per sample. See docs/PERFORMANCE.md.
//!
//! `cargo run --release -p noisefield --example bench_count -- KERNEL BACKEND N`
//! with KERNEL one of `value perlin simplex cellular`, BACKEND `scalar` or `avx2`.
//!
//! The timed work is `Backend::run` (scalar: inlined into `main`; AVX2: the function
//! `noisefield::simd::avx2::run`), so take that function's inclusive count from
//! `callgrind_annotate --inclusive=yes` and divide by N: the kernel's instructions per sample,
//! including loading the split point and storing the result. (The set-up in `main` also grows
//! with N, so a difference of two whole-program counts would overstate it.) N must be a multiple
//! of 8.

use noisefield::hash::{Cell, PrimeHash};
use noisefield::kinds::cellular::{self, CellularPlan};
use noisefield::kinds::perlin;
use noisefield::kinds::simplex::{self, Corners, SimplexPlan};
use noisefield::kinds::value;
use noisefield::lanes::Lane;
use noisefield::lattice::{Axis, Gradients, corner_hashes};
use noisefield::simd::{Backend, LaneFn};
use noisefield::{CellularReturn, Interp, Metric};

struct Count<'a> {
    kernel: &'a str,
    frac: &'a [Vec<f32>; 2],
    lo: &'a [Vec<u32>; 2],
    out: &'a mut [f32],
}

impl LaneFn for Count<'_> {
    type Output = ();
    #[inline(always)]
    fn call<L: Lane>(self) {
        let h = PrimeHash::new(1);
        let grads = Gradients::new(2);
        let scale = perlin::scale(2, Interp::Quintic);
        let (f, g) = simplex::skew(2);
        let sp = SimplexPlan {
            g: g as f32,
            scale: simplex::scale(2),
        };
        let cp = CellularPlan::new(2, Metric::Euclidean, CellularReturn::F1, 1.0);
        let n = self.out.len();
        let k = self.kernel;
        for i in (0..n).step_by(L::N) {
            let zero = Cell {
                lo: L::splat_u(0),
                hi: L::splat_u(0),
            };
            let mut p = [Axis {
                frac: L::splat(0.0),
                cells: [zero; 3],
            }; 2];
            for (a, pa) in p.iter_mut().enumerate() {
                pa.frac = L::load(&self.frac[a][i..]);
                let c = L::load_u(&self.lo[a][i..]);
                for o in 0..3 {
                    pa.cells[o] = Cell {
                        lo: L::add_u(c, L::splat_u(o as u32)),
                        hi: L::splat_u(0),
                    };
                }
            }
            let v = match k {
                "value" => value::eval::<L, _, 2, false>(Interp::Quintic, &h, &p).0,
                "perlin" => {
                    perlin::eval::<L, _, 2, false>(Interp::Quintic, &grads, scale, &h, &p).0
                }
                "simplex" => {
                    let c = corner_hashes::<L, _, 2>(&h, &p);
                    simplex::eval::<L, _, 2, false>(
                        &sp,
                        f as f32,
                        &grads,
                        &h,
                        Corners::Hashes(&c),
                        &p,
                    )
                    .0
                }
                _ => cellular::eval::<L, _, 2>(&cp, &h, &p),
            };
            L::store(v, &mut self.out[i..]);
        }
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let kernel = a.get(1).map_or("value", |s| s.as_str()).to_string();
    let backend = match a.get(2).map_or("avx2", |s| s.as_str()) {
        "scalar" => Backend::Scalar,
        _ => Backend::Avx2,
    };
    let n: usize = a.get(3).map_or(1 << 20, |s| s.parse().expect("N"));
    let frac: [Vec<f32>; 2] = core::array::from_fn(|ax| {
        (0..n)
            .map(|i| ((i * (3 + ax)) % 997) as f32 / 997.0)
            .collect()
    });
    let lo: [Vec<u32>; 2] =
        core::array::from_fn(|ax| (0..n).map(|i| (i / (7 + ax)) as u32).collect());
    let mut out = vec![0.0f32; n];
    backend.run(Count {
        kernel: &kernel,
        frac: &frac,
        lo: &lo,
        out: &mut out,
    });
    let s: f64 = out.iter().map(|&v| v as f64).sum();
    println!("{kernel} {backend} n={n} checksum {s}");
}
