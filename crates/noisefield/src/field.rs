//! [`Field`]: a recipe compiled into everything the kernels need, and the evaluation driver.
//!
//! Evaluation of one point `x` (f64, input units), in this order:
//!
//! 1. **Warp** (if any), `iterations` times: `x <- x + amplitude * (w_0(x), ..., w_{D-1}(x))`,
//!    each `w_a` an fBm field in [-1, 1] with its own seed.
//! 2. **Octaves** i = 0..octaves: `u = x * frequency_i` (f64); each axis split into an integer
//!    cell and a float32 fraction, the cell wrapped by `period_i` when tiling (`split`,
//!    `words`; simplex skews the split cells exactly, [`simplex::skewed_split`]); then the
//!    kind's kernel.
//! 3. **Fractal** combination of the octave values (see [`crate::fractal`]).
//! 4. **Range**: from the layer's native range to the recipe's `range`, then a clamp that only
//!    ever removes the last rounding.
//!
//! Gradients follow the same path by the chain rule and are returned in input units
//! (d value / d x). Non-finite coordinates, or coordinates whose lattice position reaches
//! 2^52 in magnitude, give NaN (value and gradient).

use crate::cellular::{self, CellularPlan};
use crate::compat;
use crate::error::Error;
use crate::fractal::{self, FractalPlan};
use crate::grid::Grid;
use crate::hash::{Cell, Hasher, LatticeHash, PrimeHash, SplitMix64, Stream, TableHash};
use crate::lanes::{Lane, LaneJob, Scalar};
use crate::lattice::{Axis, Gradients, corner_hashes};
use crate::perlin;
use crate::recipe::{
    CellularOptions, Compat, FractalKind, HashMode, Interp, Kind, OutputRange, Recipe,
    SinesOptions, TableOptions,
};
use crate::simd::{Backend, LaneFn};
use crate::simplex::{self, Corners, SimplexPlan};
use crate::sines::{self, SinesPlan};
use crate::value;
use crate::white;
use std::sync::Arc;

mod rows;

pub use crate::lattice::MAX_LATTICE;
use crate::lattice::split;

/// How the driver turns cells into hash words.
#[derive(Clone, Copy, Debug)]
enum Words {
    /// Low and high word of the 64-bit cell.
    Prime,
    /// `cell mod m`.
    Table(u32),
}

/// The hash words of cell `c`, wrapped by `period` first (0: no tiling).
#[inline(always)]
fn words(c: i64, period: u64, words: Words) -> Cell<Scalar> {
    let c = if period > 0 {
        c.rem_euclid(period as i64)
    } else {
        c
    };
    match words {
        Words::Prime => Cell {
            lo: c as u32,
            hi: (c >> 32) as u32,
        },
        Words::Table(m) => Cell {
            lo: c.rem_euclid(m as i64) as u32,
            hi: 0,
        },
    }
}

/// The hash words of cells `c - 1`, `c`, `c + 1` from the low and high words of `c` on every
/// lane, for an axis that does not wrap: what [`words`] gives lane by lane (a borrow or carry
/// crosses into the high word; table words are `cell mod m` for a power-of-two `m`, the low
/// bits).
#[inline(always)]
fn neighbour_words<L: Lane>(lo: L::U, hi: L::U, w: Words) -> [Cell<L>; 3] {
    let one = L::splat_u(1);
    let lo_m = L::sub_u(lo, one);
    let hi_m = L::select_u(L::ge_u(lo, one), hi, L::sub_u(hi, one));
    let lo_p = L::add_u(lo, one);
    let hi_p = L::select_u(L::ge_u(lo_p, one), hi, L::add_u(hi, one));
    let mut c = [
        Cell { lo: lo_m, hi: hi_m },
        Cell { lo, hi },
        Cell { lo: lo_p, hi: hi_p },
    ];
    if let Words::Table(m) = w {
        let mask = L::splat_u(m - 1);
        for x in c.iter_mut() {
            *x = Cell {
                lo: x.lo & mask,
                hi: L::splat_u(0),
            };
        }
    }
    c
}

/// The corner gradients of one simplex cell, for one octave: the cell the last lane of the
/// last batch that missed fell in.
///
/// Consecutive batches of a grid row (or of a coherent point array) mostly lie in one cell when
/// the wavelength spans many samples; they then skip the 2 + 4 + ... + 2^D hash steps of the
/// cell's corners and their gradient picks. A batch that is not wholly in the cached cell
/// makes its last lane's cell the cached one, whose corner gradients are computed once, in
/// scalar code (every lane of them is the same number); where the batch lies in the old and
/// the new cell (a row crossing one cell boundary), each lane takes its cell's gradients by a
/// select, so that batch needs no per-lane hashing either. Only a batch over three or more
/// cells hashes its own vertices' corners lane by lane ([`simplex::vertex_hashes`]). A lane is in a cell when its cell words
/// (offset 0) on every axis equal the cell's; that fixes the +1 cells' words too, because the
/// cache is only used for octaves that do not tile (for table hashes `(c + 1) mod m` follows
/// from `c mod m`). The cached gradients are the very numbers the hashing would give, so the
/// output does not depend on the cache. Octaves whose batches rarely share cells (fine octaves
/// of a fractal) stop trying after [`CellCache::TRIAL`] batches. Used on SIMD backends only,
/// so the scalar reference always hashes.
#[derive(Clone, Copy)]
pub(crate) struct CellCache<L: Lane, const D: usize> {
    valid: bool,
    /// Batches looked up so far, and how many of them needed no per-lane hashing (both stop
    /// counting at `TRIAL`).
    tries: u32,
    hits: u32,
    /// Per axis the words `cells[1].lo, cells[1].hi` of the cached cell, on every lane.
    key: [[L::U; 2]; D],
    /// Corner `c`'s gradient (see [`simplex::Corners`]), on every lane.
    grads: [[L::F; D]; 16],
    /// Per lane, the gradients of the old or the new cell, for a batch over both.
    mixed: [[L::F; D]; 16],
}

impl<L: Lane, const D: usize> CellCache<L, D> {
    /// After this many batches the cache stays in use only if at least a quarter of them
    /// needed no per-lane hashing.
    const TRIAL: u32 = 64;

    fn new() -> Self {
        CellCache {
            valid: false,
            tries: 0,
            hits: 0,
            key: [[L::splat_u(0); 2]; D],
            grads: [[L::splat(0.0); D]; 16],
            mixed: [[L::splat(0.0); D]; 16],
        }
    }

    /// The lanes whose cell words `words` are the cell `key`'s.
    #[inline(always)]
    fn lanes_in(words: &[[L::U; 2]; D], key: &[[L::U; 2]; D]) -> L::M {
        let mut m = L::eq_u(words[0][0], key[0][0]);
        for (w, k) in words.iter().zip(key.iter()) {
            for i in 0..2 {
                m = L::and_m(m, L::eq_u(w[i], k[i]));
            }
        }
        m
    }

    /// The corners of the batch `p` (see the type's documentation). (No closure: it would be
    /// compiled outside the backend's target-feature context.)
    #[inline(always)]
    fn corners<'a, H: LatticeHash>(
        &'a mut self,
        h: &H,
        grads: &Gradients,
        p: &[Axis<L>; D],
    ) -> Corners<'a, L, D> {
        if self.tries >= Self::TRIAL && self.hits < Self::TRIAL / 4 {
            return Corners::Lattice(uniform_hi::<L, D>(p));
        }
        let mut words = [[L::splat_u(0); 2]; D];
        for (w, pa) in words.iter_mut().zip(p.iter()) {
            *w = [pa.cells[1].lo, pa.cells[1].hi];
        }
        let counting = self.tries < Self::TRIAL;
        self.tries += counting as u32;
        let in_old = Self::lanes_in(&words, &self.key);
        if self.valid && L::all(in_old) {
            self.hits += counting as u32;
            return Corners::Gradients(&self.grads);
        }
        // The last lane's cell becomes the cached one: where a batch crosses a cell boundary,
        // the next batch of a row (in either direction of travel) usually lies wholly in the
        // cell its last lane reached. Its corners are hashed and picked once, on one lane.
        let last = L::N - 1;
        let mut one = [Axis::<Scalar> {
            frac: 0.0,
            cells: [Cell { lo: 0, hi: 0 }; 3],
        }; D];
        let mut key = [[L::splat_u(0); 2]; D];
        for a in 0..D {
            // Offsets 0 and +1 (simplex reads no other).
            for c in 1..3 {
                let mut s = L::scratch(0u32);
                L::store_u(p[a].cells[c].lo, s.as_mut());
                one[a].cells[c].lo = s.as_ref()[last];
                L::store_u(p[a].cells[c].hi, s.as_mut());
                one[a].cells[c].hi = s.as_ref()[last];
            }
            key[a] = [
                L::splat_u(one[a].cells[1].lo),
                L::splat_u(one[a].cells[1].hi),
            ];
        }
        let hs = corner_hashes::<Scalar, H, D>(h, &one);
        let mut fresh = [[L::splat(0.0); D]; 16];
        for (g, &c) in fresh.iter_mut().zip(hs.iter()).take(1 << D) {
            let gc = grads.pick::<Scalar, D>(h.bits::<Scalar>(c));
            for (ga, &x) in g.iter_mut().zip(gc.iter()) {
                *ga = L::splat(x);
            }
        }
        let in_new = Self::lanes_in(&words, &key);
        let was_valid = self.valid;
        self.valid = true;
        self.key = key;
        if L::all(in_new) {
            self.hits += counting as u32;
            self.grads[..1 << D].copy_from_slice(&fresh[..1 << D]);
            return Corners::Gradients(&self.grads);
        }
        // Lanes in the old or the new cell (no `or` of masks among the lane operations: a
        // select of flags).
        let flag = L::splat_u(1);
        let zero = L::splat_u(0);
        let either = L::eq_u(
            L::select_u(in_old, flag, L::select_u(in_new, flag, zero)),
            flag,
        );
        if was_valid && L::all(either) {
            self.hits += counting as u32;
            for ((m, g), f) in self
                .mixed
                .iter_mut()
                .zip(&self.grads)
                .zip(&fresh)
                .take(1 << D)
            {
                for ((ma, &ga), &fa) in m.iter_mut().zip(g).zip(f) {
                    *ma = L::select(in_old, ga, fa);
                }
            }
            self.grads[..1 << D].copy_from_slice(&fresh[..1 << D]);
            return Corners::Gradients(&self.mixed);
        }
        self.grads[..1 << D].copy_from_slice(&fresh[..1 << D]);
        Corners::Lattice(uniform_hi::<L, D>(p))
    }
}

/// The high words of every axis' cells at offsets 0 and +1, when they are the same on every
/// lane (see [`simplex::Corners::Lattice`]); `None` otherwise.
#[inline(always)]
fn uniform_hi<L: Lane, const D: usize>(p: &[Axis<L>; D]) -> Option<[u32; 4]> {
    let mut hi = [0u32; 4];
    for (w, pa) in hi.iter_mut().zip(p.iter()) {
        let mut s = L::scratch(0u32);
        L::store_u(pa.cells[1].hi, s.as_mut());
        *w = s.as_ref()[0];
        let all = L::splat_u(*w);
        if !L::all(L::and_m(
            L::eq_u(pa.cells[1].hi, all),
            L::eq_u(pa.cells[2].hi, all),
        )) {
            return None;
        }
    }
    Some(hi)
}

/// The compiled kernel of a layer (shared by its octaves).
#[derive(Clone, Debug)]
enum KernelPlan {
    White,
    Value(Interp),
    Perlin {
        interp: Interp,
        grads: Arc<Gradients>,
        scale: f32,
    },
    Simplex {
        sp: SimplexPlan,
        grads: Arc<Gradients>,
    },
    Cellular(CellularPlan),
    Sines,
    Perlin2002,
    Gustavson2005,
}

/// One octave: its frequency, amplitude, hash and period.
#[derive(Clone, Debug)]
struct Octave {
    /// Lattice cells per input unit.
    freq: f64,
    freq32: f32,
    amp: f32,
    hasher: Hasher,
    /// Period in lattice cells per axis (0: none).
    period: [u64; 4],
    sines: Option<Arc<SinesPlan>>,
    /// Simplex: the skew (F as float32, or the tiling skew j/g) as a fraction, and `sk.c`.
    sk: simplex::Skew,
    skew32: f32,
    /// Simplex on a tiling field: `(j, g)` of the skew, for the exact vertex reduction.
    canon: Option<(u64, u64)>,
}

/// A kind summed over octaves: the main field, or one component of a warp.
#[derive(Clone, Debug)]
struct Layer {
    kernel: KernelPlan,
    octaves: Vec<Octave>,
    fractal: FractalPlan,
    /// Range of the kernel's output.
    kind_native: OutputRange,
}

#[derive(Clone, Debug)]
struct WarpPlan {
    amplitude: f64,
    amplitude32: f32,
    iterations: u32,
    components: Vec<Layer>,
}

/// A compiled recipe: evaluate points, fill grids and point arrays, with or without gradients.
///
/// * **Output range**: [-1, 1] (`range: "signed"`) or [0, 1] (`"unit"`), guaranteed for every
///   kind, fractal and warp ([`Field::range`]); the compat modes keep their references' range.
/// * **Domain**: any finite f64 coordinates in input units whose lattice position
///   `x * frequency * lacunarity^i` stays below 2^52 in magnitude; other inputs give NaN.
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

/// The settings a layer is compiled from (the main field and warp components share this path).
struct LayerSpec<'a> {
    kind: Kind,
    dims: usize,
    seed: u64,
    hash: HashMode,
    table: Option<&'a TableOptions>,
    interp: Interp,
    frequency: f64,
    fractal: Option<crate::recipe::Fractal>,
    period: Option<Vec<u64>>,
    cellular: Option<&'a CellularOptions>,
    sines: Option<&'a SinesOptions>,
    compat: Option<Compat>,
    /// Key prefix for error messages ("" or "warp.").
    key: &'a str,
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
        let warp = match &recipe.warp {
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
            return Ok(());
        }
        let r = &self.recipe;
        let why = if matches!(r.kind, Kind::Cellular) {
            "the cellular kind has no analytic gradient".to_string()
        } else if r.compat.is_some() {
            "compat recipes reproduce reference values only, without gradients".to_string()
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
            for i in 0..n {
                let s = (b * L::N + i) * D;
                for (a, pa) in pts.iter_mut().enumerate() {
                    pa.as_mut()[i] = points[s + a];
                }
            }
            self.eval_batch::<L, D, GRAD>(&pts, n, o, g.as_mut(), &mut cache);
            if GRAD {
                for (i, gi) in g.as_ref().iter().enumerate().take(n) {
                    let s = (b * L::N + i) * D;
                    grad[s..s + D].copy_from_slice(gi);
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
        if !GRAD && rows::fill::<L, D>(self, grid, out) {
            return;
        }
        let rows = out.len() / n0;
        let xs: Vec<f64> = (0..n0).map(|i| grid.coord(0, i)).collect();
        let mut pts = [L::scratch(0.0f64); D];
        let mut g = L::scratch([0.0f32; D]);
        let mut cache = self.cell_caches::<L, D>();
        for r in 0..rows {
            // Decompose the row index into the outer axes' sample indices.
            let mut x = [0.0f64; D];
            let mut rest = r;
            for a in 1..D {
                x[a] = grid.coord(a, rest % shape[a]);
                rest /= shape[a];
            }
            let row = &mut out[r * n0..(r + 1) * n0];
            if !GRAD {
                self.fill_row::<L, D>(&xs, x, row, &mut cache);
                continue;
            }
            for a in 1..D {
                pts[a] = L::scratch(x[a]);
            }
            for (b, o) in row.chunks_mut(L::N).enumerate() {
                let n = o.len();
                copy_xs::<L>(&mut pts[0], &xs, b, n);
                self.eval_batch::<L, D, GRAD>(&pts, n, o, g.as_mut(), &mut cache);
                for (i, gi) in g.as_ref().iter().enumerate().take(n) {
                    let s = (r * n0 + b * L::N + i) * D;
                    grad[s..s + D].copy_from_slice(gi);
                }
            }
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

    /// One [`CellCache`] per octave of the main layer where its kernel uses them (simplex) on a
    /// SIMD backend; none for the scalar reference, which always hashes.
    fn cell_caches<L: Lane, const D: usize>(&self) -> Vec<CellCache<L, D>> {
        if L::N > 1 && matches!(self.main.kernel, KernelPlan::Simplex { .. }) {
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
        let v = if self.main.fractal.unbounded {
            v
        } else {
            let (lo, hi) = self.range();
            clamp::<L>(v, lo, hi)
        };
        if !GRAD && n == L::N && nan.as_ref().iter().all(|&b| !b) {
            L::store(v, out);
            return;
        }
        let mut vs = L::scratch(0.0f32);
        L::store(v, vs.as_mut());
        let mut gs = [L::scratch(0.0f32); D];
        if GRAD {
            for a in 0..D {
                L::store(g[a], gs[a].as_mut());
            }
        }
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

/// `f32::clamp` over lanes, written as its definition (`if v < lo { lo }`, then
/// `if v > hi { hi }`) so that -0.0 and the order of tests match the scalar reference exactly.
#[inline(always)]
pub(crate) fn clamp<L: Lane>(v: L::F, lo: f32, hi: f32) -> L::F {
    let (lo, hi) = (L::splat(lo), L::splat(hi));
    let v = L::select(L::lt(v, lo), lo, v);
    L::select(L::lt(hi, v), hi, v)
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
    matches!(
        l.kernel,
        KernelPlan::White
            | KernelPlan::Value(_)
            | KernelPlan::Perlin { .. }
            | KernelPlan::Simplex { .. }
            | KernelPlan::Sines
    ) && l.fractal.has_gradient()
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

fn compile_layer(s: &LayerSpec) -> Result<Layer, Error> {
    let d = s.dims;
    let tiling = s.period.is_some();
    let kernel = match (s.compat, s.kind) {
        (Some(Compat::Perlin2002), _) => KernelPlan::Perlin2002,
        (Some(Compat::Gustavson2005), _) => KernelPlan::Gustavson2005,
        (None, Kind::White) => KernelPlan::White,
        (None, Kind::Value) => KernelPlan::Value(s.interp),
        (None, Kind::Perlin) => KernelPlan::Perlin {
            interp: s.interp,
            grads: Arc::new(Gradients::new(d)),
            scale: perlin::scale(d, s.interp),
        },
        (None, Kind::Simplex) => KernelPlan::Simplex {
            sp: SimplexPlan {
                g: simplex::skew(d).1 as f32,
                scale: simplex::scale(d),
            },
            grads: Arc::new(Gradients::new(d)),
        },
        (None, Kind::Cellular) => {
            let c = s.cellular.cloned().unwrap_or_default();
            KernelPlan::Cellular(CellularPlan::new(d, c.metric, c.returns, c.jitter))
        }
        (None, Kind::Sines) => KernelPlan::Sines,
    };
    let kind_native = match kernel {
        KernelPlan::White | KernelPlan::Value(_) | KernelPlan::Cellular(_) => OutputRange::Unit,
        _ => OutputRange::Signed,
    };
    let fplan = FractalPlan::new(s.fractal.as_ref(), kind_native, s.key)?;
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
        let sines = if matches!(kernel, KernelPlan::Sines) {
            let opt = s.sines.cloned().unwrap_or_default();
            if let Some(a) = period[..d]
                .iter()
                .position(|&p| p > sines::Q_DEFAULT as u64)
            {
                return Err(Error::recipe(
                    format!("{}period[{a}]", s.key),
                    format!(
                        "gives octave {i} a period of {} cells; the sines kind tiles with periods \
                         up to 65536 cells",
                        period[a]
                    ),
                ));
            }
            let per = s.period.as_ref().map(|_| &period[..d]);
            Some(Arc::new(SinesPlan::new(d, seed, &opt, per)))
        } else {
            None
        };
        let (sk, canon) = match (&kernel, tiling) {
            (KernelPlan::Simplex { .. }, false) => (simplex::Skew::regular(d), None),
            (KernelPlan::Simplex { .. }, true) => {
                let (j, g) = simplex::tiling_skew(&period[..d]);
                (simplex::Skew::tiling(j, g), Some((j, g)))
            }
            _ => (simplex::Skew { j: 0, g: 1, c: 0.0 }, None),
        };
        octaves.push(Octave {
            freq: f,
            freq32: f as f32,
            amp,
            hasher,
            period,
            sines,
            sk,
            skew32: sk.c,
            canon,
        });
        freq *= lac;
        lacpow *= lac;
    }
    Ok(Layer {
        kernel,
        octaves,
        fractal: fplan,
        kind_native,
    })
}

/// One octave of a layer over a batch: (value in the kind's native range, gradient in input
/// units). Lanes whose coordinates cannot be split are flagged in `nan`.
///
/// Every kernel is reached from here, so this is where the code-size boundary sits: the octave
/// is an [`Lane::outline`]d job, compiled once per lane type, dimension and `GRAD`, and the
/// main layer, the warp layers, grid rows and point fills all call that one copy (before, each
/// call site inlined every kernel: a 9.5 MB library that took ten minutes to build in release).
/// One call per octave and batch of `L::N` samples costs nothing measurable against a kernel.
#[inline(always)]
fn eval_octave<L: Lane, const D: usize, const GRAD: bool>(
    kernel: &KernelPlan,
    o: &Octave,
    x: &[L::Scratch<f64>; D],
    nan: &mut L::Scratch<bool>,
    cache: Option<&mut CellCache<L, D>>,
) -> (L::F, [L::F; D]) {
    L::outline(OctaveJob::<L, D, GRAD> {
        kernel,
        o,
        x,
        nan,
        cache,
    })
}

/// The arguments of [`eval_octave`] as an outlined job.
struct OctaveJob<'a, L: Lane, const D: usize, const GRAD: bool> {
    kernel: &'a KernelPlan,
    o: &'a Octave,
    x: &'a [L::Scratch<f64>; D],
    nan: &'a mut L::Scratch<bool>,
    cache: Option<&'a mut CellCache<L, D>>,
}

impl<L: Lane, const D: usize, const GRAD: bool> LaneJob<L> for OctaveJob<'_, L, D, GRAD> {
    type Output = (L::F, [L::F; D]);
    #[inline(always)]
    fn call(self) -> Self::Output {
        octave_body::<L, D, GRAD>(self.kernel, self.o, self.x, self.nan, self.cache)
    }
}

#[inline(always)]
fn octave_body<L: Lane, const D: usize, const GRAD: bool>(
    kernel: &KernelPlan,
    o: &Octave,
    x: &[L::Scratch<f64>; D],
    nan: &mut L::Scratch<bool>,
    cache: Option<&mut CellCache<L, D>>,
) -> (L::F, [L::F; D]) {
    let zero = L::splat(0.0);
    let words_mode = match (&o.hasher, kernel) {
        (_, KernelPlan::Sines) => Words::Prime,
        (Hasher::Table(t), _) => Words::Table(t.size()),
        (Hasher::Prime(_), _) => Words::Prime,
    };
    let axis_period = |a: usize| o.period[a];
    // Only the cellular kernel reads the cells at offset -1.
    let first_offset = if matches!(kernel, KernelPlan::Cellular(_)) {
        0
    } else {
        1
    };
    // 1. Lattice coordinates per lane and axis (the compat references are evaluated right here).
    let mut us = [L::scratch(0.0f64); D];
    let mut compat_v = L::scratch(0.0f32);
    let compat = matches!(kernel, KernelPlan::Perlin2002 | KernelPlan::Gustavson2005);
    // A lane-wise f64 loop, which the compiler vectorises: per lane `u = x * freq`.
    // (`freq` copied to a local so the loop need not reload it after each store.)
    let freq = o.freq;
    for a in 0..D {
        let (ua, xa) = (us[a].as_mut(), x[a].as_ref());
        for i in 0..L::N {
            ua[i] = xa[i] * freq;
        }
    }
    if compat {
        for i in 0..L::N {
            let mut u = [0.0f64; D];
            for a in 0..D {
                u[a] = us[a].as_ref()[i];
            }
            let r = if matches!(kernel, KernelPlan::Perlin2002) {
                compat::perlin2002::<D, false>(&u)
            } else {
                compat::gustavson2005::<D>(&u)
            };
            match r {
                Some((v, _)) => compat_v.as_mut()[i] = v,
                None => nan.as_mut()[i] = true,
            }
        }
        return (L::load(compat_v.as_ref()), [zero; D]);
    }
    if matches!(kernel, KernelPlan::Simplex { .. }) {
        let mut ks = [L::scratch(0i64); D];
        let p = simplex_split::<L, D>(o, &us, words_mode, nan, &mut ks);
        let (v, mut g) = match &o.hasher {
            Hasher::Prime(h) => {
                run_kernel::<L, _, D, GRAD>(kernel, o, h, &p, &ks, words_mode, cache)
            }
            Hasher::Table(h) => {
                run_kernel::<L, _, D, GRAD>(kernel, o, h.as_ref(), &p, &ks, words_mode, cache)
            }
        };
        if GRAD {
            let f = L::splat(o.freq32);
            for ga in g.iter_mut() {
                *ga = *ga * f;
            }
        }
        return (v, g);
    }
    // 2. Split axis by axis. SIMD backends split all lanes at once where no axis wraps
    // ([`Lane::split`], the same numbers as lane by lane); the scalar reference, wrapping axes
    // and coordinates beyond 2^51 split lane by lane. Where every lane has the same coordinate
    // (the outer axes along a grid row) that split is done once and broadcast.
    // Loops, not `array::from_fn` closures: a closure is compiled outside the backend's
    // target-feature context and its lane operations would become calls.
    let zero_cell = Cell {
        lo: L::splat_u(0),
        hi: L::splat_u(0),
    };
    let mut p = [Axis {
        frac: zero,
        cells: [zero_cell; 3],
    }; D];
    let vector_words = match words_mode {
        Words::Prime => true,
        Words::Table(m) => m.is_power_of_two(),
    };
    for (a, pa) in p.iter_mut().enumerate() {
        let usr = us[a].as_ref();
        if L::N > 1
            && vector_words
            && axis_period(a) == 0
            && let Some((f, lo, hi)) = L::split(&us[a])
        {
            pa.frac = f;
            pa.cells = neighbour_words::<L>(lo, hi, words_mode);
            continue;
        }
        let u0 = usr[0];
        let mut uniform = true;
        for &u in usr.iter() {
            uniform &= u == u0;
        }
        if uniform {
            match split(u0) {
                Some((c, f)) => {
                    pa.frac = L::splat(f);
                    for k in first_offset..3 {
                        let w = words(c + k as i64 - 1, axis_period(a), words_mode);
                        pa.cells[k] = Cell {
                            lo: L::splat_u(w.lo),
                            hi: L::splat_u(w.hi),
                        };
                    }
                }
                None => {
                    for n in nan.as_mut().iter_mut() {
                        *n = true;
                    }
                }
            }
            continue;
        }
        let mut frac = L::scratch(0.0f32);
        let mut lo = [L::scratch(0u32); 3];
        let mut hi = [L::scratch(0u32); 3];
        for (i, &u) in usr.iter().enumerate() {
            match split(u) {
                Some((c, f)) => {
                    frac.as_mut()[i] = f;
                    for k in first_offset..3 {
                        let w = words(c + k as i64 - 1, axis_period(a), words_mode);
                        lo[k].as_mut()[i] = w.lo;
                        hi[k].as_mut()[i] = w.hi;
                    }
                }
                None => nan.as_mut()[i] = true,
            }
        }
        pa.frac = L::load(frac.as_ref());
        for k in first_offset..3 {
            pa.cells[k] = Cell {
                lo: L::load_u(lo[k].as_ref()),
                hi: L::load_u(hi[k].as_ref()),
            };
        }
    }
    let ks = [L::scratch(0i64); D];
    let (v, mut g) = match &o.hasher {
        Hasher::Prime(h) => run_kernel::<L, _, D, GRAD>(kernel, o, h, &p, &ks, words_mode, cache),
        Hasher::Table(h) => {
            run_kernel::<L, _, D, GRAD>(kernel, o, h.as_ref(), &p, &ks, words_mode, cache)
        }
    };
    if GRAD {
        let f = L::splat(o.freq32);
        for ga in g.iter_mut() {
            *ga = *ga * f;
        }
    }
    (v, g)
}

/// A simplex octave's split of a batch, lane by lane ([`simplex::skewed_split`]): per axis the
/// skewed fraction and the words of the skewed cell (offset 0) and the next (+1), which is all
/// the simplex kernel reads, and the skewed cells themselves (for a tiling octave's exact
/// reduction, into `ks`, on the lane-by-lane path only). A lane that does not split is marked
/// in `nan`.
#[inline(always)]
fn simplex_split<L: Lane, const D: usize>(
    o: &Octave,
    us: &[L::Scratch<f64>; D],
    wm: Words,
    nan: &mut L::Scratch<bool>,
    ks: &mut [L::Scratch<i64>; D],
) -> [Axis<L>; D] {
    let vector_words = match wm {
        Words::Prime => true,
        Words::Table(m) => m.is_power_of_two(),
    };
    if L::N > 1
        && o.sk.g == 1 << simplex::SKEW_BITS
        && vector_words
        && let Some(p) = simplex_split_lanes::<L, D>(o, us, wm)
    {
        return p;
    }
    let mut frac = [L::scratch(0.0f32); D];
    let mut lo = [[L::scratch(0u32); 2]; D];
    let mut hi = [[L::scratch(0u32); 2]; D];
    for i in 0..L::N {
        let mut u = [0.0f64; D];
        for a in 0..D {
            u[a] = us[a].as_ref()[i];
        }
        let Some((k, fv)) = simplex::skewed_split::<D>(&u, &o.sk) else {
            nan.as_mut()[i] = true;
            continue;
        };
        for a in 0..D {
            frac[a].as_mut()[i] = fv[a];
            ks[a].as_mut()[i] = k[a];
            for e in 0..2 {
                let w = words(k[a] + e as i64, 0, wm);
                lo[a][e].as_mut()[i] = w.lo;
                hi[a][e].as_mut()[i] = w.hi;
            }
        }
    }
    let zero_cell = Cell {
        lo: L::splat_u(0),
        hi: L::splat_u(0),
    };
    let mut p = [Axis {
        frac: L::splat(0.0),
        cells: [zero_cell; 3],
    }; D];
    for (a, pa) in p.iter_mut().enumerate() {
        pa.frac = L::load(frac[a].as_ref());
        for e in 0..2 {
            pa.cells[e + 1] = Cell {
                lo: L::load_u(lo[a][e].as_ref()),
                hi: L::load_u(hi[a][e].as_ref()),
            };
        }
    }
    p
}

/// Below this bound on `|u_0| + ... + |u_{D-1}|` a batch's skewed split runs on all lanes at
/// once ([`simplex_split_lanes`]): every integer it forms is then exact in f64 and every
/// skewed cell `|k_a| < (1 + F) 2^50 + 3` is inside [`Lane::split`]'s range.
const SIMPLEX_LANES_MAX: f64 = 1_125_899_906_842_624.0; // 2^50

/// [`simplex::skewed_split`] on every lane at once, for the untiled skew `j / 2^25`, with the
/// integers held in f64 (lane-wise loops, which the compiler vectorises), exactly: with
/// `S = S_hi 2^25 + S_lo` (`S_hi = floor(S 2^-25)`), `j S_lo = q 2^25 + t` gives
/// `n = j S_hi + q` and the remainder `t`, every product below 2^53. The cell words then come
/// from [`Lane::split`] of the (whole) skewed cells. `None`, having changed nothing, when a
/// lane is not finite or beyond [`SIMPLEX_LANES_MAX`] (the caller splits lane by lane).
#[inline(always)]
fn simplex_split_lanes<L: Lane, const D: usize>(
    o: &Octave,
    us: &[L::Scratch<f64>; D],
    wm: Words,
) -> Option<[Axis<L>; D]> {
    let mut total = L::scratch(0.0f64);
    for ua in us.iter() {
        for (t, &u) in total.as_mut().iter_mut().zip(ua.as_ref()) {
            *t += u.abs();
        }
    }
    let mut ok = true;
    for &t in total.as_ref().iter() {
        ok &= t < SIMPLEX_LANES_MAX; // false for NaN
    }
    if !ok {
        return None;
    }
    // 1. The axis splits, as `lattice::split`: floor, the fraction rounded to f32, and a
    //    fraction that rounds up to 1 moved to the next cell.
    let mut cf = [L::scratch(0.0f64); D];
    let mut ff = [L::scratch(0.0f32); D];
    for a in 0..D {
        let (ua, ca, fa) = (us[a].as_ref(), cf[a].as_mut(), ff[a].as_mut());
        for i in 0..L::N {
            let c = ua[i].floor();
            let f = (ua[i] - c) as f32;
            let up = f >= 1.0;
            fa[i] = if up { 0.0 } else { f };
            ca[i] = if up { c + 1.0 } else { c };
        }
    }
    // 2. The skew of the cell sum, n and r.
    let j = o.sk.j as f64;
    const TWO25: f64 = (1u64 << simplex::SKEW_BITS) as f64;
    let mut nf = L::scratch(0.0f64);
    let mut rf = L::scratch(0.0f32);
    for i in 0..L::N {
        let mut s = 0.0f64;
        for ca in cf.iter() {
            s += ca.as_ref()[i];
        }
        let s_hi = (s * (1.0 / TWO25)).floor();
        let s_lo = s - s_hi * TWO25;
        let p = j * s_lo;
        let q = (p * (1.0 / TWO25)).floor();
        let t = p - q * TWO25;
        nf.as_mut()[i] = j * s_hi + q;
        rf.as_mut()[i] = ((t * 0.5).floor() * (1.0 / 16_777_216.0)) as f32;
    }
    // 3. The skewed fractions in f32, as `skewed_split` orders them.
    let r = L::load(rf.as_ref());
    let mut f = [L::splat(0.0); D];
    for (fa, s) in f.iter_mut().zip(ff.iter()) {
        *fa = L::load(s.as_ref());
    }
    let mut sigma = L::splat(0.0);
    for &fa in f.iter().skip(1) {
        sigma = sigma + fa;
    }
    sigma = sigma + f[0];
    let cs = L::splat(o.sk.c) * sigma;
    let zero_cell = Cell {
        lo: L::splat_u(0),
        hi: L::splat_u(0),
    };
    let mut p = [Axis {
        frac: L::splat(0.0),
        cells: [zero_cell; 3],
    }; D];
    for a in 0..D {
        let w = (f[a] + r) + cs;
        let ofl = L::floor(w);
        p[a].frac = w - ofl;
        let mut os = L::scratch(0.0f32);
        L::store(ofl, os.as_mut());
        // 4. The skewed cell `c_a + n + o_a`, a whole number below 2^51.
        let mut k = L::scratch(0.0f64);
        for i in 0..L::N {
            k.as_mut()[i] = cf[a].as_ref()[i] + nf.as_ref()[i] + os.as_ref()[i] as f64;
        }
        let (_, lo, hi) = L::split(&k)?;
        let c = neighbour_words::<L>(lo, hi, wm);
        p[a].cells[1] = c[1];
        p[a].cells[2] = c[2];
    }
    Some(p)
}

#[inline(always)]
fn run_kernel<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
    kernel: &KernelPlan,
    o: &Octave,
    h: &H,
    p: &[Axis<L>; D],
    ks: &[L::Scratch<i64>; D],
    w: Words,
    cache: Option<&mut CellCache<L, D>>,
) -> (L::F, [L::F; D]) {
    let zero = L::splat(0.0);
    match kernel {
        KernelPlan::White => (white::eval::<L, H, D>(h, p), [zero; D]),
        KernelPlan::Value(i) => value::eval::<L, H, D, GRAD>(*i, h, p),
        KernelPlan::Perlin {
            interp,
            grads,
            scale,
        } => perlin::eval::<L, H, D, GRAD>(*interp, grads, *scale, h, p),
        KernelPlan::Simplex { sp, grads } => {
            // Initialised only on the paths that hash (a cache hit needs no scratch).
            let hashes: [L::U; 16];
            let corners = match o.canon {
                None => match cache {
                    Some(c) => c.corners::<H>(h, grads, p),
                    // The scalar reference hashes all the cell's corners and selects among
                    // them: a second route to the same states that the SIMD backends (the
                    // vertices' corners only) are tested against.
                    None if L::N == 1 => {
                        hashes = corner_hashes::<L, H, D>(h, p);
                        Corners::Hashes(&hashes)
                    }
                    None => Corners::Lattice(uniform_hi::<L, D>(p)),
                },
                Some((j, g)) => {
                    let mut c = [L::scratch(0u32); 16];
                    for i in 0..L::N {
                        let mut k = [0i64; D];
                        for a in 0..D {
                            k[a] = ks[a].as_ref()[i];
                        }
                        let ci = canonical_corner_hashes::<H, D>(h, &k, j, g, &o.period, w);
                        for k in 0..(1 << D) {
                            c[k].as_mut()[i] = ci[k];
                        }
                    }
                    let mut lanes = [L::splat_u(0); 16];
                    for (l, ck) in lanes.iter_mut().zip(c.iter()) {
                        *l = L::load_u(ck.as_ref());
                    }
                    hashes = lanes;
                    Corners::Hashes(&hashes)
                }
            };
            simplex::eval::<L, H, D, GRAD>(sp, o.skew32, grads, h, corners, p)
        }
        KernelPlan::Cellular(cp) => (cellular::eval::<L, H, D>(cp, h, p), [zero; D]),
        KernelPlan::Sines => sines::eval::<L, D, GRAD>(o.sines.as_ref().expect("sines plan"), p),
        KernelPlan::Perlin2002 | KernelPlan::Gustavson2005 => unreachable!("handled before split"),
    }
}

/// Corner hashes of the tiling simplex cell `base`: each corner reduced modulo the period
/// lattice first ([`simplex::canonical_cell`]), then hashed innermost axis first.
fn canonical_corner_hashes<H: LatticeHash, const D: usize>(
    h: &H,
    base: &[i64; D],
    j: u64,
    g: u64,
    period: &[u64; 4],
    w: Words,
) -> [u32; 16] {
    let mut out = [0u32; 16];
    for (c, o) in out.iter_mut().enumerate().take(1 << D) {
        let k: [i64; D] = core::array::from_fn(|a| base[a] + ((c >> a) & 1) as i64);
        let r = simplex::canonical_cell(&k, j, g, &period[..D]);
        let mut s = h.start::<Scalar>();
        for a in (0..D).rev() {
            s = h.step::<Scalar>(s, words(r[a], 0, w));
        }
        *o = s;
    }
    out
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

/// Apply the warp to a batch in place; returns the Jacobian d x' / d x (identity when not
/// `GRAD`).
#[inline(always)]
fn warp<L: Lane, const D: usize, const GRAD: bool>(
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

/// Map a value (and gradient) from one range to another: unit -> signed is `2v - 1`,
/// signed -> unit is `0.5v + 0.5`.
#[inline(always)]
fn to_range<L: Lane, const D: usize, const GRAD: bool>(
    from: OutputRange,
    to: OutputRange,
    v: L::F,
    mut g: [L::F; D],
) -> (L::F, [L::F; D]) {
    let (k, c) = match (from, to) {
        (OutputRange::Unit, OutputRange::Signed) => (2.0f32, -1.0f32),
        (OutputRange::Signed, OutputRange::Unit) => (0.5, 0.5),
        _ => return (v, g),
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
