//! Recipe file text, JSON or TOML, read into the JSON object that the core parses.
//!
//! This is the part of reading a recipe file that needs no file: [`parse`] takes the text, so
//! the fuzz targets (`fuzz/`) and tests reach exactly what the command reads.
//! `recipe_args::load_file` adds reading the file and its name in messages.

use serde_json::{Map, Value};
use std::path::Path;

/// The syntax of a recipe file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Syntax {
    Json,
    Toml,
}

impl Syntax {
    /// TOML for a `.toml` extension (any case), JSON for anything else.
    pub fn of_path(path: &Path) -> Syntax {
        let toml = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
        if toml { Syntax::Toml } else { Syntax::Json }
    }
}

/// Parse recipe text into a JSON object. JSON goes through the core's strict parser
/// ([`noisefield::recipe::parse_object`]: duplicate keys, trailing text and a value that is not
/// an object are refused, and syntax errors give the line and column of `text`). TOML is read as
/// a table and converted key by key, refusing what a JSON recipe cannot hold (NaN, infinity,
/// dates and times). The error is the message without the file's name.
pub fn parse(text: &str, syntax: Syntax) -> Result<Map<String, Value>, String> {
    match syntax {
        Syntax::Json => noisefield::recipe::parse_object(text).map_err(|e| match e {
            noisefield::Error::Recipe { key, message } if key.is_empty() => message,
            e => e.to_string(),
        }),
        Syntax::Toml => {
            let t: toml::Table = toml::from_str(text).map_err(|e| {
                // TOML's integers end at 2^63 - 1; a seed can be larger.
                let hint = if e.to_string().contains("too large") {
                    " (TOML integers stop at 9223372036854775807 = 2^63 - 1; give a larger seed \
                     with --seed or in a JSON recipe)"
                } else {
                    ""
                };
                format!("not valid TOML: {}{hint}", e.to_string().trim_end())
            })?;
            toml_table(t, "")
        }
    }
}

/// A TOML value as JSON. `path` is the key's dotted path, for the message.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_becomes_the_json_object() {
        let m = parse(
            "kind = \"perlin\"\nperiod = [4, 4]\n[fractal]\ntype = \"fbm\"\noctaves = 3\n",
            Syntax::Toml,
        )
        .unwrap();
        let want = parse(
            r#"{"kind": "perlin", "period": [4, 4], "fractal": {"type": "fbm", "octaves": 3}}"#,
            Syntax::Json,
        )
        .unwrap();
        assert_eq!(m, want);
    }

    #[test]
    fn what_json_cannot_hold_is_named() {
        for (text, want) in [
            (
                "kind = \"perlin\"\nwavelength = inf\n",
                "`wavelength` is inf",
            ),
            ("[warp]\namplitude = nan\n", "`warp.amplitude` is NaN"),
            (
                "kind = \"perlin\"\nseed = 1979-05-27\n",
                "`seed` is the date-time",
            ),
            ("period = [1, -inf]\n", "`period[1]` is -inf"),
            ("kind = \n", "not valid TOML"),
        ] {
            let e = parse(text, Syntax::Toml).unwrap_err();
            assert!(e.contains(want), "{text:?}: {e}");
        }
    }

    #[test]
    fn json_is_parsed_strictly() {
        let e = parse(r#"{"kind":"perlin"} garbage"#, Syntax::Json).unwrap_err();
        assert!(e.contains("allowed one JSON object"), "{e}");
        assert_eq!(Syntax::of_path(Path::new("a/b.TOML")), Syntax::Toml);
        assert_eq!(Syntax::of_path(Path::new("b.json")), Syntax::Json);
        assert_eq!(Syntax::of_path(Path::new("toml")), Syntax::Json);
    }
}
