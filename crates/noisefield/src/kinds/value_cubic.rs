//! Cubic value noise: random values at the lattice points, interpolated by Catmull-Rom splines
//! through four lattice points per axis (FastNoiseLite's "ValueCubic").
//!
//! Where [`super::value`] blends the 2^D corners of the point's cell with a curve, this kind
//! runs a cubic through the 4^D lattice points at offsets -1, 0, 1, 2 on every axis. Along one
//! axis, with the values `v_0 .. v_3` at offsets -1 .. 2 and the fraction `t`, the Catmull-Rom
//! weights are
//!
//! `w_0 = (-t^3 + 2t^2 - t) / 2`, `w_1 = (3t^3 - 5t^2 + 2) / 2`,
//! `w_2 = (-3t^3 + 4t^2 + t) / 2`, `w_3 = (t^3 - t^2) / 2`,
//!
//! so the curve passes through `v_1` at t = 0 and `v_2` at t = 1 with slopes
//! `(v_2 - v_0) / 2` and `(v_3 - v_1) / 2`: C1 across cells, without the flat spots that
//! value noise with `smerp` has at every lattice point.
//!
//! * Native range: signed [-1, 1]. The weights sum to 1, and `w_0`, `w_3` are at most 0, with
//!   `-(w_0 + w_3) = (t - t^2) / 2 <= 1/8` (at t = 1/2); so one axis maps values in an interval
//!   of width `W` about its centre into one of width `1.25 W`, and D axes map lattice values in
//!   [0, 1] into `[1/2 - 1.25^D / 2, 1/2 + 1.25^D / 2]`. The kernel returns
//!   `(v - 1/2) * 2 / 1.25^D` ([`scale`]): the bound is reached where the lattice values
//!   alternate between 0 and 1, so the range is both kept and used.
//! * Domain: any finite point. Period: none (prime hash); `m` (table hash); `period` if set.
//! * Cost: 4^D lattice values (4 + 16 + ... + 4^D hash steps) and (4^D - 1) / 3 four-point
//!   reductions.
//! * Order of operations (the definition of the bits): the lattice values are reduced along
//!   axis 0 first, in groups of four consecutive offsets, then axis 1, and so on; each reduction
//!   is `((w_0 v_0 + w_1 v_1) + w_2 v_2) + w_3 v_3` with the weights of [`weights`].
//! * Gradient: analytic, through the derivative weights `dw_i / dt`.

use crate::error::Error;
use crate::hash::{Cell, LatticeHash};
use crate::kinds::LayerSpec;
use crate::kinds::{Batch, Kernel};
use crate::lanes::Lane;
use crate::lattice::Axis;
use crate::recipe::OutputRange;

/// The factor `2 / 1.25^D` that maps the centred sum into [-1, 1] (see the module
/// documentation), rounded once to f32.
pub fn scale(d: usize) -> f32 {
    (2.0 / 1.25f64.powi(d as i32)) as f32
}

/// The Catmull-Rom weights of offsets -1, 0, 1, 2 at fraction `t`, and their derivatives:
/// `w_0 = ((2 - t) t - 1) t / 2`, `w_1 = ((3t - 5) t^2 + 2) / 2`, `w_2 = ((4 - 3t) t + 1) t / 2`,
/// `w_3 = (t - 1) t^2 / 2`; `dw_0 = ((4 - 3t) t - 1) / 2`, `dw_1 = (9t - 10) t / 2`,
/// `dw_2 = ((8 - 9t) t + 1) / 2`, `dw_3 = (3t - 2) t / 2`, each rounded in that order.
#[inline(always)]
pub fn weights<L: Lane>(t: L::F) -> ([L::F; 4], [L::F; 4]) {
    let (one, two, three, half) = (L::splat(1.0), L::splat(2.0), L::splat(3.0), L::splat(0.5));
    let t2 = t * t;
    let w = [
        ((two - t) * t - one) * t * half,
        ((three * t - L::splat(5.0)) * t2 + two) * half,
        ((L::splat(4.0) - three * t) * t + one) * t * half,
        (t - one) * t2 * half,
    ];
    let dw = [
        ((L::splat(4.0) - three * t) * t - one) * half,
        (L::splat(9.0) * t - L::splat(10.0)) * t * half,
        ((L::splat(8.0) - L::splat(9.0) * t) * t + one) * half,
        (three * t - two) * t * half,
    ];
    (w, dw)
}

/// Evaluate at a point split twice: `p` holds the cells at offsets -1, 0, 1 of every axis and
/// `q` (the same coordinates plus one) those at 0, 1, 2, so offset 2 is `q`'s cell +1. Returns
/// the value in [-1, 1] and, with `GRAD`, its gradient in lattice units.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the axis index selects digits, cells and weights at once
pub fn eval<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
    h: &H,
    p: &[Axis<L>; D],
    q: &[Axis<L>; D],
    scale: f32,
) -> (L::F, [L::F; D]) {
    let zero = L::splat(0.0);
    let mut w = [[zero; 4]; D];
    let mut dw = [[zero; 4]; D];
    for a in 0..D {
        (w[a], dw[a]) = weights::<L>(p[a].frac);
    }
    // Partial sums per axis level: `part[a][k]` is the value (and gradient) of the 4^a points
    // already reduced for offset k of axis a. Offsets are visited as a base-4 counter with axis
    // 0 fastest. The hash state of axes D-1 .. a is kept per level (`pre[a]`, a >= 1; the
    // outer axes are hashed first, as every lattice kind hashes a cell), and after each step
    // only the levels up to the highest digit that changed (`top`) are rehashed.
    let mut part = [[(zero, [zero; D]); 4]; D];
    let mut result = (zero, [zero; D]);
    let mut pre = [h.start::<L>(); D];
    let mut digits = [0usize; D];
    let mut top = D - 1;
    for _ in 0..1usize << (2 * D) {
        for a in (1..=top).rev() {
            let above = if a == D - 1 {
                h.start::<L>()
            } else {
                pre[a + 1]
            };
            pre[a] = h.step::<L>(above, cell_at(p, q, a, digits[a]));
        }
        let above = if D == 1 { h.start::<L>() } else { pre[1] };
        let v = h.unit::<L>(h.step::<L>(above, cell_at(p, q, 0, digits[0])));
        part[0][digits[0]] = (v, [zero; D]);
        // Reduce every level whose four offsets are now complete.
        let mut a = 0;
        while a < D && digits[a] == 3 {
            let r = reduce::<L, D, GRAD>(&part[a], &w[a], &dw[a], a);
            if a + 1 < D {
                part[a + 1][digits[a + 1]] = r;
            } else {
                result = r;
            }
            a += 1;
        }
        // Advance the counter; `top` is the highest digit that changes.
        top = 0;
        while top < D {
            digits[top] += 1;
            if digits[top] < 4 {
                break;
            }
            digits[top] = 0;
            top += 1;
        }
        top = top.min(D - 1);
    }
    let (v, mut g) = result;
    let k = L::splat(scale);
    if GRAD {
        for ga in g.iter_mut() {
            *ga = *ga * k;
        }
    }
    ((v - L::splat(0.5)) * k, g)
}

/// The words of axis `a`'s cell at offset `k - 1` (offsets -1, 0, 1 from `p`, 2 from `q`).
/// (A function, not a closure: a closure over lane values may be compiled outside the
/// backend's target-feature context.)
#[inline(always)]
fn cell_at<L: Lane, const D: usize>(
    p: &[Axis<L>; D],
    q: &[Axis<L>; D],
    a: usize,
    k: usize,
) -> Cell<L> {
    if k < 3 { p[a].cells[k] } else { q[a].cells[2] }
}

/// One four-point reduction along axis `a`: `((w_0 v_0 + w_1 v_1) + w_2 v_2) + w_3 v_3`, the
/// gradient's other components by the same weights and its axis-`a` component by `dw`.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // `b` selects the rule and the component together
fn reduce<L: Lane, const D: usize, const GRAD: bool>(
    part: &[(L::F, [L::F; D]); 4],
    w: &[L::F; 4],
    dw: &[L::F; 4],
    a: usize,
) -> (L::F, [L::F; D]) {
    let mut v = w[0] * part[0].0;
    for k in 1..4 {
        v = v + w[k] * part[k].0;
    }
    let mut g = [L::splat(0.0); D];
    if GRAD {
        for b in 0..D {
            if b == a {
                let mut s = dw[0] * part[0].0;
                for k in 1..4 {
                    s = s + dw[k] * part[k].0;
                }
                g[b] = s;
            } else if b < a {
                let mut s = w[0] * part[0].1[b];
                for k in 1..4 {
                    s = s + w[k] * part[k].1[b];
                }
                g[b] = s;
            }
        }
    }
    (v, g)
}

/// Cubic value noise's compiled form: the scale of its dimension.
#[derive(Clone, Copy, Debug)]
pub struct ValueCubic {
    /// `2 / 1.25^D` ([`scale`]).
    pub scale: f32,
}

impl Kernel for ValueCubic {
    const GRADIENT: bool = true;

    fn compile(s: &LayerSpec) -> Result<Self, Error> {
        Ok(ValueCubic {
            scale: scale(s.dims),
        })
    }

    const NATIVE: OutputRange = OutputRange::Signed;

    /// Splits the coordinates twice, at `u` (cells -1, 0, 1) and `u + 1` (cells 0, 1, 2): for
    /// `|u| < 2^52` the f64 sum `u + 1` is exact, so both splits have the same fraction and the
    /// second's cells are the first's plus one, wrapped and hashed as every lattice kind's.
    #[inline(always)]
    fn octave<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
        &self,
        mut b: Batch<'_, L, H, D>,
    ) -> (L::F, [L::F; D]) {
        let words = crate::kinds::words_mode(b.o);
        let p = b.split(0);
        let mut u1 = *b.u;
        for ua in u1.iter_mut() {
            for x in ua.as_mut().iter_mut() {
                *x += 1.0;
            }
        }
        let q = b.split_with(&u1, 1, words);
        eval::<L, H, D, GRAD>(b.h, &p, &q, self.scale)
    }
}
