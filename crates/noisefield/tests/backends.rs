//! Every backend this CPU offers gives the scalar reference's bits for whole fields: every kind,
//! dimension, hash, fractal, warp, tiling and compat mode, values and gradients, grids (with
//! widths that leave a partial last batch) and point arrays.

use noisefield::simd::Backend;
use noisefield::{Field, Grid};
use serde_json::{Value, json};

mod common;

fn recipes() -> Vec<Value> {
    let mut v = Vec::new();
    for kind in noisefield::Kind::ALL.map(noisefield::Kind::name) {
        for dims in 1..=4 {
            v.push(json!({"kind": kind, "dims": dims, "seed": 5, "wavelength": 6.5}));
            v.push(
                json!({"kind": kind, "dims": dims, "hash": "table", "wavelength": 3.0,
                          "table": {"size": 32, "noise_size": 20}, "range": "unit"}),
            );
            v.push(
                json!({"kind": kind, "dims": dims, "wavelength": 8, "period": vec![3; dims],
                          "fractal": {"type": "fbm", "octaves": 3}}),
            );
        }
        for fr in ["fbm", "ridged", "billow", "turbulence", "hybrid"] {
            v.push(json!({"kind": kind, "dims": 2, "wavelength": 11,
                          "fractal": {"type": fr, "octaves": 4, "jitter": 0.1}}));
        }
    }
    for interp in ["lerp", "smerp", "quintic", "cosine"] {
        v.push(json!({"kind": "perlin", "dims": 3, "interp": interp, "wavelength": 5}));
        v.push(json!({"kind": "value", "dims": 2, "interp": interp, "wavelength": 5}));
    }
    for m in ["euclidean", "manhattan", "chebyshev"] {
        for r in ["f1", "f2", "f2-f1", "cell"] {
            v.push(json!({"kind": "cellular", "dims": 3, "wavelength": 4,
                          "cellular": {"metric": m, "return": r}}));
        }
    }
    v.push(json!({"kind": "simplex", "dims": 2, "wavelength": 20,
                  "warp": {"amplitude": 7, "octaves": 3, "iterations": 2}}));
    v.push(
        json!({"kind": "value", "dims": 3, "wavelength": 8, "period": [2, 2, 2],
                  "warp": {"amplitude": 3, "kind": "perlin"}}),
    );
    v.push(json!({"kind": "perlin", "dims": 3, "compat": "perlin2002", "frequency": 0.11}));
    v.push(json!({"kind": "simplex", "dims": 2, "compat": "gustavson2005", "frequency": 0.13}));
    v
}

#[test]
fn every_backend_matches_the_scalar_reference() {
    let backends = Backend::available();
    println!("backends on this CPU: {backends:?}");
    for r in recipes() {
        let f = Field::from_json(&r.to_string()).unwrap();
        let d = f.dims();
        let shape: Vec<usize> = [37, 5, 3, 2][..d].to_vec();
        let g = Grid::new(&shape)
            .unwrap()
            .with_origin(&vec![-3.3; d])
            .unwrap()
            .with_step(&vec![0.77; d])
            .unwrap();
        let n = g.len();
        let mut want = vec![0.0f32; n];
        f.fill_grid_with(Backend::Scalar, &g, &mut want).unwrap();
        let mut want_grad = vec![0.0f32; n * d];
        let mut scratch = vec![0.0f32; n];
        if f.has_gradient() {
            f.fill_grid_gradient_with(Backend::Scalar, &g, &mut scratch, &mut want_grad)
                .unwrap();
        }
        // Points: the grid's coordinates plus a NaN and a far one.
        let mut pts: Vec<f64> = (0..n)
            .flat_map(|i| {
                let mut rest = i;
                (0..d)
                    .map(|a| {
                        let k = rest % shape[a];
                        rest /= shape[a];
                        g.coord(a, k)
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        pts.extend(vec![f64::NAN; d]);
        pts.extend(vec![1e11 + 0.5; d]);
        let mut want_pts = vec![0.0f32; n + 2];
        f.fill_points_with(Backend::Scalar, &pts, &mut want_pts)
            .unwrap();
        assert!(want_pts[n].is_nan());
        for &b in &backends[1..] {
            let mut got = vec![0.0f32; n];
            f.fill_grid_with(b, &g, &mut got).unwrap();
            for i in 0..n {
                assert_eq!(got[i].to_bits(), want[i].to_bits(), "{b} {r} sample {i}");
            }
            let mut got_pts = vec![0.0f32; n + 2];
            f.fill_points_with(b, &pts, &mut got_pts).unwrap();
            for i in 0..n + 2 {
                assert_eq!(
                    got_pts[i].to_bits(),
                    want_pts[i].to_bits(),
                    "{b} {r} point {i}"
                );
            }
            if f.has_gradient() {
                let mut got_grad = vec![0.0f32; n * d];
                f.fill_grid_gradient_with(b, &g, &mut scratch, &mut got_grad)
                    .unwrap();
                for i in 0..n * d {
                    assert_eq!(
                        got_grad[i].to_bits(),
                        want_grad[i].to_bits(),
                        "{b} {r} gradient {i}"
                    );
                }
            }
        }
    }
}

/// Coordinates where splitting into cell and fraction is delicate: the low/high word borrow at
/// cells 0 / -1 and 2^32 - 1 / 2^32, fractions that round up to 1.0 in f32, negative zero, the
/// 2^51 edge of the SIMD split (beyond it lanes split one by one), the 2^52 limit (NaN), and
/// non-finite values; mixed into batches with ordinary points so that whole batches go both
/// ways. Every backend must give the scalar reference's bits.
#[test]
fn split_edges_match_the_scalar_reference() {
    let two32 = 4_294_967_296.0f64;
    let two51 = 2_251_799_813_685_248.0f64;
    let two52 = 4_503_599_627_370_496.0f64;
    let edges = [
        0.0,
        -0.0,
        -1e-300,
        -0.5,
        -1.0,
        -1.0 - 1e-9,
        3.0 - 2f64.powi(-27),
        -3.0 - 2f64.powi(-27),
        2f64.powi(-30),
        two32 - 0.25,
        two32 - 2f64.powi(-26),
        two32,
        -two32,
        -two32 - 0.5,
        two32 * 7.0 - 1e-6,
        two51 - 0.5,
        -two51 + 0.5,
        two51,
        -two51,
        two51 + 1.0,
        two52 - 1.0,
        two52,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        12.25,
        -7.75,
        1e9 + 0.125,
    ];
    let fast: Vec<f64> = edges
        .iter()
        .copied()
        .filter(|v| v.abs() < two51 - 3.0)
        .collect();
    let mut rng: u64 = 0x5eed;
    let mut next = || {
        rng = rng
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (rng >> 33) as usize
    };
    for kind in ["white", "value", "perlin", "simplex", "cellular"] {
        for dims in 1..=4usize {
            for extra in [
                json!({}),
                json!({"hash": "table", "table": {"size": 256}}),
                json!({"hash": "table", "table": {"size": 20}}),
                json!({"period": vec![5; dims]}),
            ] {
                let mut r = json!({"kind": kind, "dims": dims, "seed": 3, "frequency": 1.0});
                for (k, v) in extra.as_object().unwrap() {
                    r[k] = v.clone();
                }
                let f = Field::from_json(&r.to_string()).unwrap();
                // 160 points: runs of ordinary coordinates (all lanes fast), runs of one edge on
                // every axis, random mixtures, and the same two with only the edges that the
                // vector split takes (a batch with one lane beyond 2^51 or NaN is split lane by
                // lane, which would hide a bug in the vector split on wide backends).
                let n = 160;
                let mut pts = Vec::with_capacity(n * dims);
                for i in 0..n {
                    for a in 0..dims {
                        let v = match (i / 16) % 5 {
                            0 => 0.37 * (i + a) as f64 - 5.0,
                            1 => edges[(i + a) % edges.len()],
                            2 => edges[next() % edges.len()] + (next() % 3) as f64,
                            3 => fast[(i + a) % fast.len()],
                            _ => fast[next() % fast.len()] - (next() % 3) as f64,
                        };
                        pts.push(v);
                    }
                }
                common::points_match_scalar(&f, &pts, |b, i| {
                    format!("{b} {r} point {i}: {:?}", &pts[i * dims..(i + 1) * dims])
                });
            }
        }
    }
}

/// Simplex octaves on SIMD backends reuse the corner gradients of the last cell that a whole
/// batch fell in (`CellCache`). Long rows at long wavelengths (most batches hit), short ones
/// (most miss), fractals (one cache per octave), table hashes (whose cell words repeat), warps,
/// tiling and far origins must all give the scalar reference's bits, on grids and point arrays.
#[test]
fn simplex_cell_reuse_matches_the_scalar_reference() {
    let backends = Backend::available();
    for dims in 1..=4usize {
        for (extra, wl) in [
            (json!({}), 60.0),
            (json!({}), 2.5),
            (json!({"fractal": {"type": "fbm", "octaves": 4}}), 40.0),
            (json!({"hash": "table", "table": {"size": 16}}), 30.0),
            (json!({"hash": "table", "table": {"size": 6}}), 7.0),
            (json!({"warp": {"amplitude": 3, "octaves": 2}}), 50.0),
            // Tiling octaves (`"period": p` stands for p on every axis): the cache keys on the
            // unreduced skewed cell and reduces the cell it keeps.
            (json!({"period": 7}), 60.0),
            (json!({"period": 5}), 2.5),
            (
                json!({"period": 3, "fractal": {"type": "fbm", "octaves": 4}}),
                40.0,
            ),
            (
                json!({"period": 4, "hash": "table", "table": {"size": 6}}),
                30.0,
            ),
        ] {
            let mut r = json!({"kind": "simplex", "dims": dims, "seed": 9, "wavelength": wl});
            for (k, v) in extra.as_object().unwrap() {
                r[k] = match (k.as_str(), v.as_u64()) {
                    ("period", Some(p)) => json!(vec![p; dims]),
                    _ => v.clone(),
                };
            }
            let f = Field::from_json(&r.to_string()).unwrap();
            // The second origin puts the skewed lattice coordinates (about sqrt(D + 1) times
            // the input's) just below 2^32, where the cells' low words wrap.
            let far = (4_294_967_294.0 / ((dims + 1) as f64).sqrt()).floor() * wl;
            for origin in [-150.3, far] {
                let shape: Vec<usize> = [301, 3, 2, 2][..dims].to_vec();
                let g = Grid::new(&shape)
                    .unwrap()
                    .with_origin(&vec![origin; dims])
                    .unwrap()
                    .with_step(&vec![0.93; dims])
                    .unwrap();
                let n = g.len();
                let mut want = vec![0.0f32; n];
                f.fill_grid_with(Backend::Scalar, &g, &mut want).unwrap();
                let mut want_grad = vec![0.0f32; n * dims];
                let mut scratch = vec![0.0f32; n];
                f.fill_grid_gradient_with(Backend::Scalar, &g, &mut scratch, &mut want_grad)
                    .unwrap();
                // The grid's points in order, then in reverse (cells revisited out of order).
                let mut pts: Vec<f64> = Vec::with_capacity(2 * n * dims);
                for i in (0..n).chain((0..n).rev()) {
                    let mut rest = i;
                    for (a, &m) in shape.iter().enumerate() {
                        pts.push(g.coord(a, rest % m));
                        rest /= m;
                    }
                }
                let mut want_pts = vec![0.0f32; 2 * n];
                f.fill_points_with(Backend::Scalar, &pts, &mut want_pts)
                    .unwrap();
                for &b in &backends[1..] {
                    let mut got = vec![0.0f32; n];
                    f.fill_grid_with(b, &g, &mut got).unwrap();
                    let mut got_grad = vec![0.0f32; n * dims];
                    f.fill_grid_gradient_with(b, &g, &mut scratch, &mut got_grad)
                        .unwrap();
                    let mut got_pts = vec![0.0f32; 2 * n];
                    f.fill_points_with(b, &pts, &mut got_pts).unwrap();
                    for i in 0..n {
                        assert_eq!(got[i].to_bits(), want[i].to_bits(), "{b} {r} {origin} {i}");
                    }
                    for i in 0..n * dims {
                        assert_eq!(
                            got_grad[i].to_bits(),
                            want_grad[i].to_bits(),
                            "{b} {r} {origin} gradient {i}"
                        );
                    }
                    for i in 0..2 * n {
                        assert_eq!(
                            got_pts[i].to_bits(),
                            want_pts[i].to_bits(),
                            "{b} {r} {origin} point {i}"
                        );
                    }
                }
            }
        }
    }
}

/// Periods at and beside every power of two up to 2^31, for every kind and dimension, on every
/// backend: a tiling octave takes other paths than an untiled one (wrapped cell words, the
/// simplex vertices reduced modulo the period lattice), and those paths must not be chosen by
/// the value of a period or of a skew denominator derived from it. Each field is one octave at
/// the period itself and a fractal whose finest octave reaches it; the points straddle the
/// origin, the middle and the end of the period.
#[test]
fn every_backend_matches_the_scalar_reference_at_periods_around_powers_of_two() {
    let backends = Backend::available();
    let mut periods: Vec<u64> = Vec::new();
    for k in 1..=31u32 {
        let p = 1u64 << k;
        periods.extend([p - 1, p, p + 1]);
    }
    periods.dedup();
    // The largest period is 2^31 (the recipe says so).
    let over = periods.pop().unwrap();
    assert_eq!(over, (1 << 31) + 1);
    let e = Field::from_json(&json!({"kind": "value", "period": [over, 1]}).to_string());
    assert!(
        e.unwrap_err()
            .to_string()
            .contains("allowed 1 to 2147483648")
    );
    for kind in noisefield::Kind::ALL {
        for dims in 1..=4usize {
            // Higher dimensions get a sparser set of periods: the bug class is per axis.
            let step = if dims <= 2 { 1 } else { 4 };
            for (pi, &p) in periods.iter().enumerate() {
                if pi % step != 0 && !p.is_power_of_two() {
                    continue;
                }
                let mut recipes = vec![json!({"kind": kind.name(), "dims": dims, "seed": 3,
                                             "wavelength": 1, "period": vec![p; dims]})];
                // A fractal whose finest octave's period is p (lacunarity 2 doubles it per
                // octave), where that still leaves a period of at least 1 at the base.
                if p.is_power_of_two() && p >= 8 {
                    recipes.push(json!({"kind": kind.name(), "dims": dims, "seed": 3,
                        "wavelength": 32, "period": vec![p >> 3; dims],
                        "fractal": {"type": "fbm", "octaves": 4, "lacunarity": 2}}));
                }
                for r in recipes {
                    compare_at_period(&backends, &r, p as f64);
                }
            }
        }
    }
}

/// Points and a grid row near 0, p / 2 and p (in input units at the finest octave's scale:
/// `span`) on every backend against the scalar reference.
fn compare_at_period(backends: &[Backend], r: &Value, span: f64) {
    let f = match Field::from_json(&r.to_string()) {
        // The sines kind tiles with periods up to 2^16 cells and says so.
        Err(e) if r["kind"] == "sines" && span > 65536.0 => {
            assert!(e.to_string().contains("up to 65536 cells"), "{r}: {e}");
            return;
        }
        f => f.unwrap(),
    };
    let d = f.dims();
    let mut pts = Vec::new();
    for (i, base) in [0.0, span / 2.0, span - 2.0, span + 0.5]
        .into_iter()
        .enumerate()
    {
        for k in 0..19 {
            for a in 0..d {
                pts.push(base + 0.37 * k as f64 - 0.61 * a as f64 + 0.013 * i as f64);
            }
        }
    }
    let n = pts.len() / d;
    let mut want = vec![0.0f32; n];
    f.fill_points_with(Backend::Scalar, &pts, &mut want)
        .unwrap();
    let mut shape = vec![1usize; d];
    shape[0] = 41;
    let g = Grid::new(&shape)
        .unwrap()
        .with_origin(&vec![span - 7.0; d])
        .unwrap()
        .with_step(&vec![0.37; d])
        .unwrap();
    let mut want_grid = vec![0.0f32; g.len()];
    f.fill_grid_with(Backend::Scalar, &g, &mut want_grid)
        .unwrap();
    for &b in &backends[1..] {
        let mut got = vec![0.0f32; n];
        f.fill_points_with(b, &pts, &mut got).unwrap();
        for i in 0..n {
            assert_eq!(got[i].to_bits(), want[i].to_bits(), "{b} {r} point {i}");
        }
        let mut got = vec![0.0f32; g.len()];
        f.fill_grid_with(b, &g, &mut got).unwrap();
        for i in 0..g.len() {
            assert_eq!(
                got[i].to_bits(),
                want_grid[i].to_bits(),
                "{b} {r} grid sample {i}"
            );
        }
    }
}
