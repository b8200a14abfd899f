//! Write a raw float32 fill of a recipe to a file: `cargo run --example peek -- RECIPE.json W H OUT`.
//! Used to look at fields during development; the CLI is the real front end.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let recipe = std::fs::read_to_string(&a[1]).expect("recipe");
    let (w, h): (usize, usize) = (a[2].parse().unwrap(), a[3].parse().unwrap());
    let f = noisefield::Field::from_json(&recipe).unwrap_or_else(|e| panic!("{e}"));
    let mut shape = vec![w, h];
    shape.resize(f.dims().max(2), 1);
    let g = noisefield::Grid::new(&shape).unwrap();
    let mut out = vec![0.0f32; g.len()];
    f.fill_grid(&g, &mut out).unwrap();
    let bytes: Vec<u8> = out.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(&a[4], bytes).unwrap();
}
