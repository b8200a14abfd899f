//! `spec/recipe.schema.json` and the Rust recipe type describe the same keys.

use noisefield::Recipe;
use serde_json::Value;

fn schema() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../spec/recipe.schema.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
    k.sort();
    k
}

#[test]
fn schema_and_type_have_the_same_keys() {
    let s = schema();
    // A recipe with every optional part present serialises every key the type knows.
    let full = Recipe::from_json(
        r#"{"kind":"cellular","dims":2,"seed":1,"hash":"table",
            "table":{"size":8,"noise_size":2,"hash_table":[0,1,2,3,4,5,6,7],"noise_table":[0,1]},
            "interp":"smerp","frequency":0.5,"range":"unit",
            "fractal":{"type":"fbm","octaves":2,"gain":0.5,"offset":1},
            "warp":{"amplitude":1,"frequency":0.5,"kind":"perlin"},
            "period":[4,4],"cellular":{"metric":"manhattan","return":"f2","jitter":0.5}}"#,
    )
    .unwrap();
    let v = serde_json::to_value(&full).unwrap();
    let props = &s["properties"];
    for k in keys(&v) {
        assert!(props.get(&k).is_some(), "schema lacks top-level key {k}");
    }
    for part in ["table", "fractal", "warp", "cellular"] {
        for k in keys(&v[part]) {
            assert!(
                props[part]["properties"].get(&k).is_some(),
                "schema lacks {part}.{k}"
            );
        }
    }
    // And every key the schema names is accepted by the type (no key only one side knows).
    let expected_top = [
        "cellular",
        "compat",
        "dims",
        "fractal",
        "frequency",
        "hash",
        "interp",
        "kind",
        "period",
        "range",
        "seed",
        "sines",
        "table",
        "warp",
        "wavelength",
    ];
    assert_eq!(keys(props), expected_top);
    for k in keys(&props["sines"]["properties"]) {
        let text = format!(r#"{{"kind":"sines","sines":{{"{k}":1}}}}"#);
        Recipe::from_json(&text).unwrap_or_else(|e| panic!("sines.{k}: {e}"));
    }
    for k in keys(&props["warp"]["properties"]) {
        if k == "wavelength" || k == "amplitude" {
            continue; // amplitude is always given; wavelength excludes frequency (below)
        }
        let val = if k == "kind" {
            "\"value\"".to_string()
        } else {
            "1".to_string()
        };
        let text = format!(r#"{{"kind":"perlin","warp":{{"amplitude":1,"{k}":{val}}}}}"#);
        Recipe::from_json(&text).unwrap_or_else(|e| panic!("warp.{k}: {e}"));
    }
    Recipe::from_json(r#"{"kind":"perlin","warp":{"amplitude":1,"wavelength":3}}"#).unwrap();
    Recipe::from_json(r#"{"kind":"perlin","fractal":{"type":"ridged","hurst":1,"jitter":0.1,"seed_offset":0,"lacunarity":3}}"#).unwrap();
}

#[test]
fn schema_names_every_registered_kind() {
    let s = schema();
    let names: Vec<&str> = s["properties"]["kind"]["enum"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let registered: Vec<&str> = noisefield::Kind::ALL.iter().map(|k| k.name()).collect();
    assert_eq!(names, registered);
}
