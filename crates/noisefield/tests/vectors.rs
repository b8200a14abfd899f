//! Replay every case of `spec/vectors/*.json` through the core and compare every bit.
//! (The generator's `--check` asserts the files match the code; this test replays them the way
//! another implementation would: from the JSON alone.)

use noisefield::{Field, Recipe};
use serde_json::Value;
use std::path::PathBuf;

fn vector_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../spec/vectors")
}

fn bits(v: &Value) -> u32 {
    u32::from_str_radix(v.as_str().expect("hex string"), 16).expect("hex")
}

#[test]
fn replay_every_vector_bit_for_bit() {
    let mut files: Vec<_> = std::fs::read_dir(vector_dir())
        .expect("spec/vectors exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 8,
        "expected the vector files, found {files:?}"
    );
    let mut cases = 0;
    for path in files {
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        for case in doc["cases"].as_array().unwrap() {
            let name = &case["name"];
            let recipe = Recipe::from_value(case["recipe"].clone()).unwrap();
            let field = Field::new(recipe).unwrap();
            let d = field.dims();
            let pts: Vec<f64> = case["points"]
                .as_array()
                .unwrap()
                .iter()
                .flat_map(|p| p.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
                .collect();
            let n = pts.len() / d;
            let mut out = vec![0.0f32; n];
            field.fill_points(&pts, &mut out).unwrap();
            for (i, (got, want)) in out
                .iter()
                .zip(case["expected"].as_array().unwrap())
                .enumerate()
            {
                assert_eq!(got.to_bits(), bits(want), "{path:?} {name} point {i}");
            }
            if let Some(grads) = case.get("gradient") {
                for (i, g) in grads.as_array().unwrap().iter().enumerate() {
                    let p = &pts[i * d..i * d + d];
                    let (_, got) = field.sample_gradient(p).unwrap();
                    for (a, want) in g.as_array().unwrap().iter().enumerate() {
                        assert_eq!(got[a].to_bits(), bits(want), "{path:?} {name} grad {i}/{a}");
                    }
                }
            }
            cases += 1;
        }
    }
    assert!(cases > 200, "only {cases} cases");
}
