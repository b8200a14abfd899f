//! The Rust peers on noisefield's benchmark workloads, as JSON lines (see bench/README.md).
//!
//! `noisefield-peers [--quick] [--runs N] [WORKLOAD...]`
//!
//! Each peer fills the same grid as `bench_fields` (x fastest, f32 out, frequency 0.01 per
//! sample, seed 1): `noise` (noise-rs 0.9, f64 per point through `NoiseFn::get`, converted to
//! f32), `fastnoise-lite` (1.x, f32 per point) and `simdnoise` (3.x, whole blocks with its own
//! runtime SIMD dispatch). Threads: equal bands of the outermost axis, one scoped thread each
//! (simdnoise bands through its `*_offset` builders). One warm-up, then N timed fills (median).
//! Combinations a crate does not offer are printed as `"unsupported"`.

use std::time::Instant;

#[derive(Clone, Copy)]
struct W {
    name: &'static str,
    dims: usize,
    n: usize,
}

fn workloads(quick: bool) -> Vec<W> {
    let (n2, n3) = if quick { (512, 64) } else { (2048, 256) };
    let w = |name, dims, n| W { name, dims, n };
    vec![
        w("value2d", 2, n2),
        w("perlin2d", 2, n2),
        w("simplex2d", 2, n2),
        w("cellular2d", 2, n2),
        w("fbm8-perlin2d", 2, n2),
        w("fbm8-simplex2d", 2, n2),
        w("perlin3d", 3, n3),
        w("simplex3d", 3, n3),
    ]
}

const FREQ: f64 = 0.01;

/// A peer's fill of rows `y0..y0 + rows` (outermost axis) of workload `w` into `out`.
type Fill = Box<dyn Fn(&W, usize, usize, &mut [f32]) + Sync>;

/// Per-point fill helper: `f(x, y, z)` in sample units.
fn per_point(w: &W, y0: usize, out: &mut [f32], f: &dyn Fn(f64, f64, f64) -> f32) {
    let n = w.n;
    let per_row = if w.dims == 2 { n } else { n * n };
    for (r, row) in out.chunks_mut(per_row).enumerate() {
        let outer = (y0 + r) as f64;
        if w.dims == 2 {
            for (x, o) in row.iter_mut().enumerate() {
                *o = f(x as f64, outer, 0.0);
            }
        } else {
            for (i, o) in row.iter_mut().enumerate() {
                *o = f((i % n) as f64, (i / n) as f64, outer);
            }
        }
    }
}

#[cfg(feature = "noise")]
fn noise_rs(w: &W) -> Result<Fill, String> {
    use noise::{Fbm, MultiFractal, NoiseFn, Perlin, Simplex, Value, Worley};
    fn boxed<N: NoiseFn<f64, 2> + NoiseFn<f64, 3> + Sync + Send + 'static>(n: N) -> Fill {
        Box::new(move |w, y0, _rows, out| {
            let f = |x: f64, y: f64, z: f64| {
                if w.dims == 2 {
                    NoiseFn::<f64, 2>::get(&n, [x * FREQ, y * FREQ]) as f32
                } else {
                    NoiseFn::<f64, 3>::get(&n, [x * FREQ, y * FREQ, z * FREQ]) as f32
                }
            };
            per_point(w, y0, out, &f)
        })
    }
    Ok(match w.name {
        "value2d" => boxed(Value::new(1)),
        "perlin2d" | "perlin3d" => boxed(Perlin::new(1)),
        "simplex2d" | "simplex3d" => boxed(Simplex::new(1)),
        // Worley holds an Rc (not Sync): each thread builds its own (a few bytes, no tables).
        "cellular2d" => Box::new(|w: &W, y0, _rows, out: &mut [f32]| {
            let n = Worley::new(1);
            let f =
                |x: f64, y: f64, _z: f64| NoiseFn::<f64, 2>::get(&n, [x * FREQ, y * FREQ]) as f32;
            per_point(w, y0, out, &f)
        }),
        "fbm8-perlin2d" => boxed(
            Fbm::<Perlin>::new(1)
                .set_octaves(8)
                .set_lacunarity(2.0)
                .set_persistence(0.5),
        ),
        "fbm8-simplex2d" => boxed(
            Fbm::<Simplex>::new(1)
                .set_octaves(8)
                .set_lacunarity(2.0)
                .set_persistence(0.5),
        ),
        other => return Err(format!("no workload {other}")),
    })
}

#[cfg(feature = "fastnoise-lite")]
fn fastnoise_lite(w: &W) -> Result<Fill, String> {
    use fastnoise_lite::{FastNoiseLite, FractalType, NoiseType};
    let mut n = FastNoiseLite::new();
    n.set_seed(Some(1));
    n.set_frequency(Some(FREQ as f32));
    let t = match w.name {
        "value2d" => NoiseType::Value,
        "perlin2d" | "perlin3d" | "fbm8-perlin2d" => NoiseType::Perlin,
        "simplex2d" | "simplex3d" | "fbm8-simplex2d" => NoiseType::OpenSimplex2,
        "cellular2d" => NoiseType::Cellular,
        other => return Err(format!("no workload {other}")),
    };
    n.set_noise_type(Some(t));
    if w.name.starts_with("fbm8") {
        n.set_fractal_type(Some(FractalType::FBm));
        n.set_fractal_octaves(Some(8));
        n.set_fractal_lacunarity(Some(2.0));
        n.set_fractal_gain(Some(0.5));
    }
    Ok(Box::new(move |w, y0, _rows, out| {
        let f = |x: f64, y: f64, z: f64| {
            if w.dims == 2 {
                n.get_noise_2d(x as _, y as _)
            } else {
                n.get_noise_3d(x as _, y as _, z as _)
            }
        };
        per_point(w, y0, out, &f)
    }))
}

#[cfg(feature = "simdnoise")]
fn simdnoise(w: &W) -> Result<Fill, String> {
    use simdnoise::NoiseBuilder;
    let name = w.name;
    if !matches!(
        name,
        "simplex2d" | "cellular2d" | "fbm8-simplex2d" | "simplex3d"
    ) {
        return Err("simdnoise has no value or Perlin (gradient-lattice) noise".into());
    }
    Ok(Box::new(move |w, y0, rows, out| {
        let n = w.n;
        let f = FREQ as f32;
        let v = match w.name {
            "simplex2d" => {
                let mut s = NoiseBuilder::gradient_2d_offset(0.0, n, y0 as f32, rows);
                s.with_freq(f).with_seed(1);
                s.generate().0
            }
            "cellular2d" => {
                let mut s = NoiseBuilder::cellular_2d_offset(0.0, n, y0 as f32, rows);
                s.with_freq(f).with_seed(1);
                s.generate().0
            }
            "fbm8-simplex2d" => {
                let mut s = NoiseBuilder::fbm_2d_offset(0.0, n, y0 as f32, rows);
                s.with_freq(f)
                    .with_seed(1)
                    .with_octaves(8)
                    .with_gain(0.5)
                    .with_lacunarity(2.0);
                s.generate().0
            }
            "simplex3d" => {
                let mut s = NoiseBuilder::gradient_3d_offset(0.0, n, 0.0, n, y0 as f32, rows);
                s.with_freq(f).with_seed(1);
                s.generate().0
            }
            _ => unreachable!(),
        };
        // The block is the peer's own allocation; copying it into the caller's buffer is part
        // of "fill this grid" (4 bytes a sample, small next to the noise).
        out.copy_from_slice(&v[..out.len()]);
    }))
}

fn fill(peer: &Fill, w: &W, threads: usize, out: &mut [f32]) {
    let per_row = if w.dims == 2 { w.n } else { w.n * w.n };
    let band = w.n.div_ceil(threads);
    std::thread::scope(|s| {
        for (k, chunk) in out.chunks_mut(band * per_row).enumerate() {
            let rows = chunk.len() / per_row;
            s.spawn(move || peer(w, k * band, rows, chunk));
        }
    });
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

type Maker = fn(&W) -> Result<Fill, String>;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let runs: usize = args
        .iter()
        .position(|a| a == "--runs")
        .map_or(5, |i| args[i + 1].parse().expect("--runs N"));
    let only: Vec<&String> = args
        .iter()
        .enumerate()
        .filter(|(i, a)| !a.starts_with("--") && (*i == 0 || args[i - 1] != "--runs"))
        .map(|(_, a)| a)
        .collect();
    let mut peers: Vec<(&str, &str, Maker)> = Vec::new();
    #[cfg(feature = "noise")]
    peers.push(("noise-rs", "noise 0.9 NoiseFn::get (f64)", noise_rs));
    #[cfg(feature = "fastnoise-lite")]
    peers.push((
        "fastnoise-lite",
        "fastnoise-lite 1.x get_noise",
        fastnoise_lite,
    ));
    #[cfg(feature = "simdnoise")]
    peers.push((
        "simdnoise",
        "simdnoise 3.x NoiseBuilder (runtime SIMD)",
        simdnoise,
    ));
    for w in workloads(quick) {
        if !only.is_empty() && !only.iter().any(|o| *o == w.name) {
            continue;
        }
        let samples = if w.dims == 2 {
            w.n * w.n
        } else {
            w.n * w.n * w.n
        };
        let mut out = vec![0.0f32; samples];
        for (lib, path, make) in &peers {
            let peer = match make(&w) {
                Ok(p) => p,
                Err(e) => {
                    println!(
                        r#"{{"lib": "{lib}", "workload": "{}", "unsupported": "{e}"}}"#,
                        w.name
                    );
                    continue;
                }
            };
            for threads in [1usize, 2] {
                fill(&peer, &w, threads, &mut out); // warm-up
                let mut times = Vec::new();
                for _ in 0..runs {
                    let t = Instant::now();
                    fill(&peer, &w, threads, &mut out);
                    times.push(t.elapsed().as_secs_f64() * 1e9 / samples as f64);
                }
                std::hint::black_box(&out);
                let r: Vec<String> = times.iter().map(|t| format!("{t:.3}")).collect();
                println!(
                    r#"{{"lib": "{lib}", "path": "{path}", "workload": "{}", "threads": {threads}, "samples": {samples}, "ns": {:.3}, "runs": [{}]}}"#,
                    w.name,
                    median(times),
                    r.join(", ")
                );
            }
        }
    }
}
