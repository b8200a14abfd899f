//! Every SIMD backend the CPU has gives the same bits as the scalar reference.
//!
//! For each kernel, one octave through the registry's dispatch ([`Field::octave_lanes`]): every
//! registered kind in 1D to 4D, with the prime hash and seeded table hashes of several sizes
//! (powers of two, not, small enough for register lookups and large enough for hardware
//! gathers), every interpolation curve, cellular metric and return (the choices come from the
//! parameter table), tiling, and the compat kernels. Random lattice coordinates are built for
//! 16 lanes (the widest backend): cells near 0, anywhere and near 2^52, fractions with 0, 1/2
//! and the largest float below 1 mixed in, and lanes outside the domain. The backend evaluates
//! all 16 lanes `N` at a time; `Scalar` one by one; every output bit (value, and gradient where
//! the kind has one) and the lanes marked outside the domain must agree.
//!
//! Lane primitives (arithmetic with NaN, zeros and infinities, min/max argument order, floor,
//! compare, select, unsigned compare and remainder, table lookups of every size),
//! `detmath::sin_turns` and `interp::curve` are checked the same way.
//!
//! On a CPU with no SIMD backend the tests print a notice and pass (there is nothing to compare).

use noisefield::detmath;
use noisefield::hash::SplitMix64;
use noisefield::interp;
use noisefield::lanes::Lane;
use noisefield::params::{self, Type};
use noisefield::simd::{Backend, LaneFn};
use noisefield::{Compat, Field, Interp, Kind, Recipe};
use serde_json::{Value, json};

/// Lanes per batch: the widest backend (AVX2).
const W: usize = 16;
/// Batches of `W` random points per configuration.
const ROUNDS: usize = 64;

const INTERPS: [Interp; 4] = [Interp::Lerp, Interp::Smerp, Interp::Quintic, Interp::Cosine];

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

/// Random lattice coordinates for `W` lanes: cells near 0, anywhere within 2^51 and near the
/// domain's edge at 2^52, fractions with 0, 1/2, the largest float below 1 and tiny values
/// mixed in, and now and then a lane outside the domain (NaN, infinite, past 2^52 cells).
fn coords<const D: usize>(rng: &mut SplitMix64) -> [[f64; W]; D] {
    let mut x = [[0.0f64; W]; D];
    for xa in x.iter_mut() {
        for v in xa.iter_mut() {
            let frac = match rng.below(8) {
                0 => 1e-300,
                _ => f64::from(frac(rng)),
            };
            let cell = match rng.below(8) {
                0..=3 => rng.below(64) as f64 - 32.0,
                4 | 5 => ((rng.next_u64() >> 13) as i64 - (1 << 50)) as f64,
                6 => {
                    (4_503_599_627_370_496.0 - rng.below(64) as f64)
                        * [1.0, -1.0][rng.below(2) as usize]
                }
                _ => [f64::NAN, f64::INFINITY, 9.1e15, -1e300, -0.0][rng.below(5) as usize],
            };
            *v = cell + frac;
        }
    }
    x
}

/// One octave of `field` at the `W` points, `L::N` lanes at a time: value and gradient bits
/// per lane, and which lanes were outside the domain.
struct Eval<'a, const D: usize, const GRAD: bool> {
    field: &'a Field,
    x: &'a [[f64; W]; D],
}

type Out<const D: usize> = ([f32; W], [[f32; W]; D], [bool; W]);

impl<const D: usize, const GRAD: bool> LaneFn for Eval<'_, D, GRAD> {
    type Output = Out<D>;
    #[inline(always)]
    fn call<L: Lane>(self) -> Out<D> {
        let (mut val, mut grad, mut outside) = ([0.0f32; W], [[0.0f32; W]; D], [false; W]);
        for i in (0..W).step_by(L::N) {
            let mut x = [L::scratch(0.0f64); D];
            for (xa, all) in x.iter_mut().zip(self.x) {
                xa.as_mut().copy_from_slice(&all[i..i + L::N]);
            }
            let (v, g, nan) = self.field.octave_lanes::<L, D, GRAD>(0, &x).unwrap();
            L::store(v, &mut val[i..]);
            for a in 0..D {
                L::store(g[a], &mut grad[a][i..]);
            }
            outside[i..i + L::N].copy_from_slice(nan.as_ref());
        }
        (val, grad, outside)
    }
}

fn same_bits(a: &[f32], b: &[f32]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// A fraction in [0, 1), with 0, 1/2, the largest float below 1 and the smallest subnormal
/// mixed in.
fn frac(rng: &mut SplitMix64) -> f32 {
    match rng.below(16) {
        0 => 0.0,
        1 => 0.5,
        2 => 1.0 - f32::EPSILON / 2.0,
        3 => f32::from_bits(1),
        _ => (rng.next_u64() >> 40) as f32 * (1.0 / 16_777_216.0),
    }
}

/// The bits of `a` and `b` agree on every lane inside the domain.
fn same_bits_inside(a: &[f32], b: &[f32], outside: &[bool]) -> bool {
    a.iter()
        .zip(b)
        .zip(outside)
        .all(|((x, y), &out)| out || x.to_bits() == y.to_bits())
}

/// One octave at `x` on backend `b`, with the gradient where the field has one: (values and
/// gradients, lanes outside), after checking that the value is the same with and without it.
fn eval<const D: usize>(b: Backend, field: &Field, x: &[[f64; W]; D], recipe: &Value) -> Out<D> {
    let value = b.run(Eval::<D, false> { field, x });
    if !field.has_gradient() {
        return value;
    }
    let with_gradient = b.run(Eval::<D, true> { field, x });
    assert!(
        same_bits_inside(&with_gradient.0, &value.0, &value.2) && with_gradient.2 == value.2,
        "value differs with and without gradient on {b}: {recipe}, coordinates {x:?}"
    );
    with_gradient
}

/// Compare every backend with the scalar reference on `ROUNDS` batches of one octave of
/// `recipe` (whose octave 0 has frequency 1, so the coordinates are lattice coordinates).
fn check<const D: usize>(backends: &[Backend], recipe: &Value, rng: &mut SplitMix64) -> usize {
    let field = Field::from_json(&recipe.to_string()).unwrap();
    for _ in 0..ROUNDS {
        let x = coords::<D>(rng);
        let want = eval::<D>(Backend::Scalar, &field, &x, recipe);
        for &b in backends {
            let got = eval::<D>(b, &field, &x, recipe);
            let ctx = || format!("{recipe} on {b}: coordinates {x:?}");
            assert_eq!(got.2, want.2, "lanes outside the domain; {}", ctx());
            assert!(
                same_bits_inside(&got.0, &want.0, &want.2),
                "value: {:?} vs scalar {:?}; {}",
                got.0,
                want.0,
                ctx()
            );
            for a in 0..D {
                assert!(
                    same_bits_inside(&got.1[a], &want.1[a], &want.2),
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

/// Table hashes `(m, n)`: the default 256/256, register-sized (odd, 8, 16, 32), gather-sized.
const TABLES: [(u32, u32); 6] = [(256, 256), (7, 5), (8, 16), (16, 9), (32, 3), (1000, 777)];

/// The recipe keys whose every choice is a different kernel: each is tried with every kind
/// (a kind that does not read one repeats its base case).
const KERNEL_CHOICES: [&str; 3] = ["interp", "cellular.metric", "cellular.return"];

/// Every kernel configuration of dimension `d`, from the registry and the parameter table:
/// each registered kind with the prime hash and with seeded table hashes of several sizes;
/// every choice of [`KERNEL_CHOICES`] that the recipe accepts for the kind; cellular with a
/// jitter below 1; sines tiling; the compat kernels of this dimension. Octave 0 has frequency
/// 1 in every one.
fn configs(d: usize, rng: &mut SplitMix64) -> Vec<Value> {
    let mut v = Vec::new();
    for kind in Kind::ALL.map(Kind::name) {
        let base = json!({"kind": kind, "dims": d, "wavelength": 1, "seed": rng.next_u64() >> 1});
        v.push(base.clone());
        for (m, n) in TABLES {
            let mut r = base.clone();
            r["hash"] = json!("table");
            r["table"] = json!({"size": m, "noise_size": n});
            r["seed"] = json!(rng.next_u64() >> 1);
            v.push(r);
        }
        for key in KERNEL_CHOICES {
            let param = params::param(key).unwrap();
            let Type::Choice(names) = param.ty else {
                panic!("{key} is a choice key");
            };
            for name in names {
                let mut r = base.clone();
                match key.split_once('.') {
                    Some((object, child)) => r[object][child] = json!(name),
                    None => r[key] = json!(name),
                }
                if Recipe::from_json(&r.to_string()).is_ok() {
                    v.push(r);
                }
            }
        }
    }
    v.push(json!({"kind": "cellular", "dims": d, "wavelength": 1, "cellular": {"jitter": 0.45}}));
    v.push(json!({"kind": "cellular", "dims": d, "wavelength": 1,
                  "cellular": {"jitter": 0.45, "return": "cell", "metric": "chebyshev"}}));
    v.push(
        json!({"kind": "sines", "dims": d, "wavelength": 1, "seed": 99,
                  "sines": {"waves": 12, "per_octave": 2}}),
    );
    v.push(
        json!({"kind": "sines", "dims": d, "wavelength": 1, "seed": 98,
                  "sines": {"waves": 12, "per_octave": 2},
                  "period": &[5, 12, 65536, 999][..d]}),
    );
    for kind in Kind::ALL.map(Kind::name) {
        v.push(json!({"kind": kind, "dims": d, "wavelength": 1, "period": &[3, 8, 5, 2][..d]}));
    }
    for compat in Compat::NAMES {
        let kind = if compat == "perlin2002" {
            "perlin"
        } else {
            "simplex"
        };
        let r = json!({"kind": kind, "dims": d, "compat": compat, "frequency": 1});
        if Recipe::from_json(&r.to_string()).is_ok() {
            v.push(r);
        }
    }
    v
}

fn all_kernels<const D: usize>(backends: &[Backend]) -> usize {
    let mut rng = SplitMix64::new(0x51_4d_44 + D as u64);
    let mut batches = 0;
    for recipe in configs(D, &mut rng) {
        batches += check::<D>(backends, &recipe, &mut rng);
    }
    batches
}

#[test]
fn every_registered_kind_is_compared() {
    let mut rng = SplitMix64::new(1);
    for d in 1..=4 {
        let configs = configs(d, &mut rng);
        for kind in Kind::ALL {
            assert!(
                configs.iter().filter(|r| r["kind"] == kind.name()).count() > TABLES.len(),
                "{} {d}D",
                kind.name()
            );
        }
        // Every interpolation curve and every cellular metric and return.
        for key in KERNEL_CHOICES {
            let Type::Choice(names) = params::param(key).unwrap().ty else {
                unreachable!()
            };
            let (object, child) = key.split_once('.').unwrap_or(("", key));
            for name in names {
                assert!(configs.iter().any(|r| if object.is_empty() {
                    r[child] == *name
                } else {
                    r[object][child] == *name
                }));
            }
        }
    }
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
    let x = coords::<2>(&mut rng);
    let field = |seed: u64| {
        Field::from_json(
            &json!({"kind": "value", "dims": 2, "wavelength": 1, "seed": seed}).to_string(),
        )
        .unwrap()
    };
    let (f1, f2) = (field(1), field(2));
    let a = Backend::Scalar.run(Eval::<2, false> { field: &f1, x: &x });
    let b = Backend::Scalar.run(Eval::<2, false> { field: &f2, x: &x });
    assert!(!same_bits_inside(&a.0, &b.0, &a.2));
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

const PRIMS: usize = 26;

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
                // A row table's window (every table length here, 4, 8 and 16 among them).
                L::window_f(self.ftable, idx),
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
                // f_to_u on whole floats in [0, 2^24), its contract: every `small`, and `a`
                // floored into the range (NaN and infinities to 2^24 - 1 by `min`).
                L::f_to_u(L::u_to_f(small)),
                L::f_to_u(L::floor(L::min(L::abs(a), L::splat(16_777_215.0)))),
                // `all` of an all-true and an all-false mask, as bits 0 and 1 of every lane
                // (mixed masks: `all_is_every_lane`).
                L::splat_u(
                    u32::from(L::all(L::eq_u(ua, ua))) | u32::from(L::all(L::lt(a, a))) << 1,
                ),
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
        // 4 to 32 in steps of 4: NEON's register tables (`tbl`, and `tbx` past 16 entries).
        let len = [
            1, 2, 4, 5, 8, 9, 12, 16, 17, 20, 24, 28, 31, 32, 33, 100, 256,
        ][round % 17];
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
                    // only, k < 14). Everything else must match to the bit.
                    let both_nan =
                        k < 14 && f32::from_bits(g).is_nan() && f32::from_bits(w).is_nan();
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

/// `Lane::all` of each batch of `L::N` lanes of a mask: per batch whether every lane is set.
struct AllLanes<'a> {
    set: &'a [bool; W],
}

impl LaneFn for AllLanes<'_> {
    type Output = (usize, [bool; W]);
    #[inline(always)]
    fn call<L: Lane>(self) -> (usize, [bool; W]) {
        let mut words = [0u32; W];
        for (w, &s) in words.iter_mut().zip(self.set.iter()) {
            *w = u32::from(s);
        }
        let mut out = [false; W];
        for i in (0..W).step_by(L::N) {
            out[i / L::N] = L::all(L::eq_u(L::load_u(&words[i..]), L::splat_u(1)));
        }
        (L::N, out)
    }
}

#[test]
fn all_is_every_lane() {
    let Some(backends) = simd_backends("all_is_every_lane") else {
        return;
    };
    let mut rng = SplitMix64::new(78);
    for round in 0..2000 {
        // Mostly set lanes, so that batches with every lane set and with one lane clear both
        // occur for every lane count.
        let set: [bool; W] = core::array::from_fn(|_| round % 5 == 0 || rng.below(40) != 0);
        for &be in &backends {
            let (n, got) = be.run(AllLanes { set: &set });
            for (b, batch) in set.chunks(n).enumerate() {
                let want = batch.iter().all(|&s| s);
                assert_eq!(got[b], want, "all() of lanes {batch:?} on {be}");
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
    assert_eq!(Backend::Neon.name(), "neon");
    assert_eq!(Backend::Neon.lanes(), 4);
    // NEON is part of AArch64: every aarch64 build compares it with the scalar reference
    // (scripts/test-aarch64.sh runs these tests there under QEMU).
    assert_eq!(Backend::Neon.is_available(), cfg!(target_arch = "aarch64"));
    if cfg!(target_arch = "aarch64") {
        assert_eq!(Backend::best_available(), Backend::Neon);
    }
    // The WebAssembly SIMD backend runs only on wasm32, where a build with the simd128 target
    // feature everywhere (these tests under WASI) starts with it enabled and the npm package's
    // module is told by its glue (`set_simd128`; js/ replays the vectors on both backends).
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
