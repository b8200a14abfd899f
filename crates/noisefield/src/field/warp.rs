//! Domain warp: `p <- p + amplitude * (w_0(p), ..., w_{D-1}(p))`, `iterations` times, each
//! `w_a` an fBm layer of its own seed (the warp kind, octaves and frequency of the recipe's
//! `warp`), with the Jacobian carried for gradients.

use super::{Layer, compile_layer, eval_layer, to_range};
use crate::error::Error;
use crate::hash::{SplitMix64, Stream};
use crate::kinds::LayerSpec;
use crate::lanes::{Lane, clamp};
use crate::recipe::{HashMode, Interp, Kind, OutputRange, Recipe};

/// A compiled warp: one layer per axis.
#[derive(Clone, Debug)]
pub(super) struct WarpPlan {
    pub(super) amplitude: f64,
    pub(super) amplitude32: f32,
    pub(super) iterations: u32,
    pub(super) components: Vec<Layer>,
}

impl WarpPlan {
    /// Compile the recipe's warp (`None` without one). `base` is the field's base frequency;
    /// `main` the compiled main layer, whose octaves the warped points must still reach exactly.
    pub(super) fn compile(
        recipe: &Recipe,
        base: f64,
        dims: usize,
        main: &Layer,
    ) -> Result<Option<WarpPlan>, Error> {
        let plan = match &recipe.warp {
            None => None,
            Some(w) => {
                let wf = match (w.frequency, w.wavelength) {
                    (Some(f), _) => f,
                    (None, Some(l)) => 1.0 / l,
                    (None, None) => base,
                };
                // A tiling field needs warp fields with the same period in input units:
                // P_warp = P * wf / f0 cells, which must be an integer.
                let period = match &recipe.period {
                    None => None,
                    Some(p) => {
                        let mut out = Vec::with_capacity(p.len());
                        for (a, &pa) in p.iter().enumerate() {
                            let q = pa as f64 * wf / base;
                            let qr = q.round();
                            if (q - qr).abs() > 1e-9 * q.max(1.0) || qr < 1.0 {
                                return Err(Error::recipe(
                                    "warp.frequency",
                                    format!(
                                        "is {wf}; with `period[{a}]` = {pa} at frequency {base} the warp \
                                         field would repeat every {q} of its cells, which is not a whole \
                                         number: choose a warp frequency that is a whole multiple of \
                                         frequency / period"
                                    ),
                                ));
                            }
                            out.push(qr as u64);
                        }
                        Some(out)
                    }
                };
                let kind = w.kind.unwrap_or(Kind::Simplex);
                let mut rng = SplitMix64::stream(recipe.seed, Stream::Warp);
                let mut components = Vec::with_capacity(dims);
                for _ in 0..dims {
                    let seed = rng.next_u64();
                    components.push(compile_layer(&LayerSpec {
                        kind,
                        dims,
                        seed,
                        hash: HashMode::Prime,
                        table: None,
                        interp: Interp::Quintic,
                        frequency: wf,
                        fractal: (w.octaves > 1).then(|| crate::recipe::Fractal::fbm(w.octaves)),
                        period: period.clone(),
                        cellular: None,
                        sines: None,
                        compat: None,
                        key: "warp.",
                    })?);
                }
                Some(WarpPlan {
                    amplitude: w.amplitude,
                    amplitude32: w.amplitude as f32,
                    iterations: w.iterations,
                    components,
                })
            }
        };
        if let Some(w) = &plan {
            w.check_reach(main)?;
        }
        Ok(plan)
    }

    /// Refuse a warp that can carry points out of the exact domain. Inputs within 2^20 units of
    /// the origin reach at most 2^52 lattice cells in an octave of frequency 2^32 at most (the
    /// field's promise); a warp moves them by up to `amplitude * iterations` more, so the
    /// finest octave of the main field and of the warp layers, times `2^20 + amplitude *
    /// iterations`, must stay at most 2^52.
    fn check_reach(&self, main: &Layer) -> Result<(), Error> {
        const REACH: f64 = 1_048_576.0; // 2^20 input units: the domain every field keeps
        const LIMIT: f64 = crate::lattice::MAX_LATTICE; // 2^52 cells
        let finest = main
            .octaves
            .iter()
            .chain(self.components.iter().flat_map(|l| l.octaves.iter()))
            .map(|o| o.freq)
            .fold(0.0f64, f64::max);
        let moved = self.amplitude * self.iterations as f64;
        if finest * (REACH + moved) > LIMIT {
            let allowed = (LIMIT / finest - REACH).max(0.0) / self.iterations as f64;
            return Err(Error::recipe(
                "warp.amplitude",
                format!(
                    "is {}; with {} iterations it moves points up to {moved:e} input units, \
                     where the finest octave (frequency {finest:e} cells per input unit) passes \
                     2^52 cells, the end of exact lattice positions; allowed at most {allowed:e} \
                     (or fewer octaves, a lower frequency)",
                    self.amplitude, self.iterations
                ),
            ));
        }
        Ok(())
    }

    /// Refuse gradients of a warp that can stretch them past float32's range. Each iteration
    /// multiplies the Jacobian by `I + amplitude dW`, and a warp layer's slope is taken as at
    /// most `WARP_SLOPE` times its finest frequency (the warp kinds' slopes in lattice units are
    /// a few units, and the fractal's weights sum to 1; 8 is an estimate with margin, not a
    /// proven bound); with D axes that puts the stretch at `(1 + amplitude * WARP_SLOPE * f *
    /// D)^iterations`. Up to 2^60 leaves float32 (2^128) room for the field's own gradient.
    pub(super) fn check_stretch(&self, dims: usize) -> Result<(), Error> {
        const WARP_SLOPE: f64 = 8.0;
        let w = self;
        let f = w
            .components
            .iter()
            .flat_map(|l| l.octaves.iter().map(|o| o.freq))
            .fold(0.0f64, f64::max);
        let step = 1.0 + w.amplitude * WARP_SLOPE * f * dims as f64;
        let stretch = step.powi(w.iterations as i32);
        if stretch > (1u64 << 60) as f64 {
            return Err(Error::unsupported(format!(
                "gradient: the warp (amplitude {}, finest frequency {f:e} cells per input unit, \
                 {} iterations) can stretch gradients by up to {stretch:e}, past float32's range; \
                 allowed up to 2^60 (a smaller warp.amplitude, warp.frequency or \
                 warp.iterations; values are not affected)",
                w.amplitude, w.iterations
            )));
        }
        Ok(())
    }
}

/// Apply the warp to a batch in place; returns the Jacobian d x' / d x (identity when not
/// `GRAD`).
#[inline(always)]
pub(super) fn warp<L: Lane, const D: usize, const GRAD: bool>(
    w: &WarpPlan,
    p: &mut [L::Scratch<f64>; D],
    nan: &mut L::Scratch<bool>,
) -> [[L::F; D]; D] {
    let zero = L::splat(0.0);
    let mut jac = [[zero; D]; D];
    if GRAD {
        for (a, row) in jac.iter_mut().enumerate() {
            row[a] = L::splat(1.0);
        }
    }
    for _ in 0..w.iterations {
        let mut disp = [L::scratch(0.0f32); D];
        let mut step_j = [[zero; D]; D];
        for a in 0..D {
            let l = &w.components[a];
            let (v, g) = eval_layer::<L, D, GRAD>(l, p, nan, &mut []);
            let (v, g) = to_range::<L, D, GRAD>(l.fractal.native, OutputRange::Signed, v, g);
            L::store(clamp::<L>(v, -1.0, 1.0), disp[a].as_mut());
            if GRAD {
                let amp = L::splat(w.amplitude32);
                for b in 0..D {
                    step_j[a][b] = amp * g[b];
                }
            }
        }
        if GRAD {
            // J <- (I + A dW) J
            let prev = jac;
            for a in 0..D {
                for b in 0..D {
                    let mut s = prev[a][b];
                    for (c, prow) in prev.iter().enumerate() {
                        s = s + step_j[a][c] * prow[b];
                    }
                    jac[a][b] = s;
                }
            }
        }
        for (pa, da) in p.iter_mut().zip(disp.iter()) {
            for (x, &d) in pa.as_mut().iter_mut().zip(da.as_ref()) {
                *x += w.amplitude * d as f64;
            }
        }
    }
    jac
}
