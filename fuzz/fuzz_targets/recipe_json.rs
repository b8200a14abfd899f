//! Arbitrary text through the core's recipe parser: `Recipe::from_json` and `parse_object` must
//! return Ok or Err, never panic, and agree with each other; an accepted recipe must survive
//! its own JSON (`to_json`) unchanged, and compile or be refused without a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use noisefield_fuzz::check_recipe;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let object = noisefield::recipe::parse_object(text);
    let recipe = noisefield::Recipe::from_json(text);
    match (&object, &recipe) {
        (Err(e), Ok(r)) => panic!("parse_object refused what from_json accepted: {e}; {r:?}"),
        (Ok(m), _) => {
            // One parser: the object the front ends hold gives the same recipe as the text.
            let via_value = noisefield::Recipe::from_value(serde_json::Value::Object(m.clone()));
            match (&recipe, &via_value) {
                (Ok(a), Ok(b)) => assert_eq!(a, b, "from_json and from_value differ"),
                (Err(a), Err(b)) => assert_eq!(a, b, "from_json and from_value differ"),
                (a, b) => panic!("from_json gives {a:?} but from_value {b:?}"),
            }
        }
        (Err(_), Err(_)) => {}
    }
    match recipe {
        Ok(r) => check_recipe(r),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
