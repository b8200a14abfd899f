//! The noise kinds, one module each, behind one trait, listed once in the registry.
//!
//! Each kind implements the crate's `Kernel` trait: how it is compiled from its part of the
//! recipe and its data per octave (`Kernel::prepare`), its native range, whether it has an
//! analytic gradient or a batch cache, its evaluation of one octave over a batch of lanes, and
//! which grid row form it fits (`Kernel::row_form`, optional). The driver ([`crate::field`])
//! is generic over the trait: it compiles the octaves, scales the coordinates to each
//! octave's lattice, calls the kernel, sums the octaves with the fractal, warps and maps the
//! range, without naming a kind; the grid fast path (`field::rows`) works from the row form,
//! which names a lattice shape (interpolated values, interpolated gradients, feature points,
//! the skewed simplex lattice), not a kind.
//!
//! Adding a kind: its module here with a `Kernel` impl and its doc section, one line in the
//! registry ([`crate::choices`], which also makes it a [`Kind`] of the recipe, with its name),
//! and its vectors
//! (`noisefield-vectors` generates them for every registered kind; the property and backend
//! tests iterate [`Kind::ALL`]).
//!
//! **Code size.** Each kernel is compiled once per lane type, dimension, hash mode it reads and
//! gradient flag it supports, each copy a function of its own ([`crate::lanes::Lane::outline`]):
//! a kind without a gradient (`Kernel::GRADIENT`) gets no gradient copies, one that reads
//! no hash (`Kernel::HASHED`) one copy for both hash modes, and one whose hashing part is a
//! [`crate::hash::HashFn`] (`Kernel::HASH_PER_BATCH`) one copy that matches the mode once per
//! batch.

pub mod cellular;
pub mod compat;
pub mod perlin;
pub mod simplex;
pub mod sines;
pub mod value;
pub mod value_cubic;
pub mod white;

pub use crate::choices::Kind;
use crate::choices::{Compat, HashMode, Interp, OutputRange};
use crate::error::Error;
use crate::hash::{Hasher, LatticeHash};
use crate::lanes::Lane;
use crate::lattice::{Axis, Words};
use crate::recipe::{CellularOptions, Fractal, SinesOptions, TableOptions};

/// The settings a layer is compiled from (the main field and warp components share this path).
pub(crate) struct LayerSpec<'a> {
    pub(crate) kind: Kind,
    pub(crate) dims: usize,
    pub(crate) seed: u64,
    pub(crate) hash: HashMode,
    pub(crate) table: Option<&'a TableOptions>,
    pub(crate) interp: Interp,
    pub(crate) frequency: f64,
    pub(crate) fractal: Option<Fractal>,
    pub(crate) period: Option<Vec<u64>>,
    pub(crate) cellular: Option<&'a CellularOptions>,
    pub(crate) sines: Option<&'a SinesOptions>,
    pub(crate) compat: Option<Compat>,
    /// Key prefix for error messages ("" or "warp.").
    pub(crate) key: &'a str,
}

/// One octave, whatever the kind: its place in the layer, seed, frequency, amplitude, hash and
/// period. A kind's own data per octave (sines' waves, simplex's skew) is in its kernel, made
/// by [`Kernel::prepare`] and indexed by `index`.
#[derive(Clone, Debug)]
pub(crate) struct Octave {
    /// The octave's place in its layer, 0 for the coarsest.
    pub(crate) index: usize,
    /// The octave's seed: the layer's plus `index * fractal.seed_offset`, wrapping.
    pub(crate) seed: u64,
    /// Lattice cells per input unit.
    pub(crate) freq: f64,
    pub(crate) freq32: f32,
    pub(crate) amp: f32,
    pub(crate) hasher: Hasher,
    /// Period in lattice cells per axis (0: none).
    pub(crate) period: [u64; 4],
}

/// One noise kind's compiled form and its per-octave evaluation.
pub(crate) trait Kernel: Clone + core::fmt::Debug + Send + Sync + 'static {
    /// Whether the kind has an analytic gradient (the driver compiles gradient copies only
    /// for these).
    const GRADIENT: bool;
    /// Whether the kind reads the lattice hash; one that does not is compiled for one hash mode.
    const HASHED: bool = true;
    /// Whether the per-point octave is compiled once for both hash modes, as `H = Hasher`: the
    /// kernel does its hashing inside [`LatticeHash::with`] ([`crate::hash::HashFn`]), so the
    /// mode is matched once per batch and only the hashing part has a copy per mode. Grid
    /// rows are compiled per mode either way. It pays where the hashing part hands on little
    /// (value's corner values, one value for white and cellular); perlin's corner gradients
    /// and simplex's kernel cost 3-10% more instructions per point that way, from the values
    /// merged across the branch (docs/PERFORMANCE.md, "Tried and not kept").
    const HASH_PER_BATCH: bool = false;
    /// Whether the driver clamps the field to its range (removing the last rounding of a
    /// bounded kernel); the reference kernels of `compat` are left as their references give
    /// them, which can pass the range (Improved Noise reaches about 1.036).
    const CLAMPED: bool = true;

    /// Whether the kind keeps a cache per octave and batch stream on SIMD backends
    /// ([`Batch::cache`]; simplex's corner gradients of the last cell).
    const BATCH_CACHE: bool = false;

    /// Compile the kind's part of a layer (the main field or a warp component).
    fn compile(spec: &LayerSpec) -> Result<Self, Error>;

    /// Derive the kind's data per octave once the layer's octaves are known (their seeds,
    /// frequencies and periods): sines draws each octave's waves, simplex finds each octave's
    /// skew. A kind may refuse an octave here (sines' period limit). Most kinds have none.
    fn prepare(&mut self, _spec: &LayerSpec, _octaves: &[Octave]) -> Result<(), Error> {
        Ok(())
    }

    /// The grid row form the kind fits ([`RowForm`]), if any; a kind without one is filled
    /// per point on grids too.
    fn row_form(&self) -> Option<RowForm<'_>> {
        None
    }

    /// The range of one octave's output: [`OutputRange::Unit`] or [`OutputRange::Signed`].
    const NATIVE: OutputRange;

    /// One octave over a batch ([`Batch`]): the value in the native range and, with `GRAD`, the
    /// gradient with respect to the lattice coordinates (the driver applies the frequency).
    fn octave<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
        &self,
        b: Batch<'_, L, H, D>,
    ) -> (L::F, [L::F; D]);
}

/// What a kernel receives for one octave and batch.
pub(crate) struct Batch<'a, L: Lane, H, const D: usize> {
    /// The octave (index, seed, frequency, hash, period).
    pub o: &'a Octave,
    /// The octave's hash.
    pub h: &'a H,
    /// `u[a]`: the lattice coordinates (input times the octave's frequency) of axis `a`, per lane.
    pub u: &'a [L::Scratch<f64>; D],
    /// Lanes that cannot be evaluated (beyond 2^52 cells, NaN) are marked here.
    pub nan: &'a mut L::Scratch<bool>,
    /// The octave's batch cache, on SIMD backends for kinds that use one (simplex).
    pub cache: Option<&'a mut simplex::CellCache<L, D>>,
}

impl<L: Lane, H, const D: usize> Batch<'_, L, H, D> {
    /// Split the coordinates axis by axis for the lattice kinds (everything but simplex, which
    /// splits its skewed lattice): per axis the fraction and the hash words of the cells at
    /// offsets `first - 1 ..= 1` (`first` 0 for kinds that read the cell before, 1 otherwise),
    /// wrapped by the octave's period ([`crate::lattice::split_axes`]).
    #[inline(always)]
    pub(crate) fn split(&mut self, first: usize) -> [Axis<L>; D] {
        self.split_with(self.u, first, words_mode(self.o))
    }

    /// [`split`](Self::split) of other coordinates `u`, with the given cell words.
    #[inline(always)]
    pub(crate) fn split_with(
        &mut self,
        u: &[L::Scratch<f64>; D],
        first: usize,
        words: Words,
    ) -> [Axis<L>; D] {
        crate::lattice::split_axes::<L, D>(u, &self.o.period, self.nan, first, words)
    }
}

/// The grid row forms of the driver (`field::rows`): how an octave is computed along a grid
/// row from tables its samples share. A kernel names the one it fits ([`Kernel::row_form`]);
/// each form is the row machinery of one lattice shape, which the kernels of that shape reuse.
#[derive(Clone, Copy, Debug)]
pub(crate) enum RowForm<'a> {
    /// Interpolated lattice values, axis 0 last: per x-line the outer blend
    /// ([`value::line`]).
    Value(&'a value::Value),
    /// Interpolated lattice gradients, axis 0 last: per x-line `P` and `Q` ([`perlin::line`]).
    Perlin(&'a perlin::Perlin),
    /// Feature points in the 3^D neighbour cells, axis 0 last: per outer neighbour and x cell
    /// the axis-0 jitter, the outer metric and the cell value ([`cellular::feature_outer`]).
    Cellular(&'a cellular::CellularPlan),
    /// The skewed simplex lattice: the integer skew split into a part per x sample and a part
    /// per row ([`simplex::skewed_split`]).
    Simplex(&'a simplex::Simplex),
}

/// Generic code run on the kernel of a layer, whatever its kind ([`KernelPlan::with`]).
pub(crate) trait KernelFn {
    /// What `call` returns.
    type Output;
    /// Run with the layer's kernel.
    fn call<K: Kernel>(self, kernel: &K) -> Self::Output;
}

/// Makes the driver's `KernelPlan` (one variant per registered kernel) and its one dispatch,
/// [`KernelPlan::with`], from the registry ([`crate::choices`]).
macro_rules! kernel_plans {
    (
        kinds { $( $variant:ident = $name:literal => $kernel:ty, $summary:literal; )* }
        compat { $( $cvariant:ident => $ckernel:ty, )* }
    ) => {
        /// A layer's compiled kernel: one variant per registered kernel.
        #[derive(Clone, Debug)]
        pub(crate) enum KernelPlan {
            $( $variant($kernel), )*
            $( $cvariant($ckernel), )*
        }

        impl KernelPlan {
            /// Compile the kernel a layer's settings name.
            pub(crate) fn compile(spec: &LayerSpec) -> Result<KernelPlan, Error> {
                Ok(match (spec.compat, spec.kind) {
                    $( (Some(Compat::$cvariant), _) => KernelPlan::$cvariant(<$ckernel>::compile(spec)?), )*
                    $( (None, Kind::$variant) => KernelPlan::$variant(<$kernel>::compile(spec)?), )*
                })
            }

            /// Run `f` with the kernel as its own type: the one place that matches on kinds.
            #[inline(always)]
            pub(crate) fn with<F: KernelFn>(&self, f: F) -> F::Output {
                match self {
                    $( KernelPlan::$variant(k) => f.call(k), )*
                    $( KernelPlan::$cvariant(k) => f.call(k), )*
                }
            }

            /// [`Kernel::row_form`] of the kernel.
            pub(crate) fn row_form(&self) -> Option<RowForm<'_>> {
                match self {
                    $( KernelPlan::$variant(k) => k.row_form(), )*
                    $( KernelPlan::$cvariant(k) => k.row_form(), )*
                }
            }

            /// [`Kernel::prepare`] of the kernel.
            pub(crate) fn prepare(&mut self, spec: &LayerSpec, octaves: &[Octave]) -> Result<(), Error> {
                match self {
                    $( KernelPlan::$variant(k) => k.prepare(spec, octaves), )*
                    $( KernelPlan::$cvariant(k) => k.prepare(spec, octaves), )*
                }
            }
        }
    };
}

crate::choices::registry!(kernel_plans);

/// The kernel's constants and row form, read once per layer.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Traits {
    /// [`Kernel::NATIVE`].
    pub(crate) native: OutputRange,
    /// [`Kernel::CLAMPED`].
    pub(crate) clamped: bool,
    /// [`Kernel::GRADIENT`].
    pub(crate) gradient: bool,
    /// [`Kernel::BATCH_CACHE`].
    pub(crate) batch_cache: bool,
}

impl KernelPlan {
    /// The kernel's constants.
    pub(crate) fn traits(&self) -> Traits {
        struct Get;
        impl KernelFn for Get {
            type Output = Traits;
            fn call<K: Kernel>(self, _: &K) -> Traits {
                Traits {
                    native: K::NATIVE,
                    clamped: K::CLAMPED,
                    gradient: K::GRADIENT,
                    batch_cache: K::BATCH_CACHE,
                }
            }
        }
        self.with(Get)
    }
}

/// The hash words a kernel reads for this octave: the table's cell words for a table hash,
/// the full 64-bit cell otherwise.
#[inline(always)]
pub(crate) fn words_mode(o: &Octave) -> Words {
    match &o.hasher {
        crate::hash::Hasher::Table(t) => Words::Table(t.size()),
        crate::hash::Hasher::Prime(_) => Words::Prime,
    }
}
