//! A sum of sine waves with random directions and phases: the lecture's first figures.
//!
//! Wave j (j = 0..waves) has frequency `f_j = 2^(j / per_octave)` cycles per lattice cell, a
//! random unit direction, a random phase `phi_j` in [0, 1) turns, and amplitude
//! `a_j ∝ (1 / f_j)^k` = wavelength^k, normalised so the amplitudes sum to 1: k = 0 gives equal
//! amplitudes (the lecture's "white" sum), k = 1 amplitude proportional to wavelength ("pink").
//!
//! **Exact phase.** Each wave's frequency vector is rounded to `n_a / Q_a` with integers `n_a`
//! (Q_a = 2^16 normally, the period when tiling), so the phase of a point with cell `c` and
//! fraction `f` is, in turns,
//! `phi + sum_a ((n_a * c_a) mod Q_a) / Q_a + (n_a / Q_a) * f_a`:
//! the integer part of the cell enters as an exact integer product modulo Q_a, so the waves are
//! as sharp at x = 1e12 as at 0, and with tiling each wave has an integer number of cycles per
//! period. The sine is [`crate::detmath::sin_turns`], not libm.
//!
//! * Native range: signed [-1, 1] (a convex combination of sines).
//! * Domain: any finite point. Period: 2^16 cells (the phase grid); `period` if set (<= 65536).
//! * Cost: per wave D integer products and remainders, 2D float operations and one sine.
//! * Gradient: analytic, `a_j 2 pi cos(2 pi phase) n_a / Q_a`.

use crate::detmath::{self, sin_turns};
use crate::error::Error;
use crate::hash::LatticeHash;
use crate::hash::{SplitMix64, Stream};
use crate::kinds::{Batch, Kernel, LayerSpec, Octave};
use crate::lanes::Lane;
use crate::lattice::Axis;
use crate::recipe::OutputRange;
use crate::recipe::SinesOptions;

/// The phase grid of a non-tiling sines field: frequencies are multiples of 2^-16 cycles/cell.
pub const Q_DEFAULT: u32 = 1 << 16;

/// One sine wave of a sines field.
#[derive(Clone, Debug)]
pub struct Wave {
    /// `n_a mod Q_a`, for the exact integer part of the phase.
    pub n_mod: [u32; 4],
    /// `n_a / Q_a` (signed), cycles per cell along axis a.
    pub k: [f32; 4],
    /// Phase in turns, [0, 1).
    pub phase: f32,
    /// Amplitude; the amplitudes of a field sum to 1.
    pub amp: f32,
}

/// The waves of one octave of a sines field.
#[derive(Clone, Debug)]
pub struct SinesPlan {
    /// The waves, in order of frequency.
    pub waves: Vec<Wave>,
    /// The phase denominators Q_a per axis.
    pub q: [u32; 4],
    /// Mask applied to the cell's low word to get `c mod Q` (0xffff, or all ones when tiling,
    /// where the driver has already wrapped the cell into [0, period)).
    pub mask: u32,
}

impl SinesPlan {
    /// Draw the waves of a seed. `period`, if given, must have entries of at most 65536.
    pub fn new(d: usize, seed: u64, opt: &SinesOptions, period: Option<&[u64]>) -> Self {
        let mut rng = SplitMix64::stream(seed, Stream::Sines);
        let q: [u32; 4] = core::array::from_fn(|a| {
            period.map_or(Q_DEFAULT, |p| p.get(a).copied().unwrap_or(1) as u32)
        });
        let mut waves = Vec::with_capacity(opt.waves as usize);
        let mut total = 0.0f64;
        let mut raw = Vec::new();
        for j in 0..opt.waves {
            let octave = j as f64 / opt.per_octave as f64;
            let freq = detmath::exp2(octave);
            let amp = detmath::exp2(-opt.exponent * octave);
            // Random direction: rejection sampling in the unit ball, then normalise.
            let dir: [f64; 4] = loop {
                let mut v = [0.0f64; 4];
                let mut r2 = 0.0f64;
                for x in v.iter_mut().take(d) {
                    *x = 2.0 * rng.unit_f64() - 1.0;
                    r2 += *x * *x;
                }
                if r2 > 1e-4 && r2 <= 1.0 {
                    let r = r2.sqrt();
                    for x in v.iter_mut().take(d) {
                        *x /= r;
                    }
                    break v;
                }
            };
            let phase = rng.unit_f64() as f32;
            let mut n = [0i64; 4];
            for a in 0..d {
                n[a] = (dir[a] * freq * q[a] as f64).round() as i64;
            }
            if n.iter().all(|&x| x == 0) {
                n[0] = 1; // a wave must move
            }
            raw.push((n, phase, amp));
            total += amp;
        }
        for (n, phase, amp) in raw {
            waves.push(Wave {
                n_mod: core::array::from_fn(|a| n[a].rem_euclid(q[a] as i64) as u32),
                k: core::array::from_fn(|a| (n[a] as f64 / q[a] as f64) as f32),
                phase,
                amp: (amp / total) as f32,
            });
        }
        SinesPlan {
            waves,
            q,
            mask: if period.is_some() {
                u32::MAX
            } else {
                Q_DEFAULT - 1
            },
        }
    }
}

/// Evaluate at a split point: value in [-1, 1] and, when `GRAD`, its gradient in lattice
/// units. Cost: per wave D integer products and remainders and one sine.
#[inline(always)]
pub fn eval<L: Lane, const D: usize, const GRAD: bool>(
    sp: &SinesPlan,
    p: &[Axis<L>; D],
) -> (L::F, [L::F; D]) {
    let zero = L::splat(0.0);
    // A loop, not an `array::from_fn` closure (see `Gradients::pick`).
    let mut cmod = [L::splat_u(0); D];
    for (c, pa) in cmod.iter_mut().zip(p.iter()) {
        *c = pa.cell(0).lo & L::splat_u(sp.mask);
    }
    let mut value = zero;
    let mut grad = [zero; D];
    for w in &sp.waves {
        let mut ph = L::splat(w.phase);
        for a in 0..D {
            let int = L::rem_u(L::mul_u(L::splat_u(w.n_mod[a]), cmod[a]), sp.q[a]);
            ph = ph + L::div(L::u_to_f(int), L::splat(sp.q[a] as f32));
            ph = ph + L::splat(w.k[a]) * p[a].frac;
        }
        // Reduce once to [-0.5, 0.5) so the sine and cosine see the same small argument.
        let ph = ph - L::floor(ph + L::splat(0.5));
        value = value + L::splat(w.amp) * sin_turns::<L>(ph);
        if GRAD {
            let c = L::splat(w.amp * core::f32::consts::TAU) * sin_turns::<L>(ph + L::splat(0.25));
            for (ga, &k) in grad.iter_mut().zip(w.k.iter()) {
                *ga = *ga + c * L::splat(k);
            }
        }
    }
    (value, grad)
}

/// The sines kind's compiled form: the waves of each octave, drawn from the octave's seed.
#[derive(Clone, Debug, Default)]
pub struct Sines {
    /// Per octave (`Octave::index`), its waves.
    pub octaves: Vec<SinesPlan>,
}

impl Kernel for Sines {
    const GRADIENT: bool = true;
    const HASHED: bool = false;

    fn compile(_: &LayerSpec) -> Result<Self, Error> {
        Ok(Sines::default())
    }

    /// Each octave's waves; a tiling octave's phase grid is its period, so periods past
    /// [`Q_DEFAULT`] cells (a fine octave of a tiling fractal) are refused.
    fn prepare(&mut self, spec: &LayerSpec, octaves: &[Octave]) -> Result<(), Error> {
        let d = spec.dims;
        let opt = spec.sines.cloned().unwrap_or_default();
        self.octaves.clear();
        for o in octaves {
            if let Some(a) = o.period[..d].iter().position(|&p| p > Q_DEFAULT as u64) {
                return Err(Error::recipe(
                    format!("{}period[{a}]", spec.key),
                    format!(
                        "gives octave {} a period of {} cells; the sines kind tiles with periods \
                         up to 65536 cells",
                        o.index, o.period[a]
                    ),
                ));
            }
            let period = spec.period.as_ref().map(|_| &o.period[..d]);
            self.octaves.push(SinesPlan::new(d, o.seed, &opt, period));
        }
        Ok(())
    }

    const NATIVE: OutputRange = OutputRange::Signed;

    /// The phases read the cells' low words as plain integers, whatever the hash mode.
    #[inline(always)]
    fn octave<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
        &self,
        mut b: Batch<'_, L, H, D>,
    ) -> (L::F, [L::F; D]) {
        let p = b.split_with(b.u, 1, crate::lattice::Words::Prime);
        eval::<L, D, GRAD>(&self.octaves[b.o.index], &p)
    }
}
