//! Regular grids of sample points, and regions of them.
//!
//! A grid has, per axis, an origin, a step and a count; sample `i` on axis `a` is at
//! `origin[a] + (start[a] + i) * step[a]`, computed in f64 exactly in that order. `start` is the
//! offset of this (sub-)grid inside the grid it was cut from: a region carries the parent's
//! origin and step and only moves `start`, so a region's samples are the *same f64 numbers* as
//! the parent's, and a fill of any region equals the matching part of the whole fill bit for
//! bit. Callers may therefore split work into tiles, rows or chunks in any way.
//!
//! Memory order of a fill: row-major with x fastest,
//! `out[((i3 * n2 + i2) * n1 + i1) * n0 + i0]` (for 2D: `out[y * width + x]`).

use crate::error::Error;

/// The most samples one grid may have (2^40); larger requests are refused with their size.
pub const MAX_SAMPLES: u64 = 1 << 40;

/// A regular grid of sample points, or a region of one (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    dims: usize,
    origin: [f64; 4],
    step: [f64; 4],
    start: [u64; 4],
    shape: [usize; 4],
}

impl Grid {
    /// A grid of `shape` samples (x first: `[width]`, `[width, height]`, `[w, h, depth]`,
    /// `[w, h, d, time]`) at origin 0 with step 1 on every axis.
    pub fn new(shape: &[usize]) -> Result<Self, Error> {
        let dims = shape.len();
        if !(1..=4).contains(&dims) {
            return Err(Error::argument(
                "shape",
                format!("has {dims} axes; allowed 1 to 4"),
            ));
        }
        let mut s = [1usize; 4];
        s[..dims].copy_from_slice(shape);
        let g = Grid {
            dims,
            origin: [0.0; 4],
            step: [1.0; 4],
            start: [0; 4],
            shape: s,
        };
        g.checked_len()?;
        Ok(g)
    }

    /// Set the origin (one value per axis, finite).
    pub fn with_origin(mut self, origin: &[f64]) -> Result<Self, Error> {
        self.check_axes("origin", origin.len())?;
        for (a, &o) in origin.iter().enumerate() {
            if !o.is_finite() {
                return Err(Error::argument(
                    format!("origin[{a}]"),
                    format!("is {o}; allowed any finite number"),
                ));
            }
            self.origin[a] = o;
        }
        Ok(self)
    }

    /// Set the step between samples (one value per axis, finite; negative flips the axis).
    pub fn with_step(mut self, step: &[f64]) -> Result<Self, Error> {
        self.check_axes("step", step.len())?;
        for (a, &s) in step.iter().enumerate() {
            if !s.is_finite() {
                return Err(Error::argument(
                    format!("step[{a}]"),
                    format!("is {s}; allowed any finite number"),
                ));
            }
            self.step[a] = s;
        }
        Ok(self)
    }

    /// The sub-grid of `shape` samples starting at sample `start` of this grid.
    pub fn region(&self, start: &[usize], shape: &[usize]) -> Result<Self, Error> {
        self.check_axes("start", start.len())?;
        self.check_axes("shape", shape.len())?;
        let mut g = self.clone();
        for a in 0..self.dims {
            if start[a]
                .checked_add(shape[a])
                .is_none_or(|end| end > self.shape[a])
            {
                return Err(Error::argument(
                    "start",
                    format!(
                        "axis {a}: samples {}..{} do not lie inside the grid's 0..{}",
                        start[a],
                        start[a].saturating_add(shape[a]),
                        self.shape[a]
                    ),
                ));
            }
            g.start[a] = self.start[a] + start[a] as u64;
            g.shape[a] = shape[a];
        }
        Ok(g)
    }

    /// Number of axes (1 to 4).
    pub fn dims(&self) -> usize {
        self.dims
    }
    /// Samples per axis, x first.
    pub fn shape(&self) -> &[usize] {
        &self.shape[..self.dims]
    }
    /// Origin per axis.
    pub fn origin(&self) -> &[f64] {
        &self.origin[..self.dims]
    }
    /// Step per axis.
    pub fn step(&self) -> &[f64] {
        &self.step[..self.dims]
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }
    /// Whether the grid has no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Coordinate of sample `i` along axis `a`: `origin + (start + i) * step`.
    #[inline(always)]
    pub fn coord(&self, a: usize, i: usize) -> f64 {
        self.origin[a] + (self.start[a] + i as u64) as f64 * self.step[a]
    }

    /// The outer coordinates (axes 1..D) of row `r` (rows counted in output order, axis 1
    /// fastest); axis 0's entry is 0.
    pub(crate) fn row_coords<const D: usize>(&self, r: usize) -> [f64; D] {
        let mut x = [0.0f64; D];
        let mut rest = r;
        for (a, xa) in x.iter_mut().enumerate().skip(1) {
            *xa = self.coord(a, rest % self.shape[a]);
            rest /= self.shape[a];
        }
        x
    }

    fn checked_len(&self) -> Result<usize, Error> {
        let mut n: u64 = 1;
        for &s in &self.shape {
            n = n.saturating_mul(s as u64);
        }
        if n > MAX_SAMPLES {
            return Err(Error::argument(
                "shape",
                format!(
                    "{:?} has {n} samples ({} GiB as float32); at most 2^40 samples per grid",
                    self.shape(),
                    n.saturating_mul(4) >> 30
                ),
            ));
        }
        Ok(n as usize)
    }

    fn check_axes(&self, name: &str, n: usize) -> Result<(), Error> {
        if n != self.dims {
            return Err(Error::argument(
                name,
                format!("has {n} values; this grid has {} axes", self.dims),
            ));
        }
        Ok(())
    }
}
