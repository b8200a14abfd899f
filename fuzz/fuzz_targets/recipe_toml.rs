//! Arbitrary text through the CLI's TOML recipe reading (`noisefield_cli::recipe_file::parse`,
//! what `recipe_args::load_file` does with a `.toml` file): Ok or Err, never a panic. An
//! accepted object must give the same recipe whether the core gets it as a value or as JSON
//! text, and that recipe must survive its own JSON and compile or be refused without a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use noisefield::Recipe;
use noisefield_cli::recipe_file::{Syntax, parse};
use noisefield_fuzz::check_recipe;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let m = match parse(text, Syntax::Toml) {
        Ok(m) => m,
        Err(e) => {
            assert!(!e.is_empty());
            return;
        }
    };
    let json = serde_json::to_string(&m).expect("a JSON object always serialises");
    let via_value = Recipe::from_value(serde_json::Value::Object(m));
    let via_text = Recipe::from_json(&json);
    match (via_value, via_text) {
        (Ok(a), Ok(b)) => {
            assert_eq!(a, b, "{json}");
            check_recipe(a);
        }
        (Err(a), Err(b)) => assert_eq!(a, b, "{json}"),
        (a, b) => panic!("{json}: as a value {a:?}, as text {b:?}"),
    }
});
