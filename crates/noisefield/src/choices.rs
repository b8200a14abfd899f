//! The recipe's vocabulary: every fixed-choice key's choices and the registry of noise kinds,
//! each named once.
//!
//! A leaf of the core's imports: [`crate::params`] (which lists the names in the parameter
//! table), [`crate::recipe`] (which holds the values) and [`crate::kinds`] (whose kernels read
//! them, and whose `KernelPlan` the registry also generates) all import this module, and it
//! imports none of them. The enums are re-exported from [`crate::recipe`] and the crate root.

use serde::{Deserialize, Serialize};

/// Declares a recipe enum whose choices are named once: the variants with their recipe names,
/// `ALL`, `NAMES` and `name()`, and serde by those names.
macro_rules! choices {
    (
        $(#[$meta:meta])*
        pub enum $name:ident {
            $( $(#[$vmeta:meta])* $variant:ident = $text:literal, )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        pub enum $name {
            $( $(#[$vmeta])* #[serde(rename = $text)] $variant, )*
        }

        impl $name {
            /// Every choice, in declaration order.
            pub const ALL: [Self; [$(Self::$variant),*].len()] = [$(Self::$variant),*];
            /// Every choice's recipe name, in declaration order.
            pub const NAMES: [&'static str; Self::ALL.len()] = [$($text),*];
            /// The recipe name.
            pub const fn name(self) -> &'static str {
                match self {
                    $( Self::$variant => $text, )*
                }
            }
        }
    };
}

/// The registry: every noise kind once, with its [`Kind`] variant, recipe name, kernel type (a
/// module of [`crate::kinds`]) and one-sentence summary, then the reference-compatibility
/// kernels ([`Compat`]). `registry!(callback)` hands the list to a macro: here
/// `declare_kinds` makes [`Kind`]; in [`crate::kinds`], `kernel_plans` makes the driver's
/// `KernelPlan` and its one dispatch. The kernel types are only named as tokens here and
/// resolved where the callback expands, in `kinds`.
macro_rules! registry {
    ($callback:ident) => {
        $callback! {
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
    };
}
pub(crate) use registry;

/// Makes [`Kind`] from the registry.
macro_rules! declare_kinds {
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
    };
}

registry!(declare_kinds);

choices! {
    /// How lattice cells are turned into random numbers (see [`crate::hash`]).
    #[derive(Default)]
    pub enum HashMode {
        /// 64-bit integer hash of the full cell; aperiodic. The default.
        #[default]
        Prime = "prime",
        /// The lecture's `hashTable` + `noiseTable`; periodic with the table size.
        Table = "table",
    }
}

choices! {
    /// Interpolation between lattice points (see [`crate::interp`]).
    #[derive(Default)]
    pub enum Interp {
        /// Straight lines: C0, spiky.
        Lerp = "lerp",
        /// The lecture's S-curve 3t^2 - 2t^3: C1, zero slope at lattice points.
        Smerp = "smerp",
        /// Perlin's 6t^5 - 15t^4 + 10t^3: C2. The default.
        #[default]
        Quintic = "quintic",
        /// (1 - cos(pi t)) / 2 with the project's own cosine: C1.
        Cosine = "cosine",
    }
}

choices! {
    /// The output range every kind guarantees.
    #[derive(Default)]
    pub enum OutputRange {
        /// [-1, 1]. The default.
        #[default]
        Signed = "signed",
        /// [0, 1], the lecture's.
        Unit = "unit",
    }
}

choices! {
    /// Fractal sums of octaves (see [`crate::fractal`]).
    #[derive(Default)]
    pub enum FractalKind {
        /// Fractal Brownian motion, the lecture's pink noise: sum of gain^i * noise(lacunarity^i x).
        #[default]
        Fbm = "fbm",
        /// Ridged multifractal: sharp crests from (1 - |noise|)^2 with octave feedback.
        Ridged = "ridged",
        /// fBm of 2|noise| - 1: puffy, billowing shapes.
        Billow = "billow",
        /// Perlin's turbulence: fBm of |noise|.
        Turbulence = "turbulence",
        /// Musgrave's hybrid multifractal: rough peaks, smooth valleys.
        Hybrid = "hybrid",
    }
}

choices! {
    /// Distance metric of the cellular kind.
    #[derive(Default)]
    pub enum Metric {
        /// Straight-line distance.
        #[default]
        Euclidean = "euclidean",
        /// Sum of absolute differences: diamond-shaped cells.
        Manhattan = "manhattan",
        /// Largest absolute difference: square-ish cells.
        Chebyshev = "chebyshev",
    }
}

choices! {
    /// What the cellular kind returns.
    #[derive(Default)]
    pub enum CellularReturn {
        /// Distance to the nearest feature point.
        #[default]
        F1 = "f1",
        /// Distance to the second nearest.
        F2 = "f2",
        /// F2 - F1: cell borders.
        F2MinusF1 = "f2-f1",
        /// The random value of the nearest feature point's cell: flat Voronoi cells.
        Cell = "cell",
    }
}

choices! {
    /// Reference implementations a recipe can reproduce instead of the project's own definition.
    pub enum Compat {
        /// Ken Perlin's Improved Noise (2002) reference: 3D perlin only.
        Perlin2002 = "perlin2002",
        /// Stefan Gustavson's "Simplex noise demystified" (2005) reference: 2D and 3D simplex only.
        Gustavson2005 = "gustavson2005",
    }
}
