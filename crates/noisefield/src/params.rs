//! The parameter table: every recipe key declared once, with its type, allowed range, default,
//! command-line flag and description.
//!
//! Everything else is derived from [`PARAMS`]: [`check`] (every key known, of its type, in its
//! range; required keys present; exclusive pairs not both given; a kind's options only with
//! that kind), [`schema`] (`spec/recipe.schema.json`, which a test compares with the committed
//! file), the CLI's recipe flags (`noisefield-cli`'s `recipe_args`) and the keys Python and
//! JavaScript accept. Checks that relate several keys beyond these (the table hash's sizes
//! against its tables, the period's length against `dims`, `compat`'s kinds) are in
//! [`crate::Recipe::validate`].
//!
//! ```
//! use noisefield::params;
//! let octaves = params::param("fractal.octaves").unwrap();
//! assert_eq!(octaves.allowed(), "1 to 32");
//! let e = noisefield::Recipe::from_json(r#"{"kind": "perlin", "fractal": {"octaves": 40}}"#);
//! assert_eq!(e.unwrap_err().to_string(), "recipe key `fractal.octaves` is 40; allowed 1 to 32");
//! ```

use crate::choices::{
    CellularReturn, Compat, FractalKind, HashMode, Interp, Kind, Metric, OutputRange,
};
use crate::error::Error;
use serde_json::{Map, Value, json};

/// What a key holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Type {
    /// A whole number in the key's range.
    Integer,
    /// A number in the key's range (JSON has no NaN or infinity).
    Number,
    /// One of these names.
    Choice(&'static [&'static str]),
    /// An object whose keys are the table's entries below this one (`fractal` holds
    /// `fractal.octaves`, ...).
    Object,
    /// One whole number per axis, each in the key's range, or one number for every axis.
    PerAxis,
    /// An array of whole numbers, each in the key's range; its length in [`Param`]'s `length`.
    IntegerList,
    /// An array of numbers, each in the key's range; its length in [`Param`]'s `length`.
    NumberList,
}

/// One end of a range: the number, its text as written in the table, and whether the end
/// itself is excluded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// The limit (exact for every limit in the table: small integers, powers of two and
    /// decimal powers of ten that are what a person types).
    pub value: f64,
    /// The limit as the table writes it (`1e9`, `2147483648`), for messages and the schema.
    pub text: &'static str,
    /// Whether values equal to the limit are outside the range.
    pub exclusive: bool,
}

impl Limit {
    /// The limit as a person writes it (the table's text without a literal's type suffix).
    pub fn shown(&self) -> &'static str {
        self.text.trim_end_matches("u64")
    }
}

/// The allowed values of a number: from `low` to `high`, each end included unless exclusive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The lower end.
    pub low: Limit,
    /// The upper end (always included in this table).
    pub high: Limit,
}

impl Range {
    /// Whether `v` lies in the range.
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.low.exclusive {
            v > self.low.value
        } else {
            v >= self.low.value
        };
        above && v <= self.high.value
    }

    /// The range in words: `1 to 32`, `greater than 0, at most 1e9`.
    pub fn text(&self) -> String {
        let (low, high) = (self.low.shown(), self.high.shown());
        if self.low.exclusive {
            format!("greater than {low}, at most {high}")
        } else {
            format!("{low} to {high}")
        }
    }
}

/// `range!(1 to 32)` or `range!(above 0 to 1e9)`: a [`Range`] whose texts are the literals as
/// written.
macro_rules! range {
    (above $low:literal to $high:literal) => {
        Some(Range {
            low: Limit {
                value: $low as f64,
                text: stringify!($low),
                exclusive: true,
            },
            high: Limit {
                value: $high as f64,
                text: stringify!($high),
                exclusive: false,
            },
        })
    };
    ($low:literal to $high:literal) => {
        Some(Range {
            low: Limit {
                value: $low as f64,
                text: stringify!($low),
                exclusive: false,
            },
            high: Limit {
                value: $high as f64,
                text: stringify!($high),
                exclusive: false,
            },
        })
    };
}

/// A key's default, as the recipe type applies it when the key is absent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Default {
    /// No default: the key is required, or its absence means "not used".
    None,
    /// A whole number.
    Integer(u64),
    /// A number.
    Number(f64),
    /// A choice's name.
    Name(&'static str),
    /// A default that depends on other keys, in words.
    Described(&'static str),
}

/// How the CLI offers a key as a flag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flag {
    /// The long flag without dashes (`octaves` is `--octaves`).
    pub long: &'static str,
    /// A one-letter flag, if any.
    pub short: Option<char>,
    /// The `--help` section it is listed in.
    pub heading: &'static str,
    /// What the flag means beyond the key's description (the CLI's own defaults).
    pub note: &'static str,
}

/// One recipe key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Param {
    /// The key's dotted path: `seed`, `fractal.octaves`.
    pub key: &'static str,
    /// What it holds.
    pub ty: Type,
    /// Allowed numbers (of the value, or of each entry of a list or per-axis key).
    pub range: Option<Range>,
    /// Words after the range in messages (`lattice cells`).
    pub unit: &'static str,
    /// Allowed lengths of a list or per-axis key.
    pub length: Option<(usize, usize)>,
    /// Its default.
    pub default: Default,
    /// Whether its object (the recipe, for top-level keys) must give it.
    pub required: bool,
    /// A key of the same object that must not be given with it (the two are alternatives).
    pub excludes: Option<&'static str>,
    /// The key and value it belongs to: `cellular` only with `kind` = `cellular`.
    pub only_with: Option<(&'static str, &'static str)>,
    /// Its command-line flag, if the CLI offers one.
    pub flag: Option<Flag>,
    /// One or two sentences on what it means.
    pub doc: &'static str,
}

impl Param {
    const fn new(key: &'static str, ty: Type, doc: &'static str) -> Param {
        Param {
            key,
            ty,
            range: None,
            unit: "",
            length: None,
            default: Default::None,
            required: false,
            excludes: None,
            only_with: None,
            flag: None,
            doc,
        }
    }
    const fn range(mut self, range: Option<Range>) -> Param {
        self.range = range;
        self
    }
    const fn unit(mut self, unit: &'static str) -> Param {
        self.unit = unit;
        self
    }
    const fn length(mut self, low: usize, high: usize) -> Param {
        self.length = Some((low, high));
        self
    }
    const fn default(mut self, default: Default) -> Param {
        self.default = default;
        self
    }
    const fn required(mut self) -> Param {
        self.required = true;
        self
    }
    const fn excludes(mut self, key: &'static str) -> Param {
        self.excludes = Some(key);
        self
    }
    const fn only_with(mut self, key: &'static str, value: &'static str) -> Param {
        self.only_with = Some((key, value));
        self
    }
    const fn flag(mut self, long: &'static str, heading: &'static str) -> Param {
        self.flag = Some(Flag {
            long,
            short: None,
            heading,
            note: "",
        });
        self
    }
    const fn short(mut self, short: char) -> Param {
        if let Some(f) = &mut self.flag {
            f.short = Some(short);
        }
        self
    }
    const fn note(mut self, note: &'static str) -> Param {
        if let Some(f) = &mut self.flag {
            f.note = note;
        }
        self
    }

    /// The key's last segment, as it appears inside its object (`octaves`).
    pub fn name(&self) -> &'static str {
        self.key.rsplit('.').next().unwrap_or(self.key)
    }

    /// The object holding the key (`fractal`), or "" for the recipe itself.
    pub fn parent(&self) -> &'static str {
        self.key.rsplit_once('.').map_or("", |(p, _)| p)
    }

    /// What is allowed, in words, as the messages end: `1 to 32`, `"lerp", "smerp", ...`.
    pub fn allowed(&self) -> String {
        let range = self.range.map(|r| r.text());
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        match self.ty {
            Type::Integer | Type::Number => format!("{}{unit}", range.unwrap_or_default()),
            Type::Choice(names) => quoted(names),
            Type::Object => format!(
                "an object of its own keys ({})",
                children(self.key)
                    .map(|p| p.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Type::PerAxis => format!(
                "one whole number for every axis or one per axis, each {}{unit}",
                range.unwrap_or_default()
            ),
            Type::IntegerList | Type::NumberList => {
                let (lo, hi) = self.length.unwrap_or((0, usize::MAX));
                let what = if self.ty == Type::IntegerList {
                    "whole numbers"
                } else {
                    "numbers"
                };
                format!(
                    "an array of {lo} to {hi} {what}, each {}{unit}",
                    range.unwrap_or_default()
                )
            }
        }
    }

    /// What is allowed, with the type named, for values of the wrong type: `a whole number from
    /// 1 to 32`.
    fn allowed_typed(&self) -> String {
        match self.ty {
            Type::Integer => format!("a whole number from {}", self.allowed()),
            Type::Number => format!("a number {}", self.number_words()),
            _ => self.allowed(),
        }
    }

    /// A number range as words that follow "a number": `from -2 to 4`, `greater than 0, ...`.
    fn number_words(&self) -> String {
        match self.range {
            Some(r) if !r.low.exclusive => format!("from {}", self.allowed()),
            _ => self.allowed(),
        }
    }

    /// Check one value against the key's type and range (not its neighbours), writing whole
    /// numbers given as floats (`3.0`, which JSON Schema counts as an integer) as integers.
    /// `typed` says the value comes from serialising a [`crate::Recipe`] built in code, where a
    /// null number was NaN or infinity.
    fn check_value(&self, v: &mut Value, typed: bool) -> Result<(), Error> {
        let bad = |shown: String, allowed: String| {
            Err(Error::recipe(
                self.key,
                format!("is {shown}; allowed {allowed}"),
            ))
        };
        if v.is_null() && typed && matches!(self.ty, Type::Number | Type::NumberList) {
            return bad("not a finite number".into(), self.allowed_typed());
        }
        match self.ty {
            Type::Integer | Type::Number => {
                let Some(n) = v.as_number() else {
                    return bad(describe(v), self.allowed_typed());
                };
                let f = n.as_f64().unwrap_or(f64::NAN);
                if self.ty == Type::Integer && !(n.is_u64() || n.is_i64()) {
                    // A fraction, or a whole number beyond 64 bits (no integer key reaches
                    // there); a whole float within 64 bits is that integer.
                    if f.fract() == 0.0 && (0.0..18446744073709551616.0).contains(&f) {
                        *v = Value::from(f as u64);
                    } else if f.fract() == 0.0 && (-9223372036854775808.0..0.0).contains(&f) {
                        *v = Value::from(f as i64);
                    } else {
                        return bad(number(v), self.allowed_typed());
                    }
                }
                if let Some(r) = self.range
                    && !r.contains(f)
                {
                    return bad(number(v), self.allowed());
                }
                Ok(())
            }
            Type::Choice(names) => match v.as_str() {
                Some(s) if names.contains(&s) => Ok(()),
                _ => bad(describe(v), self.allowed()),
            },
            Type::Object => match v {
                Value::Object(_) => Ok(()),
                _ => bad(describe(v), self.allowed()),
            },
            Type::PerAxis => match v {
                Value::Array(a) => self.check_entries(a, Type::Integer, true),
                Value::Number(_) => Param {
                    ty: Type::Integer,
                    ..*self
                }
                .check_value(v, typed),
                _ => bad(describe(v), self.allowed()),
            },
            Type::IntegerList | Type::NumberList => {
                let Value::Array(a) = v else {
                    return bad(describe(v), self.allowed());
                };
                if let Some((lo, hi)) = self.length
                    && !(lo..=hi).contains(&a.len())
                {
                    return bad(format!("an array of {} entries", a.len()), self.allowed());
                }
                let item = if self.ty == Type::IntegerList {
                    Type::Integer
                } else {
                    Type::Number
                };
                self.check_entries(a, item, typed)
            }
        }
    }

    /// Check each entry of a list as a key of type `item` named `key[i]`.
    fn check_entries(&self, entries: &mut [Value], item: Type, typed: bool) -> Result<(), Error> {
        let entry = Param { ty: item, ..*self };
        for (i, x) in entries.iter_mut().enumerate() {
            entry.check_value(x, typed).map_err(|e| match e {
                Error::Recipe { message, .. } => {
                    Error::recipe(format!("{}[{i}]", self.key), message)
                }
                e => e,
            })?;
        }
        Ok(())
    }
}

/// Flag headings of the CLI's `--help`.
const RECIPE: &str = "Recipe";
const FRACTAL: &str = "Fractal";
const WARP: &str = "Warp";
const CELLULAR: &str = "Cellular";
const SINES: &str = "Sines";

/// Every recipe key, each object before its own keys, in the order of the documentation.
pub const PARAMS: &[Param] = &[
    Param::new("kind", Type::Choice(&Kind::NAMES), "The noise kind.")
        .required()
        .flag("kind", RECIPE),
    Param::new("dims", Type::Integer, "Dimensions of the field.")
        .range(range!(1 to 4))
        .default(Default::Integer(2))
        .flag("dims", RECIPE)
        .note("The CLI's default is the number of --size axes."),
    Param::new("seed", Type::Integer, "The 64-bit seed.")
        .range(range!(0 to 18446744073709551615u64))
        .unit("(2^64 - 1)")
        .default(Default::Integer(0))
        .flag("seed", RECIPE)
        .note(
            "Without it and without a recipe file, the CLI draws one at random and prints it; \
             a recipe file without `seed` means seed 0, as everywhere else.",
        ),
    Param::new(
        "hash",
        Type::Choice(&HashMode::NAMES),
        "How lattice cells become random numbers: prime, a 64-bit integer hash of the whole \
         cell (aperiodic); table, the lecture's hashTable + noiseTable (periodic with the table \
         size).",
    )
    .default(Default::Name("prime"))
    .flag("hash", RECIPE),
    Param::new("table", Type::Object, "Options of the table hash.").only_with("hash", "table"),
    Param::new(
        "table.size",
        Type::Integer,
        "Size of the permutation hashTable; must agree with `table.hash_table` when both are \
         given.",
    )
    .range(range!(2 to 65536))
    .default(Default::Described(
        "the length of `table.hash_table` when given, else 256",
    ))
    .flag("table-size", RECIPE),
    Param::new(
        "table.noise_size",
        Type::Integer,
        "Size of noiseTable; must agree with `table.noise_table` when both are given.",
    )
    .range(range!(2 to 65536))
    .default(Default::Described(
        "the length of `table.noise_table` when given, else `table.size`",
    )),
    Param::new(
        "table.hash_table",
        Type::IntegerList,
        "An explicit permutation of 0 .. size - 1, used for every octave (the seed is then not \
         used for it).",
    )
    .range(range!(0 to 65535))
    .length(2, 65536),
    Param::new(
        "table.noise_table",
        Type::NumberList,
        "Explicit lattice values.",
    )
    .range(range!(0 to 1))
    .length(2, 65536),
    Param::new(
        "interp",
        Type::Choice(&Interp::NAMES),
        "Interpolation of value and perlin noise: lerp (C0), smerp = 3t^2 - 2t^3 (the \
         lecture's S-curve, C1), quintic = 6t^5 - 15t^4 + 10t^3 (C2), cosine (C1).",
    )
    .default(Default::Name("quintic"))
    .flag("interp", RECIPE),
    Param::new(
        "frequency",
        Type::Number,
        "Lattice cells per input unit (pixel).",
    )
    .range(range!(above 0 to 1e9))
    .default(Default::Described("1, or 1 / `wavelength`"))
    .flag("frequency", RECIPE),
    Param::new(
        "wavelength",
        Type::Number,
        "Input units (pixels) per lattice cell: the lecture's distance between lattice lines.",
    )
    .range(range!(1e-9 to 1e12))
    .excludes("frequency")
    .flag("wavelength", RECIPE)
    .short('w'),
    Param::new(
        "range",
        Type::Choice(&OutputRange::NAMES),
        "The output range: signed [-1, 1] or unit [0, 1].",
    )
    .default(Default::Name("signed"))
    .flag("value-range", RECIPE),
    Param::new(
        "fractal",
        Type::Object,
        "A fractal sum of octaves; without it, one octave.",
    ),
    Param::new(
        "fractal.type",
        Type::Choice(&FractalKind::NAMES),
        "The fractal: fbm (the lecture's pink noise), ridged, billow, turbulence, hybrid.",
    )
    .default(Default::Name("fbm"))
    .flag("fractal", FRACTAL),
    Param::new("fractal.octaves", Type::Integer, "Number of octaves.")
        .range(range!(1 to 32))
        .default(Default::Integer(6))
        .flag("octaves", FRACTAL),
    Param::new(
        "fractal.lacunarity",
        Type::Number,
        "Frequency ratio between octaves.",
    )
    .range(range!(above 1 to 16))
    .default(Default::Number(2.0))
    .flag("lacunarity", FRACTAL),
    Param::new(
        "fractal.gain",
        Type::Number,
        "Amplitude ratio between octaves.",
    )
    .range(range!(above 0 to 1))
    .default(Default::Described(
        "1 / lacunarity: amplitude proportional to wavelength, pink noise",
    ))
    .flag("gain", FRACTAL),
    Param::new(
        "fractal.hurst",
        Type::Number,
        "Hurst exponent H, the alternative to `gain`: gain = lacunarity^-H.",
    )
    .range(range!(0 to 2))
    .excludes("gain")
    .flag("hurst", FRACTAL),
    Param::new(
        "fractal.seed_offset",
        Type::Integer,
        "Octave i uses seed + i * seed_offset (wrapping); 0 keeps one seed.",
    )
    .range(range!(0 to 18446744073709551615u64))
    .unit("(2^64 - 1)")
    .default(Default::Integer(1))
    .flag("seed-offset", FRACTAL),
    Param::new(
        "fractal.jitter",
        Type::Number,
        "Per-octave wavelength jitter: octave i's frequency is scaled by 1 + jitter * r_i with \
         r_i in [-1, 1) from the seed (the lecture's \"rescale each wavelength a little\"); \
         must be 0 with a period.",
    )
    .range(range!(0 to 0.5))
    .default(Default::Number(0.0))
    .flag("jitter", FRACTAL),
    Param::new(
        "fractal.offset",
        Type::Number,
        "Offset of the ridged and hybrid multifractals.",
    )
    .range(range!(0 to 2))
    .default(Default::Described("1 for ridged, 0.7 for hybrid"))
    .flag("fractal-offset", FRACTAL),
    Param::new(
        "warp",
        Type::Object,
        "Domain warp: p <- p + amplitude * w(p), `iterations` times, with w a vector of fBm \
         fields.",
    ),
    Param::new(
        "warp.amplitude",
        Type::Number,
        "Displacement in input units; giving the flag enables the warp.",
    )
    .range(range!(0 to 1e6))
    .required()
    .flag("warp", WARP),
    Param::new(
        "warp.frequency",
        Type::Number,
        "Frequency of the warp field, in cells per input unit.",
    )
    .range(range!(above 0 to 1e9))
    .default(Default::Described("the field's frequency"))
    .flag("warp-frequency", WARP),
    Param::new(
        "warp.wavelength",
        Type::Number,
        "Wavelength of the warp field, in input units.",
    )
    .range(range!(1e-9 to 1e12))
    .excludes("frequency")
    .flag("warp-wavelength", WARP),
    Param::new(
        "warp.kind",
        Type::Choice(&["value", "perlin", "simplex"]),
        "Kind of the warp field.",
    )
    .default(Default::Name("simplex"))
    .flag("warp-kind", WARP),
    Param::new(
        "warp.octaves",
        Type::Integer,
        "fBm octaves of each warp component.",
    )
    .range(range!(1 to 16))
    .default(Default::Integer(1))
    .flag("warp-octaves", WARP),
    Param::new(
        "warp.iterations",
        Type::Integer,
        "How many times the warp is applied.",
    )
    .range(range!(1 to 8))
    .default(Default::Integer(1))
    .flag("warp-iterations", WARP),
    Param::new(
        "period",
        Type::PerAxis,
        "Tiling period in lattice cells at the base frequency: one entry per axis, or one \
         number for every axis. Octave i repeats every period * lacunarity^i cells, which \
         must be whole.",
    )
    .range(range!(1 to 2147483648u64))
    .unit("lattice cells")
    .length(1, 4)
    .flag("period", RECIPE),
    Param::new("cellular", Type::Object, "Options of the cellular kind.")
        .only_with("kind", "cellular"),
    Param::new(
        "cellular.metric",
        Type::Choice(&Metric::NAMES),
        "Distance metric.",
    )
    .default(Default::Name("euclidean"))
    .flag("metric", CELLULAR),
    Param::new(
        "cellular.return",
        Type::Choice(&CellularReturn::NAMES),
        "What is returned: the distance to the nearest (f1) or second nearest (f2) feature \
         point, their difference (f2-f1, cell borders), or the nearest cell's random value \
         (cell: flat Voronoi cells).",
    )
    .default(Default::Name("f1"))
    .flag("cellular-return", CELLULAR),
    Param::new(
        "cellular.jitter",
        Type::Number,
        "How far feature points stray from the cell centre.",
    )
    .range(range!(0 to 1))
    .default(Default::Number(1.0))
    .flag("cellular-jitter", CELLULAR),
    Param::new("sines", Type::Object, "Options of the sines kind.").only_with("kind", "sines"),
    Param::new(
        "sines.waves",
        Type::Integer,
        "Number of waves; wave j has frequency 2^(j / per_octave) cells^-1.",
    )
    .range(range!(1 to 64))
    .default(Default::Integer(8))
    .flag("waves", SINES),
    Param::new(
        "sines.per_octave",
        Type::Integer,
        "Waves per octave (frequency doubling).",
    )
    .range(range!(1 to 16))
    .default(Default::Integer(1))
    .flag("per-octave", SINES),
    Param::new(
        "sines.exponent",
        Type::Number,
        "Amplitude proportional to wavelength^exponent: 0 white, 1 pink, 2 brown.",
    )
    .range(range!(-2 to 4))
    .default(Default::Number(1.0))
    .flag("exponent", SINES),
    Param::new(
        "compat",
        Type::Choice(&Compat::NAMES),
        "Reproduce a reference implementation instead: perlin2002 (Ken Perlin's Improved \
         Noise, 3D perlin) or gustavson2005 (Gustavson's simplex, 2D and 3D).",
    )
    .flag("compat", RECIPE),
];

/// The table's entry for a dotted key (`fractal.octaves`).
pub fn param(key: &str) -> Option<&'static Param> {
    PARAMS.iter().find(|p| p.key == key)
}

/// The entries directly inside the object `parent` ("" for the recipe's top level).
pub fn children(parent: &str) -> impl Iterator<Item = &'static Param> + '_ {
    PARAMS.iter().filter(move |p| p.parent() == parent)
}

/// The key given as the alternative of `key` (`wavelength` for `frequency` and back), as a
/// dotted path.
pub fn alternative(key: &str) -> Option<String> {
    let p = param(key)?;
    let sibling = |name: &str| {
        if p.parent().is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", p.parent())
        }
    };
    if let Some(x) = p.excludes {
        return Some(sibling(x));
    }
    children(p.parent())
        .find(|q| q.excludes == Some(p.name()))
        .map(|q| q.key.to_string())
}

/// The default of a key that has a plain one (the recipe type's serde defaults read it here).
pub(crate) fn default_u64(key: &str) -> u64 {
    match param(key).map(|p| p.default) {
        Some(Default::Integer(v)) => v,
        _ => unreachable!("the table gives `{key}` a whole-number default"),
    }
}

/// The default of a key with a number default.
pub(crate) fn default_f64(key: &str) -> f64 {
    match param(key).map(|p| p.default) {
        Some(Default::Number(v)) => v,
        _ => unreachable!("the table gives `{key}` a number default"),
    }
}

/// Check a recipe object against the table: every key known, of its type and in its range;
/// required keys present; alternatives not both given; a kind's or hash's options only with
/// it. The first problem found, in the object's own key order, is returned with the key's
/// path, the value and what is allowed. `typed`: the object is a serialised [`crate::Recipe`]
/// (where NaN and infinity became null).
pub fn check(recipe: &mut Map<String, Value>, typed: bool) -> Result<(), Error> {
    let owners: Map<String, Value> = recipe
        .iter()
        .filter(|(_, v)| v.is_string())
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    check_object(recipe, "", &owners, typed)
}

/// Check `object` (at `prefix`); `root` holds the recipe's top-level choices, which decide
/// what `only_with` keys apply with.
fn check_object(
    object: &mut Map<String, Value>,
    prefix: &str,
    root: &Map<String, Value>,
    typed: bool,
) -> Result<(), Error> {
    let names: Vec<String> = object.keys().cloned().collect();
    for name in &names {
        let key = join(prefix, name);
        // A dotted name (`"table.size"` at the top level) is no key: its last part must be the
        // entry's own name.
        let Some(p) = param(&key).filter(|p| p.name() == name) else {
            let known: Vec<&str> = children(prefix).map(|p| p.name()).collect();
            let place = if prefix.is_empty() {
                "recipe keys".to_string()
            } else {
                format!("keys of `{prefix}`")
            };
            return Err(Error::recipe(
                key,
                format!("is not a recipe key; allowed {place}: {}", known.join(", ")),
            ));
        };
        let v = object.get_mut(name).expect("a key of the object");
        p.check_value(v, typed)?;
        if let Value::Object(inner) = v {
            check_object(inner, &key, root, typed)?;
        }
        if let Some(other) = p.excludes
            && object.contains_key(other)
        {
            return Err(Error::recipe(
                key,
                format!(
                    "is given together with `{}`; give one of them",
                    join(prefix, other)
                ),
            ));
        }
        if let Some((owner, want)) = p.only_with {
            let default = match param(owner).map(|o| o.default) {
                Some(Default::Name(d)) => Some(d),
                _ => None,
            };
            let have = match (root.get(owner).and_then(|v| v.as_str()), default) {
                (Some(v), _) if v == want => None,
                (Some(v), _) => Some(format!("\"{v}\"")),
                (None, Some(d)) if d == want => None,
                (None, Some(d)) => Some(format!("not given (so \"{d}\")")),
                (None, None) => Some("not given".to_string()),
            };
            if let Some(have) = have {
                return Err(Error::recipe(
                    key,
                    format!(
                        "is given but `{owner}` is {have}; `{}` applies only with `{owner}` = \
                         \"{want}\"",
                        p.key
                    ),
                ));
            }
        }
    }
    for p in children(prefix).filter(|p| p.required) {
        if !object.contains_key(p.name()) {
            return Err(Error::recipe(
                p.key,
                format!("is missing; allowed {}", p.allowed_typed()),
            ));
        }
    }
    Ok(())
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

/// `"a", "b", "c"`.
fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A JSON value's type, with the value where it is short, for messages.
pub(crate) fn describe(v: &Value) -> String {
    match v {
        Value::Array(_) => "an array".into(),
        Value::Object(_) => "an object".into(),
        Value::String(s) if s.chars().count() <= 40 => format!("{s:?}"),
        Value::String(s) => format!("a string of {} characters", s.chars().count()),
        Value::Number(_) => number(v),
        other => other.to_string(),
    }
}

/// A number as a person wrote it: whole numbers in full up to 64 bits and a little beyond,
/// very large or small ones in exponent form (never 300 digits).
fn number(v: &Value) -> String {
    match v.as_number() {
        Some(n) if n.is_u64() || n.is_i64() => n.to_string(),
        Some(n) => {
            let f = n.as_f64().unwrap_or(f64::NAN);
            let a = f.abs();
            if f.fract() == 0.0 && a < 1e21 {
                format!("{f:.0}")
            } else if a >= 1e21 || (a != 0.0 && a < 1e-6) {
                format!("{f:e}")
            } else {
                format!("{f}")
            }
        }
        None => v.to_string(),
    }
}

/// A number limit as a JSON number: integers exact (the seed's 2^64 - 1 included).
fn limit_json(l: &Limit) -> Value {
    serde_json::from_str(l.shown()).unwrap_or_else(|_| json!(l.value))
}

/// The recipe's JSON Schema (draft 2020-12), generated from the table: the text of
/// `spec/recipe.schema.json`.
pub fn schema() -> Value {
    let mut s = Map::new();
    s.insert(
        "$schema".into(),
        json!("https://json-schema.org/draft/2020-12/schema"),
    );
    s.insert(
        "$id".into(),
        json!("https://noisefield.invalid/spec/recipe.schema.json"),
    );
    s.insert("title".into(), json!("noisefield recipe"));
    s.insert(
        "description".into(),
        json!(
            "One field: its kind, dimension, seed, hashing, interpolation, frequency, fractal, \
             warp, tiling period and output range. The same file drives the Rust core, the CLI, \
             Python and JavaScript. Unknown keys are errors. Coordinates are in input units (e.g. \
             pixels); the lattice has `frequency` cells per input unit (= 1 / `wavelength`). \
             Generated from the parameter table in crates/noisefield/src/params.rs: do not edit."
        ),
    );
    object_schema("", &mut s);
    Value::Object(s)
}

fn object_schema(prefix: &str, s: &mut Map<String, Value>) {
    s.insert("type".into(), json!("object"));
    s.insert("additionalProperties".into(), json!(false));
    let required: Vec<&str> = children(prefix)
        .filter(|p| p.required)
        .map(|p| p.name())
        .collect();
    if !required.is_empty() {
        s.insert("required".into(), json!(required));
    }
    let mut props = Map::new();
    for p in children(prefix) {
        props.insert(p.name().into(), Value::Object(param_schema(p)));
    }
    s.insert("properties".into(), Value::Object(props));
}

fn bounds(range: Option<Range>, s: &mut Map<String, Value>) {
    if let Some(r) = range {
        let low = if r.low.exclusive {
            "exclusiveMinimum"
        } else {
            "minimum"
        };
        s.insert(low.into(), limit_json(&r.low));
        s.insert("maximum".into(), limit_json(&r.high));
    }
}

fn param_schema(p: &Param) -> Map<String, Value> {
    let mut s = Map::new();
    match p.ty {
        Type::Integer => {
            s.insert("type".into(), json!("integer"));
            bounds(p.range, &mut s);
        }
        Type::Number => {
            s.insert("type".into(), json!("number"));
            bounds(p.range, &mut s);
        }
        Type::Choice(names) => {
            s.insert("enum".into(), json!(names));
        }
        Type::Object => {}
        Type::PerAxis => {
            s.insert("type".into(), json!(["array", "integer"]));
            let mut items = Map::new();
            items.insert("type".into(), json!("integer"));
            bounds(p.range, &mut items);
            s.insert("items".into(), Value::Object(items));
            bounds(p.range, &mut s);
        }
        Type::IntegerList | Type::NumberList => {
            s.insert("type".into(), json!("array"));
            let mut items = Map::new();
            let t = if p.ty == Type::IntegerList {
                "integer"
            } else {
                "number"
            };
            items.insert("type".into(), json!(t));
            bounds(p.range, &mut items);
            s.insert("items".into(), Value::Object(items));
        }
    }
    if let Some((lo, hi)) = p.length {
        s.insert("minItems".into(), json!(lo));
        s.insert("maxItems".into(), json!(hi));
    }
    match p.default {
        Default::Integer(v) => {
            s.insert("default".into(), json!(v));
        }
        Default::Number(v) => {
            s.insert("default".into(), json!(v));
        }
        Default::Name(v) => {
            s.insert("default".into(), json!(v));
        }
        Default::None | Default::Described(_) => {}
    }
    s.insert("description".into(), json!(description(p)));
    if p.ty == Type::Object {
        object_schema(p.key, &mut s);
    }
    s
}

/// The key's description with what the table adds: per-kind summaries, a described default,
/// its alternative, what it applies with.
pub fn description(p: &Param) -> String {
    let mut d = p.doc.to_string();
    if p.key == "kind" {
        for k in Kind::ALL {
            d.push_str(&format!(" {}: {}", k.name(), k.summary()));
        }
    }
    if let Default::Described(text) = p.default {
        d.push_str(&format!(" Default: {text}."));
    }
    if let Some(other) = alternative(p.key) {
        d.push_str(&format!(" Give `{other}` or `{}`, not both.", p.key));
    }
    if let Some((owner, want)) = p.only_with {
        d.push_str(&format!(" Only with `{owner}` = \"{want}\"."));
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_object_comes_before_its_keys_and_keys_are_unique() {
        for (i, p) in PARAMS.iter().enumerate() {
            assert_eq!(
                PARAMS.iter().filter(|q| q.key == p.key).count(),
                1,
                "{}",
                p.key
            );
            if !p.parent().is_empty() {
                let parent = PARAMS.iter().position(|q| q.key == p.parent());
                assert!(
                    parent.is_some_and(|j| j < i),
                    "{}: its object is not declared before it",
                    p.key
                );
            }
            if let Some(x) = p.excludes {
                assert!(
                    param(&join(p.parent(), x)).is_some(),
                    "{}: excludes an unknown key",
                    p.key
                );
            }
        }
        let flags: Vec<&str> = PARAMS
            .iter()
            .filter_map(|p| p.flag.map(|f| f.long))
            .collect();
        let mut unique = flags.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), flags.len(), "two keys share a flag");
    }

    #[test]
    fn range_words() {
        assert_eq!(
            param("fractal.lacunarity").unwrap().allowed(),
            "greater than 1, at most 16"
        );
        assert_eq!(param("sines.exponent").unwrap().allowed(), "-2 to 4");
        assert_eq!(param("wavelength").unwrap().allowed(), "1e-9 to 1e12");
        assert_eq!(
            param("seed").unwrap().allowed_typed(),
            "a whole number from 0 to 18446744073709551615 (2^64 - 1)"
        );
        assert_eq!(alternative("frequency").as_deref(), Some("wavelength"));
        assert_eq!(alternative("wavelength").as_deref(), Some("frequency"));
        assert_eq!(
            alternative("warp.frequency").as_deref(),
            Some("warp.wavelength")
        );
        assert_eq!(
            alternative("fractal.gain").as_deref(),
            Some("fractal.hurst")
        );
        assert_eq!(alternative("seed"), None);
    }

    #[test]
    fn numbers_are_shown_as_written() {
        assert_eq!(number(&json!(40)), "40");
        assert_eq!(number(&json!(-3.0)), "-3");
        assert_eq!(number(&json!(0.9)), "0.9");
        assert_eq!(number(&json!(1e300)), "1e300");
        assert_eq!(
            number(&json!(18446744073709551616.0)),
            "18446744073709551616"
        );
    }
}
