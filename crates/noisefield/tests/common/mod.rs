//! Helpers shared by the integration tests (each test file that uses them declares `mod common;`).

use noisefield::Field;
use noisefield::simd::Backend;

/// Every SIMD backend this CPU has fills the points `pts` with the scalar reference's bits;
/// returns the reference values. `context(backend, i)` names the case in a failure.
pub fn points_match_scalar(
    f: &Field,
    pts: &[f64],
    context: impl Fn(Backend, usize) -> String,
) -> Vec<f32> {
    let n = pts.len() / f.dims();
    let mut want = vec![0.0f32; n];
    f.fill_points_with(Backend::Scalar, pts, &mut want).unwrap();
    for &b in &Backend::available()[1..] {
        let mut got = vec![0.0f32; n];
        f.fill_points_with(b, pts, &mut got).unwrap();
        for i in 0..n {
            assert_eq!(got[i].to_bits(), want[i].to_bits(), "{}", context(b, i));
        }
    }
    want
}
