//! The recipe: one small serialisable description of a whole field.
//!
//! The same JSON drives the core, the CLI, Python and (later) TypeScript; its schema is
//! `spec/recipe.schema.json`, generated from the parameter table ([`crate::params`]), which also
//! gives every key's type, range and default here. Parsing and [`Recipe::validate`] reject
//! unknown keys, wrong types and out-of-range values with the key's path, the value and what is
//! allowed. Nothing here panics on bad input.

pub use crate::choices::{
    CellularReturn, Compat, FractalKind, HashMode, Interp, Kind, Metric, OutputRange,
};
use crate::error::Error;
use crate::params::{self, describe};
use serde::{Deserialize, Serialize};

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

/// The fractal part of a recipe.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fractal {
    /// The fractal type (`type` in JSON). Default fbm.
    #[serde(rename = "type", default)]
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

// The serde defaults of the keys below are the parameter table's.
fn default_octaves() -> u32 {
    params::default_u64("fractal.octaves") as u32
}
fn default_lacunarity() -> f64 {
    params::default_f64("fractal.lacunarity")
}
fn default_seed_offset() -> u64 {
    params::default_u64("fractal.seed_offset")
}

impl Fractal {
    /// fBm with the defaults (lacunarity 2, gain 1/2).
    pub fn fbm(octaves: u32) -> Self {
        Fractal {
            kind: FractalKind::Fbm,
            octaves,
            lacunarity: default_lacunarity(),
            gain: None,
            hurst: None,
            seed_offset: default_seed_offset(),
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
    #[serde(default = "default_warp_octaves")]
    pub octaves: u32,
    /// How many times the warp is applied, 1 to 8. Default 1.
    #[serde(default = "default_warp_iterations")]
    pub iterations: u32,
}

fn default_warp_octaves() -> u32 {
    params::default_u64("warp.octaves") as u32
}
fn default_warp_iterations() -> u32 {
    params::default_u64("warp.iterations") as u32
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
    #[serde(default = "default_cellular_jitter")]
    pub jitter: f64,
}

fn default_cellular_jitter() -> f64 {
    params::default_f64("cellular.jitter")
}

impl Default for CellularOptions {
    fn default() -> Self {
        CellularOptions {
            metric: Metric::default(),
            returns: CellularReturn::default(),
            jitter: default_cellular_jitter(),
        }
    }
}

/// Options of the sines kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinesOptions {
    /// Number of waves, 1 to 64. Wave j has frequency 2^(j/ per_octave) cells^-1. Default 8.
    #[serde(default = "default_waves")]
    pub waves: u32,
    /// Waves per octave (frequency doubling), 1 to 16. Default 1.
    #[serde(default = "default_per_octave")]
    pub per_octave: u32,
    /// Amplitude ∝ wavelength^exponent, -2 to 4: 0 white, 1 pink (the default), 2 brown.
    #[serde(default = "default_exponent")]
    pub exponent: f64,
}

fn default_waves() -> u32 {
    params::default_u64("sines.waves") as u32
}
fn default_per_octave() -> u32 {
    params::default_u64("sines.per_octave") as u32
}
fn default_exponent() -> f64 {
    params::default_f64("sines.exponent")
}

impl Default for SinesOptions {
    fn default() -> Self {
        SinesOptions {
            waves: default_waves(),
            per_octave: default_per_octave(),
            exponent: default_exponent(),
        }
    }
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
    #[serde(default)]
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
    params::default_u64("dims") as u32
}

/// The largest tiling period (the parameter table's limit of `period`): periods must fit the
/// prime hash's low word comfortably.
pub const MAX_PERIOD: u64 = 1 << 31;

impl Recipe {
    /// A recipe of `kind` in `dims` dimensions with every other key at its default.
    pub fn new(kind: Kind, dims: u32) -> Self {
        Recipe {
            kind,
            dims,
            seed: params::default_u64("seed"),
            hash: HashMode::default(),
            table: None,
            interp: Interp::default(),
            frequency: None,
            wavelength: None,
            range: OutputRange::default(),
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
                .unwrap_or(default_dims() as u64)
                .clamp(1, 4);
            let every = serde_json::Value::Array(vec![p.clone(); dims as usize]);
            m.insert("period".into(), every);
        }
        params::check(&mut m, false)?;
        // `params::check` has checked every key's name, type and range, so the typed reading
        // does not fail on an object it passed. Where it did, the table would have a gap:
        // debug builds (the tests, the fuzz targets) stop there, release builds refuse the
        // recipe without a key.
        let r: Recipe = serde_json::from_value(serde_json::Value::Object(m)).map_err(|e| {
            debug_assert!(false, "the parameter table passed what serde refuses: {e}");
            Error::recipe(
                "",
                format!("the recipe is not one the parameter table allows: {e}"),
            )
        })?;
        r.validate_relations()?;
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

    /// Check every key against the parameter table (type, range, alternatives, what it applies
    /// with) and the relations between keys; the first problem found is returned.
    pub fn validate(&self) -> Result<(), Error> {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(mut m)) => params::check(&mut m, true)?,
            _ => unreachable!("a recipe serialises to an object"),
        }
        self.validate_relations()
    }

    /// The checks that relate keys beyond the table: the table hash's sizes against its
    /// tables, the period against `dims` and the jitter, what `compat` reproduces.
    fn validate_relations(&self) -> Result<(), Error> {
        let d = self.dims;
        if let Some(t) = &self.table {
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
        // A nested key's dotted name is not a key of the level above.
        let e = Recipe::from_json(r#"{"kind":"perlin","table.size":256}"#).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("recipe key `table.size` is not a recipe key; allowed"),
            "{e}"
        );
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
