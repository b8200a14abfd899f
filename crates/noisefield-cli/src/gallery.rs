//! `gallery OUT_DIR`: every figure of the noise lecture (G. Matthews, "Noise", WWU 2015), in
//! its order, plus extras, each a file captioned in `OUT_DIR/index.html`.
//!
//! Every value comes from the core. Figures that are one command are made by running that
//! command (the caption shows it, so each can be reproduced and varied); composite figures
//! (panels, plots) call the core through [`crate::fill`]. 1D figures are plots with axes and
//! labels ([`crate::plot`]). Figures are made in parallel; `--quick` renders smaller images of
//! the same figures.

use crate::plot::{self, Canvas, PALETTE, Panel, Series};
use crate::render::Look;
use crate::{Cli, CliError, Common, fill, output};
use clap::{Args, Parser};
use noisefield::{Field, Grid};
use noisefield_image::color::{self, Gradient};
use plotters::style::RGBColor;
use rayon::prelude::*;
use serde_json::{Value, json};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct GalleryArgs {
    /// Output folder (created if missing).
    pub out_dir: PathBuf,
    /// Smaller images of the same figures (for tests and previews).
    #[arg(long)]
    pub quick: bool,
}

/// The lecture's n = 8 tables: `hashTable = (5,2,7,1,0,3,4,6)`, `noiseTable` = 0, 1/7, ..., 1.
pub fn lecture_tables() -> Value {
    let noise: Vec<f32> = (0..8).map(|i| i as f32 / 7.0).collect();
    json!({"hash_table": [5, 2, 7, 1, 0, 3, 4, 6], "noise_table": noise})
}

/// A 1D recipe over the lecture's tables.
fn lecture_1d(kind: &str, interp: &str, frequency: f64) -> Value {
    json!({"kind": kind, "dims": 1, "hash": "table", "table": lecture_tables(),
           "interp": interp, "range": "unit", "frequency": frequency})
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Section {
    Lecture,
    Extra,
}

/// Makes one figure's file.
type Maker = Box<dyn Fn(&Ctx) -> Result<(), CliError> + Send + Sync>;

/// One figure: its file, title, caption and (when it is one command) the command.
struct Fig {
    file: String,
    title: String,
    caption: String,
    section: Section,
    command: Option<String>,
    make: Maker,
    /// The recipes the figure compiled, filled in when it is made.
    recipes: Vec<String>,
}

struct Ctx<'a> {
    dir: PathBuf,
    quick: bool,
    pool: &'a rayon::ThreadPool,
    threads: Option<u16>,
    /// The recipes the figure compiled (shown under its caption).
    recipes: std::sync::Mutex<Vec<String>>,
}

impl Ctx<'_> {
    /// Compile a recipe, and remember it for the figure's caption.
    fn field(&self, v: Value) -> Result<Field, CliError> {
        let text = v.to_string();
        if let Ok(mut r) = self.recipes.lock()
            && !r.contains(&text)
        {
            r.push(text.clone());
        }
        Field::from_json(&text).map_err(|e| CliError::runtime(format!("gallery recipe: {e}")))
    }

    /// Scale a full-size pixel count for quick mode.
    fn px(&self, full: usize) -> usize {
        if self.quick { (full / 4).max(16) } else { full }
    }
    fn path(&self, file: &str) -> PathBuf {
        self.dir.join(file)
    }
    fn plot_size(&self, rows: u32) -> (u32, u32) {
        if self.quick {
            (420, 170 * rows)
        } else {
            (900, 330 * rows)
        }
    }
}

fn run_err(e: noisefield::Error) -> CliError {
    CliError::runtime(e.to_string())
}

/// Values of a 1D field at `xs`.
fn sample1d(ctx: &Ctx, f: &Field, xs: &[f64]) -> Result<Vec<f32>, CliError> {
    Ok(fill::fill_points(f, xs, ctx.pool, false, None)?.0)
}

/// A 2D image of a field (`w` x `h`, origin 0, step 1).
fn image(ctx: &Ctx, f: &Field, w: usize, h: usize) -> Result<Vec<f32>, CliError> {
    let g = Grid::new(&[w, h]).map_err(run_err)?;
    Ok(fill::fill_grid(f, &g, ctx.pool, false, None)?.0)
}

fn xs(x0: f64, x1: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|i| x0 + (x1 - x0) * i as f64 / n as f64)
        .collect()
}

fn pts(x: &[f64], y: &[f32]) -> Vec<(f64, f64)> {
    x.iter().zip(y).map(|(&a, &b)| (a, b as f64)).collect()
}

fn auto_y(series: &[&[f32]], pad: f64) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in series {
        for &v in s.iter() {
            lo = lo.min(v as f64);
            hi = hi.max(v as f64);
        }
    }
    if lo >= hi || !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let m = (hi - lo) * pad;
    (lo - m, hi + m)
}

fn save_plot(
    ctx: &Ctx,
    file: &str,
    panels: &[Panel],
    rows: usize,
    cols: usize,
) -> Result<(), CliError> {
    let (w, h) = ctx.plot_size(rows as u32);
    let w = w * cols as u32
        / if cols > 1 {
            1 + (cols as u32 - 1) / 2
        } else {
            1
        };
    let buf = plot::draw(panels, rows, cols, w, h).map_err(CliError::runtime)?;
    Ok(output::save_rgb(
        &ctx.path(file),
        &plot::to_pixels(&buf),
        w as usize,
        h as usize,
    )?)
}

fn grey(v: &[f32], lo: f32, hi: f32) -> Vec<[u8; 3]> {
    color::colorize(v, lo, hi, &Gradient::preset("gray").expect("gray"))
}

const INK: RGBColor = RGBColor(20, 20, 20);

/// Panels of images in a row with a label above each.
fn labelled_row(
    ctx: &Ctx,
    file: &str,
    tiles: &[(String, Vec<[u8; 3]>)],
    t: usize,
) -> Result<(), CliError> {
    let gap = 8;
    let top = if ctx.quick { 14 } else { 26 };
    let n = tiles.len();
    let mut cv = Canvas::new(n * t + (n + 1) * gap, t + top + gap, [255, 255, 255]);
    let fs = if ctx.quick { 9.0 } else { 16.0 };
    for (i, (label, img)) in tiles.iter().enumerate() {
        let x = gap + i * (t + gap);
        cv.blit(x, top, t, t, img);
        cv.text_centred((x + t / 2) as i32, 4, label, fs, INK)
            .map_err(CliError::runtime)?;
    }
    Ok(output::save_rgb(&ctx.path(file), &cv.pixels(), cv.w, cv.h)?)
}

/// Run a `noisefield` command line inside this process.
fn command(ctx: &Ctx, line: &str) -> Result<(), CliError> {
    let mut args: Vec<String> = vec!["noisefield".into()];
    args.extend(line.split_whitespace().map(|s| s.to_string()));
    args.push("-q".into());
    if let Some(t) = ctx.threads {
        args.push("--threads".into());
        args.push(t.to_string());
    }
    let cli = Cli::try_parse_from(&args)
        .map_err(|e| CliError::runtime(format!("gallery command `{line}`: {e}")))?;
    crate::run(cli)
}

/// Sine-sum parts: wave j alone, as it enters the normalised sum, from the core's prefix sums
/// (wave parameters are drawn in order, so `waves = k` is a prefix of `waves = k + 1`).
fn sine_parts(
    ctx: &Ctx,
    exponent: f64,
    waves: u32,
    x: &[f64],
) -> Result<(Vec<Vec<f32>>, Vec<f32>), CliError> {
    let amp = |k: u32| -> f64 { (0..k).map(|j| (2f64).powf(-exponent * j as f64)).sum() };
    let total = amp(waves);
    let mut prev: Option<Vec<f32>> = None;
    let mut parts = Vec::new();
    let mut sum = Vec::new();
    for k in 1..=waves {
        let f = ctx.field(
            json!({"kind": "sines", "dims": 1, "seed": 11, "frequency": 1.0,
            "sines": {"waves": k, "per_octave": 1, "exponent": exponent}}),
        )?;
        let v = sample1d(ctx, &f, x)?;
        let tk = amp(k);
        let tp = amp(k - 1);
        let part: Vec<f32> = v
            .iter()
            .enumerate()
            .map(|(i, &s)| {
                let p = prev.as_ref().map_or(0.0, |pv| pv[i] as f64 * tp);
                ((s as f64 * tk - p) / total) as f32
            })
            .collect();
        parts.push(part);
        if k == waves {
            sum = v.clone();
        }
        prev = Some(v);
    }
    Ok((parts, sum))
}

fn sines_figure(ctx: &Ctx, file: &str, exponent: f64, name: &str) -> Result<(), CliError> {
    let x = xs(0.0, 2.0, if ctx.quick { 400 } else { 1600 });
    let (parts, sum) = sine_parts(ctx, exponent, 6, &x)?;
    let refs: Vec<&[f32]> = parts.iter().map(|p| p.as_slice()).collect();
    let mut a = Panel::new(
        &format!("{name}: the six sine curves (frequency 1, 2, 4, ... 32)"),
        "x (lattice cells)",
        "amplitude",
        (0.0, 2.0),
        auto_y(&refs, 0.08),
    );
    for (j, p) in parts.iter().enumerate() {
        a = a.with(Series::line(&format!("wave {j}"), pts(&x, p), PALETTE[j % 8]).with_width(1));
    }
    let b = Panel::new(
        &format!("{name}: their sum"),
        "x (lattice cells)",
        "value",
        (0.0, 2.0),
        auto_y(&[&sum], 0.08),
    )
    .with(Series::line("sum", pts(&x, &sum), PALETTE[3]));
    save_plot(ctx, file, &[a, b], 2, 1)
}

/// The lecture's 1D lattice figures: latticeNoise (dots), lerpNoise, smerpNoise.
fn lattice_1d(ctx: &Ctx, file: &str, interp: Option<&str>) -> Result<(), CliError> {
    let ints: Vec<f64> = (0..=16).map(|i| i as f64).collect();
    let white = ctx.field(lecture_1d("white", "lerp", 1.0))?;
    let lv = sample1d(ctx, &white, &ints)?;
    let (title, mut p) = match interp {
        None => (
            "latticeNoise(x) = noiseTable[hashTable[x % 8]]",
            Panel::new("", "x", "latticeNoise(x)", (-0.3, 16.3), (-0.05, 1.08)),
        ),
        Some(i) => (
            if i == "lerp" {
                "lerpNoise: linear interpolation between the lattice points"
            } else {
                "smerpNoise: the S-curve between the lattice points"
            },
            Panel::new("", "x", "noise(x)", (-0.3, 16.3), (-0.05, 1.08)),
        ),
    };
    p.title = title.to_string();
    p.vlines = vec![8.0, 16.0];
    if let Some(i) = interp {
        let x = xs(0.0, 16.0, if ctx.quick { 256 } else { 1024 });
        let f = ctx.field(lecture_1d("value", i, 1.0))?;
        let v = sample1d(ctx, &f, &x)?;
        p = p.with(Series::line(&format!("{i}Noise"), pts(&x, &v), PALETTE[0]));
    }
    p = p.with(Series::dots(
        "latticeNoise at the integers",
        pts(&ints, &lv),
        PALETTE[3],
    ));
    p.legend = true;
    save_plot(ctx, file, &[p], 1, 1)
}

fn s_curve(ctx: &Ctx, file: &str) -> Result<(), CliError> {
    use noisefield::interp::curve;
    use noisefield::lanes::Scalar;
    let x = xs(-1.0, 1.0, 400);
    let d: Vec<f32> = x.iter().map(|&x| (1.0 - x * x) as f32).collect();
    let i: Vec<f32> = x.iter().map(|&x| (x - x * x * x / 3.0) as f32).collect();
    let t = xs(0.0, 1.0, 400);
    let s: Vec<f32> = t
        .iter()
        .map(|&t| curve::<Scalar>(noisefield::Interp::Smerp, t as f32).0)
        .collect();
    let a = Panel::new("1 - x²: zero at ±1", "x", "y", (-1.0, 1.0), (-0.05, 1.1))
        .with(Series::line("1 - x²", pts(&x, &d), PALETTE[0]));
    let b = Panel::new(
        "x - x³/3: its integral, flat at ±1",
        "x",
        "y",
        (-1.0, 1.0),
        (-0.75, 0.75),
    )
    .with(Series::line("x - x³/3", pts(&x, &i), PALETTE[1]));
    let mut c = Panel::new(
        "smerp: x = 2t - 1, 0.5 + 0.75x - 0.25x³ (= 3t² - 2t³)",
        "t (pct)",
        "weight of b",
        (0.0, 1.0),
        (-0.05, 1.05),
    )
    .with(Series::line(
        "smerp (the core's curve)",
        pts(&t, &s),
        PALETTE[2],
    ))
    .with(
        Series::line(
            "lerp",
            vec![(0.0, 0.0), (1.0, 1.0)],
            RGBColor(150, 150, 150),
        )
        .dashed(),
    );
    c.legend = true;
    save_plot(ctx, file, &[a, b, c], 3, 1)
}

/// The six components smerpNoise(x 2^i) / 2^i, each from the core at frequency 2^i.
fn pink_components(ctx: &Ctx, x: &[f64]) -> Result<Vec<Vec<f32>>, CliError> {
    let mut out = Vec::new();
    for i in 0..6 {
        let f = ctx.field(lecture_1d("value", "smerp", (1u32 << i) as f64))?;
        let v = sample1d(ctx, &f, x)?;
        out.push(v.iter().map(|&v| v / (1u32 << i) as f32).collect());
    }
    Ok(out)
}

fn pink_fbm(jitter: f64) -> Value {
    json!({"kind": "value", "dims": 1, "hash": "table", "table": lecture_tables(), "seed": 5,
        "interp": "smerp", "range": "unit", "frequency": 1.0,
        "fractal": {"type": "fbm", "octaves": 6, "lacunarity": 2, "gain": 0.5,
                    "seed_offset": 0, "jitter": jitter}})
}

fn pink_components_fig(ctx: &Ctx, file: &str) -> Result<(), CliError> {
    let x = xs(0.0, 8.0, if ctx.quick { 400 } else { 1600 });
    let c = pink_components(ctx, &x)?;
    let mut p = Panel::new(
        "pink noise components: smerpNoise(x·2^i) / 2^i, i = 0..5",
        "x",
        "value",
        (0.0, 8.0),
        (-0.03, 1.05),
    );
    for (i, v) in c.iter().enumerate() {
        p = p.with(Series::line(&format!("i = {i}"), pts(&x, v), PALETTE[i]).with_width(1));
    }
    p.legend = true;
    save_plot(ctx, file, &[p], 1, 1)
}

fn pink_sum_fig(
    ctx: &Ctx,
    file: &str,
    x1: f64,
    repeat_lines: bool,
    jitter: f64,
) -> Result<(), CliError> {
    let n = if ctx.quick { 100 } else { 400 } * x1 as usize / 8;
    let x = xs(0.0, x1, n);
    let f = ctx.field(pink_fbm(jitter))?;
    let v = sample1d(ctx, &f, &x)?;
    let title = match (jitter > 0.0, x1 > 8.0) {
        (false, false) => {
            "pink noise: the core's fbm (sum over i = 0..5, divided by the amplitude sum 1.97 ≈ 2)"
        }
        (false, true) => "pink noise over a larger range: it repeats after n = 8",
        (true, _) => {
            "pink noise without repeats: each octave's wavelength rescaled a little (jitter 0.15)"
        }
    };
    let mut p = Panel::new(title, "x", "value", (0.0, x1), (-0.03, 1.05)).with(Series::line(
        "fbm (core)",
        pts(&x, &v),
        PALETTE[0],
    ));
    if jitter == 0.0 && x1 <= 8.0 {
        let c = pink_components(ctx, &x)?;
        let half: Vec<f32> = (0..x.len())
            .map(|i| c.iter().map(|v| v[i]).sum::<f32>() / 2.0)
            .collect();
        p = p.with(
            Series::line(
                "Σ smerpNoise(x·2^i)/2^i, divided by 2",
                pts(&x, &half),
                PALETTE[3],
            )
            .dashed(),
        );
        p.legend = true;
    }
    if repeat_lines {
        p.vlines = (1..(x1 / 8.0) as usize).map(|k| 8.0 * k as f64).collect();
    }
    save_plot(ctx, file, &[p], 1, 1)
}

/// Octave i of the jittered fbm, from the core's prefix sums: with amplitude sum A_k of the
/// first k octaves, octave i contributes A_{i+1} fbm_{i+1} - A_i fbm_i.
fn jitter_components_fig(ctx: &Ctx, file: &str) -> Result<(), CliError> {
    let x = xs(0.0, 32.0, if ctx.quick { 400 } else { 1600 });
    let mut prev: Option<Vec<f32>> = None;
    let mut p = Panel::new(
        "pink noise without repeats: the rescaled components (jitter 0.15)",
        "x",
        "value",
        (0.0, 32.0),
        (-0.03, 1.05),
    );
    p.vlines = vec![8.0, 16.0, 24.0];
    for k in 1..=6u32 {
        let mut r = pink_fbm(0.15);
        r["fractal"]["octaves"] = json!(k);
        let v = sample1d(ctx, &ctx.field(r)?, &x)?;
        let ak: f64 = (0..k).map(|i| 0.5f64.powi(i as i32)).sum();
        let ap: f64 = (0..k - 1).map(|i| 0.5f64.powi(i as i32)).sum();
        let comp: Vec<f32> = (0..x.len())
            .map(|i| (v[i] as f64 * ak - prev.as_ref().map_or(0.0, |pv| pv[i] as f64 * ap)) as f32)
            .collect();
        p = p.with(
            Series::line(
                &format!("i = {}", k - 1),
                pts(&x, &comp),
                PALETTE[(k - 1) as usize],
            )
            .with_width(1),
        );
        prev = Some(v);
    }
    p.legend = true;
    save_plot(ctx, file, &[p], 1, 1)
}

fn lattice_screen(ctx: &Ctx, file: &str) -> Result<(), CliError> {
    let (w, h, wl) = (512.0, 320.0, 64.0);
    let mut p = Panel::new(
        "a lattice over screen space: lattice coordinate = pixel / wavelength (64 px), origin at lower left",
        "x (pixels)",
        "y (pixels, up)",
        (0.0, w),
        (0.0, h),
    );
    p.solid_lines = true;
    p.vlines = (0..=8).map(|i| i as f64 * wl).collect();
    p.hlines = (0..=5).map(|i| i as f64 * wl).collect();
    let f = ctx.field(
        json!({"kind": "white", "dims": 2, "hash": "table", "seed": 3, "range": "unit",
        "table": {"size": 8}}),
    )?;
    let mut lattice = Vec::new();
    for j in 0..=5 {
        for i in 0..=8 {
            lattice.push(i as f64);
            lattice.push(j as f64);
        }
    }
    let v = fill::fill_points(&f, &lattice, ctx.pool, false, None)?.0;
    for (k, val) in v.iter().enumerate() {
        let (i, j) = (lattice[2 * k], lattice[2 * k + 1]);
        let g = (40.0 + 200.0 * val) as u8;
        p = p.with(Series {
            label: String::new(),
            points: vec![(i * wl, j * wl)],
            color: RGBColor(g, g / 2, 255 - g),
            width: 0,
            dots: if ctx.quick { 3 } else { 6 },
            dashed: false,
        });
        if j == 0.0 || i == 0.0 {
            p.texts
                .push((i * wl + 4.0, j * wl + 14.0, format!("({i},{j})")));
        }
    }
    save_plot(ctx, file, &[p], 1, 1)
}

fn white_vs_smooth(ctx: &Ctx, file: &str) -> Result<(), CliError> {
    let t = ctx.px(384);
    let white = ctx.field(json!({"kind": "white", "seed": 1, "range": "unit", "wavelength": 2}))?;
    let smooth = ctx.field(
        json!({"kind": "perlin", "seed": 1, "wavelength": t as f64 / 3.0,
        "fractal": {"type": "fbm", "octaves": 6}}),
    )?;
    let a = image(ctx, &white, t, t)?;
    let b = image(ctx, &smooth, t, t)?;
    let (lo, hi) = output::value_range(&b, output::RangeMode::Auto);
    labelled_row(
        ctx,
        file,
        &[
            ("white noise".into(), grey(&a, 0.0, 1.0)),
            ("natural, smooth (pink) noise".into(), grey(&b, lo, hi)),
        ],
        t,
    )
}

fn octave_row(ctx: &Ctx, file: &str) -> Result<(), CliError> {
    let t = ctx.px(224);
    let mut tiles = Vec::new();
    for i in 0..5 {
        let wl = ctx.px(128) as f64 / (1u32 << i) as f64;
        let f = ctx.field(
            json!({"kind": "value", "interp": "smerp", "hash": "table", "seed": 4 + i,
            "range": "unit", "wavelength": wl}),
        )?;
        let v = image(ctx, &f, t, t)?;
        let amp = 1.0 / (1u32 << i) as f32;
        let scaled: Vec<f32> = v.iter().map(|&x| 0.5 + (x - 0.5) * amp).collect();
        tiles.push((
            format!("wavelength {wl:.0}, amplitude 1/{}", 1u32 << i),
            grey(&scaled, 0.0, 1.0),
        ));
    }
    labelled_row(ctx, file, &tiles, t)
}

fn wavelength_octaves(ctx: &Ctx, file: &str) -> Result<(), CliError> {
    let t = ctx.px(150);
    let wls = [8.0, 4.0, 2.0, 1.0].map(|k: f64| k * t as f64 / 8.0 * 2.0);
    let octs = [1u32, 2, 4, 8];
    let (left, top, gap) = if ctx.quick { (40, 14, 4) } else { (120, 30, 8) };
    let fs = if ctx.quick { 8.0 } else { 16.0 };
    let w = left + octs.len() * (t + gap);
    let h = top + wls.len() * (t + gap);
    let mut cv = Canvas::new(w, h, [255, 255, 255]);
    for (c, &o) in octs.iter().enumerate() {
        cv.text_centred(
            (left + c * (t + gap) + t / 2) as i32,
            4,
            &format!("{o} octave{}", if o > 1 { "s" } else { "" }),
            fs,
            INK,
        )
        .map_err(CliError::runtime)?;
    }
    for (r, &wl) in wls.iter().enumerate() {
        cv.text(
            4,
            (top + r * (t + gap) + t / 2) as i32 - 8,
            &format!("λ0 = {wl:.0} px"),
            fs,
            INK,
        )
        .map_err(CliError::runtime)?;
        for (c, &o) in octs.iter().enumerate() {
            let f = ctx.field(json!({"kind": "perlin", "seed": 21, "wavelength": wl,
                "fractal": {"type": "fbm", "octaves": o}}))?;
            let v = image(ctx, &f, t, t)?;
            let rgb = color::colorize(
                &v,
                -0.75,
                0.75,
                &Gradient::preset("terrain").expect("terrain"),
            );
            cv.blit(left + c * (t + gap), top + r * (t + gap), t, t, &rgb);
        }
    }
    Ok(output::save_rgb(&ctx.path(file), &cv.pixels(), cv.w, cv.h)?)
}

fn side_by_side(
    ctx: &Ctx,
    file: &str,
    recipes: Vec<(String, Value)>,
    preset: &str,
) -> Result<(), CliError> {
    let t = ctx.px(200);
    let mut tiles = Vec::new();
    for (label, mut r) in recipes {
        if r.get("wavelength").is_none() {
            r["wavelength"] = json!(t as f64 / 4.0);
        }
        let f = ctx.field(r)?;
        let v = image(ctx, &f, t, t)?;
        let (lo, hi) = output::value_range(&v, output::RangeMode::Auto);
        tiles.push((
            label,
            color::colorize(&v, lo, hi, &Gradient::preset(preset).expect("preset")),
        ));
    }
    labelled_row(ctx, file, &tiles, t)
}

fn tileable(ctx: &Ctx, file: &str) -> Result<(), CliError> {
    let t = ctx.px(192);
    let wl = t as f64 / 3.0;
    // The field itself is rendered over 3 x 3 periods: no copying, the core tiles.
    let f = ctx.field(
        json!({"kind": "perlin", "seed": 8, "wavelength": wl, "period": [3, 3],
        "fractal": {"type": "fbm", "octaves": 4}}),
    )?;
    let v = image(ctx, &f, 3 * t, 3 * t)?;
    let (lo, hi) = output::value_range(&v, output::RangeMode::Auto);
    let rgb = color::colorize(&v, lo, hi, &Gradient::preset("clouds").expect("clouds"));
    output::save_rgb(&ctx.path(file), &rgb, 3 * t, 3 * t)?;
    Ok(())
}

fn solid_ball(
    ctx: &Ctx,
    file: &str,
    recipe: Value,
    shape: crate::solid::Shape,
    look: Look,
    preset: &str,
) -> Result<(), CliError> {
    let s = ctx.px(400);
    let f = ctx.field(recipe)?;
    let g = Gradient::preset(preset).expect("preset");
    let radius = 3.0 / f.recipe().base_frequency();
    let img = crate::solid::render_solid(&f, shape, s, radius, 30.0, 25.0, &look, &g, ctx.pool)?;
    Ok(output::save_rgb(&ctx.path(file), &img, s, s)?)
}

fn look(effect: Option<crate::render::EffectArg>) -> Look {
    Look {
        color: None,
        effect,
        effect_frequency: None,
        effect_strength: None,
        range: crate::render::RangeArg::Auto,
    }
}

fn figures(quick: bool) -> Vec<Fig> {
    use Section::{Extra, Lecture};
    let q = |full: usize| if quick { (full / 4).max(16) } else { full };
    let mut v: Vec<Fig> = Vec::new();
    macro_rules! fig {
        ($sec:expr, $file:expr, $title:expr, $cap:expr, $f:expr) => {
            v.push(Fig {
                file: $file.to_string(),
                title: $title.to_string(),
                caption: $cap.to_string(),
                section: $sec,
                command: None,
                make: Box::new($f),
                recipes: Vec::new(),
            })
        };
    }
    macro_rules! cmd {
        ($sec:expr, $file:expr, $title:expr, $cap:expr, $line:expr) => {{
            let line: String = $line;
            let file = $file.to_string();
            v.push(Fig {
                file: file.clone(),
                title: $title.to_string(),
                caption: $cap.to_string(),
                section: $sec,
                command: Some(format!("noisefield {line} -o {file}")),
                make: Box::new(move |ctx: &Ctx| {
                    let out = ctx.path(&file);
                    command(ctx, &format!("{line} -o {}", out.display()))
                }),
                recipes: Vec::new(),
            })
        }};
    }
    fig!(
        Lecture,
        "01-white-vs-smooth.png",
        "White noise and smooth noise",
        "Noise in nature is not white noise (left, a random value per 2-pixel cell) but much smoother (right): dark and light patches, changing gradually. We build it by adding up smoothed white noise at different wavelengths, with amplitude proportional to wavelength: pink noise.",
        |c: &Ctx| white_vs_smooth(c, "01-white-vs-smooth.png")
    );
    fig!(
        Lecture,
        "02-sines-white.png",
        "Adding up sine curves: white noise",
        "Six sine curves with frequencies 1, 2, 4, ..., 32 and equal amplitude (kind \"sines\", sines.exponent 0): the parts, and their sum. Each part is taken from the core's sums of the first k waves.",
        |c: &Ctx| sines_figure(c, "02-sines-white.png", 0.0, "white (equal amplitudes)")
    );
    fig!(
        Lecture,
        "03-sines-pink.png",
        "Adding up scaled sine curves: pink noise",
        "The same six waves with amplitude proportional to wavelength (sines.exponent 1): the parts, and their sum, which looks much more like a natural profile.",
        |c: &Ctx| sines_figure(c, "03-sines-pink.png", 1.0, "pink (amplitude ∝ wavelength)")
    );
    fig!(
        Lecture,
        "04-lattice.png",
        "Defining a lattice over screen space",
        "Divide pixel coordinates by the wavelength, the distance between lattice lines (here 64 px), with the origin flipped to the lower left. Each lattice point gets a white-noise value (dot colour).",
        |c: &Ctx| lattice_screen(c, "04-lattice.png")
    );
    fig!(
        Lecture,
        "05-lattice-noise.png",
        "latticeNoise: a white noise value for lattice points",
        "latticeNoise(x) = noiseTable[hashTable[x % n]] with the lecture's n = 8 tables: hashTable = (5,2,7,1,0,3,4,6), noiseTable = (0.00, 0.14, 0.29, 0.43, 0.57, 0.71, 0.86, 1.00) (recipe: kind white, hash table with explicit tables, range unit). Defined only at the integers; the sequence repeats every 8 (dashed lines).",
        |c: &Ctx| lattice_1d(c, "05-lattice-noise.png", None)
    );
    fig!(
        Lecture,
        "06-lerp-noise.png",
        "lerpNoise: filling in between the lattice points",
        "Linear interpolation, lerp(pct, a, b) = a + pct (b - a), between the lattice values (kind value, interp lerp): better than white noise, but spiky.",
        |c: &Ctx| lattice_1d(c, "06-lerp-noise.png", Some("lerp"))
    );
    fig!(
        Lecture,
        "07-smerp-noise.png",
        "smerpNoise: smoothly interpolate between the integers",
        "The S-curve between each pair of lattice values (interp smerp): always between 0 and 1, zero slope at the lattice points, extremes at lattice points, and it repeats after n = 8.",
        |c: &Ctx| lattice_1d(c, "07-smerp-noise.png", Some("smerp"))
    );
    fig!(
        Lecture,
        "08-s-curve.png",
        "The S-curve",
        "Deriving the S-curve without transcendental functions: 1 - x² is zero at ±1, so its integral x - x³/3 is horizontal there; shifting and scaling gives smerp: x = 2 pct - 1, a + (0.5 + 0.75x - 0.25x³)(b - a). The last panel is the core's own interpolation curve.",
        |c: &Ctx| s_curve(c, "08-s-curve.png")
    );
    fig!(
        Lecture,
        "09-pink-components.png",
        "Pink noise: the components",
        "smerpNoise(x·2^i)/2^i for i = 0..5: frequency doubles and amplitude halves, amplitude ∝ 1/frequency. Each curve is the core's smerp lattice noise at frequency 2^i.",
        |c: &Ctx| pink_components_fig(c, "09-pink-components.png")
    );
    fig!(
        Lecture,
        "10-pink-sum.png",
        "Pink noise: the sum",
        "The sum of the six components divided by 2 (dashed), and the core's fBm of the same octaves (fractal fbm, 6 octaves, lacunarity 2, gain 1/2, seed_offset 0), which divides by the amplitude sum 1 + 1/2 + ... + 1/32 = 1.97 ≈ 2. This is fractal Brownian motion.",
        |c: &Ctx| pink_sum_fig(c, "10-pink-sum.png", 8.0, false, 0.0)
    );
    fig!(
        Lecture,
        "11-pink-repeat.png",
        "Pink noise over a larger range repeats",
        "Over a larger range the sum still repeats after n = 8 integers: every octave's lattice lines up with the tables' period (dashed lines every 8).",
        |c: &Ctx| pink_sum_fig(c, "11-pink-repeat.png", 32.0, true, 0.0)
    );
    fig!(
        Lecture,
        "12-pink-no-repeat-components.png",
        "Pink noise without repeats: the components",
        "Rescale each wavelength by a small amount (fractal.jitter 0.15) so the octaves no longer line up. Each octave here is taken from the core's sums of the first k octaves.",
        |c: &Ctx| jitter_components_fig(c, "12-pink-no-repeat-components.png")
    );
    fig!(
        Lecture,
        "13-pink-no-repeat.png",
        "Pink noise without repeats: the sum",
        "Added up, the rescaled octaves do not repeat for a long time (the dashed lines mark where the plain sum repeated).",
        |c: &Ctx| pink_sum_fig(c, "13-pink-no-repeat.png", 32.0, true, 0.15)
    );
    cmd!(
        Lecture,
        "14-lattice-2d.png",
        "Lattice noise in 2D",
        "One lookup into the same 1D noise table for both axes: latticeNoise(x, y) = noiseTable[hashTable[(x + hashTable[y % n]) % n]] (hash table, n = 256, 16 px cells).",
        format!(
            "render --kind white --hash table --value-range unit --wavelength 16 --seed 2 -s {0}x{0} --range fixed",
            q(512)
        )
    );
    cmd!(
        Lecture,
        "15-smooth-2d.png",
        "Smooth noise in 2D",
        "smerpNoise2: smerp along x on the two rows of lattice values, then along y (kind value, interp smerp, hash table).",
        format!(
            "render --kind value --interp smerp --hash table --value-range unit --wavelength 32 --seed 2 -s {0}x{0} --range fixed",
            q(512)
        )
    );
    fig!(
        Lecture,
        "16-smooth-octaves.png",
        "Pink noise in 2D: smooth noises at diminishing wavelengths",
        "Smooth noise with the wavelength halved and the amplitude halved at each step (shown at their amplitude around mid-grey).",
        |c: &Ctx| octave_row(c, "16-smooth-octaves.png")
    );
    cmd!(
        Lecture,
        "17-pink-2d.png",
        "Pink noise in 2D: the sum",
        "The pink-noise sum of the above, amplitude diminishing with wavelength: fractal fbm, 5 octaves from wavelength 128 with octave i seeded 4 + i, i.e. exactly the five fields above, added with amplitudes 1, 1/2, ..., 1/16 and divided by their sum.",
        format!(
            "render --kind value --interp smerp --hash table --value-range unit --wavelength {} --octaves 5 --seed 4 -s {1}x{1}",
            q(128),
            q(512)
        )
    );
    cmd!(
        Lecture,
        "18-sky.png",
        "Colourising noise: sky",
        "The same kind of sum through a blue-to-white colour gradient gives clouds in a sky (--color sky).",
        format!(
            "render --kind perlin --wavelength {} --octaves 7 --seed 12 -s {}x{} --color sky",
            q(256),
            q(1024),
            q(512)
        )
    );
    cmd!(
        Lecture,
        "19-terrain.png",
        "Colourising noise: terrain",
        "Mapping heights through water, sand, grass, forest, rock and snow gives a map (--color terrain).",
        format!(
            "render --kind perlin --wavelength {} --octaves 8 --seed 7 -s {}x{} --color terrain",
            q(256),
            q(1024),
            q(512)
        )
    );
    fig!(
        Lecture,
        "20-wavelength-octaves.png",
        "Effects of starting wavelength and number of octaves",
        "Rows: the starting wavelength λ0 halves; columns: more octaves add finer detail (perlin fbm through the terrain gradient).",
        |c: &Ctx| wavelength_octaves(c, "20-wavelength-octaves.png")
    );
    fig!(
        Lecture,
        "21-tileable.png",
        "Tileable noise",
        "A field with period [3, 3] lattice cells (one tile = 3 cells), rendered over 3 x 3 periods: no seams. The core wraps every octave's lattice, so the tile repeats to the last bit.",
        |c: &Ctx| tileable(c, "21-tileable.png")
    );
    fig!(
        Lecture,
        "22-solid-marble.png",
        "3D noise: a solid texture (marble)",
        "A sphere carved out of 3D noise: each surface point samples turbulence at its position, through Perlin's marble sin(x f + turbulence).",
        |c: &Ctx| solid_ball(
            c,
            "22-solid-marble.png",
            json!({"kind": "perlin", "dims": 3, "seed": 5, "wavelength": 1,
                   "fractal": {"type": "turbulence", "octaves": 6}}),
            crate::solid::Shape::Sphere,
            Look {
                effect_frequency: Some(0.8),
                effect_strength: Some(0.9),
                ..look(Some(crate::render::EffectArg::Marble))
            },
            "marble"
        )
    );
    cmd!(
        Lecture,
        "23-solid-wood.png",
        "3D noise: a solid texture (wood)",
        "A cube cut from a block of wood: rings around the vertical axis, bent by 3D noise.",
        format!(
            "solid --kind perlin --dims 3 --seed 9 --wavelength 1 --octaves 3 --shape cube --effect wood --effect-frequency 3 --effect-strength 0.35 --color wood -s {}",
            q(400)
        )
    );
    cmd!(
        Lecture,
        "24-solid-clouds.png",
        "3D noise: clouds on a ball",
        "3D fBm on a sphere through the sky gradient: a cloudy planet, seamless because the noise is sampled in 3D, not wrapped.",
        format!(
            "solid --kind simplex --dims 3 --seed 3 --wavelength 1 --octaves 7 --color sky -s {}",
            q(400)
        )
    );
    cmd!(
        Lecture,
        "25-animation.gif",
        "3D noise: an animation",
        "2D slices moving through 3D noise; --loop makes time periodic (2 lattice cells per loop), so the last frame flows into the first.",
        format!(
            "animate --kind perlin --dims 3 --seed 6 --wavelength {} --octaves 5 --color sky --loop --frames {} --fps 20 -s {}x{}",
            q(80),
            if quick { 8 } else { 48 },
            q(256),
            q(256)
        )
    );
    // Extras.
    fig!(
        Extra,
        "30-kinds.png",
        "Every kind",
        "Every registered kind (white, value, value-cubic, perlin, simplex, cellular, sines), one octave each at the same wavelength.",
        |c: &Ctx| side_by_side(
            c,
            "30-kinds.png",
            noisefield::Kind::ALL
                .iter()
                .map(|k| (k.name().to_string(), json!({"kind": k.name(), "seed": 2})))
                .collect(),
            "gray"
        )
    );
    fig!(
        Extra,
        "31-fractals.png",
        "Every fractal",
        "Perlin noise: one octave, then fbm, ridged, billow, turbulence and hybrid over 6 octaves. Billow is turbulence mapped to [-1, 1] (2t - 1), so in one output range the two panels are the same field.",
        |c: &Ctx| side_by_side(
            c,
            "31-fractals.png",
            {
                let mut r = vec![(
                    "single octave".to_string(),
                    json!({"kind": "perlin", "seed": 3}),
                )];
                for t in ["fbm", "ridged", "billow", "turbulence", "hybrid"] {
                    r.push((
                        t.to_string(),
                        json!({"kind": "perlin", "seed": 3, "fractal": {"type": t, "octaves": 6}}),
                    ));
                }
                r
            },
            "gray"
        )
    );
    fig!(
        Extra,
        "32-warp.png",
        "Domain warp",
        "p + a · noise(p): the same fbm without warp, warped once, and warped twice with 3-octave warp fields.",
        move |c: &Ctx| side_by_side(
            c,
            "32-warp.png",
            vec![
                (
                    "no warp".to_string(),
                    json!({"kind": "simplex", "seed": 4, "fractal": {"type": "fbm", "octaves": 5}})
                ),
                (
                    "warp amplitude 0.5 λ".to_string(),
                    json!({"kind": "simplex", "seed": 4, "fractal": {"type": "fbm", "octaves": 5},
                "warp": {"amplitude": if quick { 6.0 } else { 25.0 }}})
                ),
                (
                    "2 iterations, 3 octaves".to_string(),
                    json!({"kind": "simplex", "seed": 4, "fractal": {"type": "fbm", "octaves": 5},
                "warp": {"amplitude": if quick { 6.0 } else { 25.0 }, "octaves": 3, "iterations": 2}})
                ),
            ],
            "ice"
        )
    );
    cmd!(
        Extra,
        "33-marble.png",
        "Marble",
        "Perlin's marble: sin(x f + turbulence) through the marble gradient (--effect marble).",
        format!(
            "render --kind perlin --wavelength {} --fractal turbulence --octaves 6 --seed 5 --effect marble --effect-frequency 1.2 --effect-strength 1 --color marble -s {1}x{1}",
            q(128),
            q(384)
        )
    );
    cmd!(
        Extra,
        "34-wood.png",
        "Wood",
        "Rings around the image centre bent by noise: fract(r f + noise) (--effect wood).",
        format!(
            "render --kind perlin --wavelength {} --octaves 3 --seed 2 --effect wood --effect-frequency 2 --effect-strength 1 --color wood -s {1}x{1}",
            q(160),
            q(384)
        )
    );
    cmd!(
        Extra,
        "35-hillshade.png",
        "Hillshaded terrain",
        "Terrain coloured by height and lit from the north-west with the field's analytic gradient (--shade); --normal-map writes the matching normal map (next figure).",
        format!(
            "render --kind perlin --wavelength {} --octaves 8 --gain 0.45 --seed 7 --color terrain --shade --relief {} --normal-map {{DIR}}36-normal-map.png -s {}x{}",
            q(256),
            if quick { 30 } else { 120 },
            q(768),
            q(384)
        )
    );
    v.push(Fig {
        file: "36-normal-map.png".into(),
        title: "Normal map".into(),
        caption: "The tangent-space normal map of the terrain above (OpenGL convention, green up), from the same analytic gradients.".into(),
        section: Extra,
        command: None,
        make: Box::new(|_c: &Ctx| Ok(())),
        recipes: Vec::new(),
    });
    v
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn index_html(figs: &[Fig], quick: bool, secs: f64) -> String {
    let mut h = String::new();
    h.push_str("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>noisefield gallery</title>\n<style>\nbody{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;color:#222}\nfigure{margin:2em 0;border-top:1px solid #ddd;padding-top:1em}\nimg{max-width:100%;image-rendering:auto}\nfigcaption{margin-top:.5em;line-height:1.4}\ncode{background:#f4f4f4;padding:.1em .3em;font-size:90%;word-break:break-all}\n</style></head><body>\n");
    h.push_str("<h1>noisefield gallery</h1>\n<p>Every figure of the lecture <em>Noise</em> (Geoffrey Matthews, Western Washington University, 2015), in its order, then extras. Every value comes from the noisefield core; figures made by one command show it.");
    if quick {
        h.push_str(" <strong>Quick mode: small images.</strong>");
    }
    h.push_str(&format!(" Made in {secs:.1} s.</p>\n"));
    for (sec, name) in [
        (Section::Lecture, "From the lecture"),
        (Section::Extra, "Extras"),
    ] {
        h.push_str(&format!("<h2>{name}</h2>\n"));
        for (i, f) in figs.iter().enumerate().filter(|(_, f)| f.section == sec) {
            h.push_str(&format!(
                "<figure id=\"fig{}\"><img src=\"{}\" alt=\"{}\"><figcaption><strong>{}.</strong> {}",
                i + 1,
                html_escape(&f.file),
                html_escape(&f.title),
                html_escape(&f.title),
                html_escape(&f.caption)
            ));
            if let Some(c) = &f.command {
                h.push_str(&format!(
                    "<br><code>{}</code>",
                    html_escape(&c.replace("{DIR}", ""))
                ));
            }
            if !f.recipes.is_empty() {
                h.push_str(&format!(
                    "<details><summary>{} recipe{}</summary><pre>{}</pre></details>",
                    f.recipes.len(),
                    if f.recipes.len() > 1 { "s" } else { "" },
                    html_escape(&f.recipes.join("\n"))
                ));
            }
            h.push_str("</figcaption></figure>\n");
        }
    }
    h.push_str("</body></html>\n");
    h
}

pub fn gallery(a: &GalleryArgs, c: &Common) -> Result<(), CliError> {
    let start = Instant::now();
    std::fs::create_dir_all(&a.out_dir)
        .map_err(|e| CliError::runtime(format!("cannot create `{}`: {e}", a.out_dir.display())))?;
    let pool = c.pool()?;
    let new_ctx = || Ctx {
        dir: a.out_dir.clone(),
        quick: a.quick,
        pool: &pool,
        threads: c.threads,
        recipes: std::sync::Mutex::new(Vec::new()),
    };
    let ctx = new_ctx();
    let mut figs = figures(a.quick);
    // Commands that name a second output write it into the gallery folder.
    let dir_prefix = format!("{}/", a.out_dir.display());
    for f in figs.iter_mut() {
        if let Some(cmdline) = &f.command
            && cmdline.contains("{DIR}")
        {
            let file = f.file.clone();
            let line = cmdline
                .trim_start_matches("noisefield ")
                .replace("{DIR}", &dir_prefix);
            let line = line
                .rsplit_once(" -o ")
                .map_or(line.clone(), |(l, _)| l.to_string());
            f.make = Box::new(move |ctx: &Ctx| {
                command(ctx, &format!("{line} -o {}", ctx.path(&file).display()))
            });
        }
    }
    let pb = fill::progress(c.quiet, figs.len() as u64, 2, "gallery");
    let results: Vec<(usize, Result<Vec<String>, CliError>)> = pool.install(|| {
        figs.par_iter()
            .enumerate()
            .map(|(i, f)| {
                let fctx = new_ctx();
                let r = (f.make)(&fctx);
                if let Some(pb) = &pb {
                    pb.inc(1);
                }
                let recipes = fctx.recipes.into_inner().unwrap_or_default();
                (i, r.map(|_| recipes))
            })
            .collect()
    });
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    for (i, r) in results {
        match r {
            Err(e) => {
                return Err(CliError::runtime(format!(
                    "gallery figure `{}`: {}",
                    figs[i].file, e.message
                )));
            }
            Ok(recipes) => figs[i].recipes = recipes,
        }
    }
    for f in &figs {
        if !ctx.path(&f.file).is_file() {
            return Err(CliError::runtime(format!(
                "gallery figure `{}` was not written",
                f.file
            )));
        }
    }
    let secs = start.elapsed().as_secs_f64();
    let html = index_html(&figs, a.quick, secs);
    output::write_bytes(&a.out_dir.join("index.html"), html.as_bytes())?;
    c.note(&format!(
        "gallery: {} figures in {} ({secs:.1} s); open {}",
        figs.len(),
        a.out_dir.display(),
        a.out_dir.join("index.html").display()
    ));
    Ok(())
}

/// The files the gallery writes, in index order (for tests and docs).
pub fn figure_files() -> Vec<String> {
    figures(true).into_iter().map(|f| f.file).collect()
}
