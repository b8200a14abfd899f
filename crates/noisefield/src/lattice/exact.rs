//! The one split of a lattice coordinate into its integer cell and float32 fraction: the
//! reference every backend's vector split ([`crate::lanes::Lane::split`]) matches. It needs
//! nothing but f64 arithmetic, so the lane layer builds on it without depending on the rest of
//! the lattice module (which is written over lanes).

/// Lattice positions at or beyond this magnitude are refused (NaN): above it f64 has no
/// fraction bits left.
pub const MAX_LATTICE: f64 = 4_503_599_627_370_496.0; // 2^52

/// Split one lattice coordinate into its integer cell and float32 fraction in [0, 1).
///
/// `floor(v)` and `v - floor(v)` are exact in f64; the fraction is then rounded once to f32.
/// If that rounding reaches 1.0 (v within 2^-25 below an integer) the point belongs to the next
/// cell with fraction 0, which keeps the fraction in [0, 1). `None` beyond 2^52 or for NaN.
#[inline(always)]
pub fn split(v: f64) -> Option<(i64, f32)> {
    // Written negated so NaN is refused too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(v.abs() < MAX_LATTICE) {
        return None;
    }
    // floor(v) without a libm call: truncate, then step down if that rounded up (exact for
    // |v| < 2^52, where every float is representable as i64 and vice versa).
    let t = v as i64;
    let mut c = if (t as f64) > v { t - 1 } else { t };
    let fl = c as f64;
    let mut f = (v - fl) as f32;
    if f >= 1.0 {
        f = 0.0;
        c += 1;
    }
    Some((c, f))
}
