//! Recipe flags: a recipe file (JSON or TOML) plus command-line flags that mirror its keys.
//!
//! The flags are derived from the core's parameter table ([`noisefield::params::PARAMS`]):
//! name, help, range and default are declared there once. Flags are written into the recipe's
//! JSON value and the core parses and validates the result, so every range check lives in one
//! place; errors are then traced back to the flag that set the key.

use crate::CliError;
use clap::{Arg, ArgMatches, Args, Command, FromArgMatches};
use noisefield::params::{self, PARAMS, Param, Type};
use noisefield::{Field, Recipe};
use serde_json::{Map, Value, json};
use std::path::PathBuf;

/// The recipe file and the flags that mirror the recipe's keys: one flag for each entry of the
/// core's parameter table that names one ([`noisefield::params::Param::flag`]), with the
/// table's description, range and default as its help. Each flag overrides the file's key.
#[derive(Clone, Debug, Default)]
pub struct RecipeFlags {
    /// Recipe file (.json or .toml); flags override its keys.
    pub recipe: Option<PathBuf>,
    /// The recipe flags given, in the table's order, each with its text.
    pub given: Vec<(&'static Param, String)>,
}

/// The flag of a table entry, with its dashes (`--octaves`).
fn flag_name(p: &Param) -> String {
    p.flag.map_or_else(String::new, |f| format!("--{}", f.long))
}

/// `--help` of a table entry: its description, what is allowed, its default, the CLI's note.
fn flag_help(p: &Param) -> String {
    let allowed = match p.ty {
        Type::Choice(names) => names.join(", "),
        Type::PerAxis => format!(
            "each {} {}; one value for every axis, or one per axis (4,4,2)",
            p.range.map(|r| r.text()).unwrap_or_default(),
            p.unit
        ),
        _ => p.allowed(),
    };
    let default = match p.default {
        params::Default::None => String::new(),
        params::Default::Integer(v) => format!("; default {v}"),
        params::Default::Number(v) => format!("; default {v}"),
        params::Default::Name(v) => format!("; default {v}"),
        params::Default::Described(v) => format!("; default {v}"),
    };
    let note = p.flag.map_or("", |f| f.note).to_string();
    let note = if note.is_empty() {
        note
    } else {
        format!(" {note}")
    };
    format!("{} [{allowed}{default}]{note}", p.doc)
}

impl Args for RecipeFlags {
    fn augment_args(cmd: Command) -> Command {
        let mut cmd = cmd.arg(
            Arg::new("recipe")
                .value_name("RECIPE")
                .value_parser(clap::value_parser!(PathBuf))
                .help("Recipe file (.json or .toml); flags override its keys."),
        );
        for p in PARAMS {
            let Some(f) = p.flag else { continue };
            let value_name = match p.ty {
                Type::Integer => "N",
                Type::Number => "X",
                Type::Choice(_) => "NAME",
                _ => "P[,P...]",
            };
            let mut arg = Arg::new(f.long)
                .long(f.long)
                .value_name(value_name)
                .help(flag_help(p))
                .help_heading(f.heading)
                .allow_negative_numbers(true);
            if let Some(c) = f.short {
                arg = arg.short(c);
            }
            cmd = cmd.arg(arg);
        }
        cmd
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

impl FromArgMatches for RecipeFlags {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut flags = RecipeFlags::default();
        flags.update_from_arg_matches(m)?;
        Ok(flags)
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        if let Some(path) = m.get_one::<PathBuf>("recipe") {
            self.recipe = Some(path.clone());
        }
        for p in PARAMS {
            let Some(f) = p.flag else { continue };
            if let Some(text) = m.get_one::<String>(f.long) {
                self.given.retain(|(q, _)| q.key != p.key);
                self.given.push((p, text.clone()));
            }
        }
        Ok(())
    }
}

/// A flag's text as the JSON value of its key. Only the text's form is checked here (a whole
/// number, a finite number); the range is the core's to check, with the table's words.
fn flag_value(p: &Param, text: &str) -> Result<Value, String> {
    let t = text.trim();
    let whole = |t: &str| -> Result<Value, String> {
        if let Ok(u) = t.parse::<u64>() {
            Ok(json!(u))
        } else if let Ok(i) = t.parse::<i64>() {
            Ok(json!(i))
        } else {
            match t.parse::<f64>() {
                // A fraction or a number beyond 64 bits: the core names the range.
                Ok(f) if f.is_finite() => Ok(json!(f)),
                _ => Err(format!(
                    "`{t}` is not a whole number; allowed {}",
                    p.allowed()
                )),
            }
        }
    };
    match p.ty {
        Type::Integer => whole(t),
        Type::Number => match t.parse::<f64>() {
            Ok(v) => serde_json::Number::from_f64(v)
                .map(Value::Number)
                .ok_or_else(|| {
                    format!(
                        "is {v}; NaN and infinity are not allowed in a recipe (allowed finite \
                         numbers, {})",
                        p.allowed()
                    )
                }),
            Err(_) => Err(format!("`{t}` is not a number; allowed {}", p.allowed())),
        },
        Type::Choice(_) => Ok(json!(t)),
        Type::PerAxis => {
            let mut v = t.split(',').map(whole).collect::<Result<Vec<_>, _>>()?;
            Ok(if v.len() == 1 {
                v.remove(0)
            } else {
                Value::Array(v)
            })
        }
        Type::Object | Type::IntegerList | Type::NumberList => Err(format!(
            "recipe key `{}` has no flag; set it in a recipe file",
            p.key
        )),
    }
}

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

/// Read a recipe file into a JSON object: `.toml` as TOML, anything else as JSON.
pub fn load_file(path: &std::path::Path) -> Result<Map<String, Value>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        CliError::usage(format!(
            "recipe file `{}`: cannot read it: {e}",
            path.display()
        ))
    })?;
    // The same parser the fuzz targets reach (`recipe_file::parse`).
    crate::recipe_file::parse(&text, crate::recipe_file::Syntax::of_path(path))
        .map_err(|e| CliError::usage(format!("recipe file `{}`: {e}", path.display())))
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
        for (p, text) in &self.given {
            let flag = flag_name(p);
            let v = flag_value(p, text).map_err(|e| CliError::usage(format!("{flag}: {e}")))?;
            let object = if p.parent().is_empty() {
                &mut m
            } else {
                obj(&mut m, p.parent(), &flag)?
            };
            // A flag replaces the file's alternative of its key (--wavelength its frequency).
            if let Some(other) = params::alternative(p.key) {
                object.remove(other.rsplit('.').next().unwrap_or(&other));
            }
            object.insert(p.name().into(), v);
        }
        // --table-size asks for the table hash unless the file or --hash names one.
        if self.given.iter().any(|(p, _)| p.key == "table.size") && !m.contains_key("hash") {
            m.insert("hash".into(), json!(noisefield::HashMode::Table.name()));
        }
        if !m.contains_key("kind") {
            if let Some(p) = &self.recipe {
                return Err(CliError::usage(format!(
                    "recipe file `{}`: recipe key `kind` is missing; allowed {} (or give --kind)",
                    p.display(),
                    noisefield::Kind::NAMES.join(", ")
                )));
            }
            m.insert("kind".into(), json!(default_kind));
        }
        if !m.contains_key("dims") {
            m.insert("dims".into(), json!(default_dims));
        }
        // With a recipe file its seed (or the recipe default, 0) holds, so a file means the
        // same field here as in every other front end; only a bare command line draws one.
        let mut random = None;
        if !m.contains_key("seed") && self.recipe.is_none() {
            let s = random_seed();
            random = Some(s);
            m.insert("seed".into(), json!(s));
        }
        Ok((m, random))
    }

    /// The flag that was given for `key` (`period[1]` is `period`'s; an object's is the first
    /// flag given for one of its keys).
    fn flag_for(&self, key: &str) -> Option<String> {
        let base = key.split('[').next().unwrap_or(key);
        self.given
            .iter()
            .find(|(p, _)| p.key == base)
            .or_else(|| self.given.iter().find(|(p, _)| p.parent() == base))
            .map(|(p, _)| flag_name(p))
    }

    /// Explain a core error in terms of the flag or the file that caused it.
    pub fn explain(&self, e: &noisefield::Error) -> CliError {
        let msg = e.to_string();
        if let noisefield::Error::Recipe { key, message } = e {
            if let Some(flag) = self.flag_for(key) {
                return CliError::usage(format!("{flag}: {msg}"));
            }
            // A missing key that a flag sets: say which.
            let hint = match params::param(key) {
                Some(p) if p.flag.is_some() && message.starts_with("is missing") => {
                    format!(" (give {})", flag_name(p))
                }
                _ => String::new(),
            };
            let msg = format!("{msg}{hint}");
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
