//! `animate`: 2D slices moving through 3D (or 4D) noise, as GIF, APNG, MP4 (ffmpeg) or NPY.
//!
//! Time is the field's last axis. With `--loop` the recipe gets a period on that axis (and a
//! period wide enough to be invisible on the others, unless the recipe already tiles), and
//! the time step is chosen so `frames` steps cover exactly one period: frame N equals frame 0
//! and the animation flows back into its start with no jump.

use crate::output;
use crate::recipe_args::RecipeFlags;
use crate::render::{Look, make_grid, report_seed, size_str};
use crate::{CliError, Common, fill, parse_list, parse_size};
use clap::Args;
use noisefield_image::color::{self, Gradient};
use serde_json::json;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct AnimateArgs {
    #[command(flatten)]
    pub recipe: RecipeFlags,
    /// Output: .gif, .apng (or .png: animated), .mp4 (needs ffmpeg on PATH), .npy (frames, H, W).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Force the format: gif, apng, mp4, npy (with `-o -` the default is gif).
    #[arg(long)]
    pub format: Option<String>,
    /// Number of frames, 1 to 10000.
    #[arg(long, short = 'n', default_value_t = 48, value_parser = parse_frames)]
    pub frames: u32,
    /// Frames per second, 1 to 100.
    #[arg(long, default_value_t = 24.0)]
    pub fps: f64,
    /// Frame size WxH.
    #[arg(long, short = 's', default_value = "256x256", value_parser = parse_size)]
    pub size: crate::Size,
    /// Coordinates of the first sample (x, y[, z, t]).
    #[arg(long, value_parser = parse_list, allow_hyphen_values = true)]
    pub origin: Option<crate::List>,
    /// Input units of time between frames (default: 1/8 of a lattice cell; with --loop, one
    /// period divided by the frame count).
    #[arg(long)]
    pub time_step: Option<f64>,
    /// Make time periodic so the last frame flows into the first (frame N equals frame 0).
    #[arg(long = "loop")]
    pub looped: bool,
    /// With --loop: lattice cells of time in one loop (a whole number, 1 to 1024).
    #[arg(long, default_value_t = 2)]
    pub cycle: u64,
    /// Also render frame N (equal to frame 0 with --loop): for checking a loop.
    #[arg(long)]
    pub include_end: bool,
    #[command(flatten)]
    pub look: Look,
}

/// Whether an executable named `name` is on PATH.
pub fn on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum AnimFormat {
    Gif,
    Apng,
    Mp4,
    Npy,
}

fn anim_format(p: &Path, forced: Option<&str>) -> Result<AnimFormat, CliError> {
    let ext = match forced {
        Some(f) => f.trim_start_matches('.').to_ascii_lowercase(),
        None if p == Path::new("-") => "gif".to_string(),
        None => p
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase(),
    };
    Ok(match ext.as_str() {
        "gif" => AnimFormat::Gif,
        "apng" | "png" => AnimFormat::Apng,
        "mp4" => AnimFormat::Mp4,
        "npy" => AnimFormat::Npy,
        _ => {
            return Err(CliError::usage(format!(
                "--output `{}`: unknown animation format `{ext}`; allowed .gif, .apng (or .png), .mp4, .npy",
                p.display()
            )));
        }
    })
}

/// Rendered frames: values of each frame, `w * h` each.
pub struct Frames {
    pub w: usize,
    pub h: usize,
    pub values: Vec<Vec<f32>>,
}

pub fn animate(a: &AnimateArgs, c: &Common) -> Result<(), CliError> {
    let fmt = anim_format(&a.output, a.format.as_deref())?;
    if fmt == AnimFormat::Mp4 && a.output == Path::new("-") {
        return Err(CliError::usage(
            "-o -: .mp4 cannot go to stdout (ffmpeg needs a seekable file); write a file, or use --format gif",
        ));
    }
    output::check_output(&a.output)?;
    a.look.check()?;
    let gradient = a.look.gradient()?;
    if !(1..=10000).contains(&a.frames) {
        return Err(CliError::usage(format!(
            "--frames is {}; allowed 1 to 10000",
            a.frames
        )));
    }
    if !(a.fps.is_finite() && (1.0..=100.0).contains(&a.fps)) {
        return Err(CliError::usage(format!(
            "--fps is {}; allowed 1 to 100",
            a.fps
        )));
    }
    if a.size.len() != 2 {
        return Err(CliError::usage(format!(
            "--size {}: frames are 2D; give WxH",
            size_str(&a.size)
        )));
    }
    if !(1..=1024).contains(&a.cycle) {
        return Err(CliError::usage(format!(
            "--cycle is {}; allowed 1 to 1024",
            a.cycle
        )));
    }
    if let Some(t) = a.time_step
        && !(t.is_finite() && t != 0.0 && t.abs() <= 1e9)
    {
        return Err(CliError::usage(format!(
            "--time-step is {t}; allowed a non-zero number, at most 1e9 in magnitude"
        )));
    }
    if a.looped && a.time_step.is_some() {
        return Err(CliError::usage(
            "--time-step cannot be combined with --loop: the loop sets it (use --cycle to choose the loop's length)",
        ));
    }
    if fmt == AnimFormat::Mp4 && on_path("ffmpeg").is_none() {
        return Err(CliError::runtime(format!(
            "--output `{}`: writing .mp4 needs ffmpeg on PATH, and none was found; write .gif or \
             .apng instead (or .npy for the raw frames), or install ffmpeg",
            a.output.display()
        )));
    }
    let (w, h) = (a.size[0], a.size[1]);
    let nframes = a.frames as usize + usize::from(a.include_end);
    // Bytes per sample of every frame at the peak: .npy, the values and their encoding (4 + 4);
    // images, the values, their copy per frame, the coloured copy, RGB and the encoder's
    // buffers (measured 19, rounded up).
    let per_sample = if fmt == AnimFormat::Npy { 8 } else { 24 };
    c.check_memory(
        (w * h) as u128 * nframes as u128 * per_sample,
        &format!("{nframes} frames of {w}x{h}"),
    )?;
    let (mut m, random) = a.recipe.to_value(3, "perlin")?;
    let dims = m.get("dims").and_then(|d| d.as_u64()).unwrap_or(3);
    if !(3..=4).contains(&dims) {
        return Err(CliError::usage(format!(
            "--dims is {dims}; animations move through 3D or 4D noise (time is the last axis): allowed 3 or 4"
        )));
    }
    let dims = dims as usize;
    // A first compile, for the base frequency and to report recipe errors before the loop's
    // changes.
    let plain = a.recipe.build_with(m.clone(), random)?;
    let f0 = plain.field.recipe().base_frequency();
    let dt = if a.looped {
        // Spatial axes: keep the recipe's period, else one wider than the frame (in cells).
        let period = match plain.field.recipe().period.clone() {
            Some(mut p) => {
                p[dims - 1] = a.cycle;
                p
            }
            None => {
                let org = a.origin.as_ref().map(|o| o.0.clone()).unwrap_or_default();
                let mut p = Vec::with_capacity(dims);
                for ax in 0..dims - 1 {
                    let o = org.get(ax).copied().unwrap_or(0.0);
                    let extent = if ax < 2 { a.size[ax] as f64 } else { 1.0 };
                    let span = ((o.abs() + extent) * f0).ceil() as u64 + 2;
                    p.push(span.next_power_of_two().max(4));
                }
                p.push(a.cycle);
                p
            }
        };
        m.insert("period".into(), json!(period));
        a.cycle as f64 / f0 / a.frames as f64
    } else {
        a.time_step.unwrap_or(0.125 / f0)
    };
    let chosen = m.get("period").cloned();
    let built = a.recipe.build_with(m, random).map_err(|e| {
        CliError::usage(format!(
            "{} (--loop set `period` to {}: --cycle lattice cells on the time axis and, unless the \
             recipe tiles already, a period wider than the frame on the others; give the recipe a \
             `period` that suits its warp)",
            e.message,
            chosen.map_or("none".to_string(), |p| p.to_string())
        ))
    })?;
    report_seed(c, built.random_seed);
    let field = &built.field;
    let mut origin = vec![0.0; dims];
    if let Some(o) = &a.origin {
        if o.len() > dims {
            return Err(CliError::usage(format!(
                "--origin has {} values; the field is {dims}D",
                o.len()
            )));
        }
        origin[..o.len()].copy_from_slice(o);
    }
    let mut size = vec![w, h];
    size.resize(dims - 1, 1);
    size.push(nframes);
    let mut step = vec![1.0; dims];
    step[dims - 1] = dt;
    // All frames are one grid with time as the slowest axis: a frame is a contiguous slab.
    let grid = make_grid(dims, &size, Some(&origin), Some(&step))?;
    let pool = c.pool()?;
    let pb = fill::progress(c.quiet, grid.len() as u64, 1 << 20, "frames");
    let (all, _) = fill::fill_grid(field, &grid, &pool, false, pb.as_ref())?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    if fmt == AnimFormat::Npy {
        // The grid is already the frames in order, time slowest.
        return Ok(output::write_bytes(
            &a.output,
            &output::npy_f32(&all, &[nframes, h, w]),
        )?);
    }
    let frames = Frames {
        w,
        h,
        values: all.chunks(w * h).map(|s| s.to_vec()).collect(),
    };
    drop(all);
    if fmt == AnimFormat::Gif {
        // GIF stores each frame's delay in hundredths of a second; the encoder truncates the
        // delay to whole milliseconds and then to whole hundredths.
        let exact = 1000.0 / a.fps;
        let ms = ((exact.floor() / 10.0).floor() * 10.0).max(10.0);
        if ms != exact {
            c.note(&format!(
                "GIF frame delays are whole multiples of 10 ms: --fps {} plays at {} fps ({ms} \
                 ms a frame); .apng keeps the exact rate",
                a.fps,
                1000.0 / ms,
            ));
        }
    }
    let grad = gradient.unwrap_or_else(|| Gradient::preset("gray").expect("gray"));
    let rgb = colour_frames(&frames, &a.look, field, &grad, &grid);
    let bytes = match fmt {
        AnimFormat::Gif => encode_gif(&rgb, w, h, a.fps)?,
        AnimFormat::Apng => encode_apng(&rgb, w, h, a.fps)?,
        AnimFormat::Mp4 => return write_mp4(&a.output, &rgb, w, h, a.fps),
        AnimFormat::Npy => unreachable!("handled above"),
    };
    Ok(output::write_bytes(&a.output, &bytes)?)
}

/// Colour every frame with one value range (over all frames), so brightness does not flicker.
fn colour_frames(
    frames: &Frames,
    look: &Look,
    field: &noisefield::Field,
    grad: &Gradient,
    grid: &noisefield::Grid,
) -> Vec<Vec<[u8; 3]>> {
    let (w, h) = (frames.w, frames.h);
    let mut vals = frames.values.clone();
    let base = field.recipe().base_frequency();
    let centre = (
        grid.coord(0, 0) + 0.5 * (w as f64 - 1.0) * grid.step()[0],
        grid.coord(1, 0) + 0.5 * (h as f64 - 1.0) * grid.step()[1],
    );
    for v in vals.iter_mut() {
        look.apply_effect(
            v,
            |i| (grid.coord(0, i % w), grid.coord(1, i / w)),
            base,
            centre,
        );
    }
    let flat: Vec<f32> = vals.iter().flatten().copied().collect();
    let (lo, hi) = look.value_range(&flat, field);
    vals.iter()
        .map(|v| color::colorize(v, lo, hi, grad))
        .collect()
}

fn delay_ms(fps: f64) -> (u32, u32) {
    // Exact rational delay: 1000 / fps ms, fps given to 1/1000.
    let den = (fps * 1000.0).round().max(1.0) as u32;
    (1_000_000, den)
}

pub fn encode_gif(
    frames: &[Vec<[u8; 3]>],
    w: usize,
    h: usize,
    fps: f64,
) -> Result<Vec<u8>, CliError> {
    use image::codecs::gif::{GifEncoder, Repeat};
    use image::{Delay, Frame, RgbaImage};
    let mut buf = Vec::new();
    {
        let mut enc = GifEncoder::new_with_speed(&mut buf, 10);
        enc.set_repeat(Repeat::Infinite)
            .map_err(|e| CliError::runtime(format!("GIF: {e}")))?;
        let (n, d) = delay_ms(fps);
        for f in frames {
            let rgba: Vec<u8> = f.iter().flat_map(|c| [c[0], c[1], c[2], 255]).collect();
            let img = RgbaImage::from_raw(w as u32, h as u32, rgba)
                .ok_or_else(|| CliError::runtime("GIF: frame buffer size"))?;
            enc.encode_frame(Frame::from_parts(
                img,
                0,
                0,
                Delay::from_numer_denom_ms(n, d),
            ))
            .map_err(|e| CliError::runtime(format!("GIF: {e}")))?;
        }
    }
    Ok(buf)
}

pub fn encode_apng(
    frames: &[Vec<[u8; 3]>],
    w: usize,
    h: usize,
    fps: f64,
) -> Result<Vec<u8>, CliError> {
    let err = |e: png::EncodingError| CliError::runtime(format!("APNG: {e}"));
    let mut buf = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut buf, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        enc.set_animated(frames.len() as u32, 0).map_err(err)?;
        // Delay as a fraction of a second: 1000 / (fps * 1000).
        let den = (fps * 1000.0).round().clamp(1.0, 65535.0) as u16;
        let num = if den == 65535 { 1 } else { 1000u16 };
        enc.set_frame_delay(num, den).map_err(err)?;
        let mut wr = enc.write_header().map_err(err)?;
        for f in frames {
            let flat: Vec<u8> = f.iter().flatten().copied().collect();
            wr.write_image_data(&flat).map_err(err)?;
        }
        wr.finish().map_err(err)?;
    }
    Ok(buf)
}

fn write_mp4(
    out: &Path,
    frames: &[Vec<[u8; 3]>],
    w: usize,
    h: usize,
    fps: f64,
) -> Result<(), CliError> {
    use std::process::{Command, Stdio};
    let ffmpeg = on_path("ffmpeg").ok_or_else(|| CliError::runtime("ffmpeg vanished from PATH"))?;
    // ffmpeg writes a temporary file beside the output (its format named, since the name no
    // longer ends in .mp4), renamed over the output only when ffmpeg succeeds.
    let tmp = output::TempOutput::new(out)?;
    let mut child = Command::new(ffmpeg)
        .args([
            "-hide_banner",
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
        ])
        .args([
            "-s",
            &format!("{w}x{h}"),
            "-r",
            &format!("{fps}"),
            "-i",
            "-",
        ])
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-pix_fmt",
            "yuv420p",
            "-movflags",
            "+faststart",
            "-f",
            "mp4",
        ])
        .arg(tmp.path())
        .stdin(Stdio::piped())
        .spawn()
        .map_err(|e| CliError::runtime(format!("cannot start ffmpeg: {e}")))?;
    {
        let stdin = child
            .stdin
            .as_mut()
            .ok_or_else(|| CliError::runtime("ffmpeg has no stdin"))?;
        for f in frames {
            let flat: Vec<u8> = f.iter().flatten().copied().collect();
            stdin
                .write_all(&flat)
                .map_err(|e| CliError::runtime(format!("writing frames to ffmpeg: {e}")))?;
        }
    }
    let st = child
        .wait()
        .map_err(|e| CliError::runtime(format!("ffmpeg: {e}")))?;
    if !st.success() {
        return Err(CliError::runtime(format!("ffmpeg failed ({st})")));
    }
    Ok(tmp.commit()?)
}

/// `--frames`: a whole number from 1 to 10000 (clap's own message would give the range of a
/// u32).
fn parse_frames(s: &str) -> Result<u32, String> {
    match s.trim().parse::<i64>() {
        Ok(n) if (1..=10000).contains(&n) => Ok(n as u32),
        Ok(n) => Err(format!("is {n}; allowed 1 to 10000")),
        Err(_) => Err(format!("`{s}` is not a whole number; allowed 1 to 10000")),
    }
}
