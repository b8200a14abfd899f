//! Lattice hashing: the two modes of the design, and the generator that builds tables from a seed.
//!
//! Every lattice kind asks the same question: "which random number belongs to this lattice cell?"
//! The answer is built axis by axis, innermost (last) axis first, exactly like the lecture's
//! nested table lookup `noiseTable[hashTable[(x + hashTable[y % n]) % n]]`:
//!
//! ```text
//! h = start
//! for axis in (0..D).rev():  h = step(h, cell[axis])
//! value = unit(h)         // a number in [0, 1]
//! ```
//!
//! Corners that share their outer coordinates share the prefix of this chain, so a 4D lattice
//! kernel hashes 2 + 4 + 8 + 16 steps rather than 16 x 4.
//!
//! * [`PrimeHash`] (the default) mixes the full 64-bit cell, as two 32-bit words, into a 32-bit
//!   state with the MurmurHash3 block function. Only 32-bit wrapping multiply, xor, shifts and
//!   rotations are used, so `Math.imul` in TypeScript and `uint` in shaders reproduce it. Nothing
//!   in it repeats: two cells give unrelated values unless their 64-bit coordinates are equal
//!   (up to the 2^-32 chance of a 32-bit collision, which never has lattice structure).
//! * [`TableHash`] is the lecture's scheme: a permutation `hash_table` of `0..m` and a
//!   `noise_table` of `n` values evenly spaced in [0, 1]. The cell coordinate enters as
//!   `cell mod m` (Euclidean), so the field repeats every `m` cells along each axis, by nature.
//!
//! Every constant and step here is restated in `docs/DETERMINISM.md` so other languages can
//! rebuild it.

use crate::error::Error;
use crate::lanes::Lane;
use std::sync::Arc;

/// The two 32-bit words of a lattice cell coordinate as a kernel sees them.
///
/// For the prime hash these are the low and high words of the (wrapped, if tiling) signed 64-bit
/// cell. For the table hash `lo` is `cell mod m` and `hi` is unused (zero).
#[derive(Clone, Copy)]
pub struct Cell<L: Lane> {
    /// Low word (prime hash) or `cell mod m` (table hash).
    pub lo: L::U,
    /// High word (prime hash) or 0 (table hash).
    pub hi: L::U,
}

/// MurmurHash3 (x86, 32-bit) block constants: `C1`, `C2` and the rotations 15 and 13, and the
/// `h * 5 + 0xe6546b64` update, are Austin Appleby's published values.
const MURMUR_C1: u32 = 0xcc9e_2d51;
const MURMUR_C2: u32 = 0x1b87_3593;
const MURMUR_N: u32 = 0xe654_6b64;
/// fmix32 finaliser constants (MurmurHash3): full avalanche of a 32-bit state.
const FMIX_1: u32 = 0x85eb_ca6b;
const FMIX_2: u32 = 0xc2b2_ae35;
/// The 32-bit golden ratio, floor(2^32 / phi): spaces the streams of [`LatticeHash::unit_k`].
const GOLDEN32: u32 = 0x9e37_79b9;
/// ASCII "nois": the state before the seed is mixed in.
const PRIME_INIT: u32 = 0x6e6f_6973;

/// One MurmurHash3 block step: mix the word `k` into the state `h`.
#[inline(always)]
pub fn murmur_round<L: Lane>(h: L::U, k: L::U) -> L::U {
    murmur_state::<L>(h, murmur_word::<L>(k))
}

/// The half of a MurmurHash3 block step that depends only on the word:
/// `rotl(k C1, 15) C2`. A word that is the same on every lane is scrambled once, in scalar
/// code ([`LatticeHash::step_hi`]).
#[inline(always)]
pub fn murmur_word<L: Lane>(k: L::U) -> L::U {
    let k = L::mul_u(k, L::splat_u(MURMUR_C1));
    let k = L::rotl_u(k, 15);
    L::mul_u(k, L::splat_u(MURMUR_C2))
}

/// The other half: mix the scrambled word `k` into the state, `rotl(h ^ k, 13) 5 + N`.
#[inline(always)]
pub fn murmur_state<L: Lane>(h: L::U, k: L::U) -> L::U {
    let h = h ^ k;
    let h = L::rotl_u(h, 13);
    L::add_u(L::mul_u(h, L::splat_u(5)), L::splat_u(MURMUR_N))
}

/// MurmurHash3's fmix32 finaliser: a bijection on 32-bit words with full avalanche.
#[inline(always)]
pub fn fmix32<L: Lane>(h: L::U) -> L::U {
    let h = h ^ L::shr_u(h, 16);
    let h = L::mul_u(h, L::splat_u(FMIX_1));
    let h = h ^ L::shr_u(h, 13);
    let h = L::mul_u(h, L::splat_u(FMIX_2));
    h ^ L::shr_u(h, 16)
}

/// What a lattice kernel needs from a hash mode. Implemented by [`PrimeHash`] and [`TableHash`].
pub trait LatticeHash {
    /// The state before any axis is mixed in.
    fn start<L: Lane>(&self) -> L::U;
    /// Mix one axis' cell coordinate into the state.
    fn step<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::U;
    /// [`step`](Self::step) for a cell whose high word `hi` is the same on every lane: the
    /// same state, for less work where the hash scrambles the word before mixing it in.
    #[inline(always)]
    fn step_hi<L: Lane>(&self, h: L::U, lo: L::U, hi: u32) -> L::U {
        self.step::<L>(
            h,
            Cell {
                lo,
                hi: L::splat_u(hi),
            },
        )
    }
    /// [`step`](Self::step) where `h` is the same on every lane and lane `i`'s cell words are
    /// lane 0's cell plus `i` in the hash's words (a row table's x cells, on an axis that does
    /// not wrap): the same state, for less work where the step reads a table (the table hash
    /// then reads `N` consecutive entries of its permutation, one vector load, instead of
    /// `N` entries lane by lane).
    #[inline(always)]
    fn step_run<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::U {
        self.step::<L>(h, c)
    }
    /// [`unit`](Self::unit) of [`step_run`](Self::step_run): the lattice values of a run of
    /// consecutive cells on the last axis, the same bits (the table hash reads them as one
    /// run of a fused table where the run does not wrap).
    #[inline(always)]
    fn unit_run<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::F {
        self.unit::<L>(self.step_run::<L>(h, c))
    }
    /// 32 random bits for the cell (gradient selection). Table mode: a value below `m`.
    fn bits<L: Lane>(&self, h: L::U) -> L::U;
    /// The cell's lattice value in [0, 1], endpoints included (the lecture's `latticeNoise`).
    fn unit<L: Lane>(&self, h: L::U) -> L::F;
    /// The `k`-th further independent value of the cell in [0, 1] (`k >= 1`; cellular feature points).
    fn unit_k<L: Lane>(&self, h: L::U, k: u32) -> L::F;
    /// The prime hash, where this is one: for code that has a faster form for it.
    #[inline(always)]
    fn prime(&self) -> Option<&PrimeHash> {
        None
    }
    /// Run `f` with the hash mode as its own type: a plain call for [`PrimeHash`] and
    /// [`TableHash`], one match for [`Hasher`] (see [`HashFn`]).
    #[inline(always)]
    fn with<F: HashFn>(&self, f: F) -> F::Output
    where
        Self: Sized,
    {
        f.call(self)
    }
}

/// The hashing part of a kernel, run with the octave's hash mode as its own type
/// ([`LatticeHash::with`]).
///
/// A per-point kernel compiled once for both modes (`H = Hasher`) puts its hash steps and what
/// reads them (value's corner values; all of white's and cellular's evaluation after the
/// split) in one `HashFn`: [`Hasher`] matches on its mode once per call, so each arm runs the
/// steps of one mode straight through, and the rest of the kernel (curves, blends) is compiled
/// once. With a mode's own type the call is the plain function: the grid rows, monomorphised
/// per mode, run the kernel's code with no branch at all.
pub trait HashFn {
    /// What the hashing part returns.
    type Output;
    /// Run with the hash `h`.
    fn call<H: LatticeHash>(self, h: &H) -> Self::Output;
}

/// The default hash: MurmurHash3 steps over the cell's two 32-bit words, seeded with 64 bits.
///
/// Cost per axis: two block steps (10 integer operations each). Period: none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PrimeHash {
    start: u32,
}

impl PrimeHash {
    /// The hash for a 64-bit seed: `start = round(round(0x6e6f6973, seed_lo), seed_hi)`.
    pub fn new(seed: u64) -> Self {
        use crate::lanes::Scalar;
        let h = murmur_round::<Scalar>(PRIME_INIT, seed as u32);
        let h = murmur_round::<Scalar>(h, (seed >> 32) as u32);
        PrimeHash { start: h }
    }
}

impl LatticeHash for PrimeHash {
    #[inline(always)]
    fn start<L: Lane>(&self) -> L::U {
        L::splat_u(self.start)
    }
    #[inline(always)]
    fn prime(&self) -> Option<&PrimeHash> {
        Some(self)
    }
    #[inline(always)]
    fn step<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::U {
        murmur_round::<L>(murmur_round::<L>(h, c.lo), c.hi)
    }
    /// The high word scrambled once in scalar code: 2 fewer multiplies per lane.
    #[inline(always)]
    fn step_hi<L: Lane>(&self, h: L::U, lo: L::U, hi: u32) -> L::U {
        use crate::lanes::Scalar;
        let k = murmur_word::<Scalar>(hi);
        murmur_state::<L>(murmur_round::<L>(h, lo), L::splat_u(k))
    }
    #[inline(always)]
    fn bits<L: Lane>(&self, h: L::U) -> L::U {
        fmix32::<L>(h)
    }
    /// `(fmix32(h) >> 8) / (2^24 - 1)`: 2^24 evenly spaced values covering [0, 1] exactly.
    #[inline(always)]
    fn unit<L: Lane>(&self, h: L::U) -> L::F {
        L::div(
            L::u_to_f(L::shr_u(fmix32::<L>(h), 8)),
            L::splat(16_777_215.0),
        )
    }
    /// `(fmix32(h + k * 0x9e3779b9) >> 8) / (2^24 - 1)`.
    #[inline(always)]
    fn unit_k<L: Lane>(&self, h: L::U, k: u32) -> L::F {
        let h = L::add_u(h, L::splat_u(k.wrapping_mul(GOLDEN32)));
        L::div(
            L::u_to_f(L::shr_u(fmix32::<L>(h), 8)),
            L::splat(16_777_215.0),
        )
    }
}

/// The lecture's table hash: a permutation `hash_table` of `0..m` and `n` lattice values.
///
/// Lookup: `h = hash_table[(cell_a mod m + h) mod m]` per axis from the last to the first, then
/// `noise_table[h mod n]`. The field repeats every `m` cells along each axis. Cost per axis: one
/// table read and a conditional subtraction.
#[derive(Clone, Debug, PartialEq)]
pub struct TableHash {
    /// The permutation of `0..m` (the lecture's `hashTable`).
    pub hash_table: Vec<u32>,
    /// The lattice values (the lecture's `noiseTable`), each in [0, 1].
    pub noise_table: Vec<f32>,
    /// `noise_table[i mod n]` for `i < m`: the last two lookups fused into one.
    value_of: Vec<f32>,
    /// `value_of[hash_table[s]]` for `s < m`: a last axis's step and the value lookup fused,
    /// for a run of consecutive cells ([`LatticeHash::unit_run`]).
    run_value: Vec<f32>,
}

impl TableHash {
    /// Tables from explicit contents. `hash_table` must be a permutation of `0..m` (m >= 2) and
    /// every `noise_table` entry must lie in [0, 1].
    pub fn from_tables(hash_table: Vec<u32>, noise_table: Vec<f32>) -> Result<Self, Error> {
        let m = hash_table.len();
        if !(2..=65536).contains(&m) {
            return Err(Error::recipe(
                "table.hash_table",
                format!("has {m} entries; allowed 2 to 65536"),
            ));
        }
        let mut seen = vec![false; m];
        for (i, &v) in hash_table.iter().enumerate() {
            if v as usize >= m || seen[v as usize] {
                return Err(Error::recipe(
                    "table.hash_table",
                    format!(
                        "is not a permutation of 0..{m}: entry {i} is {v} (each of 0..{} must appear once)",
                        m - 1
                    ),
                ));
            }
            seen[v as usize] = true;
        }
        let n = noise_table.len();
        if !(2..=65536).contains(&n) {
            return Err(Error::recipe(
                "table.noise_table",
                format!("has {n} entries; allowed 2 to 65536"),
            ));
        }
        for (i, &v) in noise_table.iter().enumerate() {
            if !(0.0..=1.0).contains(&v) {
                return Err(Error::recipe(
                    "table.noise_table",
                    format!("entry {i} is {v}; allowed values are 0 to 1"),
                ));
            }
        }
        let value_of: Vec<f32> = (0..m).map(|i| noise_table[i % n]).collect();
        let run_value = hash_table.iter().map(|&h| value_of[h as usize]).collect();
        Ok(TableHash {
            hash_table,
            noise_table,
            value_of,
            run_value,
        })
    }

    /// Tables built from a seed: `hash_table` a [`SplitMix64`] Fisher-Yates shuffle of `0..m`,
    /// `noise_table[k] = k / (n - 1)` (evenly spaced in [0, 1], not shuffled: "we randomize the
    /// index into this table", as the lecture says).
    pub fn from_seed(seed: u64, m: usize, n: usize) -> Result<Self, Error> {
        if !(2..=65536).contains(&m) {
            return Err(Error::recipe(
                "table.size",
                format!("is {m}; allowed 2 to 65536"),
            ));
        }
        if !(2..=65536).contains(&n) {
            return Err(Error::recipe(
                "table.noise_size",
                format!("is {n}; allowed 2 to 65536"),
            ));
        }
        Self::from_tables(shuffled_permutation(seed, m), evenly_spaced(n))
    }

    /// The table size `m` (the period of the field in cells).
    pub fn size(&self) -> u32 {
        self.hash_table.len() as u32
    }

    /// The table index `s = (h + c) mod m` of a step ([`LatticeHash::step`]).
    #[inline(always)]
    fn index<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::U {
        let m = self.size();
        let s = L::add_u(c.lo, h); // both < m, so s < 2m
        L::select_u(L::ge_u(s, L::splat_u(m)), L::sub_u(s, L::splat_u(m)), s)
    }

    /// A step's table indices ([`TableHash::index`]) and lane 0's.
    #[inline(always)]
    fn run_start<L: Lane>(&self, h: L::U, c: Cell<L>) -> (L::U, usize) {
        let s = self.index::<L>(h, c);
        let mut lanes = L::scratch(0u32);
        L::store_u(s, lanes.as_mut());
        (s, lanes.as_ref()[0] as usize)
    }
}

/// `k / (n - 1)` for `k in 0..n`, computed as an f64 division rounded once to f32.
pub fn evenly_spaced(n: usize) -> Vec<f32> {
    (0..n).map(|k| (k as f64 / (n - 1) as f64) as f32).collect()
}

/// The permutation of `0..m` for a seed: Fisher-Yates from the top, `j = rng.below(i + 1)`.
pub fn shuffled_permutation(seed: u64, m: usize) -> Vec<u32> {
    let mut rng = SplitMix64::stream(seed, Stream::Table);
    let mut p: Vec<u32> = (0..m as u32).collect();
    for i in (1..m).rev() {
        let j = rng.below(i as u64 + 1) as usize;
        p.swap(i, j);
    }
    p
}

impl LatticeHash for TableHash {
    #[inline(always)]
    fn start<L: Lane>(&self) -> L::U {
        L::splat_u(0)
    }
    #[inline(always)]
    fn step<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::U {
        L::gather_u(&self.hash_table, self.index::<L>(h, c))
    }
    /// With `h` the same on every lane and the cells consecutive modulo `m`, lane `i` reads
    /// entry `(s_0 + i) mod m`: one contiguous run where `s_0 + N <= m`, else lane by lane.
    #[inline(always)]
    fn step_run<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::U {
        let (s, first) = self.run_start::<L>(h, c);
        match self.hash_table.get(first..first + L::N) {
            Some(run) => L::load_u(run),
            None => L::gather_u(&self.hash_table, s),
        }
    }
    /// `run_value[s_0 + i]`, as [`step_run`](LatticeHash::step_run) reads the permutation.
    #[inline(always)]
    fn unit_run<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::F {
        let (s, first) = self.run_start::<L>(h, c);
        match self.run_value.get(first..first + L::N) {
            Some(run) => L::load(run),
            None => L::gather_f(&self.run_value, s),
        }
    }
    #[inline(always)]
    fn bits<L: Lane>(&self, h: L::U) -> L::U {
        h
    }
    #[inline(always)]
    fn unit<L: Lane>(&self, h: L::U) -> L::F {
        L::gather_f(&self.value_of, h)
    }
    /// `noise_table[hash_table[(h + k) mod m] mod n]`.
    #[inline(always)]
    fn unit_k<L: Lane>(&self, h: L::U, k: u32) -> L::F {
        let m = self.size();
        let s = L::rem_u(L::add_u(h, L::splat_u(k % m)), m);
        L::gather_f(&self.value_of, L::gather_u(&self.hash_table, s))
    }
}

/// A compiled hash for one octave. The per-point kernels and the simplex rows are
/// monomorphised over the variant (a branch on it at each hash step would cost them 3-22% more
/// instructions, docs/PERFORMANCE.md, "Tried and not kept"); the row-table builds, which hash
/// once per x cell and row, and the tiling face batches take the `Hasher` itself
/// ([`LatticeHash`] below).
#[derive(Clone, Debug)]
pub enum Hasher {
    /// The default 64-bit integer hash.
    Prime(PrimeHash),
    /// The lecture's tables (shared between octaves when explicit).
    Table(Arc<TableHash>),
}

/// Either hash, chosen per call, for code compiled once for both modes: every method is one
/// branch on the mode (the same for every call of an octave, so predicted) around the mode's
/// own code, which gives the same bits as calling the variant directly.
impl LatticeHash for Hasher {
    #[inline(always)]
    fn start<L: Lane>(&self) -> L::U {
        match self {
            Hasher::Prime(h) => h.start::<L>(),
            Hasher::Table(t) => t.start::<L>(),
        }
    }
    #[inline(always)]
    fn prime(&self) -> Option<&PrimeHash> {
        match self {
            Hasher::Prime(h) => Some(h),
            Hasher::Table(_) => None,
        }
    }
    #[inline(always)]
    fn step<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::U {
        match self {
            Hasher::Prime(p) => p.step::<L>(h, c),
            Hasher::Table(t) => t.step::<L>(h, c),
        }
    }
    #[inline(always)]
    fn step_hi<L: Lane>(&self, h: L::U, lo: L::U, hi: u32) -> L::U {
        match self {
            Hasher::Prime(p) => p.step_hi::<L>(h, lo, hi),
            Hasher::Table(t) => t.step_hi::<L>(h, lo, hi),
        }
    }
    #[inline(always)]
    fn step_run<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::U {
        match self {
            Hasher::Prime(p) => p.step_run::<L>(h, c),
            Hasher::Table(t) => t.step_run::<L>(h, c),
        }
    }
    #[inline(always)]
    fn unit_run<L: Lane>(&self, h: L::U, c: Cell<L>) -> L::F {
        match self {
            Hasher::Prime(p) => p.unit_run::<L>(h, c),
            Hasher::Table(t) => t.unit_run::<L>(h, c),
        }
    }
    #[inline(always)]
    fn bits<L: Lane>(&self, h: L::U) -> L::U {
        match self {
            Hasher::Prime(p) => p.bits::<L>(h),
            Hasher::Table(t) => t.bits::<L>(h),
        }
    }
    #[inline(always)]
    fn unit<L: Lane>(&self, h: L::U) -> L::F {
        match self {
            Hasher::Prime(p) => p.unit::<L>(h),
            Hasher::Table(t) => t.unit::<L>(h),
        }
    }
    #[inline(always)]
    fn unit_k<L: Lane>(&self, h: L::U, k: u32) -> L::F {
        match self {
            Hasher::Prime(p) => p.unit_k::<L>(h, k),
            Hasher::Table(t) => t.unit_k::<L>(h, k),
        }
    }
    #[inline(always)]
    fn with<F: HashFn>(&self, f: F) -> F::Output {
        match self {
            Hasher::Prime(p) => f.call(p),
            Hasher::Table(t) => f.call(t.as_ref()),
        }
    }
}

/// Which independent random stream of a seed a setup step draws from.
#[derive(Clone, Copy, Debug)]
pub enum Stream {
    /// The table-hash permutation.
    Table = 1,
    /// Per-octave wavelength jitter.
    Jitter = 2,
    /// Sine-wave directions and phases.
    Sines = 3,
    /// Seeds of the warp fields.
    Warp = 4,
}

/// SplitMix64 (Steele, Lea and Flood 2014): the generator for every setup-time random choice.
///
/// `state += 0x9e3779b97f4a7c15; z = state; z = (z ^ z>>30) * 0xbf58476d1ce4e5b9;
/// z = (z ^ z>>27) * 0x94d049bb133111eb; return z ^ z>>31` (all wrapping, 64-bit).
/// It never runs inside a kernel.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator with the given state.
    pub fn new(state: u64) -> Self {
        SplitMix64 { state }
    }
    /// The stream of a seed for one purpose: state `seed ^ (purpose * 0xd1b54a32d192ed03)`.
    pub fn stream(seed: u64, purpose: Stream) -> Self {
        Self::new(seed ^ (purpose as u64).wrapping_mul(0xd1b5_4a32_d192_ed03))
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform integer in `0..bound` by rejection: draw `r` until `r < 2^64 - (2^64 mod bound)`,
    /// return `r mod bound`. Unbiased.
    pub fn below(&mut self, bound: u64) -> u64 {
        debug_assert!(bound > 0);
        let reject_from = u64::MAX - (u64::MAX % bound + 1) % bound;
        loop {
            let r = self.next_u64();
            if r <= reject_from {
                return r % bound;
            }
        }
    }
    /// Uniform f64 in [0, 1): `(next >> 11) * 2^-53`.
    pub fn unit_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::Scalar;

    #[test]
    fn splitmix_reference_values() {
        // SplitMix64 seeded with 0: the first outputs published with the algorithm.
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(g.next_u64(), 0x6e78_9e6a_a1b9_65f4);
    }

    #[test]
    fn murmur_matches_reference_for_one_block() {
        // MurmurHash3_x86_32 of the 4-byte little-endian key 0x00000000 with seed 0 is
        // 0x2362f9de: one block step, then `h ^= len`, then fmix32.
        let h = murmur_round::<Scalar>(0, 0);
        assert_eq!(fmix32::<Scalar>(h ^ 4), 0x2362_f9de);
    }

    #[test]
    fn step_hi_is_step() {
        let prime = PrimeHash::new(0x1234_5678_9abc_def0);
        let table = TableHash::from_seed(3, 64, 16).expect("a valid table");
        let mut g = SplitMix64::new(5);
        for _ in 0..1000 {
            let (h, lo, hi) = (
                g.next_u64() as u32,
                g.next_u64() as u32,
                g.next_u64() as u32,
            );
            let cell = Cell::<Scalar> { lo, hi };
            assert_eq!(
                prime.step_hi::<Scalar>(h, lo, hi),
                prime.step::<Scalar>(h, cell)
            );
            let (h, lo) = (h % 64, lo % 64);
            let cell = Cell::<Scalar> { lo, hi: 0 };
            assert_eq!(
                table.step_hi::<Scalar>(h, lo, 0),
                table.step::<Scalar>(h, cell)
            );
        }
    }

    #[test]
    fn permutation_is_a_permutation_and_depends_on_seed() {
        let a = shuffled_permutation(1, 256);
        let b = shuffled_permutation(2, 256);
        let mut s = a.clone();
        s.sort();
        assert_eq!(s, (0..256).collect::<Vec<u32>>());
        assert_ne!(a, b);
    }

    #[test]
    fn below_is_in_range() {
        let mut g = SplitMix64::new(7);
        for b in 1..100 {
            assert!(g.below(b) < b);
        }
    }

    #[test]
    fn bad_tables_are_refused_with_the_key() {
        let e = TableHash::from_tables(vec![0, 0, 1], vec![0.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("table.hash_table"), "{e}");
        let e = TableHash::from_tables(vec![1, 0], vec![0.0, 1.5]).unwrap_err();
        assert!(e.to_string().contains("1.5"), "{e}");
    }
}
