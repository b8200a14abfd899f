//! # noisefield
//!
//! Deterministic procedural noise: every kind in 1D to 4D, exact far from the origin, tileable
//! with any integer period through fractals and warp, with analytic gradients, and the same
//! float32 bits from every backend, thread count, chunking and language.
//!
//! ```
//! use noisefield::{Field, Grid};
//! let field = Field::from_json(r#"{"kind": "perlin", "dims": 2, "seed": 7,
//!     "wavelength": 64, "fractal": {"type": "fbm", "octaves": 6}}"#).unwrap();
//! let grid = Grid::new(&[256, 128]).unwrap();          // 256 wide, 128 high, step 1
//! let mut out = vec![0.0f32; grid.len()];
//! field.fill_grid(&grid, &mut out).unwrap();          // out[y * 256 + x]
//! assert!(out.iter().all(|v| (-1.0..=1.0).contains(v)));
//! ```
//!
//! The layout follows the architecture (see `docs/ARCHITECTURE.md`):
//! [`recipe`] describes a field, in the names of [`choices`] and the keys of [`params`];
//! [`field`] compiles it and drives the kernels; [`kinds`] holds one module per kind behind one
//! trait, listed once in the registry ([`choices`]); [`fractal`]
//! sums octaves; [`hash`] and [`interp`] are the lecture's building blocks; [`lanes`] is the
//! abstraction every kernel is written over; [`detmath`] holds the project's own sine, exp2
//! and log2. The crate does no I/O and starts no threads.

// Kernels are written `a = a + b * c` rather than `a += b * c`: the same text works over lane
// types (which have no compound assignment) and shows the rounding order at a glance.
#![allow(clippy::assign_op_pattern)]
#![warn(missing_docs)]

pub mod choices;
pub mod detmath;
pub mod error;
pub mod field;
pub mod fractal;
pub mod grid;
pub mod hash;
pub mod interp;
pub mod kinds;
pub mod lanes;
pub mod lattice;
pub mod params;
pub mod recipe;
pub mod simd;

pub use error::Error;
pub use field::Field;
pub use grid::Grid;
pub use recipe::{
    CellularOptions, CellularReturn, Compat, Fractal, FractalKind, HashMode, Interp, Kind, Metric,
    OutputRange, Recipe, SinesOptions, TableOptions, Warp,
};

/// The crate version, for `info` commands.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
