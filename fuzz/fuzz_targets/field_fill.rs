//! Structured input: a recipe built key by key from the fuzzer's bytes (values mostly inside or
//! at the edge of each key's range, sometimes any number), compiled with `Field::new`, then a
//! small grid region and a set of points with adversarial coordinates (huge, tiny, negative,
//! subnormal, NaN, infinite) filled on every backend. A refused recipe or grid is fine; a panic
//! is not, and neither is anything `noisefield_fuzz::check_grid` and `check_points` refuse.

#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use noisefield::{Field, Grid, Kind, Recipe};
use noisefield_fuzz::{EDGES, check_grid, check_points};
use serde_json::{Map, Value, json};

/// A float for a key whose range is `lo` to `hi`.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Num {
    /// A fraction of the way from `lo` to `hi` (on a log scale for scale-like keys).
    Inside(u16),
    /// `lo`, `hi`, the floats just outside them, 0, -0 or 1.
    Edge(u8),
    /// Any bit pattern (NaN and infinity become JSON null).
    Any(f64),
}

impl Num {
    fn value(self, lo: f64, hi: f64) -> f64 {
        match self {
            Num::Inside(x) => lo + (hi - lo) * (x as f64 / 65535.0),
            Num::Edge(e) => edge(e, lo, hi),
            Num::Any(v) => v,
        }
    }
    /// For frequencies and wavelengths: `Inside` spreads evenly over the exponents.
    fn log_value(self, lo: f64, hi: f64) -> f64 {
        match self {
            Num::Inside(x) => lo * (hi / lo).powf(x as f64 / 65535.0),
            n => n.value(lo, hi),
        }
    }
    fn json(self, lo: f64, hi: f64) -> Value {
        json!(self.value(lo, hi))
    }
    fn log_json(self, lo: f64, hi: f64) -> Value {
        json!(self.log_value(lo, hi))
    }
}

fn edge(e: u8, lo: f64, hi: f64) -> f64 {
    match e % 7 {
        0 => lo,
        1 => hi,
        2 => lo.next_down(),
        3 => hi.next_up(),
        4 => 0.0,
        5 => -0.0,
        _ => 1.0,
    }
}

/// A whole number for a key whose range is `lo` to `hi`.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Int {
    Inside(u32),
    /// `lo`, `hi`, one below, one above, 0.
    Edge(u8),
    Any(u64),
    Negative(i8),
}

impl Int {
    fn json(self, lo: u64, hi: u64) -> Value {
        match self {
            Int::Inside(x) => json!(lo + x as u64 % (hi - lo + 1)),
            Int::Edge(e) => match e % 5 {
                0 => json!(lo),
                1 => json!(hi),
                2 => json!(lo as i64 - 1),
                3 => json!(hi + 1),
                _ => json!(0),
            },
            Int::Any(v) => json!(v),
            Int::Negative(v) => json!(v.min(-1)),
        }
    }
}

/// A tiling period in cells.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Period {
    /// 1 to 9.
    Small(u8),
    /// 2^k - 1, 2^k or 2^k + 1 for k = 0 to 31: where the integer paths change width.
    NearPowerOfTwo(u8, u8),
    Any(Int),
}

impl Period {
    fn json(self) -> Value {
        match self {
            Period::Small(x) => json!(1 + x % 9),
            Period::NearPowerOfTwo(k, d) => {
                let p = 1u64 << (k % 32);
                json!((p + (d % 3) as u64).saturating_sub(1).max(1))
            }
            Period::Any(i) => i.json(1, 1 << 31),
        }
    }
}

#[derive(Arbitrary, Debug)]
enum Periods {
    /// One number: that period on every axis.
    Every(Period),
    /// One per axis (the count need not match `dims`).
    PerAxis(Vec<Period>),
}

#[derive(Arbitrary, Debug)]
enum Scale {
    Frequency(Num),
    Wavelength(Num),
    Both(Num, Num),
}

#[derive(Arbitrary, Debug)]
struct TableIn {
    size: Option<Int>,
    noise_size: Option<Int>,
    /// An explicit permutation of 0..n, n = 2 to 33 (shuffled by the bytes); `duplicate` spoils it.
    hash_table: Option<(u8, Vec<u8>, bool)>,
    noise_table: Option<Vec<Num>>,
}

#[derive(Arbitrary, Debug)]
struct FractalIn {
    kind: u8,
    octaves: Option<Int>,
    lacunarity: Option<Num>,
    gain: Option<Num>,
    hurst: Option<Num>,
    seed_offset: Option<u64>,
    jitter: Option<Num>,
    offset: Option<Num>,
}

#[derive(Arbitrary, Debug)]
struct WarpIn {
    amplitude: Option<Num>,
    scale: Option<Scale>,
    kind: Option<u8>,
    octaves: Option<Int>,
    iterations: Option<Int>,
}

#[derive(Arbitrary, Debug)]
struct CellularIn {
    metric: Option<u8>,
    returns: Option<u8>,
    jitter: Option<Num>,
}

#[derive(Arbitrary, Debug)]
struct SinesIn {
    waves: Option<Int>,
    per_octave: Option<Int>,
    exponent: Option<Num>,
}

#[derive(Arbitrary, Debug)]
struct RecipeIn {
    kind: u8,
    dims: u8,
    seed: Option<u64>,
    table: Option<TableIn>,
    interp: Option<u8>,
    scale: Option<Scale>,
    unit: bool,
    fractal: Option<FractalIn>,
    warp: Option<WarpIn>,
    period: Option<Periods>,
    cellular: Option<CellularIn>,
    sines: Option<SinesIn>,
    /// Selects compat (rarely: it fits 3D perlin and 2D/3D simplex only) and whether options
    /// of another kind are given anyway.
    odd: u8,
}

/// A coordinate: ordinary, or one of the edges, or any bit pattern.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Coord {
    Plain(i16, u8),
    Edge(u8),
    /// An edge moved by a few units in the last place.
    NearEdge(u8, i8),
    /// 2^k (k = -1074 to 1023) with a sign.
    Power(i16, bool),
    Any(f64),
}

impl Coord {
    fn value(self) -> f64 {
        match self {
            Coord::Plain(i, f) => i as f64 + f as f64 / 256.0,
            Coord::Edge(e) => EDGES[e as usize % EDGES.len()],
            Coord::NearEdge(e, ulps) => {
                let v = EDGES[e as usize % EDGES.len()];
                if !v.is_finite() || v == 0.0 {
                    return v;
                }
                f64::from_bits(v.to_bits().wrapping_add_signed(ulps as i64))
            }
            Coord::Power(k, neg) => {
                let v = 2f64.powi((k as i32).rem_euclid(2098) - 1074);
                if neg { -v } else { v }
            }
            Coord::Any(v) => v,
        }
    }
}

/// One axis of the grid: the region's first sample inside its parent, its count, the parent's
/// origin and step.
#[derive(Arbitrary, Debug)]
struct AxisIn {
    start: u32,
    count: u8,
    origin: Coord,
    step: Coord,
}

#[derive(Arbitrary, Debug)]
struct Input {
    recipe: RecipeIn,
    axes: [AxisIn; 4],
    points: Vec<[Coord; 4]>,
}

const FRACTALS: [&str; 6] = ["fbm", "ridged", "billow", "turbulence", "hybrid", "wobbly"];
const INTERPS: [&str; 5] = ["lerp", "smerp", "quintic", "cosine", "cubic"];
const METRICS: [&str; 4] = ["euclidean", "manhattan", "chebyshev", "taxi"];
const RETURNS: [&str; 5] = ["f1", "f2", "f2-f1", "cell", "f3"];

fn pick<'a>(names: &[&'a str], i: u8) -> &'a str {
    names[i as usize % names.len()]
}

fn kind_name(i: u8) -> &'static str {
    let all = Kind::ALL;
    match all.get(i as usize % (all.len() + 1)) {
        Some(k) => k.name(),
        None => "gabor",
    }
}

fn scale_into(m: &mut Map<String, Value>, s: &Scale) {
    match s {
        Scale::Frequency(f) => {
            m.insert("frequency".into(), f.log_json(1e-6, 1e9));
        }
        Scale::Wavelength(w) => {
            m.insert("wavelength".into(), w.log_json(1e-9, 1e12));
        }
        Scale::Both(f, w) => {
            m.insert("frequency".into(), f.log_json(1e-6, 1e9));
            m.insert("wavelength".into(), w.log_json(1e-9, 1e12));
        }
    }
}

fn recipe_json(r: &RecipeIn) -> Value {
    let mut m = Map::new();
    let kind = kind_name(r.kind);
    m.insert("kind".into(), json!(kind));
    // 1 to 4, and rarely 0, 5 or 255 (refused).
    let dims = match r.dims {
        250.. => [0, 5, 255][r.dims as usize % 3],
        d => 1 + d % 4,
    };
    m.insert("dims".into(), json!(dims));
    if let Some(s) = r.seed {
        m.insert("seed".into(), json!(s));
    }
    let stray = r.odd % 16 == 15;
    if let Some(t) = &r.table {
        if !stray {
            m.insert("hash".into(), json!("table"));
        }
        let mut o = Map::new();
        if let Some(s) = t.size {
            o.insert("size".into(), s.json(2, 65536));
        }
        if let Some(s) = t.noise_size {
            o.insert("noise_size".into(), s.json(2, 65536));
        }
        if let Some((n, order, duplicate)) = &t.hash_table {
            let n = 2 + *n as usize % 32;
            let mut perm: Vec<u32> = (0..n as u32).collect();
            for (i, &b) in order.iter().enumerate().take(n) {
                perm.swap(i, b as usize % n);
            }
            if *duplicate {
                perm[0] = perm[n - 1];
            }
            o.insert("hash_table".into(), json!(perm));
        }
        if let Some(v) = &t.noise_table {
            let v: Vec<Value> = v.iter().take(40).map(|x| x.json(0.0, 1.0)).collect();
            o.insert("noise_table".into(), Value::Array(v));
        }
        m.insert("table".into(), Value::Object(o));
    }
    if let Some(i) = r.interp {
        m.insert("interp".into(), json!(pick(&INTERPS, i)));
    }
    if let Some(s) = &r.scale {
        scale_into(&mut m, s);
    }
    if r.unit {
        m.insert("range".into(), json!("unit"));
    }
    if let Some(f) = &r.fractal {
        let mut o = Map::new();
        o.insert("type".into(), json!(pick(&FRACTALS, f.kind)));
        if let Some(v) = f.octaves {
            o.insert("octaves".into(), v.json(1, 32));
        }
        if let Some(v) = f.lacunarity {
            // Whole lacunarities are the ones a tiling fractal takes.
            let l = match v {
                Num::Inside(x) if x % 2 == 0 => (2 + x % 15) as f64,
                v => v.value(1.0, 16.0),
            };
            o.insert("lacunarity".into(), json!(l));
        }
        if let Some(v) = f.gain {
            o.insert("gain".into(), v.json(0.0, 1.0));
        }
        if let Some(v) = f.hurst {
            o.insert("hurst".into(), v.json(0.0, 2.0));
        }
        if let Some(v) = f.seed_offset {
            o.insert("seed_offset".into(), json!(v));
        }
        if let Some(v) = f.jitter {
            o.insert("jitter".into(), v.json(0.0, 0.5));
        }
        if let Some(v) = f.offset {
            o.insert("offset".into(), v.json(0.0, 2.0));
        }
        m.insert("fractal".into(), Value::Object(o));
    }
    if let Some(w) = &r.warp {
        let mut o = Map::new();
        if let Some(a) = w.amplitude {
            o.insert("amplitude".into(), a.log_json(1e-3, 1e6));
        }
        if let Some(s) = &w.scale {
            scale_into(&mut o, s);
        }
        if let Some(k) = w.kind {
            o.insert("kind".into(), json!(kind_name(k)));
        }
        if let Some(v) = w.octaves {
            o.insert("octaves".into(), v.json(1, 16));
        }
        if let Some(v) = w.iterations {
            o.insert("iterations".into(), v.json(1, 8));
        }
        m.insert("warp".into(), Value::Object(o));
    }
    match &r.period {
        None => {}
        Some(Periods::Every(p)) => {
            m.insert("period".into(), p.json());
        }
        Some(Periods::PerAxis(v)) => {
            let v: Vec<Value> = v.iter().take(5).map(|p| p.json()).collect();
            m.insert("period".into(), Value::Array(v));
        }
    }
    if let Some(c) = &r.cellular
        && (kind == "cellular" || stray)
    {
        let mut o = Map::new();
        if let Some(v) = c.metric {
            o.insert("metric".into(), json!(pick(&METRICS, v)));
        }
        if let Some(v) = c.returns {
            o.insert("return".into(), json!(pick(&RETURNS, v)));
        }
        if let Some(v) = c.jitter {
            o.insert("jitter".into(), v.json(0.0, 1.0));
        }
        m.insert("cellular".into(), Value::Object(o));
    }
    if let Some(s) = &r.sines
        && (kind == "sines" || stray)
    {
        let mut o = Map::new();
        if let Some(v) = s.waves {
            o.insert("waves".into(), v.json(1, 64));
        }
        if let Some(v) = s.per_octave {
            o.insert("per_octave".into(), v.json(1, 16));
        }
        if let Some(v) = s.exponent {
            o.insert("exponent".into(), v.json(-2.0, 4.0));
        }
        m.insert("sines".into(), Value::Object(o));
    }
    match r.odd % 16 {
        0 => {
            m.insert("compat".into(), json!("perlin2002"));
        }
        1 => {
            m.insert("compat".into(), json!("gustavson2005"));
        }
        _ => {}
    }
    Value::Object(m)
}

fuzz_target!(|input: Input| {
    let v = recipe_json(&input.recipe);
    let recipe = match Recipe::from_value(v.clone()) {
        Ok(r) => r,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    // The same object as text takes the same way through the parser.
    assert_eq!(
        Recipe::from_json(&v.to_string()).as_ref(),
        Ok(&recipe),
        "{v}"
    );
    let Ok(field) = Field::new(recipe) else {
        return;
    };
    let d = field.dims();
    // A region of a parent grid, so that large `start` offsets enter the coordinates; the
    // parent's axes stay within 2^40 samples in all.
    let limits = [1u32 << 20, 1 << 16, 4, 4];
    let axes = &input.axes[..d];
    let start: Vec<usize> = axes
        .iter()
        .zip(limits)
        .map(|(a, l)| (a.start % l) as usize)
        .collect();
    let count: Vec<usize> = axes
        .iter()
        .enumerate()
        .map(|(i, a)| 1 + a.count as usize % if i == 0 { 33 } else { 2 })
        .collect();
    let parent: Vec<usize> = start.iter().zip(&count).map(|(s, c)| s + c).collect();
    let origin: Vec<f64> = axes.iter().map(|a| a.origin.value()).collect();
    let step: Vec<f64> = axes.iter().map(|a| a.step.value()).collect();
    if let Ok(g) = Grid::new(&parent)
        .and_then(|g| g.with_origin(&origin))
        .and_then(|g| g.with_step(&step))
    {
        let region = g.region(&start, &count).expect("inside the parent");
        check_grid(&field, &region);
    }
    let points: Vec<f64> = input
        .points
        .iter()
        .take(40)
        .flat_map(|p| p[..d].iter().map(|c| c.value()))
        .collect();
    if !points.is_empty() {
        check_points(&field, &points);
    }
});
