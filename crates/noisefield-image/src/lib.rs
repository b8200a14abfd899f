//! # noisefield-image
//!
//! What turns a noisefield fill into pictures and files, shared by every front end (the CLI,
//! the Python package, the web package), so a field saved from any of them is the same bytes:
//!
//! * [`color`]: colour gradients (the lecture's sky, terrain and others), hillshading and
//!   normal maps, computed with the core's own sine so the bytes do not depend on the platform.
//! * [`output`]: the encoders (8- and 16-bit PNG, float32 EXR and TIFF, RAW16, NPY) and
//!   [`output::write_bytes`], which writes a file whole or not at all.
//!
//! The core (`noisefield`) does no I/O and no colour; this crate does no noise.

#![warn(missing_docs)]

pub mod color;
pub mod output;
