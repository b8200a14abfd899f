//! Inputs the fuzz targets (`fuzz/`, docs/FUZZING.md) found, each kept as a test that fails
//! without its fix. The test profile keeps overflow checks on, as the fuzz builds do, so an
//! arithmetic overflow is a panic here too.

use noisefield::kinds::simplex::{canonical_cell, tiling_skew};
use noisefield::{Field, Grid};
use serde_json::json;

mod common;

fn field(v: serde_json::Value) -> Field {
    Field::from_json(&v.to_string()).unwrap_or_else(|e| panic!("{v}: {e}"))
}

/// The compat kernels' integer cells overflowed on finite coordinates past 2^63 (gustavson2005's
/// `fastfloor` and cell sums; a panic with overflow checks, wrapped garbage without). Beyond
/// 2^52 cells every kind gives NaN, the compat ones too.
#[test]
fn compat_kinds_give_nan_beyond_the_domain() {
    for (r, dims) in [
        (
            json!({"kind": "simplex", "dims": 2, "compat": "gustavson2005", "frequency": 0.13}),
            2,
        ),
        (
            json!({"kind": "simplex", "dims": 3, "compat": "gustavson2005", "frequency": 1}),
            3,
        ),
        (
            json!({"kind": "perlin", "dims": 3, "compat": "perlin2002", "frequency": 0.11}),
            3,
        ),
    ] {
        let f = field(r.clone());
        for far in [
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            9.3e18,
            -9.3e18,
            4.6e15 / 0.11,
        ] {
            let mut p = vec![0.5; dims];
            p[0] = far;
            let v = f.sample(&p).unwrap();
            assert!(v.is_nan(), "{r} at {p:?}: {v}");
            let p = vec![far; dims];
            assert!(f.sample(&p).unwrap().is_nan(), "{r} at {p:?}");
        }
        // Inside the domain, as before.
        assert!(f.sample(&vec![12.25; dims]).unwrap().is_finite());
    }
}

/// A tiling simplex octave's period lattice reduction (`canonical_cell`) multiplied numbers of
/// about P^3 in 128 bits, which overflows for octave periods past about 2^42 cells (here
/// 333554432 * 2^15 in the 16th octave). Found by `recipe_json` as this recipe.
#[test]
fn simplex_tiles_with_octave_periods_past_2_to_the_42() {
    let f = field(
        json!({"kind": "simplex", "dims": 1, "period": [333_554_432u64],
        "warp": {"amplitude": 0, "kind": "perlin", "frequency": 2, "iterations": 3},
        "fractal": {"type": "turbulence", "octaves": 16, "hurst": 0.5}}),
    );
    let g = Grid::new(&[37]).unwrap().with_origin(&[-3.0]).unwrap();
    let mut v = vec![0.0f32; 37];
    f.fill_grid(&g, &mut v).unwrap();
    assert!(v.iter().all(|x| x.is_finite()));
    let moved = Grid::new(&[37])
        .unwrap()
        .with_origin(&[-3.0 + 333_554_432.0])
        .unwrap();
    let mut w = vec![0.0f32; 37];
    f.fill_grid(&moved, &mut w).unwrap();
    assert_eq!(v, w);
}

/// `canonical_cell` returns the vertex whose scaled input position `N_a = k_a den - j sum(k)`
/// is the given vertex's wrapped into `[0, P_a den)`: checked in exact integers for periods up
/// to 2^52 (an octave's largest) in every dimension.
#[test]
fn canonical_cells_are_the_wrapped_vertices_up_to_2_to_the_52() {
    fn check<const D: usize>(k: [i64; D], p: &[u64]) {
        let (j, g) = tiling_skew(p);
        let r = canonical_cell(&k, j, g, p);
        let (ji, den) = (j as i128, g as i128 + D as i128 * j as i128);
        let n = |c: &[i64; D], a: usize| {
            c[a] as i128 * den - ji * c.iter().map(|&x| x as i128).sum::<i128>()
        };
        for a in 0..D {
            let m = p[a] as i128 * den;
            let (want, got) = (n(&k, a).rem_euclid(m), n(&r, a));
            assert_eq!(got, want, "k {k:?} periods {p:?} axis {a}: {r:?}");
        }
    }
    let big = 1u64 << 52;
    for p in [
        3u64,
        1 << 31,
        (1 << 42) + 1,
        333_554_432 << 15,
        big - 1,
        big,
    ] {
        for k in [0i64, 5, -7, 1 << 40, -(1 << 51), (1 << 52) + 3] {
            check([k], &[p]);
            check([k, 3 - k], &[p, p]);
            check([k, -k, 11], &[p, p / 2 + 1, p]);
            check([k, 1, k / 3, -k], &[p, p, p, p]);
        }
    }
}

/// On the SIMD backends a simplex batch whose points all lie outside the domain (NaN,
/// infinite, past 2^52 cells) left its lanes' +1 cell words at 0, and the cell cache then held
/// cell 0 with the wrong corners: the next batch of points in cell 0 (0.3, 0, 1e-300...) came
/// out different from the scalar reference. Found by `field_fill` as a 1D simplex field at a
/// subnormal frequency with eleven infinite points before an ordinary one.
#[test]
fn simplex_points_after_a_batch_outside_the_domain_match_the_scalar_reference() {
    for dims in 1..=4usize {
        for extra in [json!({}), json!({"hash": "table", "table": {"size": 16}})] {
            let mut r = json!({"kind": "simplex", "dims": dims, "frequency": 1});
            for (k, v) in extra.as_object().unwrap() {
                r[k] = v.clone();
            }
            let f = field(r.clone());
            for outside in [f64::NAN, f64::INFINITY, 1e300] {
                for inside in [0.3, 0.0, 1e-300, -0.2] {
                    for (before, after) in [(16, 16), (11, 1), (8, 3)] {
                        let mut pts = vec![outside; before * dims];
                        pts.extend(vec![inside; after * dims]);
                        let want = common::points_match_scalar(&f, &pts, |b, i| {
                            format!(
                                "{b} {r}: {before} x {outside} then {after} x {inside}, point {i}"
                            )
                        });
                        assert!(want[before..].iter().all(|v| v.is_finite()));
                    }
                }
            }
        }
    }
}

/// Grid rows of value and perlin keep their x-line corners while the outer cells' words stay
/// the same, and keyed them on offset 0's words alone. With a table hash and a period the
/// table size does not divide, cells 0 and P - 1 share those words ((c mod P) mod m) but not
/// their +1 cells', so the row after the change got the previous row's corners. Found by
/// `tests/proptest.rs` (grid fill == point sampling) as a 2D value field with table size 51
/// and period 65536 on two rows straddling y = 0.
#[test]
fn grid_rows_across_a_period_with_a_table_hash_equal_the_points() {
    use noisefield::simd::Backend;
    for kind in ["value", "perlin"] {
        for dims in 2..=3usize {
            for (size, period) in [(3u32, 4u64), (51, 65536), (5, 7)] {
                let r = json!({"kind": kind, "dims": dims, "wavelength": 4, "hash": "table",
                               "table": {"size": size}, "period": vec![period; dims]});
                let f = field(r.clone());
                let mut shape = vec![9usize; dims];
                shape[0] = 19;
                let g = Grid::new(&shape)
                    .unwrap()
                    .with_origin(&vec![-9.5; dims])
                    .unwrap()
                    .with_step(&vec![2.25; dims])
                    .unwrap();
                let mut pts = Vec::with_capacity(g.len() * dims);
                for i in 0..g.len() {
                    let mut rest = i;
                    for (a, &m) in shape.iter().enumerate() {
                        pts.push(g.coord(a, rest % m));
                        rest /= m;
                    }
                }
                for b in Backend::available() {
                    let mut from_grid = vec![0.0f32; g.len()];
                    f.fill_grid_with(b, &g, &mut from_grid).unwrap();
                    let mut from_points = vec![0.0f32; g.len()];
                    f.fill_points_with(b, &pts, &mut from_points).unwrap();
                    for i in 0..g.len() {
                        assert_eq!(
                            from_grid[i].to_bits(),
                            from_points[i].to_bits(),
                            "{b} {r}: sample {i} at {:?}",
                            &pts[i * dims..(i + 1) * dims]
                        );
                    }
                }
            }
        }
    }
}
