//! Every SIMD backend the CPU has gives the same bits as the scalar reference.
//!
//! For each kernel (white; value and perlin with each curve; simplex; cellular with each metric
//! and return; sines, aperiodic and tiling), in 1D to 4D, with the prime hash and seeded table
//! hashes of several sizes (powers of two, not, small enough for register lookups and large
//! enough for hardware gathers), random split points are built for 16 lanes (the widest backend): fractions in
//! [0, 1) (with 0, 1/2 and the largest float below 1 mixed in) and the hash words of random
//! 64-bit cells. The backend evaluates all 16 lanes at once; `Scalar` evaluates them one by one;
//! every output bit (value, and gradient where the kernel has one) must agree.
//!
//! Lane primitives (arithmetic with NaN, zeros and infinities, min/max argument order, floor,
//! compare, select, unsigned compare and remainder, table lookups of every size),
//! `detmath::sin_turns` and `interp::curve` are checked the same way.
//!
//! On a CPU with no SIMD backend the tests print a notice and pass (there is nothing to compare).

use noisefield::detmath;
use noisefield::hash::{Cell, LatticeHash, PrimeHash, SplitMix64, TableHash};
use noisefield::interp;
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

/// Lanes per batch: the widest backend (AVX2).
const W: usize = 16;
/// Batches of 8 random points per configuration.
const ROUNDS: usize = 64;

const INTERPS: [Interp; 4] = [Interp::Lerp, Interp::Smerp, Interp::Quintic, Interp::Cosine];
const METRICS: [Metric; 3] = [Metric::Euclidean, Metric::Manhattan, Metric::Chebyshev];
const RETURNS: [CellularReturn; 4] = [
    CellularReturn::F1,
    CellularReturn::F2,
    CellularReturn::F2MinusF1,
    CellularReturn::Cell,
];

/// The SIMD backends to compare with the reference, or `None` (with a notice) if there are none.
fn simd_backends(test: &str) -> Option<Vec<Backend>> {
    let b: Vec<Backend> = Backend::available()
        .into_iter()
        .filter(|b| *b != Backend::Scalar)
        .collect();
    if b.is_empty() {
        eprintln!("{test}: skipped, this CPU has no SIMD backend (no AVX2)");
        None
    } else {
        Some(b)
    }
}

/// Split points of `W` lanes in `D` dimensions, as the driver would hand them to a kernel.
#[derive(Clone)]
struct Pts<const D: usize> {
    frac: [[f32; W]; D],
    /// `[axis][offset + 1][lane]`
    lo: [[[u32; W]; 3]; D],
    hi: [[[u32; W]; 3]; D],
}

/// How the random cells become hash words.
#[derive(Clone, Copy, Debug)]
enum Words {
    /// Low and high words of a random 64-bit cell (near 0, or anywhere).
    Prime,
    /// `cell mod m` with a zero high word.
    Table(u32),
    /// Cells already wrapped into `[0, period[a])` (a tiling sines field).
    Period([u32; 4]),
}

fn frac(rng: &mut SplitMix64) -> f32 {
    match rng.below(16) {
        0 => 0.0,
        1 => 0.5,
        2 => 1.0 - f32::EPSILON / 2.0, // the largest float below 1
        3 => f32::from_bits(1),        // the smallest subnormal
        _ => (rng.next_u64() >> 40) as f32 * (1.0 / 16_777_216.0),
    }
}

fn points<const D: usize>(rng: &mut SplitMix64, w: Words) -> Pts<D> {
    let mut p = Pts::<D> {
        frac: [[0.0; W]; D],
        lo: [[[0; W]; 3]; D],
        hi: [[[0; W]; 3]; D],
    };
    for a in 0..D {
        for l in 0..W {
            p.frac[a][l] = frac(rng);
            let c: i64 = match rng.below(3) {
                0 => rng.below(64) as i64 - 32,
                1 => (rng.next_u64() >> 12) as i64 - (1 << 51),
                _ => rng.next_u64() as i64,
            };
            for o in 0..3 {
                let co = c.wrapping_add(o as i64 - 1);
                let (lo, hi) = match w {
                    Words::Prime => (co as u32, (co >> 32) as u32),
                    Words::Table(m) => (co.rem_euclid(m as i64) as u32, 0),
                    Words::Period(q) => (co.rem_euclid(q[a] as i64) as u32, 0),
                };
                p.lo[a][o][l] = lo;
                p.hi[a][o][l] = hi;
            }
        }
    }
    p
}

#[inline(always)]
fn axes<L: Lane, const D: usize>(p: &Pts<D>, i: usize) -> [Axis<L>; D] {
    core::array::from_fn(|a| Axis {
        frac: L::load(&p.frac[a][i..]),
        cells: core::array::from_fn(|o| Cell {
            lo: L::load_u(&p.lo[a][o][i..]),
            hi: L::load_u(&p.hi[a][o][i..]),
        }),
    })
}

/// A kernel with its compiled constants.
enum Kernel {
    White,
    Value(Interp),
    Perlin(Interp, Gradients, f32),
    Simplex(SimplexPlan, f32, Gradients),
    Cellular(CellularPlan),
    Sines(SinesPlan),
}

impl Kernel {
    fn name(&self) -> String {
        match self {
            Kernel::White => "white".into(),
            Kernel::Value(i) => format!("value/{i:?}"),
            Kernel::Perlin(i, ..) => format!("perlin/{i:?}"),
            Kernel::Simplex(..) => "simplex".into(),
            Kernel::Cellular(c) => format!("cellular/{:?}/{:?}", c.metric, c.returns),
            Kernel::Sines(s) => format!("sines/q={:?}", s.q),
        }
    }
}

/// Outputs of one batch: value and gradient bits per lane.
type Out<const D: usize> = ([f32; W], [[f32; W]; D]);

/// Evaluate `kernel` at the `W` points, `L::N` lanes at a time.
struct Eval<'a, H, const D: usize, const GRAD: bool> {
    kernel: &'a Kernel,
    h: &'a H,
    p: &'a Pts<D>,
}

impl<H: LatticeHash, const D: usize, const GRAD: bool> LaneFn for Eval<'_, H, D, GRAD> {
    type Output = Out<D>;
    #[inline(always)]
    fn call<L: Lane>(self) -> Out<D> {
        let mut val = [0.0f32; W];
        let mut grad = [[0.0f32; W]; D];
        for i in (0..W).step_by(L::N) {
            let p = axes::<L, D>(self.p, i);
            let zero = [L::splat(0.0); D];
            let (v, g) = match self.kernel {
                Kernel::White => (white::eval::<L, H, D>(self.h, &p), zero),
                Kernel::Value(c) => value::eval::<L, H, D, GRAD>(*c, self.h, &p),
                Kernel::Perlin(c, grads, scale) => {
                    perlin::eval::<L, H, D, GRAD>(*c, grads, *scale, self.h, &p)
                }
                Kernel::Simplex(sp, skew, grads) => {
                    let corners = corner_hashes::<L, H, D>(self.h, &p);
                    let r = simplex::eval::<L, H, D, GRAD>(
                        sp,
                        *skew,
                        grads,
                        self.h,
                        Corners::Hashes(&corners),
                        &p,
                    );
                    // The same kernel from the corners' gradients (what a driver caches) must
                    // give the same bits.
                    let mut cg = [[L::splat(0.0); D]; 16];
                    for (g, &c) in cg.iter_mut().zip(corners.iter()).take(1 << D) {
                        *g = grads.pick::<L, D>(self.h.bits::<L>(c));
                    }
                    let q = simplex::eval::<L, H, D, GRAD>(
                        sp,
                        *skew,
                        grads,
                        self.h,
                        Corners::Gradients(&cg),
                        &p,
                    );
                    let (mut a, mut b) = ([0.0f32; 16], [0.0f32; 16]);
                    L::store(r.0, &mut a);
                    L::store(q.0, &mut b);
                    for i in 0..L::N {
                        assert_eq!(a[i].to_bits(), b[i].to_bits(), "corner gradients");
                    }
                    r
                }
                Kernel::Cellular(cp) => (cellular::eval::<L, H, D>(cp, self.h, &p), zero),
                Kernel::Sines(sp) => sines::eval::<L, D, GRAD>(sp, &p),
            };
            L::store(v, &mut val[i..]);
            for a in 0..D {
                L::store(g[a], &mut grad[a][i..]);
            }
        }
        (val, grad)
    }
}

fn same_bits(a: &[f32], b: &[f32]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Compare every backend with the scalar reference on `ROUNDS` batches; returns batches checked.
fn check<H: LatticeHash, const D: usize>(
    backends: &[Backend],
    kernel: &Kernel,
    h: &H,
    hash_name: &str,
    words: Words,
    rng: &mut SplitMix64,
) -> usize {
    for _ in 0..ROUNDS {
        let p = points::<D>(rng, words);
        let want = Backend::Scalar.run(Eval::<H, D, true> { kernel, h, p: &p });
        let want_v = Backend::Scalar.run(Eval::<H, D, false> { kernel, h, p: &p });
        assert!(
            same_bits(&want.0, &want_v.0),
            "scalar value differs with and without gradient"
        );
        for &b in backends {
            let got = b.run(Eval::<H, D, true> { kernel, h, p: &p });
            let got_v = b.run(Eval::<H, D, false> { kernel, h, p: &p });
            let ctx = || {
                format!(
                    "{} {D}D {hash_name} on {b}: fractions {:?}, cell words {:?}",
                    kernel.name(),
                    p.frac,
                    p.lo
                )
            };
            assert!(
                same_bits(&got.0, &want.0),
                "value: {:?} vs scalar {:?}; {}",
                got.0,
                want.0,
                ctx()
            );
            assert!(
                same_bits(&got_v.0, &want.0),
                "value (no gradient): {:?} vs scalar {:?}; {}",
                got_v.0,
                want.0,
                ctx()
            );
            for a in 0..D {
                assert!(
                    same_bits(&got.1[a], &want.1[a]),
                    "gradient axis {a}: {:?} vs scalar {:?}; {}",
                    got.1[a],
                    want.1[a],
                    ctx()
                );
            }
        }
    }
    ROUNDS
}

/// The lattice kernels of dimension `d` (all but sines).
fn lattice_kernels(d: usize) -> Vec<Kernel> {
    let mut k = vec![Kernel::White];
    for i in INTERPS {
        k.push(Kernel::Value(i));
        k.push(Kernel::Perlin(i, Gradients::new(d), perlin::scale(d, i)));
    }
    let (f, g) = simplex::skew(d);
    k.push(Kernel::Simplex(
        SimplexPlan {
            g: g as f32,
            scale: simplex::scale(d),
        },
        f as f32,
        Gradients::new(d),
    ));
    for m in METRICS {
        for r in RETURNS {
            for jitter in [1.0, 0.45] {
                k.push(Kernel::Cellular(CellularPlan::new(d, m, r, jitter)));
            }
        }
    }
    k
}

/// Table hashes `(m, n)`: the default 256/256, register-sized (odd, 8, 16, 32), gather-sized.
const TABLES: [(usize, usize); 6] = [(256, 256), (7, 5), (8, 16), (16, 9), (32, 3), (1000, 777)];

fn all_kernels<const D: usize>(backends: &[Backend]) -> usize {
    let mut rng = SplitMix64::new(0x51_4d_44 + D as u64);
    let mut batches = 0;
    for kernel in lattice_kernels(D) {
        let prime = PrimeHash::new(rng.next_u64());
        batches += check::<_, D>(backends, &kernel, &prime, "prime", Words::Prime, &mut rng);
        for (m, n) in TABLES {
            let t = TableHash::from_seed(rng.next_u64(), m, n).unwrap();
            let name = format!("table {m}/{n}");
            batches += check::<_, D>(
                backends,
                &kernel,
                &t,
                &name,
                Words::Table(m as u32),
                &mut rng,
            );
        }
    }
    let opt = SinesOptions {
        waves: 12,
        per_octave: 2,
        exponent: 1.0,
    };
    let prime = PrimeHash::new(1);
    let free = Kernel::Sines(SinesPlan::new(D, 99, &opt, None));
    batches += check::<_, D>(backends, &free, &prime, "-", Words::Prime, &mut rng);
    let period = [5u64, 12, 65536, 999];
    let tiled = Kernel::Sines(SinesPlan::new(D, 98, &opt, Some(&period[..D])));
    let q = [5, 12, 65536, 999];
    batches += check::<_, D>(backends, &tiled, &prime, "-", Words::Period(q), &mut rng);
    batches
}

#[test]
fn kernels_1d_match_scalar() {
    if let Some(b) = simd_backends("kernels_1d_match_scalar") {
        assert!(all_kernels::<1>(&b) > 0);
    }
}

#[test]
fn kernels_2d_match_scalar() {
    if let Some(b) = simd_backends("kernels_2d_match_scalar") {
        assert!(all_kernels::<2>(&b) > 0);
    }
}

#[test]
fn kernels_3d_match_scalar() {
    if let Some(b) = simd_backends("kernels_3d_match_scalar") {
        assert!(all_kernels::<3>(&b) > 0);
    }
}

#[test]
fn kernels_4d_match_scalar() {
    if let Some(b) = simd_backends("kernels_4d_match_scalar") {
        assert!(all_kernels::<4>(&b) > 0);
    }
}

/// A tripwire that the comparison can fail: two different seeds give different bits.
#[test]
fn comparison_detects_a_difference() {
    let mut rng = SplitMix64::new(5);
    let p = points::<2>(&mut rng, Words::Prime);
    let k = Kernel::Value(Interp::Quintic);
    let a = Backend::Scalar.run(Eval::<_, 2, false> {
        kernel: &k,
        h: &PrimeHash::new(1),
        p: &p,
    });
    let b = Backend::Scalar.run(Eval::<_, 2, false> {
        kernel: &k,
        h: &PrimeHash::new(2),
        p: &p,
    });
    assert!(!same_bits(&a.0, &b.0));
}

/// Interesting floats: zeros, infinities, NaN, subnormals, the extremes, and random values.
fn floats(rng: &mut SplitMix64) -> [f32; W] {
    const SPECIAL: [f32; 14] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        -2.5,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        f32::MIN_POSITIVE,
        1e-45,
        -1e-45,
        f32::MAX,
        16_777_217.0,
    ];
    core::array::from_fn(|_| match rng.below(4) {
        0 => SPECIAL[rng.below(SPECIAL.len() as u64) as usize],
        1 => f32::from_bits(rng.next_u64() as u32),
        _ => (rng.unit_f64() * 200.0 - 100.0) as f32,
    })
}

/// Results of every float and integer primitive, as bits, `[result][lane]`.
struct Prims<'a> {
    a: &'a [f32; W],
    b: &'a [f32; W],
    ua: &'a [u32; W],
    ub: &'a [u32; W],
    d: u32,
    table: &'a [u32],
    ftable: &'a [f32],
}

const PRIMS: usize = 22;

impl LaneFn for Prims<'_> {
    type Output = [[u32; W]; PRIMS];
    #[inline(always)]
    fn call<L: Lane>(self) -> [[u32; W]; PRIMS] {
        let mut out = [[0u32; W]; PRIMS];
        for i in (0..W).step_by(L::N) {
            let (a, b) = (L::load(&self.a[i..]), L::load(&self.b[i..]));
            let (ua, ub) = (L::load_u(&self.ua[i..]), L::load_u(&self.ub[i..]));
            let idx = L::rem_u(ua, self.table.len() as u32);
            let m = L::lt(a, b);
            let small = L::shr_u(ua, 8); // below 2^24, the u_to_f contract
            let f = [
                a + b,
                a - b,
                a * b,
                -a,
                L::div(a, b),
                L::sqrt(a),
                L::min(a, b),
                L::max(a, b),
                L::abs(a),
                L::floor(a),
                L::select(m, a, b),
                L::u_to_f(small),
                L::gather_f(self.ftable, idx),
            ];
            let u = [
                L::add_u(ua, ub),
                L::sub_u(ua, ub),
                L::mul_u(ua, ub),
                L::rotl_u(ua, 13) ^ L::shl_u(ub, 3),
                L::select_u(L::ge_u(ua, ub), ua, ub),
                L::select_u(m, ua, ub),
                L::rem_u(ua, self.d),
                L::gather_u(self.table, idx),
                (ua & ub) | L::shr_u(ub, 31),
            ];
            let mut tmp = [0.0f32; W];
            for (k, v) in f.iter().enumerate() {
                L::store(*v, &mut tmp[i..]);
                for l in 0..L::N {
                    out[k][i + l] = tmp[i + l].to_bits();
                }
            }
            for (k, v) in u.iter().enumerate() {
                let mut t = [0u32; W];
                L::store_u(*v, &mut t[i..]);
                out[f.len() + k][i..i + L::N].copy_from_slice(&t[i..i + L::N]);
            }
        }
        out
    }
}

#[test]
fn primitives_match_scalar() {
    let Some(backends) = simd_backends("primitives_match_scalar") else {
        return;
    };
    let mut rng = SplitMix64::new(77);
    for round in 0..4000 {
        let a = floats(&mut rng);
        let b = floats(&mut rng);
        let ua: [u32; W] = core::array::from_fn(|_| rng.next_u64() as u32);
        let ub: [u32; W] = core::array::from_fn(|l| {
            if l % 3 == 0 {
                ua[l]
            } else {
                rng.next_u64() as u32
            }
        });
        let d = match round % 4 {
            0 => 1 + rng.below(40) as u32,
            1 => 1 + rng.below(70_000) as u32,
            2 => 1 << rng.below(32),
            _ => rng.next_u64() as u32 | 1,
        };
        let len = [1, 2, 5, 8, 9, 12, 16, 17, 31, 32, 33, 100, 256][round % 13];
        let table: Vec<u32> = (0..len).map(|_| rng.next_u64() as u32).collect();
        let ftable: Vec<f32> = table.iter().map(|&x| f32::from_bits(x)).collect();
        let prims = || Prims {
            a: &a,
            b: &b,
            ua: &ua,
            ub: &ub,
            d,
            table: &table,
            ftable: &ftable,
        };
        let want = Backend::Scalar.run(prims());
        for &be in &backends {
            let got = be.run(prims());
            for k in 0..PRIMS {
                for l in 0..W {
                    let (g, w) = (got[k][l], want[k][l]);
                    // NaNs made by arithmetic may differ in payload between constant folding and
                    // hardware; any NaN is accepted where the reference has a NaN (float results
                    // only, k < 13). Everything else must match to the bit.
                    let both_nan =
                        k < 13 && f32::from_bits(g).is_nan() && f32::from_bits(w).is_nan();
                    assert!(
                        g == w || both_nan,
                        "primitive {k}, lane {l} on {be}: {g:#010x} vs scalar {w:#010x}; \
                         a={a:?} b={b:?} ua={ua:?} ub={ub:?} d={d} table len {len}"
                    );
                }
            }
        }
    }
}

/// `sin_turns` and every interpolation curve (value and derivative) per lane.
struct Curves<'a> {
    t: &'a [f32; W],
}

impl LaneFn for Curves<'_> {
    type Output = [[f32; W]; 9];
    #[inline(always)]
    fn call<L: Lane>(self) -> [[f32; W]; 9] {
        let mut out = [[0.0f32; W]; 9];
        for i in (0..W).step_by(L::N) {
            let t = L::load(&self.t[i..]);
            L::store(detmath::sin_turns::<L>(t), &mut out[0][i..]);
            for (k, c) in INTERPS.iter().enumerate() {
                let (s, ds) = interp::curve::<L>(*c, t);
                L::store(s, &mut out[1 + 2 * k][i..]);
                L::store(ds, &mut out[2 + 2 * k][i..]);
            }
        }
        out
    }
}

#[test]
fn sine_and_curves_match_scalar() {
    let Some(backends) = simd_backends("sine_and_curves_match_scalar") else {
        return;
    };
    let mut rng = SplitMix64::new(3);
    for round in 0..20_000 {
        let t: [f32; W] = core::array::from_fn(|l| match (round + l) % 4 {
            0 => frac(&mut rng),
            1 => (rng.unit_f64() * 2000.0 - 1000.0) as f32,
            2 => [0.25f32, -0.25, 0.75, 0.5, -0.5, 1e7, -3e6, 1e-30][rng.below(8) as usize],
            _ => (rng.unit_f64() * 4.0 - 2.0) as f32,
        });
        let want = Backend::Scalar.run(Curves { t: &t });
        for &b in &backends {
            let got = b.run(Curves { t: &t });
            for k in 0..9 {
                assert!(
                    same_bits(&got[k], &want[k]),
                    "output {k} (0: sin_turns, then s/ds of {INTERPS:?}) on {b}: {:?} vs scalar \
                     {:?} at t = {t:?}",
                    got[k],
                    want[k]
                );
            }
        }
    }
}

#[test]
fn backend_names_and_detection() {
    assert_eq!(Backend::Scalar.name(), "scalar");
    assert_eq!(Backend::Avx2.name(), "avx2");
    assert_eq!(Backend::Avx2.lanes(), 8);
    assert_eq!(Backend::Scalar.lanes(), 1);
    assert_eq!(Backend::Avx512.name(), "avx512");
    assert_eq!(Backend::Avx512.lanes(), 16);
    assert_eq!(Backend::Simd128.name(), "simd128");
    assert_eq!(Backend::Simd128.lanes(), 4);
    // Only a wasm32 build with the simd128 target feature runs the WebAssembly SIMD backend
    // (js/ replays the vectors on it and compares it with the scalar build).
    assert_eq!(
        Backend::Simd128.is_available(),
        cfg!(all(target_arch = "wasm32", target_feature = "simd128"))
    );
    for b in Backend::ALL {
        assert_eq!(b.name().parse::<Backend>(), Ok(b));
    }
    assert!(
        "avx9"
            .parse::<Backend>()
            .unwrap_err()
            .contains("scalar, avx2, avx512")
    );
    assert!(Backend::available().contains(&Backend::detect()));
    assert_eq!(Backend::available()[0], Backend::Scalar);
    let forced = std::env::var_os("NOISEFIELD_FORCE_SCALAR")
        .is_some_and(|v| !v.is_empty() && v.as_os_str() != "0");
    if forced {
        assert_eq!(Backend::detect(), Backend::Scalar);
    } else {
        assert_eq!(Backend::detect(), Backend::best_available());
    }
}
