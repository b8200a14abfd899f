//! `spec/recipe.schema.json` is generated from the parameter table, and the table, the schema
//! and the Rust recipe type describe the same keys with the same defaults.
//!
//! After changing the table, write the schema anew with
//! `NOISEFIELD_WRITE_SCHEMA=1 cargo test -p noisefield --test schema`.

use noisefield::Recipe;
use noisefield::params::{self, Default, PARAMS, Type};
use serde_json::{Value, json};

const SCHEMA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../spec/recipe.schema.json");

fn generated() -> String {
    serde_json::to_string_pretty(&params::schema()).unwrap() + "\n"
}

#[test]
fn the_committed_schema_is_the_generated_one() {
    let want = generated();
    if std::env::var_os("NOISEFIELD_WRITE_SCHEMA").is_some() {
        std::fs::write(SCHEMA, &want).unwrap();
    }
    let have = std::fs::read_to_string(SCHEMA).unwrap();
    assert!(
        have == want,
        "spec/recipe.schema.json differs from the parameter table; write it anew with \
         NOISEFIELD_WRITE_SCHEMA=1 cargo test -p noisefield --test schema"
    );
}

#[test]
fn schema_names_every_registered_kind() {
    let s = params::schema();
    let names: Vec<&str> = s["properties"]["kind"]["enum"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let registered: Vec<&str> = noisefield::Kind::ALL.iter().map(|k| k.name()).collect();
    assert_eq!(names, registered);
}

/// A value of the key's type inside its range (the lower end, or the first choice).
fn sample(p: &params::Param) -> Value {
    let low = p.range.map(|r| {
        if r.low.exclusive {
            (r.low.value + r.high.value) / 2.0
        } else {
            r.low.value
        }
    });
    match p.ty {
        Type::Integer => json!(low.unwrap() as u64),
        Type::Number => json!(low.unwrap()),
        Type::Choice(names) => json!(names[0]),
        Type::Object => Value::Object(
            params::children(p.key)
                .filter(|q| q.required)
                .map(|q| (q.name().to_string(), sample(q)))
                .collect(),
        ),
        Type::PerAxis => json!(vec![low.unwrap() as u64; 2]),
        Type::IntegerList => json!([1, 0]),
        Type::NumberList => json!([0.0, 1.0]),
    }
}

/// The smallest recipe in which `key` may be given: its object with the object's required
/// keys, and the kind or hash the key or its object belongs to.
fn recipe_with(key: &str, value: Value) -> Value {
    let mut r = json!({"kind": "perlin"});
    let p = params::param(key).unwrap();
    let owner = if p.parent().is_empty() {
        p
    } else {
        params::param(p.parent()).unwrap()
    };
    if let Some((k, v)) = owner.only_with {
        r[k] = json!(v);
    }
    if key == "compat" {
        r["dims"] = json!(3); // the references are 3D perlin and 2D/3D simplex
    }
    if p.parent().is_empty() {
        r[key] = value;
    } else {
        let mut object = serde_json::Map::new();
        for q in params::children(p.parent()).filter(|q| q.required) {
            object.insert(q.name().into(), sample(q));
        }
        object.insert(p.name().into(), value);
        r[p.parent()] = Value::Object(object);
    }
    r
}

/// Every key of the table is accepted by the recipe type with a value of its type, and a
/// value out of its range is refused naming the key, the value and the table's words.
#[test]
fn every_key_of_the_table_is_accepted_and_checked() {
    for p in PARAMS {
        let r = recipe_with(p.key, sample(p));
        Recipe::from_value(r.clone()).unwrap_or_else(|e| panic!("{}: {e} in {r}", p.key));
        if let (Some(range), Type::Integer | Type::Number) = (p.range, p.ty) {
            if range.high.value >= 1.8e19 {
                continue; // a u64's whole range
            }
            let above = if p.ty == Type::Integer {
                json!(range.high.value as u64 + 1)
            } else {
                json!(range.high.value * 2.0 + 1.0)
            };
            let e = Recipe::from_value(recipe_with(p.key, above))
                .unwrap_err()
                .to_string();
            let start = format!("recipe key `{}` is ", p.key);
            let end = format!("; allowed {}", p.allowed());
            assert!(e.starts_with(&start) && e.ends_with(&end), "{e}");
        }
        if let Type::Choice(_) = p.ty {
            let e = Recipe::from_value(recipe_with(p.key, json!("no-such-name")))
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(p.key) && e.contains("\"no-such-name\"") && e.contains(&p.allowed()),
                "{e}"
            );
        }
    }
}

/// The table's defaults are the recipe type's: a recipe with every object present and no
/// other key serialises each key that has a plain default at that default.
#[test]
fn the_tables_defaults_are_the_types() {
    let r = Recipe::from_json(
        r#"{"kind": "cellular", "fractal": {}, "warp": {"amplitude": 1}, "cellular": {}}"#,
    )
    .unwrap();
    let sines = Recipe::from_json(r#"{"kind": "sines", "sines": {}}"#).unwrap();
    let v = serde_json::to_value(&r).unwrap();
    let vs = serde_json::to_value(&sines).unwrap();
    for p in PARAMS {
        let want = match p.default {
            Default::Integer(x) => json!(x),
            Default::Number(x) => json!(x),
            Default::Name(x) => json!(x),
            Default::None | Default::Described(_) => continue,
        };
        let root = if p.key.starts_with("sines") { &vs } else { &v };
        let mut have = root;
        for seg in p.key.split('.') {
            have = &have[seg];
        }
        if p.key == "warp.kind" {
            // An absent warp kind is applied when the warp is compiled.
            assert!(have.is_null());
            continue;
        }
        let same = match (have.as_f64(), want.as_f64()) {
            (Some(a), Some(b)) => a == b,
            _ => have == &want,
        };
        assert!(same, "{}: the type gives {have}, the table {want}", p.key);
    }
}

/// The period limit of the core is the table's.
#[test]
fn the_period_limit_is_the_tables() {
    let p = params::param("period").unwrap();
    assert_eq!(
        p.range.unwrap().high.value,
        noisefield::recipe::MAX_PERIOD as f64
    );
}
