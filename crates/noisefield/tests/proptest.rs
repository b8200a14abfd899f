//! Properties over random recipes and coordinates (proptest): a grid fill equals point sampling
//! at the grid's coordinates, every backend the CPU offers equals the scalar reference, values
//! inside the domain are finite and in range, and tiling fields repeat to the bit. The other
//! test files check chosen recipes; these draw every key's values, so combinations that no one
//! listed are tried too. A failure prints the recipe and the coordinates.

use noisefield::simd::Backend;
use noisefield::{Field, Grid, Kind};
use proptest::prelude::*;
use proptest::test_runner::Config;
use serde_json::{Map, Value, json};

const FRACTALS: [&str; 5] = ["fbm", "ridged", "billow", "turbulence", "hybrid"];
const INTERPS: [&str; 4] = ["lerp", "smerp", "quintic", "cosine"];
const METRICS: [&str; 3] = ["euclidean", "manhattan", "chebyshev"];
const RETURNS: [&str; 4] = ["f1", "f2", "f2-f1", "cell"];
const WARP_KINDS: [&str; 3] = ["value", "perlin", "simplex"];

/// Inputs within 2^20 units of the origin are in every field's domain (`noisefield::field`).
const REACH: f64 = 1_048_576.0;

fn kind() -> impl Strategy<Value = &'static str> {
    (0..Kind::ALL.len()).prop_map(|i| Kind::ALL[i].name())
}

/// Tiling periods in cells: small ones, and ones beside powers of two up to 2^31 (where the
/// integer paths change width).
fn period() -> impl Strategy<Value = u64> {
    prop_oneof![
        1u64..=9,
        (1u32..=31, 0u64..=2).prop_map(|(k, d)| ((1u64 << k) + d - 1).min(1 << 31)),
    ]
}

fn fractal(tiling: bool) -> impl Strategy<Value = Value> {
    (
        prop::sample::select(&FRACTALS[..]),
        1u32..=6,
        prop_oneof![Just(2.0), Just(3.0), Just(4.0), 1.1f64..4.0],
        prop::option::of(0.1f64..=1.0),
        prop::option::of(0.0f64..=2.0),
        prop_oneof![Just(0.0), 0.0f64..=0.5],
        prop::option::of(0.0f64..=2.0),
        any::<u64>(),
    )
        .prop_map(
            move |(t, octaves, lac, gain, hurst, jitter, offset, seed_offset)| {
                // A tiling fractal needs a whole lacunarity and no jitter (refused otherwise).
                let lac = if tiling { lac.round().max(2.0) } else { lac };
                let mut f = json!({"type": t, "octaves": octaves, "lacunarity": lac,
                               "seed_offset": seed_offset});
                match (gain, hurst) {
                    (Some(g), _) => f["gain"] = json!(g),
                    (None, Some(h)) => f["hurst"] = json!(h),
                    _ => {}
                }
                if !tiling {
                    f["jitter"] = json!(jitter);
                }
                if let Some(o) = offset {
                    f["offset"] = json!(o);
                }
                f
            },
        )
}

fn warp() -> impl Strategy<Value = Value> {
    (
        0.0f64..20.0,
        prop::sample::select(&WARP_KINDS[..]),
        1u32..=3,
        1u32..=3,
    )
        .prop_map(|(amplitude, kind, octaves, iterations)| {
            json!({"amplitude": amplitude, "kind": kind, "octaves": octaves,
                   "iterations": iterations})
        })
}

/// Any recipe: every kind and dimension, either hash, any curve and range, with or without a
/// fractal, warp, period and the kinds' own options, and now and then a compat mode.
fn recipe() -> impl Strategy<Value = Value> {
    let base = (
        kind(),
        1usize..=4,
        any::<u64>(),
        prop::option::of((2u32..=300, prop::option::of(2u32..=300))),
        prop::sample::select(&INTERPS[..]),
        prop_oneof![
            (0.3f64..=64.0).prop_map(|w| ("wavelength", w)),
            (1e-3f64..=4.0).prop_map(|f| ("frequency", f)),
        ],
        any::<bool>(),
    );
    let extras = (
        prop::option::of(prop::collection::vec(period(), 4)),
        any::<bool>(),
        prop::option::of(warp()),
        (
            prop::sample::select(&METRICS[..]),
            prop::sample::select(&RETURNS[..]),
            0.0f64..=1.0,
        ),
        (1u32..=16, 1u32..=4, -2.0f64..=4.0),
        0u8..16,
    );
    (base, extras)
        .prop_flat_map(|(base, extras)| {
            let tiling = extras.0.is_some();
            (Just((base, extras)), prop::option::of(fractal(tiling)))
        })
        .prop_map(|((base, extras), fractal)| {
            let (kind, dims, seed, table, interp, (scale_key, scale), unit) = base;
            let (period, _, warp, cellular, sines, odd) = extras;
            let mut m = Map::new();
            m.insert("kind".into(), json!(kind));
            m.insert("dims".into(), json!(dims));
            m.insert("seed".into(), json!(seed));
            m.insert("interp".into(), json!(interp));
            m.insert(scale_key.into(), json!(scale));
            if unit {
                m.insert("range".into(), json!("unit"));
            }
            let compat = match (odd, kind, dims) {
                (0, "perlin", 3) => Some("perlin2002"),
                (0, "simplex", 2 | 3) => Some("gustavson2005"),
                _ => None,
            };
            if let Some(c) = compat {
                m.insert("compat".into(), json!(c));
            } else {
                if let Some((size, noise)) = table {
                    m.insert("hash".into(), json!("table"));
                    let mut t = json!({"size": size});
                    if let Some(n) = noise {
                        t["noise_size"] = json!(n);
                    }
                    m.insert("table".into(), t);
                }
                if let Some(p) = period {
                    m.insert("period".into(), json!(p[..dims]));
                }
            }
            if let Some(f) = fractal {
                m.insert("fractal".into(), f);
            }
            if let Some(w) = warp {
                m.insert("warp".into(), w);
            }
            if kind == "cellular" {
                let (metric, ret, jitter) = cellular;
                m.insert(
                    "cellular".into(),
                    json!({"metric": metric, "return": ret, "jitter": jitter}),
                );
            }
            if kind == "sines" {
                let (waves, per_octave, exponent) = sines;
                m.insert(
                    "sines".into(),
                    json!({"waves": waves, "per_octave": per_octave, "exponent": exponent}),
                );
            }
            Value::Object(m)
        })
}

/// A coordinate inside the domain: ordinary, near the origin, or far out (below 2^20).
fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -300.0f64..300.0,
        1 => -1e-3f64..1e-3,
        1 => (0u32..=20, any::<bool>(), 0.0f64..1.0).prop_map(|(k, neg, f)| {
            let v = (1u64 << k) as f64 * (0.5 + 0.5 * f);
            if neg { -v } else { v }
        }),
        1 => Just(-0.0),
    ]
}

/// Coordinates on and beyond the edges too: past 2^20, at 2^51 and 2^52, NaN, infinities,
/// subnormals.
fn any_coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => coordinate(),
        1 => prop::sample::select(vec![
            2_251_799_813_685_247.5, 2_251_799_813_685_248.0, -2_251_799_813_685_248.0,
            4_503_599_627_370_495.0, 4_503_599_627_370_496.0, 1e300, f64::INFINITY,
            f64::NEG_INFINITY, f64::NAN, 5e-324, -1e-310, 4_294_967_296.0 - 0.25,
        ]),
        1 => any::<f64>(),
    ]
}

fn compile(r: &Value) -> Option<Field> {
    Field::from_json(&r.to_string()).ok()
}

/// Grid coordinates in fill order, `dims` per sample.
fn grid_points(g: &Grid) -> Vec<f64> {
    let shape = g.shape();
    let mut pts = Vec::with_capacity(g.len() * shape.len());
    for i in 0..g.len() {
        let mut rest = i;
        for (a, &m) in shape.iter().enumerate() {
            pts.push(g.coord(a, rest % m));
            rest /= m;
        }
    }
    pts
}

/// Grids: row lengths that leave partial SIMD batches, any origin within reach, steps of
/// either sign from a thousandth of a unit to many cells.
fn grid(dims: usize) -> impl Strategy<Value = Grid> {
    (
        1usize..=37,
        prop::collection::vec(1usize..=3, 3),
        prop::collection::vec(coordinate(), 4),
        prop::collection::vec(
            prop_oneof![
                Just(1.0),
                Just(0.37),
                Just(-0.77),
                (1e-3f64..40.0),
                (-40.0f64..-1e-3),
            ],
            4,
        ),
    )
        .prop_map(move |(w, rest, origin, step)| {
            let mut shape = vec![w];
            shape.extend(&rest[..dims - 1]);
            Grid::new(&shape)
                .unwrap()
                .with_origin(&origin[..dims])
                .unwrap()
                .with_step(&step[..dims])
                .unwrap()
        })
}

fn recipe_and_grid() -> impl Strategy<Value = (Value, Grid)> {
    recipe().prop_flat_map(|r| {
        let dims = r["dims"].as_u64().unwrap() as usize;
        (Just(r), grid(dims))
    })
}

fn recipe_and_points(
    coordinate: fn() -> BoxedStrategy<f64>,
) -> impl Strategy<Value = (Value, Vec<f64>)> {
    recipe().prop_flat_map(move |r| {
        let dims = r["dims"].as_u64().unwrap() as usize;
        (
            Just(r),
            prop::collection::vec(coordinate(), dims..=40 * dims),
        )
    })
}

/// Runs of one point repeated 1 to 17 times: whole SIMD batches of one kind of point (all
/// outside the domain, say) next to batches of another, which mixed points rarely give.
fn recipe_and_runs() -> impl Strategy<Value = (Value, Vec<f64>)> {
    recipe().prop_flat_map(|r| {
        let dims = r["dims"].as_u64().unwrap() as usize;
        let run = (prop::collection::vec(any_coordinate(), dims), 1usize..=17);
        let runs = prop::collection::vec(run, 1..=5).prop_map(|runs| {
            runs.into_iter()
                .flat_map(|(p, k)| std::iter::repeat_n(p, k).flatten())
                .collect::<Vec<f64>>()
        });
        (Just(r), runs)
    })
}

/// `cases` cases, of which at most a quarter may be recipes the core refuses (so that a
/// generator drifting into refused combinations fails instead of testing nothing).
fn config(cases: u32) -> Config {
    Config {
        cases,
        max_global_rejects: cases / 4,
        failure_persistence: None,
        ..Config::default()
    }
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

proptest! {
    #![proptest_config(config(512))]

    /// A grid fill, on every backend, equals point sampling at the grid's coordinates bit for
    /// bit (row tables and simplex row batches compute the per-point numbers).
    #[test]
    fn grid_fill_equals_point_sampling((r, g) in recipe_and_grid()) {
        let f = compile(&r);
        prop_assume!(f.is_some());
        let f = f.unwrap();
        let pts = grid_points(&g);
        for b in Backend::available() {
            let mut from_grid = vec![0.0f32; g.len()];
            f.fill_grid_with(b, &g, &mut from_grid).unwrap();
            let mut from_points = vec![0.0f32; g.len()];
            f.fill_points_with(b, &pts, &mut from_points).unwrap();
            prop_assert_eq!(bits(&from_grid), bits(&from_points), "{} {} {:?}", b, r, g);
        }
    }

    /// Every backend this CPU offers gives the scalar reference's bits: grids, points at any
    /// coordinates (NaN and beyond the domain included, mixed or in runs), values and
    /// gradients.
    #[test]
    fn every_backend_equals_the_scalar_reference(
        (r, pts) in prop_oneof![
            recipe_and_points(|| any_coordinate().boxed()),
            recipe_and_runs(),
        ],
        g in grid(4),
    ) {
        let f = compile(&r);
        prop_assume!(f.is_some());
        let f = f.unwrap();
        let d = f.dims();
        let n = pts.len() / d;
        let pts = &pts[..n * d];
        // The drawn 4D grid cut to the field's axes.
        let shape: Vec<usize> = g.shape()[..d].to_vec();
        let g = Grid::new(&shape)
            .unwrap()
            .with_origin(&g.origin()[..d])
            .unwrap()
            .with_step(&g.step()[..d])
            .unwrap();
        let mut want = vec![0.0f32; n];
        f.fill_points_with(Backend::Scalar, pts, &mut want).unwrap();
        let mut want_grid = vec![0.0f32; g.len()];
        f.fill_grid_with(Backend::Scalar, &g, &mut want_grid).unwrap();
        let mut want_grad = vec![0.0f32; n * d];
        let mut scratch = vec![0.0f32; n];
        let grad = f.fill_points_gradient_with(Backend::Scalar, pts, &mut scratch, &mut want_grad);
        for &b in &Backend::available()[1..] {
            let mut got = vec![0.0f32; n];
            f.fill_points_with(b, pts, &mut got).unwrap();
            prop_assert_eq!(bits(&got), bits(&want), "{} points {} {:?}", b, r, pts);
            let mut got = vec![0.0f32; g.len()];
            f.fill_grid_with(b, &g, &mut got).unwrap();
            prop_assert_eq!(bits(&got), bits(&want_grid), "{} grid {} {:?}", b, r, g);
            if grad.is_ok() {
                let mut got_grad = vec![0.0f32; n * d];
                f.fill_points_gradient_with(b, pts, &mut scratch, &mut got_grad).unwrap();
                prop_assert_eq!(bits(&got_grad), bits(&want_grad), "{} gradient {} {:?}", b, r, pts);
            }
        }
    }

    /// Inside the domain (finite, within 2^20 units of the origin) every value is finite and in
    /// the field's range, and every offered gradient is finite. The compat modes reproduce
    /// their references, which pass the range by a few percent: they are held to ±1.1.
    #[test]
    fn values_inside_the_domain_are_finite_and_in_range(
        (r, pts) in recipe_and_points(|| coordinate().boxed()),
    ) {
        let f = compile(&r);
        prop_assume!(f.is_some());
        let f = f.unwrap();
        let d = f.dims();
        let n = pts.len() / d;
        let pts = &pts[..n * d];
        prop_assert!(pts.iter().all(|x| x.abs() < REACH));
        let (lo, hi) = if f.recipe().compat.is_some() { (-1.1, 1.1) } else { f.range() };
        let mut v = vec![0.0f32; n];
        f.fill_points(pts, &mut v).unwrap();
        for (i, x) in v.iter().enumerate() {
            prop_assert!(x.is_finite() && (lo..=hi).contains(x),
                "{} at {:?}: {}", r, &pts[i * d..(i + 1) * d], x);
        }
        let mut grad = vec![0.0f32; n * d];
        if f.fill_points_gradient(pts, &mut v, &mut grad).is_ok() {
            for (i, g) in grad.chunks(d).enumerate() {
                prop_assert!(g.iter().all(|x| x.is_finite()),
                    "{} at {:?}: gradient {:?}", r, &pts[i * d..(i + 1) * d], g);
            }
        }
    }
}

/// A tiling recipe at a power-of-two wavelength, with or without a fractal of whole
/// lacunarity, either hash: the case where the docs promise `f(p + period / frequency) ==
/// f(p)` to the bit (both coordinates exact binary fractions, so they split to the same
/// fraction; docs/DETERMINISM.md, Tiling).
fn tiling_recipe() -> impl Strategy<Value = Value> {
    (
        kind(),
        1usize..=4,
        any::<u64>(),
        0u32..=4,
        prop::collection::vec(period(), 4),
        prop::option::of((prop::sample::select(&FRACTALS[..]), 1u32..=4, 2u32..=4)),
        prop::option::of(2u32..=64),
    )
        .prop_map(|(kind, dims, seed, k, period, fractal, table)| {
            let mut r = json!({"kind": kind, "dims": dims, "seed": seed,
                               "wavelength": (1u32 << k), "period": period[..dims]});
            if let Some((t, octaves, lac)) = fractal {
                r["fractal"] = json!({"type": t, "octaves": octaves, "lacunarity": lac});
            }
            if let Some(size) = table {
                r["hash"] = json!("table");
                r["table"] = json!({"size": size});
            }
            r
        })
}

proptest! {
    #![proptest_config(config(512))]

    /// f(p + m * period / frequency) == f(p) bit for bit on every axis, for dyadic points
    /// (quarters of a unit) and shifts of -2 to 2 whole periods.
    #[test]
    fn tiling_fields_repeat_to_the_bit(
        r in tiling_recipe(),
        quarters in prop::collection::vec(prop::collection::vec(-16384i32..16384, 4), 1..24),
        shifts in prop::collection::vec(-2i64..=2, 4),
    ) {
        let f = compile(&r);
        prop_assume!(f.is_some());
        let f = f.unwrap();
        let d = f.dims();
        let wl = r["wavelength"].as_f64().unwrap();
        let tile: Vec<f64> = (0..d)
            .map(|a| r["period"][a].as_f64().unwrap() * wl)
            .collect();
        let mut pts = Vec::new();
        let mut moved = Vec::new();
        for q in &quarters {
            for a in 0..d {
                let x = q[a] as f64 / 4.0;
                pts.push(x);
                moved.push(x + shifts[a] as f64 * tile[a]);
            }
        }
        let n = quarters.len();
        let mut want = vec![0.0f32; n];
        f.fill_points(&pts, &mut want).unwrap();
        let mut got = vec![0.0f32; n];
        f.fill_points(&moved, &mut got).unwrap();
        for i in 0..n {
            prop_assert_eq!(got[i].to_bits(), want[i].to_bits(),
                "{} at {:?} and {:?}: {} vs {}", r, &pts[i * d..(i + 1) * d],
                &moved[i * d..(i + 1) * d], got[i], want[i]);
        }
    }
}
