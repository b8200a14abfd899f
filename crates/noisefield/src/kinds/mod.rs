//! The noise kinds, one module each, behind one trait, listed once in the registry.
//!
//! Each kind implements the crate's `Kernel` trait: how it is compiled from its part of the
//! recipe, its native range, whether it has an analytic gradient, and its evaluation of one
//! octave over a batch of lanes. The per-point driver ([`crate::field`]) is generic over the
//! trait: it scales the coordinates to the octave's lattice, calls the kernel, sums the octaves
//! with the fractal, warps and maps the range, without naming a kind. Two parts still match on
//! kinds: the grid row form (`field::rows`: value, perlin, cellular and simplex) and the
//! per-octave data of sines (its waves) and simplex (its skew), made in `field::compile_layer`.
//!
//! Adding a kind: its module here with a `Kernel` impl and its doc section, one line in the
//! registry below (which also makes it a [`Kind`] of the recipe, with its name), and its vectors
//! (`noisefield-vectors` generates them for every registered kind; the property and backend
//! tests iterate [`Kind::ALL`]).
//!
//! **Code size.** Each kernel is compiled once per lane type, dimension, hash mode it reads and
//! gradient flag it supports, each copy a function of its own ([`crate::lanes::Lane::outline`]):
//! a kind without a gradient (`Kernel::GRADIENT`) gets no gradient copies, and one that reads
//! no hash (`Kernel::HASHED`) one copy for both hash modes.

pub mod cellular;
pub mod compat;
pub mod perlin;
pub mod simplex;
pub mod sines;
pub mod value;
pub mod value_cubic;
pub mod white;

use crate::error::Error;
use crate::hash::{Hasher, LatticeHash};
use crate::lanes::Lane;
use crate::lattice::{Axis, Words};
use crate::recipe::{
    CellularOptions, Compat, Fractal, HashMode, Interp, OutputRange, SinesOptions, TableOptions,
};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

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

/// One octave: its frequency, amplitude, hash and period, and the per-octave data of the kinds
/// that have some (sines' waves, simplex's skew).
#[derive(Clone, Debug)]
pub(crate) struct Octave {
    /// Lattice cells per input unit.
    pub(crate) freq: f64,
    pub(crate) freq32: f32,
    pub(crate) amp: f32,
    pub(crate) hasher: Hasher,
    /// Period in lattice cells per axis (0: none).
    pub(crate) period: [u64; 4],
    pub(crate) sines: Option<Arc<sines::SinesPlan>>,
    /// Simplex: the skew (F as float32, or the tiling skew j/g) as a fraction.
    pub(crate) sk: simplex::Skew,
    /// Simplex on a tiling field: `(j, g)` of the skew, for the exact vertex reduction.
    pub(crate) canon: Option<(u64, u64)>,
}

/// One noise kind's compiled form and its per-octave evaluation.
pub(crate) trait Kernel: Clone + core::fmt::Debug + Send + Sync + 'static {
    /// Whether the kind has an analytic gradient (the driver compiles gradient copies only
    /// for these).
    const GRADIENT: bool;
    /// Whether the kind reads the lattice hash; one that does not is compiled for one hash mode.
    const HASHED: bool = true;
    /// Whether the driver clamps the field to its range (removing the last rounding of a
    /// bounded kernel); the reference kernels of `compat` are left as their references give
    /// them, which can pass the range (Improved Noise reaches about 1.036).
    const CLAMPED: bool = true;

    /// Compile the kind's part of a layer (the main field or a warp component).
    fn compile(spec: &LayerSpec) -> Result<Self, Error>;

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
    /// The octave (frequency, hash, period, per-octave data).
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

/// Generic code run on the kernel of a layer, whatever its kind ([`KernelPlan::with`]).
pub(crate) trait KernelFn {
    /// What `call` returns.
    type Output;
    /// Run with the layer's kernel.
    fn call<K: Kernel>(self, kernel: &K) -> Self::Output;
}

/// The registry: every kind's recipe name, its [`Kind`] variant and its kernel type, and the
/// reference-compatibility kernels. Generates [`Kind`] (with [`Kind::ALL`] and [`Kind::name`])
/// and the driver's `KernelPlan` with its one dispatch, [`KernelPlan::with`].
macro_rules! registry {
    (
        kinds { $( $variant:ident = $name:literal => $kernel:ty, $summary:literal; )* }
        compat { $( $cvariant:ident => $ckernel:ty, )* }
    ) => {
        /// The noise kinds. Each lives in its own module of [`crate::kinds`] and works in 1D to 4D.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum Kind {
            $( #[doc = $summary] #[serde(rename = $name)] $variant, )*
        }

        impl Kind {
            /// Every kind, in registry (and documentation) order.
            pub const ALL: [Kind; [$(Kind::$variant),*].len()] = [$(Kind::$variant),*];
            /// Every kind's recipe name, in registry order.
            pub const NAMES: [&'static str; Self::ALL.len()] = [$($name),*];
            /// The recipe name.
            pub const fn name(self) -> &'static str {
                match self {
                    $( Kind::$variant => $name, )*
                }
            }
            /// One sentence on what the kind is (the schema's and `--help`'s description).
            pub const fn summary(self) -> &'static str {
                match self {
                    $( Kind::$variant => $summary, )*
                }
            }
        }

        /// A layer's compiled kernel: one variant per registered kernel.
        #[derive(Clone, Debug)]
        pub(crate) enum KernelPlan {
            $( $variant($kernel), )*
            $( $cvariant($ckernel), )*
        }

        impl KernelPlan {
            /// Compile the kernel a layer's settings name.
            pub(crate) fn compile(spec: &LayerSpec) -> Result<KernelPlan, Error> {
                use crate::recipe::Compat;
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
        }
    };
}

registry! {
    kinds {
        White = "white" => white::White,
            "The lattice value of the cell containing the point: white noise on the lattice.";
        Value = "value" => value::Value,
            "Lattice (value) noise: random values at lattice points, interpolated.";
        ValueCubic = "value-cubic" => value_cubic::ValueCubic,
            "Cubic value noise: lattice values through Catmull-Rom splines over 4 points per axis.";
        Perlin = "perlin" => perlin::Perlin,
            "Gradient noise: random gradients at lattice points, interpolated dot products.";
        Simplex = "simplex" => simplex::Simplex,
            "Simplex noise: radial kernels on the simplices of a skewed lattice.";
        Cellular = "cellular" => cellular::CellularPlan,
            "Worley noise: distances to random feature points, one per cell.";
        Sines = "sines" => sines::Sines,
            "A sum of sine waves with random directions and phases, amplitude proportional to wavelength^exponent.";
    }
    compat {
        Perlin2002 => compat::Perlin2002,
        Gustavson2005 => compat::Gustavson2005,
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
