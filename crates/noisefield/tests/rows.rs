//! The grid fast path (row tables, `field/rows.rs`) gives the per-point path's bits: every grid
//! fill is compared with a point fill of the same coordinates (points never use row tables), on
//! every backend, for the kinds with a row form (and simplex, whose rows skip the per-point
//! driver) in every dimension, hash, curve, metric, return, fractal and tiling, and for grids whose steps put one, several or fewer than one
//! sample in a cell, negative and zero steps, partial last batches, and far origins.

use noisefield::simd::Backend;
use noisefield::{Field, Grid};
use serde_json::{Value, json};

fn recipes() -> Vec<Value> {
    let mut v = Vec::new();
    for kind in ["value", "perlin", "cellular", "simplex"] {
        for dims in 1..=4 {
            v.push(json!({"kind": kind, "dims": dims, "seed": 9, "wavelength": 6.5}));
            v.push(
                json!({"kind": kind, "dims": dims, "hash": "table", "wavelength": 3.0,
                          "table": {"size": 32, "noise_size": 20}, "range": "unit"}),
            );
            v.push(
                json!({"kind": kind, "dims": dims, "wavelength": 8, "period": vec![3; dims],
                          "fractal": {"type": "fbm", "octaves": 4}}),
            );
        }
        for fr in ["fbm", "ridged", "billow", "turbulence", "hybrid"] {
            v.push(json!({"kind": kind, "dims": 2, "wavelength": 23,
                          "fractal": {"type": fr, "octaves": 6, "jitter": 0.1}}));
        }
    }
    for interp in ["lerp", "smerp", "quintic", "cosine"] {
        for kind in ["value", "perlin"] {
            for dims in [2, 3] {
                v.push(json!({"kind": kind, "dims": dims, "interp": interp, "wavelength": 5}));
            }
        }
    }
    for m in ["euclidean", "manhattan", "chebyshev"] {
        for r in ["f1", "f2", "f2-f1", "cell"] {
            for dims in [2, 3] {
                v.push(json!({"kind": "cellular", "dims": dims, "wavelength": 4,
                              "cellular": {"metric": m, "return": r, "jitter": 0.8}}));
            }
            // Jitter 0: every feature point at its cell's centre, so distances tie exactly
            // (F2 = F1 on cell faces, the earlier cell's value for `cell`).
            v.push(json!({"kind": "cellular", "dims": 2, "wavelength": 4,
                          "cellular": {"metric": m, "return": r, "jitter": 0.0}}));
            v.push(json!({"kind": "cellular", "dims": 3, "wavelength": 3,
                          "cellular": {"metric": m, "return": r, "jitter": 0.0}}));
        }
    }
    // The rows skip outer neighbours that cannot change the return (`cellular_bounds`): in
    // 4D, where most are skipped, and at full jitter, where the bounds are tightest.
    for r in ["f1", "f2", "f2-f1", "cell"] {
        for (dims, wavelength) in [(4, 2.5), (2, 40.0)] {
            v.push(
                json!({"kind": "cellular", "dims": dims, "wavelength": wavelength,
                          "cellular": {"return": r, "jitter": 1.0}}),
            );
        }
    }
    // Tiling simplex octaves in the row form (cells reduced modulo the periods, those near the
    // period box's faces reduced corner by corner): periods long enough for cells well inside
    // the box, unequal periods (a skew denominator of their gcd), a table hash, a fractal
    // whose octaves' periods grow, and periods too long for the row form (per point).
    for dims in 1..=4usize {
        let unequal: Vec<u64> = [12, 18, 30, 24][..dims].to_vec();
        for (period, extra) in [
            (vec![40; dims], json!({"wavelength": 6.5})),
            (vec![9; dims], json!({"wavelength": 2.0})),
            (unequal, json!({"wavelength": 3.5})),
            (
                vec![20; dims],
                json!({"hash": "table", "table": {"size": 16}, "wavelength": 5}),
            ),
            (
                vec![6; dims],
                json!({"wavelength": 9, "fractal": {"type": "fbm", "octaves": 5}}),
            ),
            (vec![1 << 25; dims], json!({"wavelength": 4})),
        ] {
            let mut r = json!({"kind": "simplex", "dims": dims, "seed": 3, "period": period});
            for (k, x) in extra.as_object().unwrap() {
                r[k] = x.clone();
            }
            v.push(r);
        }
    }
    // The table kinds' x-line runs (`LatticeHash::step_run`, `unit_run`): a table size that is
    // not a power of two, a table shorter than a batch, and a period on axis 0 (no runs).
    for kind in ["value", "perlin", "cellular"] {
        for table in [json!({"size": 24, "noise_size": 7}), json!({"size": 6})] {
            v.push(
                json!({"kind": kind, "dims": 2, "hash": "table", "wavelength": 2.5,
                          "table": table.clone()}),
            );
        }
        v.push(
            json!({"kind": kind, "dims": 2, "hash": "table", "wavelength": 2.5,
                      "table": {"size": 16}, "period": [5, 3]}),
        );
    }
    // Simplex with a table whose size is not a power of two (split lane by lane: per point).
    for dims in [2, 3] {
        v.push(
            json!({"kind": "simplex", "dims": dims, "hash": "table", "wavelength": 7.0,
                      "table": {"size": 24}}),
        );
    }
    // The lecture's tables, explicit.
    v.push(
        json!({"kind": "value", "dims": 2, "hash": "table", "wavelength": 4,
                  "table": {"hash_table": [3, 0, 2, 1], "noise_table": [0.0, 0.25, 0.5, 1.0]}}),
    );
    v
}

/// (origin, step) per axis, the same for every axis but axis 0's step.
fn grids(d: usize) -> Vec<Grid> {
    let shape: Vec<usize> = [45, 4, 3, 2][..d].to_vec();
    let mut out = Vec::new();
    for (o, s0) in [
        (-3.3, 0.77),
        (0.0, 1.0),
        (2.0, 0.01),
        (-7.25, -0.4),
        (5.5, 0.0),
        (1.0, 3.0),
        (1e9 + 0.25, 0.3),
        (-2.5e13, 0.5),
        // Lattice coordinates summing past 2^49 over the axes: simplex rows go per point.
        (2e15, 0.5),
        // x lattice coordinates from 2^51 to 2^52 at wavelengths 5 to 8 (beyond at shorter
        // ones: per point): the row's x axis splits lane by lane past `Lane::split`'s range.
        (2e16, 0.5),
    ] {
        let mut step = vec![0.61; d];
        step[0] = s0;
        out.push(
            Grid::new(&shape)
                .unwrap()
                .with_origin(&vec![o; d])
                .unwrap()
                .with_step(&step)
                .unwrap(),
        );
    }
    out
}

fn coords(g: &Grid, shape: &[usize]) -> Vec<f64> {
    let d = shape.len();
    (0..g.len())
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
        .collect()
}

#[test]
fn row_tables_give_the_per_point_bits() {
    let mut checked = 0;
    for r in recipes() {
        let f = Field::from_json(&r.to_string()).unwrap();
        let d = f.dims();
        for g in grids(d) {
            let shape = g.shape().to_vec();
            let n = g.len();
            let pts = coords(&g, &shape);
            let mut want = vec![0.0f32; n];
            f.fill_points_with(Backend::Scalar, &pts, &mut want)
                .unwrap();
            for b in Backend::available() {
                let mut got = vec![0.0f32; n];
                f.fill_grid_with(b, &g, &mut got).unwrap();
                for i in 0..n {
                    assert_eq!(
                        got[i].to_bits(),
                        want[i].to_bits(),
                        "{b} {r} grid {g:?} sample {i}: {} vs {}",
                        got[i],
                        want[i]
                    );
                }
                checked += n;
            }
        }
    }
    assert!(checked > 100_000, "{checked}");
}

/// Gradient grids (`Field::fill_grid_gradient`) of value, perlin and simplex take the row form
/// too (`rows::fill_gradient`): values and gradients are the per-point path's bits, for every
/// recipe above with a gradient, tiling simplex octaves and their faces' batches included.
#[test]
fn gradient_rows_give_the_per_point_bits() {
    let mut checked = 0;
    for r in recipes() {
        let f = Field::from_json(&r.to_string()).unwrap();
        if !f.has_gradient() {
            continue;
        }
        let d = f.dims();
        let mut gs = grids(d);
        if d > 1 {
            // Rows whose outer coordinates lie beyond the lattice (NaN, per point) among rows
            // that take the tables.
            let mut step = vec![0.7; d];
            for far in [4e16, -4e16] {
                step[d - 1] = far;
                let g = Grid::new(&[19, 2, 2, 2][..d]).unwrap();
                gs.push(
                    g.with_origin(&vec![0.5; d])
                        .unwrap()
                        .with_step(&step)
                        .unwrap(),
                );
            }
        }
        for g in gs {
            let shape = g.shape().to_vec();
            let n = g.len();
            let pts = coords(&g, &shape);
            let (mut want, mut want_g) = (vec![0.0f32; n], vec![0.0f32; n * d]);
            f.fill_points_gradient_with(Backend::Scalar, &pts, &mut want, &mut want_g)
                .unwrap();
            for b in Backend::available() {
                let (mut got, mut got_g) = (vec![0.0f32; n], vec![0.0f32; n * d]);
                f.fill_grid_gradient_with(b, &g, &mut got, &mut got_g)
                    .unwrap();
                for i in 0..n {
                    assert_eq!(
                        got[i].to_bits(),
                        want[i].to_bits(),
                        "{b} {r} {g:?} value {i}"
                    );
                    for a in 0..d {
                        let (x, y) = (got_g[i * d + a], want_g[i * d + a]);
                        assert_eq!(
                            x.to_bits(),
                            y.to_bits(),
                            "{b} {r} {g:?} d/dx{a} {i}: {x} {y}"
                        );
                    }
                }
                checked += n;
            }
        }
    }
    assert!(checked > 50_000, "{checked}");
}

/// A one-octave fBm fills by the one-octave path (`+ 0` aside, see `Finish::new`), every
/// kind, 1D and 2D, lattice points included (wavelength 1 on a unit grid).
#[test]
fn a_one_octave_fbm_gives_the_per_point_bits() {
    for dims in [1, 2] {
        let g = Grid::new(&[67, 5][..dims])
            .unwrap()
            .with_origin(&[-3.0, 0.5][..dims])
            .unwrap();
        let shape = g.shape().to_vec();
        let pts = coords(&g, &shape);
        for kind in ["value", "perlin", "simplex", "cellular"] {
            for wl in [1.0, 7.5] {
                let r = json!({"kind": kind, "dims": dims, "seed": 5, "wavelength": wl,
                               "fractal": {"type": "fbm", "octaves": 1}});
                let f = Field::from_json(&r.to_string()).unwrap();
                assert_grid_is_points(&f, &g, &pts, &r.to_string());
            }
        }
    }
}

/// Rows whose x cells reach or cross a boundary of the prime hash's low word (cells
/// `k 2^32 - 1` to `k 2^32`): up to the boundary a row's x-line words run on as `lo + k` with
/// one high word (`rows::PrimeRun`), across it they do not. The boundary at every lane of a
/// batch and at the last cell of the row, for x cells near 2^32, 0 and -2^32, value and perlin
/// in 1 to 3 dimensions, fBm over fine octaves (several x-lines per sample) included.
#[test]
fn rows_across_a_low_word_boundary_give_the_per_point_bits() {
    let width = 37;
    for dims in 1..=3 {
        for kind in ["value", "perlin"] {
            for extra in [json!({}), json!({"fractal": {"type": "fbm", "octaves": 3}})] {
                let mut r = json!({"kind": kind, "dims": dims, "seed": 4, "wavelength": 1.0});
                for (k, x) in extra.as_object().unwrap() {
                    r[k] = x.clone();
                }
                let f = Field::from_json(&r.to_string()).unwrap();
                for wrap in [4_294_967_296.0f64, 0.0, -4_294_967_296.0] {
                    // The boundary from past the row's end to its first sample.
                    for before in 0..=width + 1 {
                        let x0 = wrap - before as f64 + 0.25;
                        let g = Grid::new(&[width, 2, 2][..dims])
                            .unwrap()
                            .with_origin(&[x0, 0.5, -1.5][..dims])
                            .unwrap();
                        let pts = coords(&g, g.shape());
                        assert_grid_is_points(&f, &g, &pts, &format!("{r} x0 {x0}"));
                    }
                }
            }
        }
    }
}

#[test]
fn a_region_of_a_row_table_fill_equals_the_whole() {
    let f = Field::from_json(
        r#"{"kind": "perlin", "dims": 2, "wavelength": 40, "fractal": {"type": "fbm", "octaves": 8}}"#,
    )
    .unwrap();
    let g = Grid::new(&[300, 20]).unwrap();
    let mut whole = vec![0.0f32; g.len()];
    f.fill_grid(&g, &mut whole).unwrap();
    // Regions whose x ranges start in the middle of cells and of batches.
    for (x0, w) in [(0, 300), (13, 101), (299, 1), (41, 7)] {
        let r = g.region(&[x0, 3], &[w, 5]).unwrap();
        let mut part = vec![0.0f32; r.len()];
        f.fill_grid(&r, &mut part).unwrap();
        for y in 0..5 {
            for x in 0..w {
                assert_eq!(
                    part[y * w + x].to_bits(),
                    whole[(y + 3) * 300 + x0 + x].to_bits()
                );
            }
        }
    }
}

/// Simplex rows whose skewed cells cross a 2^32 boundary, where a batch's cells do not all
/// share their high word (the row form then hashes them in full 64 bits), with the row cache
/// (small steps) and without (large steps).
#[test]
fn simplex_rows_across_high_word_boundaries_give_the_per_point_bits() {
    use noisefield::kinds::simplex::Skew;
    for d in 1..=4 {
        let f =
            Field::from_json(&format!(r#"{{"kind": "simplex", "dims": {d}, "seed": 3}}"#)).unwrap();
        let j = Skew::regular(d).j as i64;
        // The cell `c_0` (outer axes at cell 0) where `k = c_0 + floor(j c_0 / 2^25)`, axis 0's
        // skewed cell, first reaches 2^32; and where `n = floor(j c_0 / 2^25)`, the outer
        // axes' skewed cell, does.
        let first = |g: &dyn Fn(i64) -> i64| {
            let (mut lo, mut hi) = (0i64, 1i64 << 36);
            while lo < hi {
                let m = (lo + hi) / 2;
                if g(m) >= 1 << 32 { hi = m } else { lo = m + 1 }
            }
            lo
        };
        let axis0 = first(&|c| c + ((j * c) >> 25));
        let outer = first(&|c| (j * c) >> 25);
        for c in [axis0, outer] {
            for step in [0.37, 0.013] {
                let shape: Vec<usize> = [160, 3, 2, 2][..d].to_vec();
                let mut origin = vec![0.25; d];
                origin[0] = c as f64 - 80.0 * step;
                let mut steps = vec![0.61; d];
                steps[0] = step;
                let g = Grid::new(&shape)
                    .unwrap()
                    .with_origin(&origin)
                    .unwrap()
                    .with_step(&steps)
                    .unwrap();
                let pts = coords(&g, &shape);
                assert_grid_is_points(&f, &g, &pts, &format!("{d}D cell {c} step {step}"));
            }
        }
    }
}

/// The row tables kept from row to row (value and perlin corners, cellular feature points) are
/// keyed by the words of the row's outer cells at offsets -1, 0 and +1. With a table of 4 and a
/// period of 7 on axis 1 the words are `(c mod 7) mod 4`, and rows 4 cells apart step from
/// cell 0 to 4: the same words at offsets 0 and +1, not at -1 (6 -> 2 against 3), which
/// cellular's neighbours read.
#[test]
fn rows_kept_from_row_to_row_are_keyed_by_every_cell_they_read() {
    let g = Grid::new(&[64, 16])
        .unwrap()
        .with_step(&[0.01, 4.0])
        .unwrap();
    let pts = coords(&g, g.shape());
    for kind in ["value", "perlin", "cellular"] {
        for ret in ["f1", "cell"] {
            let mut r = json!({"kind": kind, "dims": 2, "hash": "table", "wavelength": 1,
                               "table": {"size": 4}, "period": [64, 7]});
            if kind == "cellular" {
                r["cellular"] = json!({"return": ret});
            }
            let f = Field::from_json(&r.to_string()).unwrap();
            assert_grid_is_points(&f, &g, &pts, &r.to_string());
        }
    }
}

/// Every backend's grid fill of `g` equals the scalar point fill of its coordinates `pts`, to
/// the bit (`what` names the case in a failure).
fn assert_grid_is_points(f: &Field, g: &Grid, pts: &[f64], what: &str) {
    let mut want = vec![0.0f32; g.len()];
    f.fill_points_with(Backend::Scalar, pts, &mut want).unwrap();
    for b in Backend::available() {
        let mut got = vec![0.0f32; g.len()];
        f.fill_grid_with(b, g, &mut got).unwrap();
        for i in 0..g.len() {
            assert_eq!(got[i].to_bits(), want[i].to_bits(), "{b} {what} sample {i}");
        }
    }
}

/// A thread keeps its last fill's row tables for the next fill (`rows::FillTables`): a fill
/// after fills of other fields and grids on the same thread — the same field over the same
/// rows shifted along x (whose x-line corners' key and length would match), another seed,
/// more and fewer octaves, other kinds — gives the bits of the same fill on a thread that has
/// filled nothing.
#[test]
fn row_tables_kept_between_fills_carry_nothing_over() {
    let recipes = [
        json!({"kind": "perlin", "dims": 2, "seed": 1, "wavelength": 16,
               "fractal": {"type": "fbm", "octaves": 8}}),
        json!({"kind": "perlin", "dims": 2, "seed": 2, "wavelength": 16,
               "fractal": {"type": "fbm", "octaves": 3}}),
        json!({"kind": "value", "dims": 2, "seed": 2, "wavelength": 16,
               "fractal": {"type": "fbm", "octaves": 8}}),
        json!({"kind": "cellular", "dims": 2, "seed": 3, "wavelength": 16}),
        json!({"kind": "value", "dims": 2, "seed": 4, "wavelength": 16, "hash": "table"}),
        json!({"kind": "simplex", "dims": 2, "seed": 5, "wavelength": 16}),
    ];
    let fields: Vec<Field> = recipes
        .iter()
        .map(|r| Field::from_json(&r.to_string()).unwrap())
        .collect();
    // 8 rows within one cell of the coarsest octave, so that a fill's first row there has the
    // outer cells of the last fill's last row.
    let at = |x: f64| Grid::new(&[40, 8]).unwrap().with_origin(&[x, 0.0]).unwrap();
    // (field, grid): each field over one grid, then over the grid 16 samples on, and back.
    let fills: Vec<(usize, Grid)> = (0..fields.len())
        .flat_map(|i| [(i, at(0.0)), (i, at(16.0)), (i, at(0.0))])
        .chain([(0, at(16.0)), (3, at(0.0)), (0, at(0.0))])
        .collect();
    let fill = |b: Backend, f: &Field, g: &Grid| -> Vec<u32> {
        let mut out = vec![0.0f32; g.len()];
        f.fill_grid_with(b, g, &mut out).unwrap();
        out.iter().map(|v| v.to_bits()).collect()
    };
    for b in Backend::available() {
        for (n, (i, g)) in fills.iter().enumerate() {
            let got = fill(b, &fields[*i], g);
            let fresh = std::thread::scope(|s| s.spawn(|| fill(b, &fields[*i], g)).join()).unwrap();
            assert!(
                got == fresh,
                "{b}: fill {n} (field {i}) after fills 0..{n} on one thread"
            );
        }
    }
}
