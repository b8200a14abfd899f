//! `render`, `sample` and `info`.

use crate::output::{self, Format, RangeMode, SaveOptions};
use crate::recipe_args::RecipeFlags;
use crate::{CliError, Common, fill, parse_list, parse_size};
use clap::{Args, ValueEnum};
use noisefield::{Field, Grid};
use noisefield_image::color::{self, Gradient};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RangeArg {
    /// The image's own minimum and maximum (full contrast).
    Auto,
    /// The field's guaranteed range ([-1, 1] or [0, 1]): neighbouring tiles line up.
    Fixed,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EffectArg {
    /// Perlin's marble: sin(x f + strength * value), veins along y.
    Marble,
    /// Wood rings around the image centre: fract(r f + strength * value).
    Wood,
}

/// Image options shared by `render`, `animate` and `solid`.
#[derive(Args, Clone, Debug)]
pub struct Look {
    /// Colour: a preset (gray sky clouds terrain ocean marble wood fire lava ice) or stops
    /// like 0:#001040,0.5:#2080ff,1:#ffffff.
    #[arg(long, short = 'c', help_heading = "Look")]
    pub color: Option<String>,
    /// A value effect applied before colouring.
    #[arg(long, value_enum, help_heading = "Look")]
    pub effect: Option<EffectArg>,
    /// Effect frequency: marble stripes or wood rings per lattice cell (default 0.5 / 3).
    #[arg(long, help_heading = "Look")]
    pub effect_frequency: Option<f64>,
    /// Effect strength: how far the noise bends the stripes, in stripes (default 2 / 1).
    #[arg(long, help_heading = "Look")]
    pub effect_strength: Option<f32>,
    /// Value mapping for 8- and 16-bit output.
    #[arg(long, value_enum, default_value = "auto", help_heading = "Look")]
    pub range: RangeArg,
}

impl Look {
    pub fn gradient(&self) -> Result<Option<Gradient>, CliError> {
        match &self.color {
            None => Ok(None),
            Some(s) => Gradient::parse(s)
                .map(Some)
                .map_err(|e| CliError::usage(format!("--color: {e}"))),
        }
    }

    pub fn check(&self) -> Result<(), CliError> {
        if let Some(f) = self.effect_frequency
            && !(f.is_finite() && f > 0.0 && f <= 1e6)
        {
            return Err(CliError::usage(format!(
                "--effect-frequency is {f}; allowed greater than 0, at most 1e6"
            )));
        }
        if let Some(s) = self.effect_strength
            && !(s.is_finite() && (-1e4..=1e4).contains(&s))
        {
            return Err(CliError::usage(format!(
                "--effect-strength is {s}; allowed -1e4 to 1e4"
            )));
        }
        Ok(())
    }

    /// Apply the effect to values at 2D coordinates (x, y) in input units; `base` is the
    /// field's base frequency and `centre` the wood rings' axis.
    pub fn apply_effect(
        &self,
        v: &mut [f32],
        coord: impl Fn(usize) -> (f64, f64),
        base: f64,
        centre: (f64, f64),
    ) {
        match self.effect {
            None => {}
            Some(EffectArg::Marble) => {
                let f = self.effect_frequency.unwrap_or(0.5) * base;
                let s = self.effect_strength.unwrap_or(2.0);
                for (i, x) in v.iter_mut().enumerate() {
                    *x = color::marble(*x, coord(i).0, f, s);
                }
            }
            Some(EffectArg::Wood) => {
                let f = self.effect_frequency.unwrap_or(3.0) * base;
                let s = self.effect_strength.unwrap_or(1.0);
                for (i, x) in v.iter_mut().enumerate() {
                    let (px, py) = coord(i);
                    let r = ((px - centre.0).powi(2) + (py - centre.1).powi(2)).sqrt();
                    *x = color::wood(*x, r, f, s);
                }
            }
        }
    }

    /// `(lo, hi)` for colouring these values.
    pub fn value_range(&self, v: &[f32], field: &Field) -> (f32, f32) {
        if self.effect.is_some() {
            return (0.0, 1.0);
        }
        let mode = match self.range {
            RangeArg::Auto => RangeMode::Auto,
            RangeArg::Fixed => {
                let (lo, hi) = field.range();
                RangeMode::Fixed(lo, hi)
            }
        };
        output::value_range(v, mode)
    }
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct RenderArgs {
    #[command(flatten)]
    pub recipe: RecipeFlags,
    /// Output file; the format comes from the extension (.png .exr .tif .tiff .r16 .raw .npy);
    /// `-` writes to stdout (PNG unless --format says otherwise).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Force the output format: png, exr, tiff, r16, npy.
    #[arg(long)]
    pub format: Option<String>,
    /// Samples per axis: WIDTH, WxH, WxHxD (a volume, .npy) or WxHxDxT.
    #[arg(long, short = 's', default_value = "512x512", value_parser = parse_size)]
    pub size: crate::Size,
    /// Coordinates of the first sample, one per field axis (e.g. 1024,0 for the next tile).
    #[arg(long, value_parser = parse_list, allow_hyphen_values = true)]
    pub origin: Option<crate::List>,
    /// Input units between samples: one value for every axis, or one per axis (negative
    /// steps run the axis backwards).
    #[arg(long, value_parser = parse_list, allow_hyphen_values = true)]
    pub step: Option<crate::List>,
    #[command(flatten)]
    pub look: Look,
    /// Hillshade the colours with the field's analytic gradient (finite differences for
    /// fractals without one).
    #[arg(long, help_heading = "Look")]
    pub shade: bool,
    /// Height scale for shading and normal maps: surface height = relief * value, in input units.
    #[arg(long, default_value_t = 32.0, help_heading = "Look")]
    pub relief: f32,
    /// Also write a tangent-space normal map (PNG, OpenGL convention) to this file.
    #[arg(long, help_heading = "Look")]
    pub normal_map: Option<PathBuf>,
    /// PNG bit depth: 8 (RGB) or 16 (grey heights).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u8).range(8..=16))]
    pub bits: u8,
    /// Write rows bottom to top (RAW16 and PNG): the lower-left origin of terrain engines.
    #[arg(long)]
    pub flip_y: bool,
    /// Refuse, instead of a note, a tiling field (--period) whose image is not a whole number
    /// of periods wide or high (it would show a seam where tiles meet).
    #[arg(long)]
    pub strict: bool,
}

/// A tiling field's image tiles seamlessly when each imaged axis spans a whole number of
/// periods (period cells / base frequency input units each). Otherwise: a note, or with
/// `strict` an error, naming the axis, its extent and a size that would tile.
fn check_tile(
    c: &Common,
    field: &noisefield::Field,
    size: &[usize],
    grid: &Grid,
    strict: bool,
) -> Result<(), CliError> {
    let Some(period) = &field.recipe().period else {
        return Ok(());
    };
    let base = field.recipe().base_frequency();
    for (axis, &n) in size.iter().enumerate() {
        if n < 2 {
            continue;
        }
        let unit = period[axis] as f64 / base;
        let step = grid.step()[axis].abs();
        let extent = n as f64 * step;
        let periods = extent / unit;
        if (periods - periods.round()).abs() <= 1e-9 * periods.max(1.0) {
            continue;
        }
        let whole = periods.round().max(1.0);
        let fits = whole * unit / step;
        let suggestion = if (fits - fits.round()).abs() < 1e-9 * fits.max(1.0) {
            format!("--size with {} samples on that axis", fits.round())
        } else {
            "a size and --step that span whole periods".to_string()
        };
        let msg = format!(
            "axis {} of --size spans {extent} input units, {periods:.4} periods of {unit} \
             (--period {} cells at frequency {base}); tiles of this image will show a seam. Use \
             {suggestion}",
            "xyzw".as_bytes()[axis] as char,
            period[axis],
        );
        if strict {
            return Err(CliError::usage(format!("--strict: {msg}")));
        }
        c.note(&msg);
    }
    Ok(())
}

fn format_of(
    path: &Path,
    forced: &Option<String>,
    default_stdout: Format,
) -> Result<Format, CliError> {
    if let Some(f) = forced {
        return Format::from_name(f).ok_or_else(|| {
            CliError::usage(format!(
                "--format `{f}`: unknown; allowed png, exr, tiff, r16, npy"
            ))
        });
    }
    if path == Path::new("-") {
        return Ok(default_stdout);
    }
    Ok(Format::from_path(path)?)
}

/// Build the sampling grid: `size` axes, padded with single samples up to the field's dims.
pub fn make_grid(
    dims: usize,
    size: &[usize],
    origin: Option<&[f64]>,
    step: Option<&[f64]>,
) -> Result<Grid, CliError> {
    if size.len() > dims {
        return Err(CliError::usage(format!(
            "--size has {} axes but the field is {dims}D; give at most {dims} axes or raise --dims",
            size.len()
        )));
    }
    let mut shape = size.to_vec();
    shape.resize(dims, 1);
    let mut o = vec![0.0; dims];
    if let Some(org) = origin {
        if org.len() > dims {
            return Err(CliError::usage(format!(
                "--origin has {} values but the field is {dims}D; allowed 1 to {dims}",
                org.len()
            )));
        }
        o[..org.len()].copy_from_slice(org);
    }
    let mut st = vec![1.0; dims];
    if let Some(s) = step {
        match s.len() {
            1 => st.iter_mut().for_each(|x| *x = s[0]),
            n if n <= dims => st[..n].copy_from_slice(s),
            n => {
                return Err(CliError::usage(format!(
                    "--step has {n} values but the field is {dims}D; allowed 1 to {dims}"
                )));
            }
        }
        if st.contains(&0.0) {
            return Err(CliError::usage(
                "--step: 0 is not allowed; samples must move",
            ));
        }
    }
    Grid::new(&shape)
        .and_then(|g| g.with_origin(&o))
        .and_then(|g| g.with_step(&st))
        .map_err(|e| CliError::usage(e.to_string()))
}

/// numpy shape (slowest first) of a grid with trailing single axes dropped.
pub fn numpy_shape(size: &[usize]) -> Vec<usize> {
    let mut s: Vec<usize> = size.to_vec();
    while s.len() > 1 && *s.last().unwrap_or(&0) == 1 {
        s.pop();
    }
    s.reverse();
    s
}

pub fn report_seed(c: &Common, seed: Option<u64>) {
    if let Some(s) = seed {
        c.note(&format!(
            "seed {s} (chosen at random; pass --seed {s} to get the same field again)"
        ));
    }
}

pub fn render(a: &RenderArgs, c: &Common) -> Result<(), CliError> {
    let format = format_of(&a.output, &a.format, Format::Png)?;
    a.look.check()?;
    let gradient = a.look.gradient()?;
    if !(a.bits == 8 || a.bits == 16) {
        return Err(CliError::usage(format!(
            "--bits is {}; allowed 8 or 16",
            a.bits
        )));
    }
    if !(a.relief.is_finite() && a.relief.abs() <= 1e6) {
        return Err(CliError::usage(format!(
            "--relief is {}; allowed -1e6 to 1e6",
            a.relief
        )));
    }
    let png8 = format == Format::Png && a.bits == 8;
    if a.shade && !png8 {
        return Err(CliError::usage(
            "--shade colours an 8-bit PNG; it does not apply to this output (use .png without --bits 16)",
        ));
    }
    if a.bits == 16 && format != Format::Png {
        return Err(CliError::usage("--bits 16 applies to .png output only"));
    }
    if gradient.is_some() && !png8 {
        return Err(CliError::usage(
            "--color applies to 8-bit PNG output; .exr, .tif, .r16, .npy and 16-bit PNG hold values",
        ));
    }
    // Every output is checked before any work, so a bad one replaces nothing.
    output::check_output(&a.output)?;
    if let Some(nm) = &a.normal_map {
        output::check_output(nm)?;
    }
    let built = a.recipe.build(a.size.len() as u32, "perlin")?;
    let field = &built.field;
    let dims = field.dims();
    let grid = make_grid(dims, &a.size, a.origin.as_deref(), a.step.as_deref())?;
    check_tile(c, field, &a.size, &grid, a.strict)?;
    let need_grad = a.shade || a.normal_map.is_some();
    let image2d = a.size.len() <= 2 || a.size[2..].iter().all(|&s| s == 1);
    if need_grad && (!image2d || dims < 2) {
        return Err(CliError::usage(
            "--shade and --normal-map need a 2D image (--size WxH) of a field with at least 2 dims",
        ));
    }
    let n = grid.len() as u128;
    let per = 4 + 4 + if png8 { 6 } else { 0 } + if need_grad { 4 * dims as u128 + 6 } else { 0 };
    c.check_memory(n * per, &format!("--size {}", size_str(&a.size)))?;
    report_seed(c, built.random_seed);

    let pool = c.pool()?;
    let analytic = need_grad && field.has_gradient();
    let pb = fill::progress(c.quiet, grid.len() as u64, 1 << 21, "render");
    let (mut values, grad) = fill::fill_grid(field, &grid, &pool, analytic, pb.as_ref())?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let w = a.size[0];
    let h = a.size.get(1).copied().unwrap_or(1);
    let grad2 = if need_grad {
        Some(match grad {
            Some(g) if dims == 2 => g,
            Some(g) => g.chunks_exact(dims).flat_map(|s| [s[0], s[1]]).collect(),
            None => fill::finite_gradient(&values, w, h, [grid.step()[0], grid.step()[1]]),
        })
    } else {
        None
    };
    if let Some(nm) = &a.normal_map {
        let g = grad2.as_ref().expect("gradient computed");
        let rgb = color::normal_map(g, 2, a.relief);
        output::save_rgb(nm, &rgb, w, h)?;
    }
    if a.look.effect.is_some() {
        let g = &grid;
        let centre = (
            g.coord(0, 0) + 0.5 * (w as f64 - 1.0) * g.step()[0],
            if dims > 1 {
                g.coord(1, 0) + 0.5 * (h as f64 - 1.0) * g.step()[1]
            } else {
                0.0
            },
        );
        a.look.apply_effect(
            &mut values,
            |i| {
                let x = g.coord(0, i % w);
                let y = if dims > 1 {
                    g.coord(1, (i / w) % h)
                } else {
                    0.0
                };
                (x, y)
            },
            field.recipe().base_frequency(),
            centre,
        );
    }
    let shape = numpy_shape(&a.size);
    if png8 && dims == 1 && a.look.color.is_none() && !a.flip_y {
        // A 1D field as a PNG is a plot with axes, not a one-pixel-high strip.
        let xs: Vec<f64> = (0..w).map(|i| grid.coord(0, i)).collect();
        return plot_1d(&a.output, &xs, &values, field);
    }
    if png8 {
        if !image2d {
            return Err(CliError::usage(format!(
                "PNG holds one image, but --size {} is a volume; write .npy for volumes or give --size WxH",
                size_str(&a.size)
            )));
        }
        let (lo, hi) = a.look.value_range(&values, field);
        let grad_c = gradient.unwrap_or_else(|| Gradient::preset("gray").expect("gray"));
        let mut rgb = color::colorize(&values, lo, hi, &grad_c);
        if a.shade {
            let g = grad2.as_ref().expect("gradient computed");
            let s = color::hillshade(g, 2, a.relief, color::DEFAULT_LIGHT);
            rgb = color::shade_rgb(&rgb, &s, 0.35);
        }
        if a.flip_y {
            rgb = rgb.chunks(w).rev().flatten().copied().collect();
        }
        output::write_bytes(&a.output, &output::png_rgb8(&rgb, w, h)?)?;
    } else {
        let range = match a.look.range {
            RangeArg::Auto if a.look.effect.is_none() => RangeMode::Auto,
            _ if a.look.effect.is_some() => RangeMode::Fixed(0.0, 1.0),
            _ => {
                let (lo, hi) = field.range();
                RangeMode::Fixed(lo, hi)
            }
        };
        let opts = SaveOptions {
            format: Some(format),
            bits: a.bits,
            range,
            flip_y: a.flip_y,
            gradient: None,
        };
        let bytes = output::encode(&values, &shape, format, &opts)?;
        output::write_bytes(&a.output, &bytes)?;
    }
    Ok(())
}

/// Plot a 1D field's values against x (plotters, with axes and labels).
fn plot_1d(out: &Path, xs: &[f64], v: &[f32], field: &Field) -> Result<(), CliError> {
    use crate::plot::{PALETTE, Panel, Series, draw, to_pixels};
    let (lo, hi) = field.range();
    let x0 = xs.first().copied().unwrap_or(0.0);
    let x1 = xs.last().copied().unwrap_or(1.0);
    let (x0, x1) = if x1 > x0 {
        (x0, x1)
    } else {
        (x0 - 0.5, x0 + 0.5)
    };
    let r = field.recipe();
    let title = format!(
        "{} noise, 1D, seed {}{}",
        r.kind.name(),
        r.seed,
        r.fractal
            .as_ref()
            .map_or(String::new(), |f| format!(", {} octaves", f.octaves))
    );
    let pad = 0.05 * (hi - lo) as f64;
    let p = Panel::new(
        &title,
        "x",
        "value",
        (x0, x1),
        (lo as f64 - pad, hi as f64 + pad),
    )
    .with(Series::line(
        "",
        xs.iter().zip(v).map(|(&x, &y)| (x, y as f64)).collect(),
        PALETTE[0],
    ));
    let (w, h) = (900u32, 360u32);
    let buf = draw(&[p], 1, 1, w, h).map_err(CliError::runtime)?;
    Ok(output::write_bytes(
        out,
        &output::png_rgb8(&to_pixels(&buf), w as usize, h as usize)?,
    )?)
}

pub fn size_str(s: &[usize]) -> String {
    s.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join("x")
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct SampleArgs {
    #[command(flatten)]
    pub recipe: RecipeFlags,
    /// Points: an (N, D) float64 (or float32) .npy array, D = the field's dims ((N,) for 1D).
    #[arg(long, short = 'p')]
    pub points: PathBuf,
    /// Output .npy: (N,) float32 values, or (N, 1 + D) with --gradient.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Add the analytic derivatives d value / d x_a as extra columns.
    #[arg(long)]
    pub gradient: bool,
}

pub fn sample(a: &SampleArgs, c: &Common) -> Result<(), CliError> {
    if a.output != Path::new("-") && Format::from_path(&a.output)? != Format::Npy {
        return Err(CliError::usage(format!(
            "--output `{}`: sample writes .npy only",
            a.output.display()
        )));
    }
    let meta = std::fs::metadata(&a.points).map_err(|e| {
        CliError::usage(format!(
            "--points `{}`: cannot read it: {e}",
            a.points.display()
        ))
    })?;
    c.check_memory(
        meta.len() as u128 * 2,
        &format!("--points `{}`", a.points.display()),
    )?;
    let bytes = std::fs::read(&a.points).map_err(|e| {
        CliError::usage(format!(
            "--points `{}`: cannot read it: {e}",
            a.points.display()
        ))
    })?;
    let (pts, shape) = output::read_npy_f64(&bytes)
        .map_err(|e| CliError::usage(format!("--points `{}`: {e}", a.points.display())))?;
    let (n, d) = match shape.as_slice() {
        [n] => (*n, 1usize),
        [n, d] => (*n, *d),
        s => {
            return Err(CliError::usage(format!(
                "--points `{}`: shape {s:?}; allowed (N, D) with D = 1 to 4, or (N,)",
                a.points.display()
            )));
        }
    };
    if !(1..=4).contains(&d) {
        return Err(CliError::usage(format!(
            "--points `{}`: D = {d} coordinates per point; allowed 1 to 4",
            a.points.display()
        )));
    }
    let built = a.recipe.build(d as u32, "perlin")?;
    let field = &built.field;
    if field.dims() != d {
        return Err(CliError::usage(format!(
            "--points `{}` has {d} coordinates per point but the field is {}D; they must match",
            a.points.display(),
            field.dims()
        )));
    }
    if a.gradient && !field.has_gradient() {
        let e = field.sample_gradient(&vec![0.0; d]).err();
        return Err(CliError::usage(format!(
            "--gradient: {}",
            e.map_or("this recipe has no analytic gradient".to_string(), |e| e
                .to_string())
        )));
    }
    c.check_memory(
        n as u128 * (4 + if a.gradient { 8 * (d as u128 + 1) } else { 4 }),
        "the output",
    )?;
    report_seed(c, built.random_seed);
    let pool = c.pool()?;
    let pb = fill::progress(c.quiet, n as u64, 1 << 20, "sample");
    let (v, g) = fill::fill_points(field, &pts, &pool, a.gradient, pb.as_ref())?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let bytes = match g {
        None => output::npy_f32(&v, &[n]),
        Some(g) => {
            let mut t = Vec::with_capacity(n * (d + 1));
            for i in 0..n {
                t.push(v[i]);
                t.extend_from_slice(&g[i * d..i * d + d]);
            }
            output::npy_f32(&t, &[n, d + 1])
        }
    };
    output::write_bytes(&a.output, &bytes)?;
    Ok(())
}

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Print only the recipe schema (JSON).
    #[arg(long)]
    pub schema: bool,
}

/// The recipe schema, `spec/recipe.schema.json`, embedded at build time when it exists.
pub const SCHEMA: &str = include_str!(concat!(env!("OUT_DIR"), "/recipe.schema.json"));

pub fn info(a: &InfoArgs, _c: &Common) -> Result<(), CliError> {
    use std::fmt::Write as _;
    let mut o = String::new();
    macro_rules! outln {
        ($o:expr, $($t:tt)*) => {
            let _ = writeln!($o, $($t)*);
        };
    }
    let have_schema = !SCHEMA.trim().is_empty();
    if a.schema {
        if !have_schema {
            return Err(CliError::runtime(
                "this build has no recipe schema (spec/recipe.schema.json was absent when it was built)",
            ));
        }
        outln!(o, "{}", SCHEMA.trim_end());
        return print_out(&o);
    }
    outln!(
        o,
        "noisefield {} (core {})",
        env!("CARGO_PKG_VERSION"),
        noisefield::VERSION
    );
    {
        use noisefield::simd::Backend;
        let best = Backend::detect();
        let avail: Vec<String> = Backend::available()
            .into_iter()
            .map(|b| match b {
                Backend::Scalar => "scalar (reference)".to_string(),
                b => format!("{} ({} lanes)", b.name(), b.lanes()),
            })
            .collect();
        outln!(
            o,
            "SIMD level: {} (detected at run time; {}=1 forces scalar); available: {}",
            best.name(),
            noisefield::simd::FORCE_SCALAR_ENV,
            avail.join(", ")
        );
    }
    outln!(
        o,
        "threads: {} available",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    outln!(
        o,
        "kinds: {}",
        noisefield::Kind::ALL.map(|k| k.name()).join(", ")
    );
    outln!(o, "dims: 1 to 4");
    outln!(o, "fractals: fbm, ridged, billow, turbulence, hybrid");
    outln!(o, "interpolation: lerp, smerp, quintic, cosine");
    outln!(
        o,
        "hash: prime (default, aperiodic), table (the lecture's permutation tables)"
    );
    outln!(o, "colour presets: {}", color::PRESETS.join(", "));
    outln!(o, "effects: marble, wood");
    outln!(
        o,
        "formats: {}; animations .gif, .apng, .mp4 (ffmpeg), .npy",
        output::EXTENSIONS
    );
    if have_schema {
        outln!(
            o,
            "recipe schema (spec/recipe.schema.json; `noisefield info --schema` prints it alone):"
        );
        outln!(o, "{}", SCHEMA.trim_end());
    } else {
        outln!(
            o,
            "recipe schema: not in this build (spec/recipe.schema.json absent at build time)"
        );
        let example = noisefield::Recipe::from_json(
            r#"{"kind":"perlin","dims":2,"seed":7,"wavelength":64,"fractal":{"type":"fbm","octaves":6}}"#,
        )
        .map(|r| r.to_json())
        .unwrap_or_default();
        outln!(o, "example recipe:\n{example}");
    }
    print_out(&o)
}

/// Write text to stdout; a closed pipe (`| head`) is not an error.
fn print_out(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(CliError::runtime(format!("writing to stdout: {e}")))
        }
        _ => Ok(()),
    }
}
