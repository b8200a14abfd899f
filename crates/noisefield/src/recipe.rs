//! The recipe: one small serialisable description of a whole field.
//!
//! The same JSON drives the core, the CLI, Python and (later) TypeScript; its schema is
//! `spec/recipe.schema.json`. Parsing rejects unknown keys and wrong types with the key's path;
//! [`Recipe::validate`] rejects out-of-range values with the key, the value and the allowed range.
//! Nothing here panics on bad input.

use crate::error::Error;
use serde::{Deserialize, Serialize};

pub use crate::kinds::Kind;

/// How lattice cells are turned into random numbers (see [`crate::hash`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HashMode {
    /// 64-bit integer hash of the full cell; aperiodic. The default.
    #[default]
    Prime,
    /// The lecture's `hashTable` + `noiseTable`; periodic with the table size.
    Table,
}

/// Options of the table hash (used when `hash = "table"`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableOptions {
    /// Size `m` of the permutation `hashTable` (2 to 65536). Default: the length of
    /// `hash_table` when given, else 256.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<u32>,
    /// Size `n` of `noiseTable` (2 to 65536). Default: the same as `size`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_size: Option<u32>,
    /// An explicit permutation of `0..m`; when given, `size` is its length and the seed is not used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hash_table: Option<Vec<u32>>,
    /// Explicit lattice values in [0, 1]; when given, `noise_size` is its length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_table: Option<Vec<f32>>,
}

/// Interpolation between lattice points (see [`crate::interp`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interp {
    /// Straight lines: C0, spiky.
    Lerp,
    /// The lecture's S-curve 3t^2 - 2t^3: C1, zero slope at lattice points.
    Smerp,
    /// Perlin's 6t^5 - 15t^4 + 10t^3: C2. The default.
    #[default]
    Quintic,
    /// (1 - cos(pi t)) / 2 with the project's own cosine: C1.
    Cosine,
}

/// The output range every kind guarantees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OutputRange {
    /// [-1, 1]. The default.
    #[default]
    Signed,
    /// [0, 1], the lecture's.
    Unit,
}

/// Fractal sums of octaves (see [`crate::fractal`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FractalKind {
    /// Fractal Brownian motion, the lecture's pink noise: sum of gain^i * noise(lacunarity^i x).
    Fbm,
    /// Ridged multifractal: sharp crests from (1 - |noise|)^2 with octave feedback.
    Ridged,
    /// fBm of 2|noise| - 1: puffy, billowing shapes.
    Billow,
    /// Perlin's turbulence: fBm of |noise|.
    Turbulence,
    /// Musgrave's hybrid multifractal: rough peaks, smooth valleys.
    Hybrid,
}

/// The fractal part of a recipe.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fractal {
    /// The fractal type (`type` in JSON).
    #[serde(rename = "type")]
    pub kind: FractalKind,
    /// Number of octaves, 1 to 32. Default 6.
    #[serde(default = "default_octaves")]
    pub octaves: u32,
    /// Frequency ratio between octaves, 1 to 16 (exclusive of 1). Default 2.
    #[serde(default = "default_lacunarity")]
    pub lacunarity: f64,
    /// Amplitude ratio between octaves, 0 to 1. Default 1/lacunarity (amplitude ∝ wavelength).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<f64>,
    /// Hurst exponent H, 0 to 2, as an alternative to `gain`: gain = lacunarity^-H.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hurst: Option<f64>,
    /// Seed of octave i is `seed + i * seed_offset` (wrapping). Default 1; 0 keeps one seed.
    #[serde(default = "default_seed_offset")]
    pub seed_offset: u64,
    /// Per-octave wavelength jitter, 0 to 0.5: octave i's frequency is scaled by 1 + jitter * r_i,
    /// r_i in [-1, 1) drawn from the seed (the lecture's "rescale each wavelength a little").
    #[serde(default)]
    pub jitter: f64,
    /// Offset of the ridged and hybrid multifractals, 0 to 2. Default 1 (ridged), 0.7 (hybrid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

fn default_octaves() -> u32 {
    6
}
fn default_lacunarity() -> f64 {
    2.0
}
fn default_seed_offset() -> u64 {
    1
}

impl Fractal {
    /// fBm with the defaults (lacunarity 2, gain 1/2).
    pub fn fbm(octaves: u32) -> Self {
        Fractal {
            kind: FractalKind::Fbm,
            octaves,
            lacunarity: 2.0,
            gain: None,
            hurst: None,
            seed_offset: 1,
            jitter: 0.0,
            offset: None,
        }
    }
}

/// Domain warp: `p <- p + amplitude * w(p)`, `iterations` times, with `w` a vector of fBm fields.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Warp {
    /// Displacement in input units (the units of the points you sample). 0 to 1e6.
    pub amplitude: f64,
    /// Frequency of the warp field, in cycles per input unit. Default: the field's frequency.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency: Option<f64>,
    /// Wavelength of the warp field in input units; the alternative to `frequency`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wavelength: Option<f64>,
    /// Kind of the warp field; value, perlin or simplex. Default simplex.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<Kind>,
    /// fBm octaves of each warp component, 1 to 16. Default 1.
    #[serde(default = "default_one")]
    pub octaves: u32,
    /// How many times the warp is applied, 1 to 8. Default 1.
    #[serde(default = "default_one")]
    pub iterations: u32,
}

fn default_one() -> u32 {
    1
}

/// Options of the cellular kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellularOptions {
    /// Distance metric. Default euclidean.
    #[serde(default)]
    pub metric: Metric,
    /// What is returned (`return` in JSON). Default f1.
    #[serde(default, rename = "return")]
    pub returns: CellularReturn,
    /// How far feature points stray from the cell centre, 0 to 1. Default 1.
    #[serde(default = "default_jitter_one")]
    pub jitter: f64,
}

fn default_jitter_one() -> f64 {
    1.0
}

impl Default for CellularOptions {
    fn default() -> Self {
        CellularOptions {
            metric: Metric::Euclidean,
            returns: CellularReturn::F1,
            jitter: 1.0,
        }
    }
}

/// Distance metric of the cellular kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// Straight-line distance.
    #[default]
    Euclidean,
    /// Sum of absolute differences: diamond-shaped cells.
    Manhattan,
    /// Largest absolute difference: square-ish cells.
    Chebyshev,
}

/// What the cellular kind returns.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CellularReturn {
    /// Distance to the nearest feature point.
    #[default]
    F1,
    /// Distance to the second nearest.
    F2,
    /// F2 - F1: cell borders.
    #[serde(rename = "f2-f1")]
    F2MinusF1,
    /// The random value of the nearest feature point's cell: flat Voronoi cells.
    Cell,
}

/// Options of the sines kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinesOptions {
    /// Number of waves, 1 to 64. Wave j has frequency 2^(j/ per_octave) cells^-1. Default 8.
    #[serde(default = "default_waves")]
    pub waves: u32,
    /// Waves per octave (frequency doubling), 1 to 16. Default 1.
    #[serde(default = "default_one")]
    pub per_octave: u32,
    /// Amplitude ∝ wavelength^exponent, -2 to 4: 0 white, 1 pink (the default), 2 brown.
    #[serde(default = "default_exponent")]
    pub exponent: f64,
}

fn default_waves() -> u32 {
    8
}
fn default_exponent() -> f64 {
    1.0
}

impl Default for SinesOptions {
    fn default() -> Self {
        SinesOptions {
            waves: 8,
            per_octave: 1,
            exponent: 1.0,
        }
    }
}

/// Reference implementations a recipe can reproduce instead of the project's own definition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Compat {
    /// Ken Perlin's Improved Noise (2002) reference: 3D perlin only.
    Perlin2002,
    /// Stefan Gustavson's "Simplex noise demystified" (2005) reference: 2D and 3D simplex only.
    Gustavson2005,
}

/// A whole field. See `spec/recipe.schema.json` and the user guide for every key.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recipe {
    /// The noise kind (required).
    pub kind: Kind,
    /// 1 to 4. Default 2.
    #[serde(default = "default_dims")]
    pub dims: u32,
    /// 64-bit seed. Default 0.
    #[serde(default, deserialize_with = "seed_u64")]
    pub seed: u64,
    /// Hash mode. Default prime.
    #[serde(default)]
    pub hash: HashMode,
    /// Table-hash options (only with `hash = "table"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<TableOptions>,
    /// Interpolation of value and perlin noise. Default quintic.
    #[serde(default)]
    pub interp: Interp,
    /// Lattice cells per input unit (> 0, at most 1e9). Default 1 unless `wavelength` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency: Option<f64>,
    /// Input units per lattice cell, the lecture's "distance between lattice lines" (> 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wavelength: Option<f64>,
    /// Output range. Default signed.
    #[serde(default)]
    pub range: OutputRange,
    /// Fractal sum of octaves; none means one octave.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fractal: Option<Fractal>,
    /// Domain warp.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warp: Option<Warp>,
    /// Tiling period per axis, in lattice cells at the base frequency (1 to 2^31).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<Vec<u64>>,
    /// Options of the cellular kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cellular: Option<CellularOptions>,
    /// Options of the sines kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sines: Option<SinesOptions>,
    /// Reproduce a reference implementation instead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compat: Option<Compat>,
}

fn default_dims() -> u32 {
    2
}

/// The largest tiling period: periods must fit the prime hash's low word comfortably.
pub const MAX_PERIOD: u64 = 1 << 31;

impl Recipe {
    /// A recipe of `kind` in `dims` dimensions with every other key at its default.
    pub fn new(kind: Kind, dims: u32) -> Self {
        Recipe {
            kind,
            dims,
            seed: 0,
            hash: HashMode::Prime,
            table: None,
            interp: Interp::Quintic,
            frequency: None,
            wavelength: None,
            range: OutputRange::Signed,
            fractal: None,
            warp: None,
            period: None,
            cellular: None,
            sines: None,
            compat: None,
        }
    }

    /// Parse JSON. Unknown keys, duplicate keys, wrong types (an array where an object
    /// belongs, too) and anything after the recipe's closing brace are errors naming the key's
    /// path ([`parse_object`]).
    pub fn from_json(text: &str) -> Result<Self, Error> {
        Self::from_object(parse_object(text)?)
    }

    /// Parse a recipe already held as a JSON object (front ends that merge flags into one).
    fn from_object(mut m: serde_json::Map<String, serde_json::Value>) -> Result<Self, Error> {
        // `"period": P` means P on every axis (as the CLI's `--period P`).
        if let Some(p) = m.get("period")
            && p.is_number()
        {
            let dims = m
                .get("dims")
                .and_then(|d| d.as_u64())
                .unwrap_or(2)
                .clamp(1, 4);
            let every = serde_json::Value::Array(vec![p.clone(); dims as usize]);
            m.insert("period".into(), every);
        }
        for key in OBJECT_KEYS {
            if let Some(v) = m.get(key)
                && !v.is_object()
            {
                return Err(Error::recipe(
                    key,
                    format!("is {}; allowed an object of its own keys", describe(v)),
                ));
            }
        }
        let r: Recipe =
            serde_path_to_error::deserialize(serde_json::Value::Object(m)).map_err(|e| {
                let path = e.path().to_string();
                let key = if path == "." { String::new() } else { path };
                Error::recipe(key, e.into_inner().to_string())
            })?;
        r.validate()?;
        Ok(r)
    }

    /// Parse from a `serde_json::Value` (for front ends that hold a dict); it must be an
    /// object.
    pub fn from_value(value: serde_json::Value) -> Result<Self, Error> {
        match value {
            serde_json::Value::Object(m) => Self::from_object(m),
            v => Err(Error::recipe(
                "",
                format!(
                    "the recipe is {}; allowed an object with at least `kind`",
                    describe(&v)
                ),
            )),
        }
    }

    /// Pretty JSON with every default omitted where it is optional.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a recipe always serialises")
    }

    /// The base frequency in lattice cells per input unit.
    pub fn base_frequency(&self) -> f64 {
        match (self.frequency, self.wavelength) {
            (Some(f), _) => f,
            (None, Some(w)) => 1.0 / w,
            (None, None) => 1.0,
        }
    }

    /// Check every value against its allowed range; the first problem found is returned.
    pub fn validate(&self) -> Result<(), Error> {
        let d = self.dims;
        if !(1..=4).contains(&d) {
            return Err(Error::recipe("dims", format!("is {d}; allowed 1 to 4")));
        }
        check_frequency("frequency", "wavelength", self.frequency, self.wavelength)?;
        if let Some(t) = &self.table {
            if self.hash != HashMode::Table {
                return Err(Error::recipe(
                    "table",
                    "is given but `hash` is not \"table\"; set \"hash\": \"table\" or drop `table`",
                ));
            }
            if let Some(m) = t.size
                && !(2..=65536).contains(&m)
            {
                return Err(Error::recipe(
                    "table.size",
                    format!("is {m}; allowed 2 to 65536"),
                ));
            }
            if let (Some(m), Some(h)) = (t.size, &t.hash_table)
                && m as usize != h.len()
            {
                return Err(Error::recipe(
                    "table.size",
                    format!(
                        "is {m} but `table.hash_table` has {} entries; give one or make them agree",
                        h.len()
                    ),
                ));
            }
            if let (Some(n), Some(v)) = (t.noise_size, &t.noise_table)
                && n as usize != v.len()
            {
                return Err(Error::recipe(
                    "table.noise_size",
                    format!(
                        "is {n} but `table.noise_table` has {} entries; give one or make them agree",
                        v.len()
                    ),
                ));
            }
            if let Some(n) = t.noise_size
                && !(2..=65536).contains(&n)
            {
                return Err(Error::recipe(
                    "table.noise_size",
                    format!("is {n}; allowed 2 to 65536"),
                ));
            }
        }
        if let Some(f) = &self.fractal {
            let o = f.octaves;
            if !(1..=32).contains(&o) {
                return Err(Error::recipe(
                    "fractal.octaves",
                    format!("is {o}; allowed 1 to 32"),
                ));
            }
            let l = f.lacunarity;
            if !(l.is_finite() && l > 1.0 && l <= 16.0) {
                return Err(Error::recipe(
                    "fractal.lacunarity",
                    format!("is {l}; allowed greater than 1, at most 16"),
                ));
            }
            if f.gain.is_some() && f.hurst.is_some() {
                return Err(Error::recipe(
                    "fractal.hurst",
                    "is given together with `fractal.gain`; give one of them",
                ));
            }
            if let Some(g) = f.gain
                && !(g.is_finite() && g > 0.0 && g <= 1.0)
            {
                return Err(Error::recipe(
                    "fractal.gain",
                    format!("is {g}; allowed greater than 0, at most 1"),
                ));
            }
            if let Some(h) = f.hurst
                && !(h.is_finite() && (0.0..=2.0).contains(&h))
            {
                return Err(Error::recipe(
                    "fractal.hurst",
                    format!("is {h}; allowed 0 to 2"),
                ));
            }
            let j = f.jitter;
            if !(j.is_finite() && (0.0..=0.5).contains(&j)) {
                return Err(Error::recipe(
                    "fractal.jitter",
                    format!("is {j}; allowed 0 to 0.5"),
                ));
            }
            if let Some(off) = f.offset
                && !(off.is_finite() && (0.0..=2.0).contains(&off))
            {
                return Err(Error::recipe(
                    "fractal.offset",
                    format!("is {off}; allowed 0 to 2"),
                ));
            }
        }
        if let Some(w) = &self.warp {
            let a = w.amplitude;
            if !(a.is_finite() && (0.0..=1e6).contains(&a)) {
                return Err(Error::recipe(
                    "warp.amplitude",
                    format!("is {a}; allowed 0 to 1e6"),
                ));
            }
            check_frequency(
                "warp.frequency",
                "warp.wavelength",
                w.frequency,
                w.wavelength,
            )?;
            if let Some(k) = w.kind
                && !matches!(k, Kind::Value | Kind::Perlin | Kind::Simplex)
            {
                return Err(Error::recipe(
                    "warp.kind",
                    format!(
                        "is \"{}\"; allowed \"value\", \"perlin\", \"simplex\"",
                        k.name()
                    ),
                ));
            }
            if !(1..=16).contains(&w.octaves) {
                return Err(Error::recipe(
                    "warp.octaves",
                    format!("is {}; allowed 1 to 16", w.octaves),
                ));
            }
            if !(1..=8).contains(&w.iterations) {
                return Err(Error::recipe(
                    "warp.iterations",
                    format!("is {}; allowed 1 to 8", w.iterations),
                ));
            }
        }
        if let Some(p) = &self.period {
            if p.len() != d as usize {
                return Err(Error::recipe(
                    "period",
                    format!(
                        "has {} entries; a {d}D field needs one period per axis ({d} entries)",
                        p.len()
                    ),
                ));
            }
            for (i, &v) in p.iter().enumerate() {
                if !(1..=MAX_PERIOD).contains(&v) {
                    return Err(Error::recipe(
                        format!("period[{i}]"),
                        format!("is {v}; allowed 1 to {MAX_PERIOD} (2^31) lattice cells"),
                    ));
                }
            }
            if let Some(f) = &self.fractal
                && f.jitter != 0.0
            {
                return Err(Error::recipe(
                    "fractal.jitter",
                    format!(
                        "is {}; a tiling field (`period` given) needs jitter 0, since jittered \
                         octaves have no integer period",
                        f.jitter
                    ),
                ));
            }
        }
        if let Some(c) = &self.cellular {
            if self.kind != Kind::Cellular {
                return Err(Error::recipe(
                    "cellular",
                    format!(
                        "is given but `kind` is \"{}\", not \"cellular\"",
                        self.kind.name()
                    ),
                ));
            }
            if !(c.jitter.is_finite() && (0.0..=1.0).contains(&c.jitter)) {
                return Err(Error::recipe(
                    "cellular.jitter",
                    format!("is {}; allowed 0 to 1", c.jitter),
                ));
            }
        }
        if let Some(s) = &self.sines {
            if self.kind != Kind::Sines {
                return Err(Error::recipe(
                    "sines",
                    format!(
                        "is given but `kind` is \"{}\", not \"sines\"",
                        self.kind.name()
                    ),
                ));
            }
            if !(1..=64).contains(&s.waves) {
                return Err(Error::recipe(
                    "sines.waves",
                    format!("is {}; allowed 1 to 64", s.waves),
                ));
            }
            if !(1..=16).contains(&s.per_octave) {
                return Err(Error::recipe(
                    "sines.per_octave",
                    format!("is {}; allowed 1 to 16", s.per_octave),
                ));
            }
            let e = s.exponent;
            if !(e.is_finite() && (-2.0..=4.0).contains(&e)) {
                return Err(Error::recipe(
                    "sines.exponent",
                    format!("is {e}; allowed -2 to 4"),
                ));
            }
        }
        if let Some(c) = self.compat {
            match c {
                Compat::Perlin2002 if !(self.kind == Kind::Perlin && d == 3) => {
                    return Err(Error::recipe(
                        "compat",
                        format!(
                            "is \"perlin2002\", which reproduces 3D perlin only; this recipe is {d}D {}",
                            self.kind.name()
                        ),
                    ));
                }
                Compat::Gustavson2005 if !(self.kind == Kind::Simplex && (d == 2 || d == 3)) => {
                    return Err(Error::recipe(
                        "compat",
                        format!(
                            "is \"gustavson2005\", which reproduces 2D and 3D simplex only; this recipe is {d}D {}",
                            self.kind.name()
                        ),
                    ));
                }
                _ => {}
            }
            if self.period.is_some() {
                return Err(Error::recipe(
                    "period",
                    "cannot be combined with `compat`: the reference implementations repeat every 256 cells and have no tiling option",
                ));
            }
            if self.hash != HashMode::Prime || self.table.is_some() {
                return Err(Error::recipe(
                    "hash",
                    "cannot be set with `compat`: the reference permutation is part of the reference",
                ));
            }
        }
        Ok(())
    }
}

fn check_frequency(
    fkey: &str,
    wkey: &str,
    frequency: Option<f64>,
    wavelength: Option<f64>,
) -> Result<(), Error> {
    if frequency.is_some() && wavelength.is_some() {
        return Err(Error::recipe(
            wkey,
            format!("is given together with `{fkey}`; give one of them"),
        ));
    }
    if let Some(f) = frequency
        && !(f.is_finite() && f > 0.0 && f <= 1e9)
    {
        return Err(Error::recipe(
            fkey,
            format!("is {f}; allowed greater than 0, at most 1e9"),
        ));
    }
    if let Some(w) = wavelength
        && !(w.is_finite() && (1e-9..=1e12).contains(&w))
    {
        return Err(Error::recipe(wkey, format!("is {w}; allowed 1e-9 to 1e12")));
    }
    Ok(())
}

/// A seed: a whole number from 0 to 2^64 - 1. (serde_json reads larger integers as floats,
/// which the plain `u64` impl would report as "floating point"; this says what was given.)
fn seed_u64<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    use serde::de::Error as _;
    let v = serde_json::Value::deserialize(d)?;
    if let Some(s) = v.as_u64() {
        return Ok(s);
    }
    let shown = match v.as_f64() {
        Some(f) if f.fract() == 0.0 && f.abs() < 1e300 => format!("{f:.0}"),
        _ => v.to_string(),
    };
    Err(D::Error::custom(format!(
        "is {shown}; allowed a whole number from 0 to 18446744073709551615 (2^64 - 1)"
    )))
}

/// The recipe keys whose value is an object. (serde would also read their structs from arrays,
/// field by field, which no front end means.)
const OBJECT_KEYS: [&str; 5] = ["table", "fractal", "warp", "cellular", "sines"];

/// A JSON value's type, with the value where it is short, for messages.
fn describe(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Array(_) => "an array".into(),
        serde_json::Value::Object(_) => "an object".into(),
        serde_json::Value::String(s) if s.len() <= 40 => format!("the string {s:?}"),
        serde_json::Value::String(_) => "a string".into(),
        other => other.to_string(),
    }
}

/// Parse JSON text into an object strictly: a key that appears twice in one object, and
/// anything but white space after the value, are errors (serde_json alone would keep the last
/// duplicate and, for a value, ignore nothing), and so is a value that is not an object. Errors
/// name the key's path and, for syntax errors, the line and column of `text`. Every front end
/// parses recipe text through this, so they all refuse the same things.
pub fn parse_object(text: &str) -> Result<serde_json::Map<String, serde_json::Value>, Error> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let v: Strict = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if inner.is_syntax() || inner.is_eof() {
            return Error::recipe("", format!("not valid JSON: {inner}"));
        }
        let key = if path == "." { String::new() } else { path };
        Error::recipe(key, inner.to_string())
    })?;
    de.end().map_err(|e| {
        Error::recipe(
            "",
            format!("{e}: text after the recipe's closing brace; allowed one JSON object"),
        )
    })?;
    match v.0 {
        serde_json::Value::Object(m) => Ok(m),
        other => Err(Error::recipe(
            "",
            format!(
                "the recipe is {}; allowed an object with at least `kind`",
                describe(&other)
            ),
        )),
    }
}

/// A JSON value read with duplicate keys refused.
struct Strict(serde_json::Value);

impl<'de> Deserialize<'de> for Strict {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(Strict)
    }
}

struct StrictVisitor;

impl<'de> serde::de::Visitor<'de> for StrictVisitor {
    type Value = serde_json::Value;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_i64<E>(self, v: i64) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_u64<E>(self, v: u64) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
        serde_json::Number::from_f64(v)
            .map(serde_json::Value::Number)
            .ok_or_else(|| E::custom(format!("{v} is not a finite number")))
    }
    fn visit_str<E>(self, v: &str) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_string<E>(self, v: String) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_unit<E>(self) -> Result<Self::Value, E> {
        Ok(serde_json::Value::Null)
    }
    fn visit_none<E>(self) -> Result<Self::Value, E> {
        Ok(serde_json::Value::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut a: A) -> Result<Self::Value, A::Error> {
        let mut v = Vec::new();
        while let Some(Strict(x)) = a.next_element()? {
            v.push(x);
        }
        Ok(serde_json::Value::Array(v))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut a: A) -> Result<Self::Value, A::Error> {
        let mut m = serde_json::Map::new();
        while let Some(k) = a.next_key::<String>()? {
            if m.contains_key(&k) {
                return Err(serde::de::Error::custom(format!(
                    "the key `{k}` appears twice; allowed once"
                )));
            }
            let Strict(v) = a.next_value()?;
            m.insert(k, v);
        }
        Ok(serde_json::Value::Object(m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_key_names_the_key() {
        let e = Recipe::from_json(r#"{"kind":"perlin","octaves":3}"#).unwrap_err();
        assert!(e.to_string().contains("octaves"), "{e}");
        let e = Recipe::from_json(r#"{"kind":"perlin","fractal":{"type":"fbm","octave":3}}"#)
            .unwrap_err();
        let s = e.to_string();
        assert!(s.contains("fractal") && s.contains("octave"), "{s}");
    }

    #[test]
    fn out_of_range_names_key_value_and_range() {
        let e = Recipe::from_json(r#"{"kind":"perlin","fractal":{"type":"fbm","octaves":40}}"#)
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "recipe key `fractal.octaves` is 40; allowed 1 to 32"
        );
        let e = Recipe::from_json(r#"{"kind":"perlin","dims":5}"#).unwrap_err();
        assert_eq!(e.to_string(), "recipe key `dims` is 5; allowed 1 to 4");
        let e = Recipe::from_json(r#"{"kind":"perlin","dims":2,"period":[4]}"#).unwrap_err();
        assert!(e.to_string().contains("period"), "{e}");
    }

    #[test]
    fn wrong_type_names_the_key() {
        let e = Recipe::from_json(r#"{"kind":"perlin","seed":"x"}"#).unwrap_err();
        assert!(e.to_string().contains("seed"), "{e}");
        let e = Recipe::from_json(r#"{"kind":"plasma"}"#).unwrap_err();
        assert!(
            e.to_string().contains("kind") && e.to_string().contains("perlin"),
            "{e}"
        );
    }

    #[test]
    fn round_trip() {
        let text = r#"{"kind":"simplex","dims":3,"seed":9,"wavelength":64,
            "fractal":{"type":"ridged","octaves":5,"lacunarity":2,"gain":0.5},
            "warp":{"amplitude":8,"octaves":2},"period":[4,4,2]}"#;
        let r = Recipe::from_json(text).unwrap();
        let back = Recipe::from_json(&r.to_json()).unwrap();
        assert_eq!(r, back);
    }
}
