//! `noisefield-vectors`: write or check the shared test vectors in `spec/vectors/`.
//!
//! ```text
//! cargo run -p noisefield --bin noisefield-vectors -- spec/vectors          # (re)write
//! cargo run -p noisefield --bin noisefield-vectors -- --check spec/vectors  # fail on drift
//! ```
//!
//! Every case is a recipe, a list of points and the float32 outputs of the scalar reference as
//! hex bit patterns (and, where the recipe has gradients, the gradient's bits). The cases cover
//! every kind x dimension x interpolation x hash mode, every fractal type, tiling and warp, the
//! reference-compatibility modes, and gradients. Points are drawn from SplitMix64 seeded by the
//! case's name, plus the origin, lattice points and a point far from the origin.

use noisefield::hash::SplitMix64;
use noisefield::{Field, Recipe};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const INTERPS: [&str; 4] = ["lerp", "smerp", "quintic", "cosine"];
const FRACTALS: [&str; 5] = ["fbm", "ridged", "billow", "turbulence", "hybrid"];

/// The seed of a case's points: FNV-1a (64-bit: offset basis 0xcbf29ce484222325, prime
/// 0x100000001b3) of its name's UTF-8 bytes, so that adding a case (a new kind adds cases to
/// several files) leaves every other case's points as they are.
fn name_seed(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Points of a case: 9 random points in [-40, 40)^d (SplitMix64 from [`name_seed`]), then 0,
/// a lattice point, a point at x = 1e9 + 0.3 and a negative one.
fn points(seed: u64, dims: usize, wavelength: f64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::new(seed);
    let mut pts: Vec<Vec<f64>> = (0..9)
        .map(|_| (0..dims).map(|_| rng.unit_f64() * 80.0 - 40.0).collect())
        .collect();
    pts.push(vec![0.0; dims]);
    pts.push((0..dims).map(|a| (3 + a) as f64 * wavelength).collect());
    pts.push((0..dims).map(|a| 1e9 + 0.3 + a as f64).collect());
    pts.push((0..dims).map(|a| -17.25 - 3.5 * a as f64).collect());
    pts
}

fn hex(v: f32) -> String {
    format!("{:08x}", v.to_bits())
}

/// All cases, grouped by file name.
fn cases() -> BTreeMap<String, Vec<Value>> {
    let mut files: BTreeMap<String, Vec<Value>> = BTreeMap::new();
    let mut add = |file: &str, name: String, recipe: Value| {
        files
            .entry(file.to_string())
            .or_default()
            .push(json!({"name": name, "recipe": recipe}));
    };
    for kind in noisefield::Kind::ALL.map(noisefield::Kind::name) {
        for dims in 1..=4 {
            for hash in ["prime", "table"] {
                let interps: &[&str] = if matches!(kind, "value" | "perlin") {
                    &INTERPS
                } else {
                    &["quintic"]
                };
                for interp in interps {
                    let mut r = json!({"kind": kind, "dims": dims, "seed": 12345,
                                       "hash": hash, "interp": interp, "wavelength": 4.5});
                    if hash == "table" {
                        r["table"] = json!({"size": 64, "noise_size": 48});
                    }
                    add(
                        &kind_file(kind),
                        format!("{kind} {dims}D {hash} {interp}"),
                        r,
                    );
                }
            }
            add(
                &kind_file(kind),
                format!("{kind} {dims}D range unit"),
                json!({"kind": kind, "dims": dims, "seed": 7, "range": "unit", "frequency": 0.3}),
            );
            for fr in FRACTALS {
                add(
                    "fractal.json",
                    format!("{kind} {dims}D {fr}"),
                    json!({"kind": kind, "dims": dims, "seed": 99, "wavelength": 16,
                           "fractal": {"type": fr, "octaves": 4}}),
                );
            }
            let period = vec![3u64; dims];
            add(
                "tiling.json",
                format!("{kind} {dims}D period 3 fbm"),
                json!({"kind": kind, "dims": dims, "seed": 5, "wavelength": 8, "period": period,
                       "fractal": {"type": "fbm", "octaves": 3}}),
            );
        }
    }
    {
        let kind = "cellular";
        for metric in ["euclidean", "manhattan", "chebyshev"] {
            for ret in ["f1", "f2", "f2-f1", "cell"] {
                add(
                    "cellular.json",
                    format!("cellular 2D {metric} {ret}"),
                    json!({"kind": kind, "dims": 2, "seed": 3, "wavelength": 5,
                           "cellular": {"metric": metric, "return": ret, "jitter": 0.9}}),
                );
            }
        }
    }
    add(
        "fractal.json",
        "perlin 2D fbm hurst, seed offset 0, jitter".into(),
        json!({"kind": "perlin", "dims": 2, "wavelength": 20,
               "fractal": {"type": "fbm", "octaves": 7, "lacunarity": 2.1, "hurst": 0.8,
                           "seed_offset": 0, "jitter": 0.2}}),
    );
    add(
        "sines.json",
        "sines 1D white (exponent 0)".into(),
        json!({"kind": "sines", "dims": 1, "seed": 2, "wavelength": 64,
               "sines": {"waves": 12, "per_octave": 2, "exponent": 0}}),
    );
    for dims in 1..=4 {
        add(
            "warp.json",
            format!("simplex {dims}D warped"),
            json!({"kind": "simplex", "dims": dims, "seed": 21, "wavelength": 30,
                   "warp": {"amplitude": 9, "wavelength": 40, "octaves": 3, "iterations": 2}}),
        );
        let period = vec![2u64; dims];
        add(
            "warp.json",
            format!("value {dims}D warped and tiled"),
            json!({"kind": "value", "dims": dims, "seed": 22, "wavelength": 16, "period": period,
                   "fractal": {"type": "fbm", "octaves": 3},
                   "warp": {"amplitude": 5, "kind": "perlin", "octaves": 2}}),
        );
    }
    add(
        "compat.json",
        "Perlin 2002 Improved Noise".into(),
        json!({"kind": "perlin", "dims": 3, "compat": "perlin2002"}),
    );
    for dims in [2, 3] {
        add(
            "compat.json",
            format!("Gustavson 2005 simplex {dims}D"),
            json!({"kind": "simplex", "dims": dims, "compat": "gustavson2005"}),
        );
    }
    add(
        "lecture.json",
        "latticeNoise with the lecture's n = 8 tables, smerp".into(),
        json!({"kind": "value", "dims": 1, "hash": "table", "interp": "smerp", "range": "unit",
               "wavelength": 1,
               "table": {"hash_table": [5, 2, 7, 1, 0, 3, 4, 6],
                         "noise_table": [0.0, 1.0/7.0, 2.0/7.0, 3.0/7.0, 4.0/7.0, 5.0/7.0, 6.0/7.0, 1.0]}}),
    );
    add(
        "lecture.json",
        "pink noise: 6 octaves of smerp lattice noise, one table".into(),
        json!({"kind": "value", "dims": 2, "hash": "table", "interp": "smerp", "range": "unit",
               "wavelength": 32, "fractal": {"type": "fbm", "octaves": 6, "seed_offset": 0}}),
    );
    files
}

/// Each registered kind's vectors are in `<name>.json`.
fn kind_file(kind: &str) -> String {
    format!("{kind}.json")
}

/// Evaluate one case into its full JSON form.
fn evaluate(case: &Value) -> Result<Value, String> {
    let recipe = Recipe::from_value(case["recipe"].clone()).map_err(|e| e.to_string())?;
    let field = Field::new(recipe.clone()).map_err(|e| e.to_string())?;
    let dims = field.dims();
    let wavelength = 1.0 / recipe.base_frequency();
    let pts = points(
        name_seed(case["name"].as_str().unwrap_or_default()),
        dims,
        wavelength,
    );
    let flat: Vec<f64> = pts.iter().flatten().copied().collect();
    let mut out = vec![0.0f32; pts.len()];
    let mut case = case.clone();
    if field.has_gradient() {
        let mut grad = vec![0.0f32; pts.len() * dims];
        field
            .fill_points_gradient(&flat, &mut out, &mut grad)
            .map_err(|e| e.to_string())?;
        case["gradient"] = Value::from(
            grad.chunks(dims)
                .map(|g| Value::from(g.iter().map(|&x| hex(x)).collect::<Vec<_>>()))
                .collect::<Vec<_>>(),
        );
    } else {
        field
            .fill_points(&flat, &mut out)
            .map_err(|e| e.to_string())?;
    }
    case["points"] = json!(pts);
    case["expected"] = Value::from(out.iter().map(|&v| hex(v)).collect::<Vec<_>>());
    // Keep a readable key order: name, recipe, points, expected, gradient.
    let mut ordered = serde_json::Map::new();
    for k in ["name", "recipe", "points", "expected", "gradient"] {
        if let Some(v) = case.get(k) {
            ordered.insert(k.to_string(), v.clone());
        }
    }
    Ok(Value::Object(ordered))
}

fn document(file: &str, cases: &[Value]) -> Value {
    json!({
        "comment": format!(
            "noisefield test vectors ({file}). Each case: a recipe, points (f64, input units), the \
             float32 output of the Rust scalar reference as hex IEEE-754 bit patterns, and for \
             recipes with analytic gradients the gradient (d value / d x per axis) likewise. \
             Points: 9 SplitMix64 draws in [-40, 40)^d seeded with the 64-bit FNV-1a hash of the \
             case's name, then the origin, a lattice point, a point near 1e9, a negative point. \
             Generated by `cargo run -p noisefield --bin noisefield-vectors -- spec/vectors`; \
             CI runs it with --check. Every implementation must reproduce every bit."
        ),
        "version": 1,
        "cases": cases,
    })
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let check = args.iter().any(|a| a == "--check");
    let dir = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("spec/vectors"));
    let mut index = 0u64;
    let mut failures = 0;
    for (file, cases) in cases() {
        let mut full = Vec::with_capacity(cases.len());
        for c in &cases {
            match evaluate(c) {
                Ok(v) => full.push(v),
                Err(e) => {
                    eprintln!("error: case {:?}: {e}", c["name"]);
                    return ExitCode::from(1);
                }
            }
            index += 1;
        }
        let doc = document(&file, &full);
        let path = dir.join(file);
        if check {
            failures += check_file(&path, &doc);
        } else if let Err(e) = write(&path, &doc) {
            eprintln!("error: writing {}: {e}", path.display());
            return ExitCode::from(1);
        }
    }
    if check {
        if failures > 0 {
            eprintln!(
                "{failures} vector file(s) disagree with the code. If the change is intended, \
                 regenerate with `cargo run -p noisefield --bin noisefield-vectors -- {}` and say \
                 why in the commit: every port replays these bits.",
                dir.display()
            );
            return ExitCode::from(1);
        }
        println!("spec vectors: every case matches the scalar reference");
    } else {
        println!("wrote {} vector cases to {}", index, dir.display());
    }
    ExitCode::SUCCESS
}

/// Pretty enough to read and diff: the header keys one per line, then one case per line.
fn write(path: &Path, doc: &Value) -> std::io::Result<()> {
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p)?;
    }
    let mut text = String::from("{\n");
    for k in ["comment", "version"] {
        text.push_str(&format!("  {}: {},\n", Value::from(k), doc[k]));
    }
    text.push_str("  \"cases\": [\n");
    let cases = doc["cases"].as_array().expect("cases");
    for (i, c) in cases.iter().enumerate() {
        let sep = if i + 1 < cases.len() { "," } else { "" };
        text.push_str(&format!("    {c}{sep}\n"));
    }
    text.push_str("  ]\n}\n");
    std::fs::write(path, text)
}

fn check_file(path: &Path, want: &Value) -> usize {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{}: cannot read ({e})", path.display());
            return 1;
        }
    };
    let got: Value = match serde_json::from_str(&text) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("{}: not JSON ({e})", path.display());
            return 1;
        }
    };
    if &got == want {
        return 0;
    }
    let (g, w) = (&got["cases"], &want["cases"]);
    let n = g
        .as_array()
        .map_or(0, |a| a.len())
        .max(w.as_array().map_or(0, |a| a.len()));
    for i in 0..n {
        if g.get(i) != w.get(i) {
            eprintln!(
                "{}: case {i} ({}) differs from the code",
                path.display(),
                w.get(i).map_or(Value::Null, |c| c["name"].clone())
            );
            break;
        }
    }
    1
}
