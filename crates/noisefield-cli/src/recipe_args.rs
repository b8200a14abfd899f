//! Recipe flags: a recipe file (JSON or TOML) plus command-line flags that mirror its keys.
//!
//! Flags are written into the recipe's JSON value and the core parses and validates the result,
//! so every range check lives in one place; errors are then traced back to the flag that set the
//! key.

use crate::CliError;
use clap::Args;
use noisefield::{Field, Recipe};
use serde_json::{Map, Value, json};
use std::path::PathBuf;

/// Flags that mirror the recipe's keys; each overrides the key of the recipe file.
#[derive(Args, Clone, Debug, Default)]
pub struct RecipeFlags {
    /// Recipe file (.json or .toml); flags override its keys.
    pub recipe: Option<PathBuf>,
    /// Noise kind: white, value, value-cubic, perlin, simplex, cellular, sines.
    #[arg(long, help_heading = "Recipe")]
    pub kind: Option<String>,
    /// Dimensions of the field, 1 to 4 (default: the number of --size axes).
    #[arg(long, help_heading = "Recipe")]
    pub dims: Option<u32>,
    /// Seed (0 to 2^64-1). Without it and without a recipe file, one is chosen at random and
    /// printed; a recipe file without `seed` means seed 0, as everywhere else.
    #[arg(long, help_heading = "Recipe")]
    pub seed: Option<u64>,
    /// Lattice hash: prime (aperiodic, default) or table (the lecture's permutation table).
    #[arg(long, help_heading = "Recipe")]
    pub hash: Option<String>,
    /// Size of the table hash's permutation, 2 to 65536 (with --hash table).
    #[arg(long, help_heading = "Recipe")]
    pub table_size: Option<u32>,
    /// Interpolation: lerp, smerp, quintic, cosine.
    #[arg(long, help_heading = "Recipe")]
    pub interp: Option<String>,
    /// Lattice cells per input unit (pixel).
    #[arg(long, help_heading = "Recipe")]
    pub frequency: Option<f64>,
    /// Input units (pixels) per lattice cell.
    #[arg(long, short = 'w', help_heading = "Recipe")]
    pub wavelength: Option<f64>,
    /// The field's value range: signed ([-1, 1]) or unit ([0, 1]).
    #[arg(long, help_heading = "Recipe")]
    pub value_range: Option<String>,
    /// Fractal: fbm, ridged, billow, turbulence, hybrid (fbm when only --octaves is given).
    #[arg(long, help_heading = "Fractal")]
    pub fractal: Option<String>,
    /// Octaves, 1 to 32.
    #[arg(long, help_heading = "Fractal")]
    pub octaves: Option<u32>,
    /// Frequency ratio between octaves, above 1 to 16.
    #[arg(long, help_heading = "Fractal")]
    pub lacunarity: Option<f64>,
    /// Amplitude ratio between octaves, above 0 to 1 (default 1/lacunarity: pink).
    #[arg(long, help_heading = "Fractal")]
    pub gain: Option<f64>,
    /// Hurst exponent, 0 to 2 (instead of --gain).
    #[arg(long, help_heading = "Fractal")]
    pub hurst: Option<f64>,
    /// Seed step between octaves (0 keeps one seed).
    #[arg(long, help_heading = "Fractal")]
    pub seed_offset: Option<u64>,
    /// Per-octave wavelength jitter, 0 to 0.5 (the lecture's pink noise without repeats).
    #[arg(long, help_heading = "Fractal")]
    pub jitter: Option<f64>,
    /// Offset of the ridged and hybrid fractals, 0 to 2.
    #[arg(long, help_heading = "Fractal")]
    pub fractal_offset: Option<f64>,
    /// Domain warp amplitude in input units (enables the warp).
    #[arg(long, help_heading = "Warp")]
    pub warp: Option<f64>,
    /// Wavelength of the warp field (input units).
    #[arg(long, help_heading = "Warp")]
    pub warp_wavelength: Option<f64>,
    /// Frequency of the warp field (cells per input unit).
    #[arg(long, help_heading = "Warp")]
    pub warp_frequency: Option<f64>,
    /// Kind of the warp field: value, perlin, simplex.
    #[arg(long, help_heading = "Warp")]
    pub warp_kind: Option<String>,
    /// Octaves of the warp field, 1 to 16.
    #[arg(long, help_heading = "Warp")]
    pub warp_octaves: Option<u32>,
    /// Warp iterations, 1 to 8.
    #[arg(long, help_heading = "Warp")]
    pub warp_iterations: Option<u32>,
    /// Tiling period in lattice cells: one value for every axis, or one per axis (4,4,2).
    #[arg(long, value_delimiter = ',', help_heading = "Recipe")]
    pub period: Option<Vec<u64>>,
    /// Cellular distance metric: euclidean, manhattan, chebyshev.
    #[arg(long, help_heading = "Cellular")]
    pub metric: Option<String>,
    /// Cellular return: f1, f2, f2-f1, cell.
    #[arg(long, help_heading = "Cellular")]
    pub cellular_return: Option<String>,
    /// Cellular feature-point jitter, 0 to 1.
    #[arg(long, help_heading = "Cellular")]
    pub cellular_jitter: Option<f64>,
    /// Sines: number of waves, 1 to 64.
    #[arg(long, help_heading = "Sines")]
    pub waves: Option<u32>,
    /// Sines: waves per octave, 1 to 16.
    #[arg(long, help_heading = "Sines")]
    pub per_octave: Option<u32>,
    /// Sines: amplitude exponent, -2 to 4 (0 white, 1 pink, 2 brown).
    #[arg(long, help_heading = "Sines")]
    pub exponent: Option<f64>,
    /// Reproduce a reference implementation: perlin2002 (3D perlin), gustavson2005 (2D/3D simplex).
    #[arg(long, help_heading = "Recipe")]
    pub compat: Option<String>,
}

/// Which flag sets which recipe key (for error messages).
const FLAG_KEYS: &[(&str, &str)] = &[
    ("kind", "--kind"),
    ("dims", "--dims"),
    ("seed", "--seed"),
    ("hash", "--hash"),
    ("table.size", "--table-size"),
    ("table", "--table-size"),
    ("interp", "--interp"),
    ("frequency", "--frequency"),
    ("wavelength", "--wavelength"),
    ("range", "--value-range"),
    ("fractal.type", "--fractal"),
    ("fractal.octaves", "--octaves"),
    ("fractal.lacunarity", "--lacunarity"),
    ("fractal.gain", "--gain"),
    ("fractal.hurst", "--hurst"),
    ("fractal.seed_offset", "--seed-offset"),
    ("fractal.jitter", "--jitter"),
    ("fractal.offset", "--fractal-offset"),
    ("warp.amplitude", "--warp"),
    ("warp.wavelength", "--warp-wavelength"),
    ("warp.frequency", "--warp-frequency"),
    ("warp.kind", "--warp-kind"),
    ("warp.octaves", "--warp-octaves"),
    ("warp.iterations", "--warp-iterations"),
    ("period", "--period"),
    ("cellular.metric", "--metric"),
    ("cellular.return", "--cellular-return"),
    ("cellular.jitter", "--cellular-jitter"),
    ("sines.waves", "--waves"),
    ("sines.per_octave", "--per-octave"),
    ("sines.exponent", "--exponent"),
    ("compat", "--compat"),
];

/// A recipe built from a file and flags, with what the user should be told about it.
pub struct Built {
    pub field: Field,
    /// The seed when it was chosen at random.
    pub random_seed: Option<u64>,
}

/// The object at `key` (made empty when absent), for flags that set keys inside it. A value
/// there that is not an object is an error, not something to replace.
fn obj<'a>(
    root: &'a mut Map<String, Value>,
    key: &str,
    flag: &str,
) -> Result<&'a mut Map<String, Value>, CliError> {
    let e = root
        .entry(key.to_string())
        .or_insert_with(|| Value::Object(Map::new()));
    match e {
        Value::Object(m) => Ok(m),
        other => Err(CliError::usage(format!(
            "{flag}: recipe key `{key}` in the recipe file is {other}; allowed an object of its \
             own keys, which {flag} adds to"
        ))),
    }
}

/// Set `k` to a flag's number; NaN and infinity are refused (JSON has no such numbers, and a
/// recipe must not silently fall back to a default).
fn put_f(m: &mut Map<String, Value>, k: &str, v: Option<f64>, flag: &str) -> Result<(), CliError> {
    if let Some(v) = v {
        let n = serde_json::Number::from_f64(v).ok_or_else(|| {
            CliError::usage(format!(
                "{flag}: is {v}; NaN and infinity are not allowed in a recipe (allowed finite \
                 numbers)"
            ))
        })?;
        m.insert(k.into(), Value::Number(n));
    }
    Ok(())
}

/// A TOML value as JSON, refusing what JSON recipes cannot hold: NaN and infinity, dates and
/// times. `path` is the key's dotted path, for the message.
fn toml_to_json(v: toml::Value, path: &str) -> Result<Value, String> {
    Ok(match v {
        toml::Value::String(s) => Value::String(s),
        toml::Value::Integer(i) => Value::from(i),
        toml::Value::Float(f) => match serde_json::Number::from_f64(f) {
            Some(n) => Value::Number(n),
            None => {
                return Err(format!(
                    "recipe key `{path}` is {f}; NaN and infinity are not allowed in a recipe \
                     (allowed finite numbers)"
                ));
            }
        },
        toml::Value::Boolean(b) => Value::Bool(b),
        toml::Value::Datetime(d) => {
            return Err(format!(
                "recipe key `{path}` is the date-time {d}; allowed numbers, strings, arrays and \
                 tables"
            ));
        }
        toml::Value::Array(a) => Value::Array(
            a.into_iter()
                .enumerate()
                .map(|(i, x)| toml_to_json(x, &format!("{path}[{i}]")))
                .collect::<Result<_, _>>()?,
        ),
        toml::Value::Table(t) => Value::Object(toml_table(t, path)?),
    })
}

fn toml_table(t: toml::Table, path: &str) -> Result<Map<String, Value>, String> {
    let mut m = Map::new();
    for (k, x) in t {
        let p = if path.is_empty() {
            k.clone()
        } else {
            format!("{path}.{k}")
        };
        m.insert(k, toml_to_json(x, &p)?);
    }
    Ok(m)
}

/// Read a recipe file into a JSON object: `.toml` as TOML, anything else as JSON.
pub fn load_file(path: &std::path::Path) -> Result<Map<String, Value>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        CliError::usage(format!(
            "recipe file `{}`: cannot read it: {e}",
            path.display()
        ))
    })?;
    let is_toml = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    let bad = |e: String| CliError::usage(format!("recipe file `{}`: {e}", path.display()));
    if is_toml {
        let t: toml::Table = toml::from_str(&text).map_err(|e| {
            CliError::usage(format!(
                "recipe file `{}`: not valid TOML: {e}",
                path.display()
            ))
        })?;
        toml_table(t, "").map_err(bad)
    } else {
        // The core's strict parser: duplicate keys and trailing text are refused, as in every
        // front end, and syntax errors give the line and column of the user's file.
        noisefield::recipe::parse_object(&text).map_err(|e| match e {
            noisefield::Error::Recipe { key, message } if key.is_empty() => bad(message),
            e => bad(e.to_string()),
        })
    }
}

fn random_seed() -> u64 {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u128(
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos()),
    );
    // Keep seeds short enough to type back.
    h.finish() % 1_000_000_000
}

impl RecipeFlags {
    /// The recipe as a JSON object: the file's keys, then the flags. `default_dims` is used when
    /// neither gives `dims`; `default_kind` when neither gives `kind`.
    pub fn to_value(
        &self,
        default_dims: u32,
        default_kind: &str,
    ) -> Result<(Map<String, Value>, Option<u64>), CliError> {
        let mut m = match &self.recipe {
            Some(p) => load_file(p)?,
            None => Map::new(),
        };
        if let Some(k) = &self.kind {
            m.insert("kind".into(), json!(k));
        }
        if !m.contains_key("kind") {
            if let Some(p) = &self.recipe {
                return Err(CliError::usage(format!(
                    "recipe file `{}`: recipe key `kind` is missing; allowed {} (or give --kind)",
                    p.display(),
                    noisefield::Kind::ALL.map(|k| k.name()).join(", ")
                )));
            }
            m.insert("kind".into(), json!(default_kind));
        }
        if let Some(d) = self.dims {
            m.insert("dims".into(), json!(d));
        }
        if !m.contains_key("dims") {
            m.insert("dims".into(), json!(default_dims));
        }
        let mut random = None;
        if let Some(s) = self.seed {
            m.insert("seed".into(), json!(s));
        }
        // With a recipe file its seed (or the recipe default, 0) holds, so a file means the
        // same field here as in every other front end; only a bare command line draws one.
        if !m.contains_key("seed") && self.recipe.is_none() {
            let s = random_seed();
            random = Some(s);
            m.insert("seed".into(), json!(s));
        }
        if let Some(h) = &self.hash {
            m.insert("hash".into(), json!(h));
        }
        if let Some(t) = self.table_size {
            obj(&mut m, "table", "--table-size")?.insert("size".into(), json!(t));
            if !m.contains_key("hash") {
                m.insert("hash".into(), json!("table"));
            }
        }
        if let Some(i) = &self.interp {
            m.insert("interp".into(), json!(i));
        }
        if self.frequency.is_some() {
            m.remove("wavelength");
        }
        if self.wavelength.is_some() {
            m.remove("frequency");
        }
        put_f(&mut m, "frequency", self.frequency, "--frequency")?;
        put_f(&mut m, "wavelength", self.wavelength, "--wavelength")?;
        if let Some(r) = &self.value_range {
            m.insert("range".into(), json!(r));
        }
        let any_fractal = self.fractal.is_some()
            || self.octaves.is_some()
            || self.lacunarity.is_some()
            || self.gain.is_some()
            || self.hurst.is_some()
            || self.seed_offset.is_some()
            || self.jitter.is_some()
            || self.fractal_offset.is_some();
        if any_fractal {
            let had = m.contains_key("fractal");
            let flag = self.fractal_flag();
            let f = obj(&mut m, "fractal", flag)?;
            if let Some(t) = &self.fractal {
                f.insert("type".into(), json!(t));
            } else if !had || !f.contains_key("type") {
                f.insert("type".into(), json!("fbm"));
            }
            if let Some(o) = self.octaves {
                f.insert("octaves".into(), json!(o));
            }
            put_f(f, "lacunarity", self.lacunarity, "--lacunarity")?;
            if self.gain.is_some() {
                f.remove("hurst");
            }
            if self.hurst.is_some() {
                f.remove("gain");
            }
            put_f(f, "gain", self.gain, "--gain")?;
            put_f(f, "hurst", self.hurst, "--hurst")?;
            if let Some(s) = self.seed_offset {
                f.insert("seed_offset".into(), json!(s));
            }
            put_f(f, "jitter", self.jitter, "--jitter")?;
            put_f(f, "offset", self.fractal_offset, "--fractal-offset")?;
        }
        let any_warp = self.warp.is_some()
            || self.warp_wavelength.is_some()
            || self.warp_frequency.is_some()
            || self.warp_kind.is_some()
            || self.warp_octaves.is_some()
            || self.warp_iterations.is_some();
        if any_warp {
            let w = obj(&mut m, "warp", "--warp")?;
            put_f(w, "amplitude", self.warp, "--warp")?;
            if !w.contains_key("amplitude") {
                return Err(CliError::usage(
                    "--warp-*: the warp needs an amplitude; give --warp AMPLITUDE (input units)",
                ));
            }
            if self.warp_frequency.is_some() {
                w.remove("wavelength");
            }
            if self.warp_wavelength.is_some() {
                w.remove("frequency");
            }
            put_f(w, "wavelength", self.warp_wavelength, "--warp-wavelength")?;
            put_f(w, "frequency", self.warp_frequency, "--warp-frequency")?;
            if let Some(k) = &self.warp_kind {
                w.insert("kind".into(), json!(k));
            }
            if let Some(o) = self.warp_octaves {
                w.insert("octaves".into(), json!(o));
            }
            if let Some(i) = self.warp_iterations {
                w.insert("iterations".into(), json!(i));
            }
        }
        if let Some(p) = &self.period {
            let d = m.get("dims").and_then(|d| d.as_u64()).unwrap_or(2) as usize;
            let p = if p.len() == 1 {
                vec![p[0]; d]
            } else {
                p.clone()
            };
            m.insert("period".into(), json!(p));
        }
        if self.metric.is_some() || self.cellular_return.is_some() || self.cellular_jitter.is_some()
        {
            let c = obj(
                &mut m,
                "cellular",
                "--metric/--cellular-return/--cellular-jitter",
            )?;
            if let Some(v) = &self.metric {
                c.insert("metric".into(), json!(v));
            }
            if let Some(v) = &self.cellular_return {
                c.insert("return".into(), json!(v));
            }
            put_f(c, "jitter", self.cellular_jitter, "--cellular-jitter")?;
        }
        if self.waves.is_some() || self.per_octave.is_some() || self.exponent.is_some() {
            let s = obj(&mut m, "sines", "--waves/--per-octave/--exponent")?;
            if let Some(v) = self.waves {
                s.insert("waves".into(), json!(v));
            }
            if let Some(v) = self.per_octave {
                s.insert("per_octave".into(), json!(v));
            }
            put_f(s, "exponent", self.exponent, "--exponent")?;
        }
        if let Some(c) = &self.compat {
            m.insert("compat".into(), json!(c));
        }
        Ok((m, random))
    }

    /// The first fractal flag given, for messages about the `fractal` object.
    fn fractal_flag(&self) -> &'static str {
        [
            (self.fractal.is_some(), "--fractal"),
            (self.octaves.is_some(), "--octaves"),
            (self.lacunarity.is_some(), "--lacunarity"),
            (self.gain.is_some(), "--gain"),
            (self.hurst.is_some(), "--hurst"),
            (self.seed_offset.is_some(), "--seed-offset"),
            (self.jitter.is_some(), "--jitter"),
        ]
        .into_iter()
        .find_map(|(given, flag)| given.then_some(flag))
        .unwrap_or("--fractal-offset")
    }

    /// Whether the flag that sets `key` was given.
    fn flag_for(&self, key: &str) -> Option<&'static str> {
        let base = key.split('[').next().unwrap_or(key);
        let flag = FLAG_KEYS
            .iter()
            .find(|(k, _)| *k == base)
            .map(|(_, f)| *f)?;
        let given = match flag {
            "--kind" => self.kind.is_some(),
            "--dims" => self.dims.is_some(),
            "--seed" => self.seed.is_some(),
            "--hash" => self.hash.is_some(),
            "--table-size" => self.table_size.is_some(),
            "--interp" => self.interp.is_some(),
            "--frequency" => self.frequency.is_some(),
            "--wavelength" => self.wavelength.is_some(),
            "--value-range" => self.value_range.is_some(),
            "--fractal" => self.fractal.is_some(),
            "--octaves" => self.octaves.is_some(),
            "--lacunarity" => self.lacunarity.is_some(),
            "--gain" => self.gain.is_some(),
            "--hurst" => self.hurst.is_some(),
            "--seed-offset" => self.seed_offset.is_some(),
            "--jitter" => self.jitter.is_some(),
            "--fractal-offset" => self.fractal_offset.is_some(),
            "--warp" => self.warp.is_some(),
            "--warp-wavelength" => self.warp_wavelength.is_some(),
            "--warp-frequency" => self.warp_frequency.is_some(),
            "--warp-kind" => self.warp_kind.is_some(),
            "--warp-octaves" => self.warp_octaves.is_some(),
            "--warp-iterations" => self.warp_iterations.is_some(),
            "--period" => self.period.is_some(),
            "--metric" => self.metric.is_some(),
            "--cellular-return" => self.cellular_return.is_some(),
            "--cellular-jitter" => self.cellular_jitter.is_some(),
            "--waves" => self.waves.is_some(),
            "--per-octave" => self.per_octave.is_some(),
            "--exponent" => self.exponent.is_some(),
            "--compat" => self.compat.is_some(),
            _ => false,
        };
        given.then_some(flag)
    }

    /// Explain a core error in terms of the flag or the file that caused it.
    pub fn explain(&self, e: &noisefield::Error) -> CliError {
        let msg = e.to_string();
        if let noisefield::Error::Recipe { key, .. } = e {
            if let Some(flag) = self.flag_for(key) {
                return CliError::usage(format!("{flag}: {msg}"));
            }
            if let Some(p) = &self.recipe {
                return CliError::usage(format!("recipe file `{}`: {msg}", p.display()));
            }
            return CliError::usage(msg);
        }
        CliError::usage(msg)
    }

    /// Parse and compile the recipe.
    pub fn build_with(
        &self,
        m: Map<String, Value>,
        random: Option<u64>,
    ) -> Result<Built, CliError> {
        let recipe = Recipe::from_value(Value::Object(m)).map_err(|e| self.explain(&e))?;
        let field = Field::new(recipe).map_err(|e| self.explain(&e))?;
        Ok(Built {
            field,
            random_seed: random,
        })
    }

    /// Parse and compile the recipe with the given defaults.
    pub fn build(&self, default_dims: u32, default_kind: &str) -> Result<Built, CliError> {
        let (m, random) = self.to_value(default_dims, default_kind)?;
        self.build_with(m, random)
    }
}
