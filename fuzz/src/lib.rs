//! What every recipe and every compiled field must satisfy, whatever the input: the checks the
//! fuzz targets share.
//!
//! * An accepted recipe reads back from its own JSON unchanged.
//! * Every backend this CPU offers gives the scalar reference's bits, for grids and points,
//!   values and gradients (NaN included).
//! * A grid fill equals point sampling at the grid's coordinates, bit for bit.
//! * Every value that is not NaN lies in [`Field::range`] (the compat modes reproduce their
//!   references, which pass it by a few percent, so they are held to ±[`COMPAT_BOUND`]).
//! * A finite input within [`EXACT_REACH`] of the origin gives a finite value and, where the
//!   field offers gradients, a finite gradient: that is the domain every field promises.

use noisefield::simd::Backend;
use noisefield::{Field, Grid, Recipe};

/// Inputs within 2^20 units of the origin are in every field's domain (`noisefield::field`:
/// every octave's frequency is at most 2^32, and lattice positions are exact below 2^52).
pub const EXACT_REACH: f64 = 1_048_576.0;

/// The compat modes' references reach about ±1.036 (perlin2002); this leaves room for the
/// gustavson2005 simplex without letting a broken scale pass.
pub const COMPAT_BOUND: f32 = 1.1;

/// Coordinates where the split into cell and fraction, the SIMD fast split and the domain's
/// edges are delicate, plus values that are not numbers at all.
pub const EDGES: [f64; 30] = [
    0.0,
    -0.0,
    0.5,
    -0.5,
    1e-310,
    -5e-324,
    f64::MIN_POSITIVE,
    -1e-9,
    2.999_999_992_549_419, // 3 - 2^-27: the fraction rounds to 1.0 in float32
    -2.999_999_992_549_419,
    1_048_575.999_999_999, // just inside EXACT_REACH
    -1_048_575.5,
    2_147_483_648.0,
    4_294_967_295.75,
    4_294_967_296.0,
    -4_294_967_296.5,
    2_251_799_813_685_247.5, // 2^51 - 0.5: the SIMD split's edge
    2_251_799_813_685_248.0,
    -2_251_799_813_685_248.0,
    4_503_599_627_370_495.0,
    4_503_599_627_370_496.0, // 2^52: the domain's edge
    1e15,
    1e300,
    f64::MAX,
    f64::MIN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    12.25,
    -7.75,
];

/// Round-trip an accepted recipe through its JSON, then compile it and check the field on a
/// small grid and on points at every edge coordinate.
pub fn check_recipe(r: Recipe) {
    let json = r.to_json();
    match Recipe::from_json(&json) {
        Ok(back) => assert_eq!(back, r, "the recipe reads back changed from\n{json}"),
        Err(e) => panic!("the recipe's own JSON is refused: {e}\n{json}"),
    }
    let Ok(field) = Field::new(r) else {
        return;
    };
    let d = field.dims();
    let grid = Grid::new(&[19, 2, 1, 1][..d])
        .and_then(|g| g.with_origin(&[-3.3, 7.9, 0.25, -1.0][..d]))
        .and_then(|g| g.with_step(&[0.77, -1.5, 1.0, 1.0][..d]))
        .expect("a small grid");
    check_grid(&field, &grid);
    let n = 2 * EDGES.len();
    let points: Vec<f64> = (0..n * d)
        .map(|k| EDGES[(k * 7 + k / d) % EDGES.len()])
        .collect();
    check_points(&field, &points);
}

/// The grid's coordinates in fill order (x fastest), `dims` per sample.
pub fn grid_points(grid: &Grid) -> Vec<f64> {
    let shape = grid.shape();
    let d = shape.len();
    let mut pts = Vec::with_capacity(grid.len() * d);
    for i in 0..grid.len() {
        let mut rest = i;
        for (a, &m) in shape.iter().enumerate() {
            pts.push(grid.coord(a, rest % m));
            rest /= m;
        }
    }
    pts
}

/// `got` (from backend `b`) and `want` bit for bit; entry `i` belongs to the point
/// `points[i * per / d..]` (`per` entries per point: 1 for values, `d` for gradients).
fn same_bits(what: &str, b: Backend, got: &[f32], want: &[f32], field: &Field, points: &[f64]) {
    let d = field.dims();
    let per = got.len() / (points.len() / d).max(1);
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let k = i / per.max(1);
        assert_eq!(
            g.to_bits(),
            w.to_bits(),
            "{what} {i} at {:?} on {b}: {g:e} but the scalar reference gives {w:e}\n{}",
            &points[k * d..(k + 1) * d],
            field.recipe().to_json()
        );
    }
}

/// Fill `grid` on every backend and compare with the scalar reference and with point sampling
/// at the grid's coordinates; then check every value against the range and the domain.
pub fn check_grid(field: &Field, grid: &Grid) {
    let backends = Backend::available();
    let n = grid.len();
    let d = field.dims();
    let mut want = vec![0.0f32; n];
    field
        .fill_grid_with(Backend::Scalar, grid, &mut want)
        .expect("a grid of the field's dims and a buffer of its length");
    let pts = grid_points(grid);
    let mut got = vec![0.0f32; n];
    for &b in &backends[1..] {
        field.fill_grid_with(b, grid, &mut got).unwrap();
        same_bits("grid sample", b, &got, &want, field, &pts);
    }
    let mut at_points = vec![0.0f32; n];
    field
        .fill_points_with(Backend::Scalar, &pts, &mut at_points)
        .unwrap();
    for (i, (g, p)) in want.iter().zip(&at_points).enumerate() {
        assert_eq!(
            g.to_bits(),
            p.to_bits(),
            "grid sample {i} at {:?} is {g} but the point there is {p}\n{}",
            &pts[i * d..(i + 1) * d],
            field.recipe().to_json()
        );
    }
    check_values(field, &pts, &want);
    if field.has_gradient() {
        let mut want_grad = vec![0.0f32; n * d];
        let mut vals = vec![0.0f32; n];
        let scalar =
            field.fill_grid_gradient_with(Backend::Scalar, grid, &mut vals, &mut want_grad);
        let mut got_grad = vec![0.0f32; n * d];
        for &b in &backends[1..] {
            let r = field.fill_grid_gradient_with(b, grid, &mut got, &mut got_grad);
            assert_eq!(r.is_ok(), scalar.is_ok(), "{b}: {r:?} vs {scalar:?}");
            if r.is_ok() {
                same_bits("grid value (with gradient)", b, &got, &vals, field, &pts);
                same_bits("grid gradient", b, &got_grad, &want_grad, field, &pts);
            }
        }
        if scalar.is_ok() {
            same_bits(
                "grid value (with gradient)",
                Backend::Scalar,
                &vals,
                &want,
                field,
                &pts,
            );
            // The reference's gradient grid against its points (the SIMD backends' gradient
            // grids, from row tables, are compared with this grid above).
            let mut point_grad = vec![0.0f32; n * d];
            field
                .fill_points_gradient_with(Backend::Scalar, &pts, &mut got, &mut point_grad)
                .unwrap();
            same_bits("point gradient", Backend::Scalar, &want_grad, &point_grad, field, &pts);
            check_gradients(field, &pts, &want_grad);
        }
    }
}

/// Fill `points` on every backend and compare with the scalar reference; then check every
/// value against the range and the domain.
pub fn check_points(field: &Field, points: &[f64]) {
    let backends = Backend::available();
    let d = field.dims();
    let n = points.len() / d;
    let points = &points[..n * d];
    let mut want = vec![0.0f32; n];
    field
        .fill_points_with(Backend::Scalar, points, &mut want)
        .expect("points of the field's dims and a buffer of their count");
    let mut got = vec![0.0f32; n];
    for &b in &backends[1..] {
        field.fill_points_with(b, points, &mut got).unwrap();
        same_bits("point", b, &got, &want, field, points);
    }
    check_values(field, points, &want);
    if field.has_gradient() {
        let mut want_grad = vec![0.0f32; n * d];
        let mut vals = vec![0.0f32; n];
        let scalar =
            field.fill_points_gradient_with(Backend::Scalar, points, &mut vals, &mut want_grad);
        let mut got_grad = vec![0.0f32; n * d];
        for &b in &backends[1..] {
            let r = field.fill_points_gradient_with(b, points, &mut got, &mut got_grad);
            assert_eq!(r.is_ok(), scalar.is_ok(), "{b}: {r:?} vs {scalar:?}");
            if r.is_ok() {
                same_bits("point value (with gradient)", b, &got, &vals, field, points);
                same_bits("point gradient", b, &got_grad, &want_grad, field, points);
            }
        }
        if scalar.is_ok() {
            same_bits(
                "point value (with gradient)",
                Backend::Scalar,
                &vals,
                &want,
                field,
                points,
            );
            check_gradients(field, points, &want_grad);
        }
    }
}

/// Whether every coordinate of `p` is finite and within [`EXACT_REACH`] of the origin.
pub fn in_domain(p: &[f64]) -> bool {
    p.iter().all(|x| x.abs() < EXACT_REACH)
}

fn check_values(field: &Field, points: &[f64], values: &[f32]) {
    let d = field.dims();
    let (lo, hi) = if field.recipe().compat.is_some() {
        (-COMPAT_BOUND, COMPAT_BOUND)
    } else {
        field.range()
    };
    for (i, &v) in values.iter().enumerate() {
        let p = &points[i * d..(i + 1) * d];
        if in_domain(p) {
            assert!(
                v.is_finite(),
                "value {v} at {p:?}, a finite input within 2^20 of the origin\n{}",
                field.recipe().to_json()
            );
        }
        assert!(
            v.is_nan() || (lo..=hi).contains(&v),
            "value {v} at {p:?} is outside [{lo}, {hi}]\n{}",
            field.recipe().to_json()
        );
    }
}

fn check_gradients(field: &Field, points: &[f64], grad: &[f32]) {
    let d = field.dims();
    for (i, g) in grad.chunks(d).enumerate() {
        let p = &points[i * d..(i + 1) * d];
        if in_domain(p) {
            assert!(
                g.iter().all(|x| x.is_finite()),
                "gradient {g:?} at {p:?}, a finite input within 2^20 of the origin\n{}",
                field.recipe().to_json()
            );
        }
    }
}
