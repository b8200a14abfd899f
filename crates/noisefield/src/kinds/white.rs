//! White noise on the lattice: the lecture's `latticeNoise`, held constant over each cell.
//!
//! `white(p) = unit(hash(floor(p)))`: every lattice cell gets an independent value, so sampling
//! with one cell per pixel gives the lecture's first figure (white noise). With the table hash
//! and n = 8 this is exactly `noiseTable[hashTable[x % n]]`.
//!
//! * Native range: unit [0, 1], endpoints reachable.
//! * Domain: any finite point. Period: none (prime hash); `m` cells (table hash); `period` if set.
//! * Cost: D hash steps. Gradient: zero (piecewise constant).

use crate::error::Error;
use crate::hash::{HashFn, LatticeHash};
use crate::kinds::LayerSpec;
use crate::kinds::{Batch, Kernel};
use crate::lanes::Lane;
use crate::lattice::Axis;
use crate::recipe::OutputRange;

/// The lattice value of the point's cell, in [0, 1]. Cost: D hash steps.
#[inline(always)]
pub fn eval<L: Lane, H: LatticeHash, const D: usize>(h: &H, p: &[Axis<L>; D]) -> L::F {
    let mut s = h.start::<L>();
    for a in (0..D).rev() {
        s = h.step::<L>(s, p[a].cell(0));
    }
    h.unit::<L>(s)
}

/// [`eval`] as the hashing part of the octave (all of it but the split).
struct CellValue<'a, L: Lane, const D: usize> {
    p: &'a [Axis<L>; D],
}

impl<L: Lane, const D: usize> HashFn for CellValue<'_, L, D> {
    type Output = L::F;
    #[inline(always)]
    fn call<H: LatticeHash>(self, h: &H) -> L::F {
        eval::<L, H, D>(h, self.p)
    }
}

/// White noise's compiled form: nothing beyond the octave's hash.
#[derive(Clone, Copy, Debug)]
pub struct White;

impl Kernel for White {
    /// Zero: the field is constant over each cell.
    const GRADIENT: bool = true;
    const HASH_PER_BATCH: bool = true;

    fn compile(_: &LayerSpec) -> Result<Self, Error> {
        Ok(White)
    }

    const NATIVE: OutputRange = OutputRange::Unit;

    #[inline(always)]
    fn octave<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
        &self,
        mut b: Batch<'_, L, H, D>,
    ) -> (L::F, [L::F; D]) {
        let p = b.split(1);
        (b.h.with(CellValue::<L, D> { p: &p }), [L::splat(0.0); D])
    }
}
