//! Embeds `spec/recipe.schema.json` (when the repository has it) for `noisefield info`.
use std::path::Path;

fn main() {
    let manifest = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    let spec = Path::new(&manifest).join("../../spec");
    let schema = spec.join("recipe.schema.json");
    // The folder (not the file) is watched, so a schema added later triggers a rebuild without
    // a missing file forcing one on every build.
    println!("cargo:rerun-if-changed={}", spec.display());
    if schema.exists() {
        println!("cargo:rerun-if-changed={}", schema.display());
    }
    let text = std::fs::read_to_string(&schema).unwrap_or_default();
    let out = std::env::var("OUT_DIR").unwrap_or_default();
    if let Err(e) = std::fs::write(Path::new(&out).join("recipe.schema.json"), text) {
        println!("cargo:warning=cannot write the embedded schema: {e}");
    }
}
