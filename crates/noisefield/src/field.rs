//! [`Field`]: a recipe compiled into everything the kernels need, and the evaluation driver.
//!
//! Evaluation of one point `x` (f64, input units), in this order:
//!
//! 1. **Warp** (if any), `iterations` times: `x <- x + amplitude * (w_0(x), ..., w_{D-1}(x))`,
//!    each `w_a` an fBm field in [-1, 1] with its own seed.
//! 2. **Octaves** i = 0..octaves: `u = x * frequency_i` (f64); each axis split into an integer
//!    cell and a float32 fraction, the cell wrapped by `period_i` when tiling (`split`,
//!    `words`; simplex skews the split cells exactly,
//!    [`crate::kinds::simplex::skewed_split`]); then the kind's kernel.
//! 3. **Fractal** combination of the octave values (see [`crate::fractal`]).
//! 4. **Range**: from the layer's native range to the recipe's `range`, then a clamp that only
//!    ever removes the last rounding.
//!
//! Gradients follow the same path by the chain rule and are returned in input units
//! (d value / d x). Non-finite coordinates, or coordinates whose lattice position reaches
//! 2^52 in magnitude, give NaN (value and gradient).

use crate::error::Error;
use crate::fractal::{self, FractalPlan};
use crate::grid::Grid;
use crate::hash::{Hasher, LatticeHash, PrimeHash, SplitMix64, Stream, TableHash};
use crate::kinds::simplex::CellCache;
use crate::kinds::{Batch, Kernel, KernelFn, KernelPlan, LayerSpec, Octave, Traits};
use crate::lanes::{Lane, LaneJob, Scalar, clamp};
use crate::recipe::{FractalKind, HashMode, OutputRange, Recipe};
use crate::simd::{Backend, LaneFn};
use std::sync::Arc;

mod rows;
mod warp;

use warp::{WarpPlan, warp};

pub use crate::lattice::MAX_LATTICE;

/// A kind summed over octaves: the main field, or one component of a warp.
#[derive(Clone, Debug)]
struct Layer {
    kernel: KernelPlan,
    /// The kernel's constants.
    traits: Traits,
    octaves: Vec<Octave>,
    fractal: FractalPlan,
    /// Range of the kernel's output.
    kind_native: OutputRange,
}

/// A compiled recipe: evaluate points, fill grids and point arrays, with or without gradients.
///
/// * **Output range**: [-1, 1] (`range: "signed"`) or [0, 1] (`"unit"`), guaranteed for every
///   kind, fractal and warp ([`Field::range`]); the compat modes keep their references' range.
/// * **Domain**: any finite f64 coordinates in input units whose lattice position
///   `x * frequency * lacunarity^i` stays below 2^52 in magnitude; other inputs give NaN.
///   Every octave's frequency is at most [`MAX_OCTAVE_FREQUENCY`] (2^32; recipes beyond it are
///   refused), so inputs within 2^20 units of the origin are always in the domain.
/// * **Period**: none with the prime hash; the table size with the table hash; `period` cells
///   (at the base frequency) per axis when the recipe tiles.
/// * **Cost** per sample: the kind's kernel cost (see its module) times the octave count, plus
///   `dims * iterations` warp layers; fills run on the best SIMD backend of the CPU
///   ([`crate::simd::Backend::detect`]).
///
/// A `Field` is immutable and `Send + Sync`: share it between threads and fill disjoint regions
/// concurrently; the result never depends on how the work is split, nor on the backend.
#[derive(Clone, Debug)]
pub struct Field {
    recipe: Recipe,
    dims: usize,
    main: Layer,
    warp: Option<WarpPlan>,
}

impl Field {
    /// Compile a recipe. Every error names the key, the value and what is allowed.
    pub fn new(recipe: Recipe) -> Result<Self, Error> {
        recipe.validate()?;
        let dims = recipe.dims as usize;
        let base = recipe.base_frequency();
        let main = compile_layer(&LayerSpec {
            kind: recipe.kind,
            dims,
            seed: recipe.seed,
            hash: recipe.hash,
            table: recipe.table.as_ref(),
            interp: recipe.interp,
            frequency: base,
            fractal: recipe.fractal.clone(),
            period: recipe.period.clone(),
            cellular: recipe.cellular.as_ref(),
            sines: recipe.sines.as_ref(),
            compat: recipe.compat,
            key: "",
        })?;
        let warp = WarpPlan::compile(&recipe, base, dims, &main)?;
        Ok(Field {
            recipe,
            dims,
            main,
            warp,
        })
    }

    /// Parse and compile a JSON recipe.
    pub fn from_json(text: &str) -> Result<Self, Error> {
        Self::new(Recipe::from_json(text)?)
    }

    /// The recipe this field was compiled from.
    pub fn recipe(&self) -> &Recipe {
        &self.recipe
    }

    /// Number of input coordinates per point (1 to 4).
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// The guaranteed output range `(lo, hi)`: (-1, 1) or (0, 1). The compat kinds reproduce
    /// their references' unscaled output and can leave it slightly (about ±1.04).
    pub fn range(&self) -> (f32, f32) {
        match self.recipe.range {
            OutputRange::Signed => (-1.0, 1.0),
            OutputRange::Unit => (0.0, 1.0),
        }
    }

    /// Whether analytic gradients are offered for this recipe (value, perlin, simplex, sines and
    /// white kinds; no fractal, fbm, billow or turbulence; warp allowed; no compat).
    pub fn has_gradient(&self) -> bool {
        layer_has_gradient(&self.main)
            && self
                .warp
                .as_ref()
                .is_none_or(|w| w.components.iter().all(layer_has_gradient))
    }

    fn check_gradient(&self) -> Result<(), Error> {
        if self.has_gradient() {
            return self
                .warp
                .as_ref()
                .map_or(Ok(()), |w| w.check_stretch(self.dims));
        }
        let r = &self.recipe;
        let why = if r.compat.is_some() {
            "compat recipes reproduce reference values only, without gradients".to_string()
        } else if !self.main.traits.gradient {
            format!("the {} kind has no analytic gradient", r.kind.name())
        } else {
            format!(
                "the {} fractal has no analytic gradient (fbm, billow and turbulence have)",
                r.fractal.as_ref().map_or("", |f| fractal::name(f.kind))
            )
        };
        Err(Error::unsupported(format!("gradient: {why}")))
    }

    /// The value at one point (`p.len() == dims`).
    pub fn sample(&self, p: &[f64]) -> Result<f32, Error> {
        self.check_point(p)?;
        Ok(dispatch!(self.dims, D => {
            let x: [f64; D] = core::array::from_fn(|a| p[a]);
            self.eval::<D, false>(&x).0
        }))
    }

    /// The value and gradient (d value / d x, one entry per axis, rest 0) at one point.
    pub fn sample_gradient(&self, p: &[f64]) -> Result<(f32, [f32; 4]), Error> {
        self.check_gradient()?;
        self.check_point(p)?;
        Ok(dispatch!(self.dims, D => {
            let x: [f64; D] = core::array::from_fn(|a| p[a]);
            let (v, g) = self.eval::<D, true>(&x);
            let mut out = [0.0f32; 4];
            out[..D].copy_from_slice(&g);
            (v, out)
        }))
    }

    /// Fill `out[i]` with the value at point `i`, points given row-major as
    /// `points[i * dims + a]`. Cost: one evaluation per point.
    pub fn fill_points(&self, points: &[f64], out: &mut [f32]) -> Result<(), Error> {
        self.fill_points_with(Backend::detect(), points, out)
    }

    /// [`Field::fill_points`] on a chosen backend (the result is the same on every backend).
    pub fn fill_points_with(
        &self,
        backend: Backend,
        points: &[f64],
        out: &mut [f32],
    ) -> Result<(), Error> {
        self.check_backend(backend)?;
        self.check_points(points, out.len())?;
        backend.run(PointsJob::<false> {
            field: self,
            points,
            out,
            grad: &mut [],
        });
        Ok(())
    }

    /// Values and gradients at points: `grad[i * dims + a]` = d value / d x_a at point `i`.
    pub fn fill_points_gradient(
        &self,
        points: &[f64],
        out: &mut [f32],
        grad: &mut [f32],
    ) -> Result<(), Error> {
        self.fill_points_gradient_with(Backend::detect(), points, out, grad)
    }

    /// [`Field::fill_points_gradient`] on a chosen backend.
    pub fn fill_points_gradient_with(
        &self,
        backend: Backend,
        points: &[f64],
        out: &mut [f32],
        grad: &mut [f32],
    ) -> Result<(), Error> {
        self.check_backend(backend)?;
        self.check_gradient()?;
        let n = self.check_points(points, out.len())?;
        check_len("grad", grad.len(), n * self.dims)?;
        backend.run(PointsJob::<true> {
            field: self,
            points,
            out,
            grad,
        });
        Ok(())
    }

    /// Points in batches of `L::N`.
    #[inline(always)]
    fn fill_points_d<L: Lane, const D: usize, const GRAD: bool>(
        &self,
        points: &[f64],
        out: &mut [f32],
        grad: &mut [f32],
    ) {
        let mut pts = [L::scratch(0.0f64); D];
        let mut g = L::scratch([0.0f32; D]);
        let mut cache = self.cell_caches::<L, D>();
        for (b, o) in out.chunks_mut(L::N).enumerate() {
            let n = o.len();
            // The batch's points under one bounds check, in chunks of the constant `D` (checks
            // per lane and axis would be 104 of a value 2D batch's 241 instructions around the
            // octave, AVX2).
            let s = b * L::N * D;
            for (i, p) in points[s..s + n * D].chunks_exact(D).enumerate() {
                for (pa, &c) in pts.iter_mut().zip(p) {
                    pa.as_mut()[i] = c;
                }
            }
            self.eval_batch::<L, D, GRAD>(&pts, n, o, g.as_mut(), &mut cache);
            if GRAD {
                // As in `fill_grid_d`: one bounds check per batch.
                let s = b * L::N * D;
                for (dst, gi) in grad[s..s + n * D].chunks_exact_mut(D).zip(g.as_ref()) {
                    dst.copy_from_slice(gi);
                }
            }
        }
    }

    /// Fill a grid (or a region of one) into `out`, row-major with x fastest:
    /// `out[((i3 * n2 + i2) * n1 + i1) * n0 + i0]`. `out.len()` must equal `grid.len()`, and
    /// the grid must have as many axes as the field (use a count of 1 to take a slice).
    pub fn fill_grid(&self, grid: &Grid, out: &mut [f32]) -> Result<(), Error> {
        self.fill_grid_with(Backend::detect(), grid, out)
    }

    /// [`Field::fill_grid`] on a chosen backend (the result is the same on every backend).
    pub fn fill_grid_with(
        &self,
        backend: Backend,
        grid: &Grid,
        out: &mut [f32],
    ) -> Result<(), Error> {
        self.check_backend(backend)?;
        self.check_grid(grid)?;
        check_len("out", out.len(), grid.len())?;
        backend.run(GridJob::<false> {
            field: self,
            grid,
            out,
            grad: &mut [],
        });
        Ok(())
    }

    /// Values and gradients of a grid; `grad[s * dims + a]` for sample `s` in fill order.
    pub fn fill_grid_gradient(
        &self,
        grid: &Grid,
        out: &mut [f32],
        grad: &mut [f32],
    ) -> Result<(), Error> {
        self.fill_grid_gradient_with(Backend::detect(), grid, out, grad)
    }

    /// [`Field::fill_grid_gradient`] on a chosen backend.
    pub fn fill_grid_gradient_with(
        &self,
        backend: Backend,
        grid: &Grid,
        out: &mut [f32],
        grad: &mut [f32],
    ) -> Result<(), Error> {
        self.check_backend(backend)?;
        self.check_gradient()?;
        self.check_grid(grid)?;
        check_len("out", out.len(), grid.len())?;
        check_len("grad", grad.len(), grid.len() * self.dims)?;
        backend.run(GridJob::<true> {
            field: self,
            grid,
            out,
            grad,
        });
        Ok(())
    }

    fn check_backend(&self, backend: Backend) -> Result<(), Error> {
        if !backend.is_available() {
            return Err(Error::argument(
                "backend",
                format!(
                    "is {backend}, which this CPU does not offer; available: {}",
                    Backend::available()
                        .iter()
                        .map(|b| b.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        Ok(())
    }

    /// A grid row by row, each row in batches of `L::N` consecutive x samples.
    #[inline(always)]
    fn fill_grid_d<L: Lane, const D: usize, const GRAD: bool>(
        &self,
        grid: &Grid,
        out: &mut [f32],
        grad: &mut [f32],
    ) {
        let shape = grid.shape();
        let n0 = shape[0];
        if n0 == 0 || out.is_empty() {
            return;
        }
        if GRAD && rows::fill_gradient::<L, D>(self, grid, out, grad) {
            return;
        }
        if !GRAD && rows::fill::<L, D>(self, grid, out) {
            return;
        }
        let rows = out.len() / n0;
        let xs: Vec<f64> = (0..n0).map(|i| grid.coord(0, i)).collect();
        let mut cache = self.cell_caches::<L, D>();
        for r in 0..rows {
            let x = grid.row_coords::<D>(r);
            let row = &mut out[r * n0..(r + 1) * n0];
            if GRAD {
                let grad_row = &mut grad[r * n0 * D..(r + 1) * n0 * D];
                self.fill_row_gradient::<L, D>(&xs, x, row, grad_row, &mut cache);
            } else {
                self.fill_row::<L, D>(&xs, x, row, &mut cache);
            }
        }
    }

    /// One grid row's values and gradients (`grad[i * D + a]`) by the per-point path: x
    /// coordinates `xs`, outer coordinates `x[1..]`.
    #[inline(always)]
    fn fill_row_gradient<L: Lane, const D: usize>(
        &self,
        xs: &[f64],
        x: [f64; D],
        row: &mut [f32],
        grad: &mut [f32],
        cache: &mut [CellCache<L, D>],
    ) {
        let mut pts = [L::scratch(0.0f64); D];
        for a in 1..D {
            pts[a] = L::scratch(x[a]);
        }
        // The gradients as `[f32; D]` per sample, written in place.
        let grad = grad.as_chunks_mut::<D>().0;
        for (b, (o, g)) in row.chunks_mut(L::N).zip(grad.chunks_mut(L::N)).enumerate() {
            let n = o.len();
            copy_xs::<L>(&mut pts[0], xs, b, n);
            self.eval_batch::<L, D, true>(&pts, n, o, g, cache);
        }
    }

    /// One grid row by the per-point path: x coordinates `xs`, outer coordinates `x[1..]`.
    #[inline(always)]
    fn fill_row<L: Lane, const D: usize>(
        &self,
        xs: &[f64],
        x: [f64; D],
        row: &mut [f32],
        cache: &mut [CellCache<L, D>],
    ) {
        let mut pts = [L::scratch(0.0f64); D];
        for a in 1..D {
            pts[a] = L::scratch(x[a]);
        }
        let mut g = L::scratch([0.0f32; D]);
        for (b, o) in row.chunks_mut(L::N).enumerate() {
            let n = o.len();
            copy_xs::<L>(&mut pts[0], xs, b, n);
            self.eval_batch::<L, D, false>(&pts, n, o, g.as_mut(), cache);
        }
    }

    /// One octave of the main layer at `L::N` points, on the lane type `L` of the backend that
    /// runs the caller ([`Backend::run`] with a [`LaneFn`]): the kind's kernel through the one
    /// dispatch every fill uses, without the fractal sum, the range mapping or the warp. The
    /// kernel-level view of a field, for comparing backends kernel by kernel
    /// (`tests/simd.rs`) and timing kernels (`examples/bench_kernels.rs`).
    ///
    /// `x[a]` holds axis `a`'s input coordinates, one per lane. Returns the value in the kind's
    /// native range (signed or unit, whatever the recipe's `range`), the gradient in input
    /// units when `GRAD` (NaN for kinds without one), and the lanes outside the domain (NaN
    /// or beyond 2^52 cells), whose values are unspecified. Cost: one octave of the kernel.
    ///
    /// ```
    /// use noisefield::lanes::{Lane, Scalar};
    /// let f = noisefield::Field::from_json(r#"{"kind": "value", "dims": 2, "wavelength": 1}"#).unwrap();
    /// let x = [[0.0f64], [0.0f64]]; // the lattice point (0, 0); `Scalar` has one lane
    /// let (v, _, outside) = f.octave_lanes::<Scalar, 2, false>(0, &x).unwrap();
    /// assert!(!outside[0] && (-1.0..=1.0).contains(&v));
    /// ```
    #[allow(clippy::type_complexity)]
    pub fn octave_lanes<L: Lane, const D: usize, const GRAD: bool>(
        &self,
        octave: usize,
        x: &[L::Scratch<f64>; D],
    ) -> Result<(L::F, [L::F; D], L::Scratch<bool>), Error> {
        if D != self.dims {
            return Err(Error::argument(
                "x",
                format!("has {D} axes; this field is {}D", self.dims),
            ));
        }
        let octaves = self.main.octaves.len();
        let Some(o) = self.main.octaves.get(octave) else {
            return Err(Error::argument(
                "octave",
                format!("is {octave}; this field has octaves 0 to {}", octaves - 1),
            ));
        };
        let mut nan = L::scratch(false);
        let (v, g) = eval_octave::<L, D, GRAD>(&self.main.kernel, o, x, &mut nan, None);
        Ok((v, g, nan))
    }

    /// One [`CellCache`] per octave of the main layer where its kernel uses them (simplex) on a
    /// SIMD backend; none for the scalar reference, which always hashes.
    fn cell_caches<L: Lane, const D: usize>(&self) -> Vec<CellCache<L, D>> {
        if L::N > 1 && self.main.traits.batch_cache {
            vec![CellCache::new(); self.main.octaves.len()]
        } else {
            Vec::new()
        }
    }

    fn check_point(&self, p: &[f64]) -> Result<(), Error> {
        if p.len() != self.dims {
            return Err(Error::argument(
                "point",
                format!(
                    "has {} coordinates; this field is {}D and needs {}",
                    p.len(),
                    self.dims,
                    self.dims
                ),
            ));
        }
        Ok(())
    }

    fn check_points(&self, points: &[f64], n_out: usize) -> Result<usize, Error> {
        if !points.len().is_multiple_of(self.dims) {
            return Err(Error::argument(
                "points",
                format!(
                    "has {} numbers, not a whole number of {}D points",
                    points.len(),
                    self.dims
                ),
            ));
        }
        let n = points.len() / self.dims;
        check_len("out", n_out, n)?;
        Ok(n)
    }

    fn check_grid(&self, grid: &Grid) -> Result<(), Error> {
        if grid.dims() != self.dims {
            return Err(Error::argument(
                "grid",
                format!(
                    "has {} axes; this field is {}D (give a count of 1 on an axis to take a slice)",
                    grid.dims(),
                    self.dims
                ),
            ));
        }
        Ok(())
    }

    /// Evaluate one point with the scalar reference (a batch of one lane).
    #[inline]
    fn eval<const D: usize, const GRAD: bool>(&self, x: &[f64; D]) -> (f32, [f32; D]) {
        let mut pts = [[0.0f64; 1]; D];
        for a in 0..D {
            pts[a] = [x[a]];
        }
        let mut v = [0.0f32; 1];
        let mut g = [[0.0f32; D]; 1];
        self.eval_batch::<Scalar, D, GRAD>(&pts, 1, &mut v, &mut g, &mut []);
        (v[0], g[0])
    }

    /// Evaluate `n <= L::N` points at once, `x[a][i]` the coordinate on axis `a` of point `i`
    /// (`i < n`): warp, octaves, fractal, range. Writes
    /// `out[..n]` and, when `GRAD`, `grad[..n]` (d value / d x). Lanes beyond `n` compute
    /// copies of the last point and are discarded.
    #[inline(always)]
    pub(crate) fn eval_batch<L: Lane, const D: usize, const GRAD: bool>(
        &self,
        x: &[L::Scratch<f64>; D],
        n: usize,
        out: &mut [f32],
        grad: &mut [[f32; D]],
        cache: &mut [CellCache<L, D>],
    ) {
        let mut pts = *x;
        for pa in pts.iter_mut() {
            let ps = pa.as_mut();
            for i in n..L::N {
                ps[i] = ps[n - 1];
            }
        }
        let mut nan = L::scratch(false);
        let jac = self
            .warp
            .as_ref()
            .map(|w| warp::<L, D, GRAD>(w, &mut pts, &mut nan));
        let (v, g) = eval_layer::<L, D, GRAD>(&self.main, &pts, &mut nan, cache);
        let (v, mut g) = to_range::<L, D, GRAD>(self.main.fractal.native, self.recipe.range, v, g);
        if GRAD && let Some(j) = jac {
            // d f / d x = J^T (d f / d x'), J = d x' / d x.
            let gi = g;
            for (b, gb) in g.iter_mut().enumerate() {
                let mut s = L::splat(0.0);
                for (a, &ga) in gi.iter().enumerate() {
                    s = s + j[a][b] * ga;
                }
                *gb = s;
            }
        }
        // The clamp of the value, unless the fractal is unbounded.
        let v = if self.main.fractal.unbounded {
            v
        } else {
            let (lo, hi) = self.range();
            clamp::<L>(v, lo, hi)
        };
        store_lanes::<L, D, GRAD>(v, g, &nan, false, n, out, grad);
    }
}

/// `n` samples of a finished batch (the value in the recipe's range and clamped) into `out`
/// and `grad`, NaN where `nan` (not read where the caller knows it clear, `no_nan`): the end
/// of [`Field::eval_batch`] and of the row fills' gradient batches.
#[inline(always)]
pub(crate) fn store_lanes<L: Lane, const D: usize, const GRAD: bool>(
    v: L::F,
    g: [L::F; D],
    nan: &L::Scratch<bool>,
    no_nan: bool,
    n: usize,
    out: &mut [f32],
    grad: &mut [[f32; D]],
) {
    if n == L::N && (no_nan || nan.as_ref().iter().all(|&b| !b)) {
        L::store(v, out);
        if GRAD {
            // A full batch without NaN: the gradients' lanes interleaved, with no test
            // per lane.
            L::store_interleaved::<D>(g, grad);
        }
        return;
    }
    let mut gs = [L::scratch(0.0f32); D];
    if GRAD {
        for a in 0..D {
            L::store(g[a], gs[a].as_mut());
        }
    }
    let mut vs = L::scratch(0.0f32);
    L::store(v, vs.as_mut());
    let (nan, vs) = (nan.as_ref(), vs.as_ref());
    for i in 0..n {
        out[i] = if nan[i] { f32::NAN } else { vs[i] };
        if GRAD {
            for a in 0..D {
                grad[i][a] = if nan[i] { f32::NAN } else { gs[a].as_ref()[i] };
            }
        }
    }
}

/// The x coordinates of batch `b` (`n` of them) into the batch's axis-0 lanes. A full batch
/// is copied with a constant length (a few vector moves); a `copy_from_slice` of the variable
/// length `n` was a call to `memcpy` per batch.
#[inline(always)]
fn copy_xs<L: Lane>(dst: &mut L::Scratch<f64>, xs: &[f64], b: usize, n: usize) {
    let src = &xs[b * L::N..b * L::N + n];
    let dst = dst.as_mut();
    if n == L::N {
        dst[..L::N].copy_from_slice(&src[..L::N]);
    } else {
        dst[..n].copy_from_slice(src);
    }
}

/// A grid fill as generic code for [`Backend::run`].
struct GridJob<'a, const GRAD: bool> {
    field: &'a Field,
    grid: &'a Grid,
    out: &'a mut [f32],
    grad: &'a mut [f32],
}

impl<const GRAD: bool> LaneFn for GridJob<'_, GRAD> {
    type Output = ();
    #[inline(always)]
    fn call<L: Lane>(self) {
        let f = self.field;
        dispatch!(f.dims, D => f.fill_grid_d::<L, D, GRAD>(self.grid, self.out, self.grad));
    }
}

/// A point fill as generic code for [`Backend::run`].
struct PointsJob<'a, const GRAD: bool> {
    field: &'a Field,
    points: &'a [f64],
    out: &'a mut [f32],
    grad: &'a mut [f32],
}

impl<const GRAD: bool> LaneFn for PointsJob<'_, GRAD> {
    type Output = ();
    #[inline(always)]
    fn call<L: Lane>(self) {
        let f = self.field;
        dispatch!(f.dims, D => f.fill_points_d::<L, D, GRAD>(self.points, self.out, self.grad));
    }
}

fn check_len(name: &str, got: usize, want: usize) -> Result<(), Error> {
    if got != want {
        return Err(Error::argument(
            name,
            format!("has length {got}; this call needs {want}"),
        ));
    }
    Ok(())
}

fn layer_has_gradient(l: &Layer) -> bool {
    l.traits.gradient && l.fractal.has_gradient()
}

/// Run `body` with a const `D` equal to the runtime `dims` (1 to 4).
macro_rules! dispatch {
    ($dims:expr, $d:ident => $body:expr) => {
        match $dims {
            1 => {
                const $d: usize = 1;
                $body
            }
            2 => {
                const $d: usize = 2;
                $body
            }
            3 => {
                const $d: usize = 3;
                $body
            }
            _ => {
                const $d: usize = 4;
                $body
            }
        }
    };
}
use dispatch;

/// The largest frequency an octave may have, in lattice cells per input unit: 2^32. A lattice
/// position `x * frequency` must stay below 2^52 (where float64 has fraction bits left), so with
/// this bound every input within 2^20 units of the origin (a million pixels) is exact in every
/// octave; a recipe whose fractal would pass it is refused when it is compiled rather than
/// filled with NaN.
pub const MAX_OCTAVE_FREQUENCY: f64 = 4_294_967_296.0;

fn compile_layer(s: &LayerSpec) -> Result<Layer, Error> {
    let mut kernel = KernelPlan::compile(s)?;
    let traits = kernel.traits();
    let kind_native = traits.native;
    let mut fplan = FractalPlan::new(s.fractal.as_ref(), kind_native, s.key)?;
    fplan.unbounded = !traits.clamped;
    let lac = s.fractal.as_ref().map_or(2.0, |f| f.lacunarity);
    let seed_offset = s.fractal.as_ref().map_or(1, |f| f.seed_offset);
    let jitter = s.fractal.as_ref().map_or(0.0, |f| f.jitter);
    let mut jgen = SplitMix64::stream(s.seed, Stream::Jitter);
    // Explicit tables are the same for every octave; seeded tables follow the octave's seed.
    let explicit_tables = match s.table {
        Some(t) if t.hash_table.is_some() || t.noise_table.is_some() => {
            let m = t
                .hash_table
                .as_ref()
                .map_or(t.size.unwrap_or(256) as usize, |h| h.len());
            let hash_table = t
                .hash_table
                .clone()
                .unwrap_or_else(|| crate::hash::shuffled_permutation(s.seed, m));
            let n = t.noise_size.map_or(m, |n| n as usize);
            let noise_table = t
                .noise_table
                .clone()
                .unwrap_or_else(|| crate::hash::evenly_spaced(n));
            Some(Arc::new(TableHash::from_tables(hash_table, noise_table)?))
        }
        _ => None,
    };
    let mut octaves = Vec::with_capacity(fplan.amps.len());
    let mut freq = s.frequency;
    let mut lacpow = 1.0f64;
    for (i, &amp) in fplan.amps.iter().enumerate() {
        let seed = s.seed.wrapping_add((i as u64).wrapping_mul(seed_offset));
        let mut f = freq;
        if i > 0 && jitter > 0.0 {
            f *= 1.0 + jitter * (2.0 * jgen.unit_f64() - 1.0);
        }
        if f > MAX_OCTAVE_FREQUENCY {
            let (key, fr) = (s.key, s.fractal.as_ref());
            let (octaves, lac) = (fplan.amps.len(), fr.map_or(2.0, |f| f.lacunarity));
            return Err(Error::recipe(
                format!("{key}fractal.octaves"),
                format!(
                    "is {octaves}; with lacunarity {lac} octave {i} would have {f:e} cells per \
                     input unit, and the finest octave may have at most 2^32 ({MAX_OCTAVE_FREQUENCY:e}) \
                     so that every input within 2^20 units of the origin keeps its fraction \
                     (fewer octaves, a smaller lacunarity or a longer wavelength)"
                ),
            ));
        }
        let hasher = match (s.hash, s.compat) {
            (_, Some(_)) | (HashMode::Prime, None) => Hasher::Prime(PrimeHash::new(seed)),
            (HashMode::Table, None) => match &explicit_tables {
                Some(t) => Hasher::Table(t.clone()),
                None => {
                    let t = s.table.cloned().unwrap_or_default();
                    let m = t.size.unwrap_or(256) as usize;
                    let n = t.noise_size.map_or(m, |n| n as usize);
                    Hasher::Table(Arc::new(TableHash::from_seed(seed, m, n)?))
                }
            },
        };
        let mut period = [0u64; 4];
        if let Some(p) = &s.period {
            for (a, &pa) in p.iter().enumerate() {
                let q = pa as f64 * lacpow;
                if q != q.floor() || q > MAX_LATTICE {
                    return Err(Error::recipe(
                        format!("{}fractal.lacunarity", s.key),
                        format!(
                            "is {lac}; with `period[{a}]` = {pa} octave {i} would repeat every {q} of \
                             its cells, which is not a whole number: a tiling fractal needs \
                             period * lacunarity^i to be whole for every octave (use a whole \
                             lacunarity such as 2 or 3)"
                        ),
                    ));
                }
                period[a] = q as u64;
            }
        }
        octaves.push(Octave {
            index: i,
            seed,
            freq: f,
            freq32: f as f32,
            amp,
            hasher,
            period,
        });
        freq *= lac;
        lacpow *= lac;
    }
    kernel.prepare(s, &octaves)?;
    Ok(Layer {
        kernel,
        traits,
        octaves,
        fractal: fplan,
        kind_native,
    })
}

/// One octave of a layer over a batch: (value in the kind's native range, gradient in input
/// units). Lanes whose coordinates cannot be split are flagged in `nan`.
///
/// Every kernel is reached from here, so this is where the code-size boundary sits: one match
/// on the kind ([`KernelPlan::with`]) and one on the hash mode, then a call to the kind's
/// octave as an [`Lane::outline`]d job, a function of its own per kind, lane type, hash mode
/// (one for both with `Kernel::HASH_PER_BATCH`), dimension and `GRAD`, which the main layer,
/// the warp layers, grid rows and point fills all call. One call per octave and batch of
/// `L::N` samples costs nothing measurable against a kernel.
#[inline(always)]
fn eval_octave<L: Lane, const D: usize, const GRAD: bool>(
    kernel: &KernelPlan,
    o: &Octave,
    x: &[L::Scratch<f64>; D],
    nan: &mut L::Scratch<bool>,
    cache: Option<&mut CellCache<L, D>>,
) -> (L::F, [L::F; D]) {
    kernel.with(OctaveFn::<L, D, GRAD> { o, x, nan, cache })
}

/// Whether the per-point octaves on the scalar lanes are compiled once for both hash modes
/// (`H = Hasher`, a branch at each hash step) for every kind. In WebAssembly builds, where the
/// scalar lanes are the fallback for engines without SIMD (`simd::set_simd128`) and each
/// kernel copy is download size: with `rows::SCALAR_SIMPLEX_ROWS` it makes the npm package
/// about 44 KB smaller gzipped and scalar simplex grids 3-6% slower (docs/PERFORMANCE.md,
/// "JavaScript package size"). The simd128 lanes keep a copy per mode: for them it would save
/// 21 KB more at the cost of every point fill.
const COMPACT_SCALAR: bool = cfg!(target_arch = "wasm32");

/// The arguments of [`eval_octave`], for any kernel.
struct OctaveFn<'a, L: Lane, const D: usize, const GRAD: bool> {
    o: &'a Octave,
    x: &'a [L::Scratch<f64>; D],
    nan: &'a mut L::Scratch<bool>,
    cache: Option<&'a mut CellCache<L, D>>,
}

impl<L: Lane, const D: usize, const GRAD: bool> KernelFn for OctaveFn<'_, L, D, GRAD> {
    type Output = (L::F, [L::F; D]);
    #[inline(always)]
    fn call<K: Kernel>(self, kernel: &K) -> Self::Output {
        // No gradient copies of kinds without a gradient (`check_gradient` refuses them before
        // any fill), and one copy for both hash modes of kinds that read no hash: the
        // conditions are constants, so the other arms are never compiled for this instance.
        if const { GRAD && !K::GRADIENT } {
            return (L::splat(f32::NAN), [L::splat(f32::NAN); D]);
        }
        let OctaveFn { o, x, nan, cache } = self;
        if const { !K::HASHED } {
            let h = PrimeHash::new(0);
            return L::outline(OctaveJob::<K, L, PrimeHash, D, GRAD> {
                kernel,
                h: &h,
                o,
                x,
                nan,
                cache,
            });
        }
        // One copy for both modes where the kernel matches the mode itself, once per batch,
        // and on the scalar lanes of a WebAssembly build (`COMPACT_SCALAR`).
        if const { K::HASH_PER_BATCH || (COMPACT_SCALAR && L::N == 1) } {
            return L::outline(OctaveJob::<K, L, Hasher, D, GRAD> {
                kernel,
                h: &o.hasher,
                o,
                x,
                nan,
                cache,
            });
        }
        match &o.hasher {
            Hasher::Prime(h) => L::outline(OctaveJob::<K, L, PrimeHash, D, GRAD> {
                kernel,
                h,
                o,
                x,
                nan,
                cache,
            }),
            Hasher::Table(h) => L::outline(OctaveJob::<K, L, TableHash, D, GRAD> {
                kernel,
                h: h.as_ref(),
                o,
                x,
                nan,
                cache,
            }),
        }
    }
}

/// One kind's octave with one hash mode as an outlined job.
struct OctaveJob<'a, K, L: Lane, H, const D: usize, const GRAD: bool> {
    kernel: &'a K,
    h: &'a H,
    o: &'a Octave,
    x: &'a [L::Scratch<f64>; D],
    nan: &'a mut L::Scratch<bool>,
    cache: Option<&'a mut CellCache<L, D>>,
}

impl<K: Kernel, L: Lane, H: LatticeHash, const D: usize, const GRAD: bool> LaneJob<L>
    for OctaveJob<'_, K, L, H, D, GRAD>
{
    type Output = (L::F, [L::F; D]);
    /// Lattice coordinates `u = x * frequency` per lane (a lane-wise f64 loop, which the
    /// compiler vectorises), the kernel, and the gradient back to input units.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // `a` indexes the input and the output together
    fn call(self) -> Self::Output {
        let o = self.o;
        let mut us = [L::scratch(0.0f64); D];
        // `freq` copied to a local so the loop need not reload it after each store.
        let freq = o.freq;
        for a in 0..D {
            let (ua, xa) = (us[a].as_mut(), self.x[a].as_ref());
            for i in 0..L::N {
                ua[i] = xa[i] * freq;
            }
        }
        let batch = Batch {
            o,
            h: self.h,
            u: &us,
            nan: self.nan,
            cache: self.cache,
        };
        let (v, mut g) = self.kernel.octave::<L, H, D, GRAD>(batch);
        if GRAD {
            let f = L::splat(o.freq32);
            for ga in g.iter_mut() {
                *ga = *ga * f;
            }
        }
        (v, g)
    }
}

/// All octaves of a layer over a batch, combined by its fractal, in the fractal's native range.
#[inline(always)]
fn eval_layer<L: Lane, const D: usize, const GRAD: bool>(
    l: &Layer,
    x: &[L::Scratch<f64>; D],
    nan: &mut L::Scratch<bool>,
    cache: &mut [CellCache<L, D>],
) -> (L::F, [L::F; D]) {
    let mut acc = fractal::Acc::<L, D>::new();
    for (k, o) in l.octaves.iter().enumerate() {
        let (v, g) = eval_octave::<L, D, GRAD>(&l.kernel, o, x, nan, cache.get_mut(k));
        acc.add::<GRAD>(&l.fractal, l.kind_native, o.amp, v, g);
    }
    acc.finish::<GRAD>(&l.fractal)
}

/// The map `v k + c` from one range to another, `(k, c)`: unit -> signed is `2v - 1`,
/// signed -> unit is `0.5v + 0.5`; `None` between equal ranges. `c` is never 0.
fn range_map(from: OutputRange, to: OutputRange) -> Option<(f32, f32)> {
    match (from, to) {
        (OutputRange::Unit, OutputRange::Signed) => Some((2.0, -1.0)),
        (OutputRange::Signed, OutputRange::Unit) => Some((0.5, 0.5)),
        _ => None,
    }
}

/// Map a value (and gradient) from one range to another ([`range_map`]).
#[inline(always)]
fn to_range<L: Lane, const D: usize, const GRAD: bool>(
    from: OutputRange,
    to: OutputRange,
    v: L::F,
    mut g: [L::F; D],
) -> (L::F, [L::F; D]) {
    let Some((k, c)) = range_map(from, to) else {
        return (v, g);
    };
    if GRAD {
        for x in g.iter_mut() {
            *x = *x * L::splat(k);
        }
    }
    (v * L::splat(k) + L::splat(c), g)
}

impl FractalKind {
    /// Whether this fractal is a plain weighted sum (so its gradient is the weighted sum).
    pub fn is_sum(self) -> bool {
        matches!(
            self,
            FractalKind::Fbm | FractalKind::Billow | FractalKind::Turbulence
        )
    }
}
