//! Cross-cutting properties of every kind: range, continuity, tiling seams, derivatives against
//! finite differences, split invariance, far-origin statistics, and the lecture's tables.

use noisefield::{Field, Grid, Recipe};
use serde_json::{Value, json};

fn field(v: Value) -> Field {
    Field::from_json(&v.to_string()).unwrap_or_else(|e| panic!("{v}: {e}"))
}

fn fill(f: &Field, grid: &Grid) -> Vec<f32> {
    let mut out = vec![0.0; grid.len()];
    f.fill_grid(grid, &mut out).unwrap();
    out
}

/// A grid of about `n` samples in `dims` dimensions with step `step`.
fn grid(dims: usize, side: usize, origin: f64, step: f64) -> Grid {
    let shape = vec![side; dims];
    Grid::new(&shape)
        .unwrap()
        .with_origin(&vec![origin; dims])
        .unwrap()
        .with_step(&vec![step; dims])
        .unwrap()
}

fn side(dims: usize) -> usize {
    [4000, 120, 24, 10][dims - 1]
}

/// Every registered kind.
const KINDS: [&str; noisefield::Kind::ALL.len()] = {
    let mut names = [""; noisefield::Kind::ALL.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = noisefield::Kind::ALL[i].name();
        i += 1;
    }
    names
};
const INTERPS: [&str; 4] = ["lerp", "smerp", "quintic", "cosine"];
const FRACTALS: [&str; 5] = ["fbm", "ridged", "billow", "turbulence", "hybrid"];

// ---------------------------------------------------------------- the lecture

/// The lecture's n = 8 tables.
fn lecture_tables() -> Value {
    json!({"hash_table": [5, 2, 7, 1, 0, 3, 4, 6],
           "noise_table": [0.0, 1.0/7.0, 2.0/7.0, 3.0/7.0, 4.0/7.0, 5.0/7.0, 6.0/7.0, 1.0]})
}

#[test]
fn lattice_noise_with_the_lectures_tables() {
    let hash = [5usize, 2, 7, 1, 0, 3, 4, 6];
    let noise: Vec<f32> = (0..8).map(|k| (k as f64 / 7.0) as f32).collect();
    for kind in ["white", "value"] {
        for interp in INTERPS {
            let f = field(
                json!({"kind": kind, "dims": 1, "hash": "table", "interp": interp,
                                 "range": "unit", "table": lecture_tables()}),
            );
            for x in -16i64..24 {
                let want = noise[hash[x.rem_euclid(8) as usize]];
                assert_eq!(
                    f.sample(&[x as f64]).unwrap(),
                    want,
                    "{kind} {interp} x={x}"
                );
            }
        }
    }
    // Between lattice points: lerpNoise is the straight line.
    let f = field(
        json!({"kind": "value", "dims": 1, "hash": "table", "interp": "lerp",
                         "range": "unit", "table": lecture_tables()}),
    );
    let a = noise[hash[2]];
    let b = noise[hash[3]];
    let v = f.sample(&[2.25]).unwrap();
    assert!((v - (a + 0.25 * (b - a))).abs() < 1e-7);
}

#[test]
fn lecture_2d_nesting() {
    // latticeNoise(x, y) = noiseTable[hashTable[(x + hashTable[y % n]) % n]]
    let hash = [5usize, 2, 7, 1, 0, 3, 4, 6];
    let f = field(
        json!({"kind": "white", "dims": 2, "hash": "table", "range": "unit",
                         "table": lecture_tables()}),
    );
    for y in -3i64..9 {
        for x in -3i64..9 {
            let i = hash[((x + hash[y.rem_euclid(8) as usize] as i64).rem_euclid(8)) as usize];
            let want = (i as f64 / 7.0) as f32;
            assert_eq!(f.sample(&[x as f64 + 0.5, y as f64 + 0.25]).unwrap(), want);
        }
    }
}

#[test]
fn table_and_noise_table_sizes_may_differ() {
    let f = field(
        json!({"kind": "value", "dims": 2, "hash": "table", "range": "unit",
                         "table": {"size": 16, "noise_size": 5}}),
    );
    let values: std::collections::BTreeSet<u32> = (0..200)
        .map(|i| f.sample(&[i as f64, (i * 7) as f64]).unwrap().to_bits())
        .collect();
    assert!(
        values.len() <= 5,
        "{} distinct lattice values",
        values.len()
    );
    // Periodic with the permutation size along each axis.
    for i in 0..50 {
        let p = [i as f64 * 0.37, i as f64 * 0.91];
        assert_eq!(
            f.sample(&p).unwrap(),
            f.sample(&[p[0] + 16.0, p[1] - 32.0]).unwrap()
        );
    }
}

#[test]
fn pink_noise_repeats_after_n_with_one_table_and_not_with_jitter() {
    // The lecture's fBm over the n = 8 tables repeats after 8 cells...
    let base = json!({"kind": "value", "dims": 1, "hash": "table", "interp": "smerp",
        "range": "unit", "table": lecture_tables(),
        "fractal": {"type": "fbm", "octaves": 6, "seed_offset": 0}});
    let f = field(base.clone());
    for i in 0..100 {
        let x = i as f64 * 0.0625;
        assert_eq!(f.sample(&[x]).unwrap(), f.sample(&[x + 8.0]).unwrap());
    }
    // ...and "rescaling each wavelength a little" breaks the repeat.
    let mut j = base;
    j["fractal"]["jitter"] = json!(0.1);
    let f = field(j);
    let same = (0..100)
        .filter(|&i| {
            let x = i as f64 * 0.0625 + 0.01;
            f.sample(&[x]).unwrap() == f.sample(&[x + 8.0]).unwrap()
        })
        .count();
    assert!(same < 5, "{same} of 100 samples repeat");
}

// ---------------------------------------------------------------- range and mean

#[test]
fn every_kind_dimension_interp_and_fractal_stays_in_range() {
    for kind in KINDS {
        for dims in 1..=4 {
            for range in ["signed", "unit"] {
                let mut recipes = vec![json!({"kind": kind, "dims": dims, "seed": 3,
                                              "wavelength": 7.3, "range": range})];
                if matches!(kind, "value" | "perlin") {
                    for interp in INTERPS {
                        recipes.push(json!({"kind": kind, "dims": dims, "interp": interp,
                                            "wavelength": 5.1, "range": range}));
                    }
                }
                for fr in FRACTALS {
                    recipes.push(json!({"kind": kind, "dims": dims, "wavelength": 9.0,
                        "range": range, "fractal": {"type": fr, "octaves": 4}}));
                }
                let (lo, hi) = if range == "signed" {
                    (-1.0, 1.0)
                } else {
                    (0.0, 1.0)
                };
                for r in recipes {
                    let f = field(r.clone());
                    let g = grid(dims, side(dims) / 2, -13.7, 0.71);
                    for v in fill(&f, &g) {
                        assert!(v >= lo && v <= hi, "{r}: {v}");
                    }
                }
            }
        }
    }
}

#[test]
fn perlin_and_simplex_use_most_of_the_range() {
    // The scale constants are suprema, not loose bounds: large fills come near them.
    for (kind, dims, want) in [
        ("perlin", 2, 0.8),
        ("perlin", 3, 0.8),
        ("simplex", 2, 0.8),
        ("simplex", 3, 0.7),
    ] {
        let f = field(json!({"kind": kind, "dims": dims, "wavelength": 3.3}));
        let g = grid(dims, if dims == 2 { 1500 } else { 130 }, 0.0, 1.0);
        let m = fill(&f, &g).iter().fold(0.0f32, |m, v| m.max(v.abs()));
        assert!(m > want, "{kind} {dims}D: max |v| = {m}");
    }
}

#[test]
fn means_sit_in_the_middle_of_the_range() {
    for kind in [
        "white",
        "value",
        "value-cubic",
        "perlin",
        "simplex",
        "sines",
    ] {
        for dims in 1..=3 {
            let f = field(
                json!({"kind": kind, "dims": dims, "seed": 11, "wavelength": 4.0,
                                 "range": "unit"}),
            );
            let n = [200_000, 450, 60][dims - 1];
            let g = grid(dims, n, 0.0, 0.75);
            let v = fill(&f, &g);
            let mean = v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64;
            let tol = if kind == "sines" { 0.08 } else { 0.03 };
            assert!((mean - 0.5).abs() < tol, "{kind} {dims}D mean {mean}");
        }
    }
}

// ---------------------------------------------------------------- continuity

#[test]
fn smooth_kinds_are_continuous() {
    // Neighbouring samples 1e-4 cells apart differ by little, for every smooth kind/curve.
    for kind in ["value", "value-cubic", "perlin", "simplex", "sines"] {
        for dims in 1..=4 {
            for interp in INTERPS {
                let f = field(json!({"kind": kind, "dims": dims, "interp": interp, "seed": 5}));
                let h = 1e-4;
                let mut worst = 0.0f32;
                for i in 0..2000 {
                    let p: Vec<f64> = (0..dims)
                        .map(|a| ((i * (7 + a * 3)) % 997) as f64 * 0.0513 - 20.0)
                        .collect();
                    let mut q = p.clone();
                    q[i % dims] += h;
                    let d = (f.sample(&p).unwrap() - f.sample(&q).unwrap()).abs();
                    worst = worst.max(d);
                }
                // Lipschitz bound: |slope| stays below ~30 in these units.
                assert!(
                    worst < 30.0 * h as f32,
                    "{kind} {dims}D {interp}: jump {worst}"
                );
            }
        }
    }
}

#[test]
fn smerp_value_noise_is_flat_at_lattice_points() {
    // C1 with smerp: the derivative is zero at lattice points (the lecture's observation).
    for dims in 1..=4 {
        let f = field(json!({"kind": "value", "dims": dims, "interp": "smerp", "seed": 2}));
        for i in 0..50 {
            let p: Vec<f64> = (0..dims)
                .map(|a| ((i * 3 + a * 5) % 17) as f64 - 8.0)
                .collect();
            let (_, g) = f.sample_gradient(&p).unwrap();
            assert!(g.iter().all(|&x| x == 0.0), "{dims}D at {p:?}: {g:?}");
        }
    }
}

#[test]
fn quintic_is_c2_and_smerp_is_not() {
    // The second derivative (a difference of analytic first derivatives) is continuous across
    // lattice points with quintic (C2) and jumps with smerp (C1 only); slopes jump with lerp.
    let curvature_jumps = |interp: &str| {
        let f = field(json!({"kind": "value", "dims": 1, "interp": interp, "seed": 1}));
        let g = |x: f64| f.sample_gradient(&[x]).unwrap().1[0] as f64;
        let (d, h) = (2e-3, 1e-4);
        let d2 = |x: f64| (g(x + h) - g(x - h)) / (2.0 * h);
        (1..60)
            .map(|k| (d2(k as f64 + d) - d2(k as f64 - d)).abs())
            .fold(0.0, f64::max)
    };
    let q = curvature_jumps("quintic");
    let s = curvature_jumps("smerp");
    assert!(q < 0.3, "quintic curvature jumps by {q}");
    assert!(s > 1.0, "smerp curvature should jump ({s})");
    let l = field(json!({"kind": "value", "dims": 1, "interp": "lerp", "seed": 1}));
    let jumps = (1..40)
        .filter(|&k| {
            let x = k as f64;
            let a = l.sample_gradient(&[x - 1e-3]).unwrap().1[0];
            let b = l.sample_gradient(&[x + 1e-3]).unwrap().1[0];
            (a - b).abs() > 0.01
        })
        .count();
    assert!(
        jumps > 30,
        "lerp slopes should jump at lattice points ({jumps})"
    );
}

// ---------------------------------------------------------------- tiling

/// f(p + period) == f(p) bit for bit, for every sample of a grid fill.
fn assert_tiles(r: Value, dims: usize, period_cells: u64, wavelength: f64) {
    let f = field(r.clone());
    let tile = (period_cells as f64 * wavelength) as usize; // samples per period, step 1
    let n = match dims {
        1 => 2 * tile,
        2 => tile + 9,
        _ => tile + 3,
    };
    let shape: Vec<usize> = (0..dims)
        .map(|a| if a < 2 { n } else { tile + 2 })
        .collect();
    let g = Grid::new(&shape).unwrap();
    let v = fill(&f, &g);
    let idx = |c: &[usize]| {
        let mut i = 0;
        for a in (0..dims).rev() {
            i = i * shape[a] + c[a];
        }
        i
    };
    let mut checked = 0;
    for (s, &val) in v.iter().enumerate() {
        let mut c = vec![0usize; dims];
        let mut rest = s;
        for a in 0..dims {
            c[a] = rest % shape[a];
            rest /= shape[a];
        }
        for a in 0..dims {
            if c[a] + tile < shape[a] {
                let mut d = c.clone();
                d[a] += tile;
                assert_eq!(
                    val.to_bits(),
                    v[idx(&d)].to_bits(),
                    "{r}: seam on axis {a} at {c:?}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 0);
}

#[test]
fn every_kind_tiles_to_the_bit() {
    for kind in KINDS {
        for dims in 1..=3 {
            let period = vec![3u64; dims];
            assert_tiles(
                json!({"kind": kind, "dims": dims, "seed": 4, "wavelength": 8, "period": period}),
                dims,
                3,
                8.0,
            );
        }
    }
}

#[test]
fn tiling_survives_fractals_warp_and_table_hash() {
    for fr in FRACTALS {
        assert_tiles(
            json!({"kind": "perlin", "dims": 2, "wavelength": 16, "period": [2, 2],
                   "fractal": {"type": fr, "octaves": 5}}),
            2,
            2,
            16.0,
        );
    }
    for kind in ["simplex", "value", "cellular"] {
        assert_tiles(
            json!({"kind": kind, "dims": 2, "wavelength": 16, "period": [2, 2],
                   "fractal": {"type": "fbm", "octaves": 4, "lacunarity": 3},
                   "warp": {"amplitude": 6.0, "octaves": 2, "iterations": 2}}),
            2,
            2,
            16.0,
        );
    }
    assert_tiles(
        json!({"kind": "value", "dims": 2, "wavelength": 8, "period": [5, 5], "hash": "table",
               "fractal": {"type": "fbm", "octaves": 3}}),
        2,
        5,
        8.0,
    );
    // 4D: time periodic too, so animations loop.
    assert_tiles(
        json!({"kind": "simplex", "dims": 4, "wavelength": 4, "period": [2, 2, 2, 2]}),
        4,
        2,
        4.0,
    );
}

#[test]
fn tiling_with_a_fractional_lacunarity_is_refused() {
    let e = Field::from_json(
        r#"{"kind":"perlin","period":[3,3],"fractal":{"type":"fbm","lacunarity":2.5}}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("fractal.lacunarity") && e.contains("whole"),
        "{e}"
    );
    let e = Field::from_json(
        r#"{"kind":"perlin","period":[3,3],"warp":{"amplitude":2,"frequency":0.3}}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("warp.frequency"), "{e}");
}

// ---------------------------------------------------------------- derivatives

fn check_gradient(r: Value, h: f64, tol: f64) {
    let f = field(r.clone());
    let dims = f.dims();
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for i in 0..300 {
        let p: Vec<f64> = (0..dims)
            .map(|a| ((i * (13 + 7 * a) + 3 * a) % 1009) as f64 * 0.1173 - 50.0)
            .collect();
        let (_, g) = f.sample_gradient(&p).unwrap();
        for a in 0..dims {
            let mut hi = p.clone();
            let mut lo = p.clone();
            hi[a] += h;
            lo[a] -= h;
            let fd = (f.sample(&hi).unwrap() as f64 - f.sample(&lo).unwrap() as f64) / (2.0 * h);
            worst = worst.max((fd - g[a] as f64).abs());
            scale = scale.max(fd.abs());
        }
    }
    assert!(
        worst < tol * scale.max(1e-3),
        "{r}: worst {worst} (scale {scale})"
    );
}

#[test]
fn gradients_match_finite_differences() {
    for kind in ["value", "value-cubic", "perlin", "simplex", "sines"] {
        for dims in 1..=4 {
            for interp in ["smerp", "quintic", "cosine"] {
                check_gradient(
                    json!({"kind": kind, "dims": dims, "interp": interp, "wavelength": 6.0}),
                    1e-3,
                    0.02,
                );
            }
            check_gradient(
                json!({"kind": kind, "dims": dims, "wavelength": 9.0, "range": "unit",
                       "fractal": {"type": "fbm", "octaves": 4}}),
                1e-3,
                0.03,
            );
        }
    }
    check_gradient(
        json!({"kind": "perlin", "dims": 2, "wavelength": 20.0,
               "warp": {"amplitude": 4.0, "octaves": 2, "iterations": 2}}),
        1e-3,
        0.03,
    );
    check_gradient(
        json!({"kind": "simplex", "dims": 3, "wavelength": 10.0, "period": [4, 4, 4]}),
        1e-3,
        0.02,
    );
}

#[test]
fn gradient_of_unsupported_recipes_is_a_clear_error() {
    let f = field(json!({"kind": "cellular"}));
    let e = f.sample_gradient(&[0.5, 0.5]).unwrap_err().to_string();
    assert!(e.contains("cellular"), "{e}");
    let f = field(json!({"kind": "perlin", "fractal": {"type": "ridged"}}));
    let e = f.sample_gradient(&[0.5, 0.5]).unwrap_err().to_string();
    assert!(e.contains("ridged"), "{e}");
}

// ---------------------------------------------------------------- splitting

#[test]
fn any_region_equals_the_matching_part_of_the_whole() {
    let f = field(
        json!({"kind": "simplex", "dims": 2, "seed": 8, "wavelength": 13.7,
                         "fractal": {"type": "fbm", "octaves": 5},
                         "warp": {"amplitude": 3.0}}),
    );
    let g = Grid::new(&[97, 61])
        .unwrap()
        .with_origin(&[-1234.567, 89.01])
        .unwrap()
        .with_step(&[0.37, 0.41])
        .unwrap();
    let whole = fill(&f, &g);
    for (x0, y0, w, h) in [
        (0, 0, 97, 61),
        (13, 7, 40, 19),
        (96, 60, 1, 1),
        (50, 0, 47, 61),
    ] {
        let r = g.region(&[x0, y0], &[w, h]).unwrap();
        let part = fill(&f, &r);
        for y in 0..h {
            for x in 0..w {
                assert_eq!(
                    part[y * w + x].to_bits(),
                    whole[(y0 + y) * 97 + x0 + x].to_bits()
                );
            }
        }
    }
    // Points give the same numbers as the grid.
    let mut pts = Vec::new();
    for y in 0..61 {
        for x in 0..97 {
            pts.push(g.coord(0, x));
            pts.push(g.coord(1, y));
        }
    }
    let mut out = vec![0.0; whole.len()];
    f.fill_points(&pts, &mut out).unwrap();
    assert!(
        out.iter()
            .zip(&whole)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
}

// ---------------------------------------------------------------- far from the origin

fn stats(f: &Field, origin: f64) -> (f64, f64, f64) {
    let g = Grid::new(&[512, 512])
        .unwrap()
        .with_origin(&[origin, origin])
        .unwrap();
    let mut v = vec![0.0; g.len()];
    let mut gr = vec![0.0; g.len() * 2];
    f.fill_grid_gradient(&g, &mut v, &mut gr).unwrap();
    let n = v.len() as f64;
    let mean = v.iter().map(|&x| x as f64).sum::<f64>() / n;
    let sd = (v.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / n).sqrt();
    let gm = gr
        .chunks(2)
        .map(|c| ((c[0] as f64).powi(2) + (c[1] as f64).powi(2)).sqrt())
        .sum::<f64>()
        / n;
    (mean, sd, gm)
}

#[test]
fn far_from_the_origin_looks_the_same() {
    for kind in ["value", "perlin", "simplex"] {
        let f = field(json!({"kind": kind, "seed": 1, "wavelength": 8.0, "range": "unit"}));
        let (m0, s0, g0) = stats(&f, 0.0);
        let (m1, s1, g1) = stats(&f, 1e12);
        assert!((m0 - m1).abs() < 0.02 * m0, "{kind} mean {m0} vs {m1}");
        assert!((s0 - s1).abs() < 0.02 * s0, "{kind} sd {s0} vs {s1}");
        assert!((g0 - g1).abs() < 0.02 * g0, "{kind} gradient {g0} vs {g1}");
        // No blockiness: neighbouring samples at 1e12 still differ.
        let g = Grid::new(&[64, 1])
            .unwrap()
            .with_origin(&[1e12, 1e12])
            .unwrap();
        let v = fill(&f, &g);
        let distinct = v.windows(2).filter(|w| w[0] != w[1]).count();
        assert!(distinct > 60, "{kind}: {distinct} of 63 neighbours differ");
    }
}

#[test]
fn the_prime_hash_does_not_repeat() {
    // No 256/289/2^31 wrap-around: shifts by powers of two give different fields.
    let f = field(json!({"kind": "value", "dims": 1, "seed": 3}));
    for k in [8u32, 16, 31, 32, 40, 52] {
        let shift = 2f64.powi(k as i32);
        let same = (0..200)
            .filter(|&i| {
                let x = i as f64 * 0.31;
                f.sample(&[x]).unwrap() == f.sample(&[x + shift]).unwrap()
            })
            .count();
        assert!(same < 3, "repeats after 2^{k}");
    }
}

#[test]
fn non_finite_coordinates_give_nan() {
    let f = field(json!({"kind": "perlin"}));
    assert!(f.sample(&[f64::NAN, 0.0]).unwrap().is_nan());
    assert!(f.sample(&[0.0, f64::INFINITY]).unwrap().is_nan());
    assert!(f.sample(&[1e300, 0.0]).unwrap().is_nan());
}

// ---------------------------------------------------------------- errors

#[test]
fn bad_arguments_name_the_argument() {
    let f = field(json!({"kind": "perlin", "dims": 2}));
    let e = f.sample(&[1.0]).unwrap_err().to_string();
    assert!(e.contains("point") && e.contains("2D"), "{e}");
    let g = Grid::new(&[4, 4]).unwrap();
    let e = f.fill_grid(&g, &mut [0.0; 3]).unwrap_err().to_string();
    assert!(e.contains("`out`") && e.contains("16"), "{e}");
    let g3 = Grid::new(&[4, 4, 1]).unwrap();
    let e = f.fill_grid(&g3, &mut [0.0; 16]).unwrap_err().to_string();
    assert!(e.contains("grid") && e.contains("3 axes"), "{e}");
    let e = f
        .fill_points(&[0.0; 5], &mut [0.0; 2])
        .unwrap_err()
        .to_string();
    assert!(e.contains("points"), "{e}");
    let e = Grid::new(&[1 << 30, 1 << 30]).unwrap_err().to_string();
    assert!(e.contains("shape") && e.contains("GiB"), "{e}");
    let e = g.region(&[2, 0], &[3, 4]).unwrap_err().to_string();
    assert!(e.contains("start"), "{e}");
    let e = Grid::new(&[2, 2])
        .unwrap()
        .with_step(&[1.0, f64::NAN])
        .unwrap_err();
    assert!(e.to_string().contains("step[1]"));
}

#[test]
fn bad_recipes_name_key_value_and_range() {
    let cases = [
        (r#"{"kind":"perlin","dims":0}"#, "dims"),
        (r#"{"kind":"perlin","frequency":-1}"#, "frequency"),
        (
            r#"{"kind":"perlin","frequency":1,"wavelength":2}"#,
            "wavelength",
        ),
        (
            r#"{"kind":"perlin","fractal":{"type":"fbm","lacunarity":1}}"#,
            "fractal.lacunarity",
        ),
        (
            r#"{"kind":"perlin","fractal":{"type":"fbm","gain":1.5}}"#,
            "fractal.gain",
        ),
        (
            r#"{"kind":"perlin","fractal":{"type":"fbm","hurst":3}}"#,
            "fractal.hurst",
        ),
        (
            r#"{"kind":"perlin","fractal":{"type":"fbm","jitter":0.9}}"#,
            "fractal.jitter",
        ),
        (
            r#"{"kind":"perlin","fractal":{"type":"wobbly"}}"#,
            "fractal.type",
        ),
        (
            r#"{"kind":"perlin","warp":{"amplitude":-1}}"#,
            "warp.amplitude",
        ),
        (
            r#"{"kind":"perlin","warp":{"amplitude":1,"iterations":0}}"#,
            "warp.iterations",
        ),
        (
            r#"{"kind":"perlin","warp":{"amplitude":1,"kind":"cellular"}}"#,
            "warp.kind",
        ),
        (r#"{"kind":"perlin","period":[0,4]}"#, "period[0]"),
        (r#"{"kind":"perlin","period":[4,4,4]}"#, "period"),
        (r#"{"kind":"perlin","cellular":{}}"#, "cellular"),
        (
            r#"{"kind":"cellular","cellular":{"jitter":2}}"#,
            "cellular.jitter",
        ),
        (
            r#"{"kind":"cellular","cellular":{"metric":"taxi"}}"#,
            "cellular.metric",
        ),
        (r#"{"kind":"sines","sines":{"waves":0}}"#, "sines.waves"),
        (
            r#"{"kind":"sines","sines":{"exponent":9}}"#,
            "sines.exponent",
        ),
        (
            r#"{"kind":"perlin","dims":2,"compat":"perlin2002"}"#,
            "compat",
        ),
        (
            r#"{"kind":"simplex","dims":4,"compat":"gustavson2005"}"#,
            "compat",
        ),
        (
            r#"{"kind":"value","hash":"table","table":{"size":1}}"#,
            "table.size",
        ),
        (r#"{"kind":"value","table":{"size":8}}"#, "table"),
        (
            r#"{"kind":"value","hash":"table","table":{"hash_table":[0,0]}}"#,
            "table.hash_table",
        ),
        (
            r#"{"kind":"value","hash":"table","table":{"noise_table":[0,2]}}"#,
            "table.noise_table",
        ),
        (
            r#"{"kind":"perlin","period":[4,4],"fractal":{"type":"fbm","jitter":0.1}}"#,
            "fractal.jitter",
        ),
        (r#"{"kind":"sines","period":[70000,4]}"#, "period[0]"),
        (r#"{"kind":"perlin","colour":"red"}"#, "colour"),
        // A warp that moves points far enough for the finest octave to pass 2^52 cells.
        (
            r#"{"kind":"perlin","fractal":{"type":"fbm","octaves":32},"warp":{"amplitude":1e6,"iterations":8}}"#,
            "warp.amplitude",
        ),
        (r#"[1,2]"#, "recipe"),
        (r#"{"kind":"perlin""#, "recipe"),
    ];
    for (text, key) in cases {
        let e = match Field::from_json(text) {
            Ok(_) => panic!("{text} was accepted"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(key), "{text}: {e}");
    }
}

#[test]
fn explicit_tables_serialise_without_a_default_size() {
    let r = Recipe::from_json(
        r#"{"kind":"white","hash":"table","table":{"hash_table":[5,2,7,1,0,3,4,6]}}"#,
    )
    .unwrap();
    let j = r.to_json();
    assert!(!j.contains("\"size\""), "{j}");
    assert_eq!(Recipe::from_json(&j).unwrap(), r);
}

#[test]
fn recipes_round_trip_through_json() {
    let r = Recipe::from_json(
        r#"{"kind":"cellular","dims":3,"seed":77,"wavelength":12.5,
            "cellular":{"metric":"manhattan","return":"f2-f1","jitter":0.8},
            "fractal":{"type":"hybrid","octaves":3,"offset":0.5}}"#,
    )
    .unwrap();
    assert_eq!(Recipe::from_json(&r.to_json()).unwrap(), r);
}

/// `compat: "perlin2002"` gives Improved Noise as Ken Perlin's reference computes it, including
/// where it passes 1 (it reaches about 1.036): no clamp to the signed range.
#[test]
fn compat_perlin2002_is_not_clamped() {
    let f = Field::from_json(
        r#"{"kind": "perlin", "dims": 3, "compat": "perlin2002", "frequency": 1}"#,
    )
    .unwrap();
    let v = f.sample(&[199.35, 246.5, 179.525]).unwrap();
    assert!((v - 1.036_150_3).abs() < 1e-6, "{v}");
}

/// Cubic value noise passes through the lattice values (rescaled to the signed range) and
/// reaches past the range of the values' blend, which is what its bound 1.25^D allows for.
#[test]
fn cubic_value_noise_interpolates_the_lattice_values() {
    for dims in 1..=3usize {
        let cubic = field(json!({"kind": "value-cubic", "dims": dims, "seed": 4, "frequency": 1}));
        let white = field(json!({"kind": "white", "dims": dims, "seed": 4, "frequency": 1}));
        let k = 2.0 / 1.25f64.powi(dims as i32);
        for i in 0..50 {
            let p: Vec<f64> = (0..dims)
                .map(|a| ((i * 7 + a * 13) % 41) as f64 - 20.0)
                .collect();
            let v = cubic.sample(&p).unwrap() as f64;
            let w = (white.sample(&p).unwrap() as f64 + 1.0) / 2.0; // the lattice value in [0, 1]
            assert!(
                (v - (w - 0.5) * k).abs() < 1e-6,
                "{dims}D at {p:?}: {v} vs {w}"
            );
        }
    }
}

/// Recipe text is parsed strictly, the same in every front end: text after the object, a key
/// given twice, an array where an object belongs and a recipe that is not an object are
/// refused with the key and what is allowed.
#[test]
fn recipe_text_is_parsed_strictly() {
    for (text, want) in [
        (r#"{"kind":"perlin"} garbage"#, "allowed one JSON object"),
        (
            r#"{"kind":"perlin","kind":"value"}"#,
            "`kind` appears twice",
        ),
        (
            r#"{"kind":"perlin","fractal":{"type":"fbm","type":"ridged"}}"#,
            "`type` appears twice",
        ),
        (r#"{"kind":"perlin","fractal":["ridged",3]}"#, "fractal"),
        (r#"{"kind":"perlin","warp":[5]}"#, "allowed an object"),
        (r#"[1, 2]"#, "allowed an object with at least `kind`"),
        (r#"{"kind":"perlin","dims":2}{}"#, "allowed one JSON object"),
    ] {
        let e = Recipe::from_json(text).unwrap_err().to_string();
        assert!(e.contains(want), "{text}: {e}");
    }
    // White space after the object is fine.
    Recipe::from_json("{\"kind\": \"perlin\"}\n\n").unwrap();
}

/// A fractal whose finest octave would pass 2^32 cells per input unit is refused when it is
/// compiled (it would give NaN from a few input units on); at the bound every sample of an
/// image is finite. A warp that would stretch gradients past float32 refuses gradients, not
/// values.
#[test]
fn octaves_and_warps_that_leave_the_exact_range_are_refused() {
    let e = Field::from_json(
        r#"{"kind":"perlin","fractal":{"type":"fbm","octaves":14,"lacunarity":16}}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("fractal.octaves") && e.contains("2^32"), "{e}");
    let e =
        Field::from_json(r#"{"kind":"perlin","warp":{"amplitude":1,"frequency":1e9,"octaves":4}}"#)
            .unwrap_err()
            .to_string();
    assert!(e.contains("warp.fractal.octaves"), "{e}");
    for kind in KINDS {
        let f = field(json!({"kind": kind, "frequency": 1,
                             "fractal": {"type": "fbm", "octaves": 32, "lacunarity": 2}}));
        let v = fill(&f, &grid(2, 64, 0.0, 1.0));
        assert!(v.iter().all(|x| x.is_finite()), "{kind}");
    }
    let strong = field(json!({"kind": "perlin", "wavelength": 16,
        "warp": {"amplitude": 8, "frequency": 1e9, "iterations": 8}}));
    let e = strong
        .sample_gradient(&[0.5, 0.25])
        .unwrap_err()
        .to_string();
    assert!(e.contains("stretch gradients"), "{e}");
    assert!(strong.sample(&[0.5, 0.25]).unwrap().is_finite());
    let mild = field(json!({"kind": "perlin", "wavelength": 16,
        "warp": {"amplitude": 8, "frequency": 0.05, "iterations": 2}}));
    let (v, g) = mild.sample_gradient(&[0.5, 0.25]).unwrap();
    assert!(v.is_finite() && g.iter().all(|x| x.is_finite()));
}

/// One number for `period` means that period on every axis (the CLI's `--period P`, Python's
/// `period=P`); a seed past 2^64 - 1 is named with its value.
#[test]
fn a_single_period_is_every_axis_and_big_seeds_are_named() {
    let a = field(json!({"kind": "simplex", "dims": 3, "wavelength": 4, "period": 5}));
    let b = field(json!({"kind": "simplex", "dims": 3, "wavelength": 4, "period": [5, 5, 5]}));
    assert_eq!(a.recipe(), b.recipe());
    let e = Recipe::from_json(r#"{"kind":"perlin","seed":18446744073709551616}"#)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`seed` is 18446744073709551616; allowed a whole number"),
        "{e}"
    );
    Recipe::from_json(r#"{"kind":"perlin","seed":18446744073709551615}"#).unwrap();
}
