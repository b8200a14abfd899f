//! Fractal sums of octaves.
//!
//! Octave i samples the kind at frequency `f0 * lacunarity^i` (wavelength divided by
//! lacunarity^i) with amplitude `a_i = gain^i`, computed in f64 by repeated multiplication and
//! rounded once to f32. The default gain is 1/lacunarity: amplitude proportional to wavelength,
//! the lecture's pink noise. A Hurst exponent H gives gain = lacunarity^-H
//! ([`crate::detmath::pow`]). Sums are divided by `sum_i a_i` so they stay in range: the
//! lecture's "sum is divided by 2" (1 + 1/2 + 1/4 + ... -> 2).
//!
//! With `s_i` the octave's value in [-1, 1] (unit kinds mapped by 2v - 1):
//!
//! | type         | per octave                                      | result                        | range   |
//! |--------------|-------------------------------------------------|-------------------------------|---------|
//! | `fbm`        | `a_i v_i` (v in the kind's own range)           | `sum / sum a_i`               | kind's  |
//! | `billow`     | `a_i (2 abs(s_i) - 1)`                          | `sum / sum a_i`               | [-1, 1] |
//! | `turbulence` | `a_i abs(s_i)`                                  | `sum / sum a_i`               | [0, 1]  |
//! | `ridged`     | `r = (offset - abs(s_i))^2 / M^2 * w`, `w <- clamp(2 r, 0, 1)` (w starts at 1), `a_i r` | `sum / sum a_i` | [0, 1] |
//! | `hybrid`     | `x = (s_i + offset) a_i`; i = 0: `sum = w = x`; else `w <- clamp(w, 0, 1)`, `sum += w x`, `w *= x` | `(sum - lo) 2 / (hi - lo) - 1` | [-1, 1] |
//!
//! **Billow and turbulence are one field in two ranges**: billow's terms are `2 t - 1` of
//! turbulence's, so billow is turbulence mapped to [-1, 1], as in libnoise and FastNoise. A
//! recipe's `range` maps every layer to the same output range, so with the same range the two
//! give the same values up to the last rounding; they differ in their native range, not in
//! shape. Both rarely reach the top of their range: `abs(s)` of every octave would have to be
//! near 1 at one point.
//!
//! `M = max(offset, abs(1 - offset))` bounds `abs(offset - abs(s))`; `lo` and `hi` bound the
//! hybrid sum (`(offset - 1) a_0` plus the negative parts, `(offset + 1) a_0` plus the positive
//! parts). Gradients: fbm, billow and turbulence (sums; `abs` differentiates to the sign).

use crate::detmath;
use crate::error::Error;
use crate::lanes::Lane;
use crate::lanes::clamp;
use crate::recipe::{Fractal, FractalKind, OutputRange};

/// The recipe name of a fractal type.
pub fn name(k: FractalKind) -> &'static str {
    match k {
        FractalKind::Fbm => "fbm",
        FractalKind::Ridged => "ridged",
        FractalKind::Billow => "billow",
        FractalKind::Turbulence => "turbulence",
        FractalKind::Hybrid => "hybrid",
    }
}

/// A compiled fractal: per-octave amplitudes and the normalisation.
#[derive(Clone, Debug)]
pub struct FractalPlan {
    /// `None`: a single octave, returned as it is.
    pub kind: Option<FractalKind>,
    /// Amplitude of each octave, `gain^i` rounded to f32; its length is the octave count.
    pub amps: Vec<f32>,
    /// `1 / sum a_i` (f64 sum, rounded once).
    pub norm: f32,
    /// Range of the result.
    pub native: OutputRange,
    /// Ridged/hybrid offset.
    pub offset: f32,
    /// Ridged: `1 / M^2`.
    pub inv_m2: f32,
    /// Hybrid: the lower bound of the raw sum.
    pub lo: f32,
    /// Hybrid: 2 / (upper - lower bound).
    pub inv_span2: f32,
    /// The result may leave the range (compat references): no final clamp.
    pub unbounded: bool,
}

impl FractalPlan {
    /// Whether this is an fBm: the plain weighted sum ([`Acc::add_fbm`]).
    pub fn is_fbm(&self) -> bool {
        self.kind == Some(FractalKind::Fbm)
    }

    /// Compile the fractal part of a recipe (`None`: a single octave). `key` prefixes error keys.
    pub fn new(f: Option<&Fractal>, kind_native: OutputRange, key: &str) -> Result<Self, Error> {
        let Some(f) = f else {
            return Ok(FractalPlan {
                kind: None,
                amps: vec![1.0],
                norm: 1.0,
                native: kind_native,
                offset: 0.0,
                inv_m2: 1.0,
                lo: 0.0,
                inv_span2: 1.0,
                unbounded: false,
            });
        };
        let lac = f.lacunarity;
        let gain = match (f.gain, f.hurst) {
            (Some(g), _) => g,
            (None, Some(h)) => detmath::pow(lac, -h),
            (None, None) => 1.0 / lac,
        };
        if !(gain > 0.0 && gain <= 1.0) {
            return Err(Error::recipe(
                format!("{key}fractal.hurst"),
                format!("gives gain {gain}; allowed greater than 0, at most 1"),
            ));
        }
        let mut amps = Vec::with_capacity(f.octaves as usize);
        let mut a = 1.0f64;
        let mut total = 0.0f64;
        for _ in 0..f.octaves {
            let a32 = a as f32;
            amps.push(a32);
            total += a32 as f64;
            a *= gain;
        }
        let native = match f.kind {
            FractalKind::Fbm => kind_native,
            FractalKind::Billow | FractalKind::Hybrid => OutputRange::Signed,
            FractalKind::Turbulence | FractalKind::Ridged => OutputRange::Unit,
        };
        let offset = f.offset.unwrap_or(match f.kind {
            FractalKind::Hybrid => 0.7,
            _ => 1.0,
        });
        let m = offset.max((1.0 - offset).abs());
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for (i, &a) in amps.iter().enumerate() {
            let (l, h) = ((offset - 1.0) * a as f64, (offset + 1.0) * a as f64);
            if i == 0 {
                lo += l;
                hi += h;
            } else {
                lo += l.min(0.0);
                hi += h.max(0.0);
            }
        }
        Ok(FractalPlan {
            kind: Some(f.kind),
            amps,
            norm: (1.0 / total) as f32,
            native,
            offset: offset as f32,
            inv_m2: (1.0 / (m * m)) as f32,
            lo: lo as f32,
            inv_span2: (2.0 / (hi - lo)) as f32,
            unbounded: false,
        })
    }

    /// Whether the combination has an analytic gradient (fbm, billow, turbulence, none).
    pub fn has_gradient(&self) -> bool {
        self.kind.is_none_or(|k| k.is_sum())
    }
}

/// The running state of a fractal sum over a batch of lanes.
#[derive(Clone, Copy)]
pub struct Acc<L: Lane, const D: usize> {
    sum: L::F,
    grad: [L::F; D],
    weight: L::F,
    first: bool,
}

impl<L: Lane, const D: usize> Default for Acc<L, D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<L: Lane, const D: usize> Acc<L, D> {
    /// An empty sum.
    #[inline(always)]
    pub fn new() -> Self {
        Acc {
            sum: L::splat(0.0),
            grad: [L::splat(0.0); D],
            weight: L::splat(1.0),
            first: true,
        }
    }

    /// Add one octave's value `v` (in the kind's native range) and gradient `g`.
    #[inline(always)]
    pub fn add<const GRAD: bool>(
        &mut self,
        p: &FractalPlan,
        kind_native: OutputRange,
        amp: f32,
        v: L::F,
        g: [L::F; D],
    ) {
        let kind = match p.kind {
            None => {
                self.sum = v;
                self.grad = g;
                return;
            }
            Some(k) => k,
        };
        if kind == FractalKind::Fbm {
            self.add_fbm::<GRAD>(amp, v, g);
            return;
        }
        let a = L::splat(amp);
        // Signed octave value s and its gradient's factor.
        let (s, ds_scale) = match kind_native {
            OutputRange::Unit => (v * L::splat(2.0) - L::splat(1.0), 2.0f32),
            OutputRange::Signed => (v, 1.0f32),
        };
        let sign = L::select(L::lt(s, L::splat(0.0)), L::splat(-1.0), L::splat(1.0));
        match kind {
            FractalKind::Billow | FractalKind::Turbulence => {
                let (term, k) = if kind == FractalKind::Billow {
                    (
                        L::abs(s) * L::splat(2.0) - L::splat(1.0),
                        L::splat(2.0) * sign * L::splat(ds_scale),
                    )
                } else {
                    (L::abs(s), sign * L::splat(ds_scale))
                };
                self.sum = self.sum + a * term;
                if GRAD {
                    for (acc, &x) in self.grad.iter_mut().zip(g.iter()) {
                        *acc = *acc + a * (k * x);
                    }
                }
            }
            FractalKind::Ridged => {
                let r = L::splat(p.offset) - L::abs(s);
                let r = r * r * L::splat(p.inv_m2) * self.weight;
                self.weight = clamp::<L>(r * L::splat(2.0), 0.0, 1.0);
                self.sum = self.sum + a * r;
            }
            FractalKind::Hybrid => {
                let x = (s + L::splat(p.offset)) * a;
                if self.first {
                    self.sum = x;
                    self.weight = x;
                } else {
                    self.weight = clamp::<L>(self.weight, 0.0, 1.0);
                    self.sum = self.sum + self.weight * x;
                    self.weight = self.weight * x;
                }
            }
            FractalKind::Fbm => unreachable!(),
        }
        self.first = false;
    }

    /// [`add`](Self::add) for an fBm plan, `sum + amp v` (and `grad + amp g`), for a caller
    /// that has tested the plan's kind once for many batches.
    #[inline(always)]
    pub fn add_fbm<const GRAD: bool>(&mut self, amp: f32, v: L::F, g: [L::F; D]) {
        let a = L::splat(amp);
        self.sum = self.sum + a * v;
        if GRAD {
            for (acc, &x) in self.grad.iter_mut().zip(g.iter()) {
                *acc = *acc + a * x;
            }
        }
    }

    /// The normalised result in the plan's native range, and its gradient.
    #[inline(always)]
    pub fn finish<const GRAD: bool>(self, p: &FractalPlan) -> (L::F, [L::F; D]) {
        match p.kind {
            None => (self.sum, self.grad),
            Some(FractalKind::Hybrid) => (
                (self.sum - L::splat(p.lo)) * L::splat(p.inv_span2) - L::splat(1.0),
                self.grad,
            ),
            Some(_) => {
                let mut g = self.grad;
                let n = L::splat(p.norm);
                if GRAD {
                    for x in g.iter_mut() {
                        *x = *x * n;
                    }
                }
                (self.sum * n, g)
            }
        }
    }
}
