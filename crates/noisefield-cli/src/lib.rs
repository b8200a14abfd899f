//! The `noisefield` command-line front end: render, sample, animate, solid textures, the
//! lecture's gallery and info. It never re-implements noise: every value comes from the core
//! crate's [`noisefield::Field`], filled in parallel bands whose result does not depend on the
//! thread count.
//!
//! The modules are usable as a library: [`fill`] holds the parallel fills, and the commands
//! live in [`render`], [`animate`], [`solid`] and [`gallery`]. Colour and the file encoders
//! are the `noisefield-image` crate's ([`output`] is its module, re-exported), shared with the
//! Python binding.

pub mod alloc;
pub mod animate;
pub mod fill;
pub mod gallery;
pub mod plot;
pub mod recipe_args;
pub mod recipe_file;
pub mod render;
pub mod solid;

pub use noisefield_image::output;

use clap::{Parser, Subcommand};
use std::ffi::OsString;

/// An error of the command, with its exit code: 2 for usage and recipe errors, 1 for runtime
/// failures.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CliError {
    pub code: i32,
    pub message: String,
}

impl CliError {
    pub fn usage(m: impl Into<String>) -> Self {
        CliError {
            code: 2,
            message: m.into(),
        }
    }
    pub fn runtime(m: impl Into<String>) -> Self {
        CliError {
            code: 1,
            message: m.into(),
        }
    }
}

impl From<output::OutputError> for CliError {
    fn from(e: output::OutputError) -> Self {
        match e {
            output::OutputError::Usage(m) => CliError::usage(m),
            output::OutputError::Io(m) => CliError::runtime(m),
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Options shared by every command.
#[derive(clap::Args, Clone, Debug)]
pub struct Common {
    /// No progress bars and no notes on stderr (errors are still printed).
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// Worker threads (default: one per core); the output never depends on it.
    #[arg(long, global = true, value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub threads: Option<u16>,
    /// Refuse requests that would need more memory than this (e.g. 512MiB, 4GiB, 16G).
    #[arg(long, global = true, default_value = "4GiB", value_parser = parse_memory)]
    pub max_memory: u64,
}

impl Common {
    pub fn pool(&self) -> Result<rayon::ThreadPool, CliError> {
        fill::pool(self.threads.map(|t| t as usize)).map_err(CliError::runtime)
    }

    /// Refuse up front when a command's peak memory would exceed `--max-memory`. `bytes` is
    /// what its buffers take at their largest (each command's bytes per sample are measured
    /// peaks, rounded up: `tests/memory.rs` checks the peak resident size stays under the
    /// estimate); [`BASE_MEMORY`] is added for the program itself.
    pub fn check_memory(&self, bytes: u128, what: &str) -> Result<(), CliError> {
        let bytes = bytes + BASE_MEMORY as u128;
        if bytes > self.max_memory as u128 {
            return Err(CliError::usage(format!(
                "{what} would need {} ({bytes} bytes) of memory; --max-memory is {} (raise it, \
                 e.g. --max-memory {}, or render a smaller size or tiles with --origin)",
                human_bytes(bytes),
                human_bytes(self.max_memory as u128),
                human_bytes_ceil_gib(bytes)
            )));
        }
        Ok(())
    }

    /// A note on stderr unless `-q`.
    pub fn note(&self, msg: &str) {
        if !self.quiet {
            eprintln!("noisefield: {msg}");
        }
    }
}

/// The program's own resident memory beside its buffers: code, the thread pool, the encoders'
/// state (about 6 MiB measured with 2 threads; rounded up for more threads and other libcs).
pub const BASE_MEMORY: u64 = 24 << 20;

/// `1.5 GiB`-style sizes.
pub fn human_bytes(b: u128) -> String {
    let units = ["bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{b} bytes")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

fn human_bytes_ceil_gib(b: u128) -> String {
    format!("{}GiB", b.div_ceil(1 << 30).max(1))
}

/// Parse `4GiB`, `512MiB`, `16G`, `100M`, `2T` or a plain number of bytes.
pub fn parse_memory(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let n: f64 = num
        .parse()
        .map_err(|_| format!("`{s}` is not a size; use e.g. 512MiB, 4GiB, 16G"))?;
    let mul: f64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" | "kib" => 1024.0,
        "m" | "mb" | "mib" => 1024.0 * 1024.0,
        "g" | "gb" | "gib" => 1024.0 * 1024.0 * 1024.0,
        "t" | "tb" | "tib" => 1024.0 * 1024.0 * 1024.0 * 1024.0,
        "p" | "pb" | "pib" => 1024.0 * 1024.0 * 1024.0 * 1024.0 * 1024.0,
        "e" | "eb" | "eib" => 1024.0 * 1024.0 * 1024.0 * 1024.0 * 1024.0 * 1024.0,
        u => {
            return Err(format!(
                "unit `{u}` is not one of B, KiB, MiB, GiB, TiB, PiB, EiB"
            ));
        }
    };
    let v = n * mul;
    // u64::MAX bytes is just under 16 EiB (2^64 as f64 would round up past it).
    if !(v.is_finite() && (1.0..18_446_744_073_709_551_616.0).contains(&v)) {
        return Err(format!(
            "`{s}` is out of range; allowed 1 byte to just under 16 EiB"
        ));
    }
    Ok(v as u64)
}

#[derive(Parser, Debug)]
#[command(
    name = "noisefield",
    version,
    about = "Deterministic procedural noise: render, sample, animate, solid textures and the noise lecture's gallery.",
    after_help = "Exit codes: 0 ok, 2 usage or recipe error, 1 runtime failure. See docs/CLI.md."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    #[command(flatten)]
    pub common: Common,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a field to an image or an array (.png .exr .tif .r16 .npy; `-o -` for stdout).
    Render(render::RenderArgs),
    /// Values (and gradients) of a field at an (N, D) float64 .npy array of points.
    Sample(render::SampleArgs),
    /// Animate 2D slices moving through 3D or 4D noise (.gif .apng .mp4 .npy).
    Animate(animate::AnimateArgs),
    /// A lit sphere or cube whose surface is coloured by 3D noise: solid textures.
    Solid(solid::SolidArgs),
    /// Every figure of the noise lecture and extras, with captions in OUT_DIR/index.html.
    Gallery(gallery::GalleryArgs),
    /// Version, SIMD level, kinds, presets, formats and the recipe schema.
    Info(render::InfoArgs),
}

/// Run the command line `args` (with the program name first); returns the exit code. Errors are
/// printed to stderr. Never panics outward: a panic inside becomes exit code 1 with a message.
pub fn main_with_args<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    // Panics are reported below as one line; keep the default hook's backtrace out of it.
    std::panic::set_hook(Box::new(|_| {}));
    let args: Vec<OsString> = args.into_iter().map(Into::into).collect();
    let result =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(
            move || match Cli::try_parse_from(args) {
                Ok(cli) => run(cli),
                Err(e) => {
                    let code = if e.use_stderr() { 2 } else { 0 };
                    let _ = e.print();
                    Err(CliError {
                        code,
                        message: String::new(),
                    })
                }
            },
        ));
    match result {
        Ok(Ok(())) => 0,
        Ok(Err(e)) => {
            if !e.message.is_empty() {
                eprintln!("noisefield: error: {}", e.message);
            }
            e.code
        }
        Err(p) => {
            let what = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            eprintln!("noisefield: internal error (please report it): {what}");
            1
        }
    }
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    let c = &cli.common;
    match &cli.command {
        Command::Render(a) => render::render(a, c),
        Command::Sample(a) => render::sample(a, c),
        Command::Animate(a) => animate::animate(a, c),
        Command::Solid(a) => solid::solid(a, c),
        Command::Gallery(a) => gallery::gallery(a, c),
        Command::Info(a) => render::info(a, c),
    }
}

/// Samples per axis, x first (a newtype so clap treats it as one value).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Size(pub Vec<usize>);

impl std::ops::Deref for Size {
    type Target = [usize];
    fn deref(&self) -> &[usize] {
        &self.0
    }
}

/// A comma-separated list of numbers (one clap value).
#[derive(Clone, Debug, PartialEq)]
pub struct List(pub Vec<f64>);

impl std::ops::Deref for List {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.0
    }
}

/// Parse `WxH`, `WxHxD`, `WxHxDxT` or `N`.
pub fn parse_size(s: &str) -> Result<Size, String> {
    let parts: Vec<&str> = s.split(['x', 'X']).collect();
    if parts.is_empty() || parts.len() > 4 {
        return Err(format!(
            "`{s}` has {} axes; allowed WIDTH, WxH, WxHxD or WxHxDxT",
            parts.len()
        ));
    }
    let names = ["width", "height", "depth", "time"];
    let mut v = Vec::new();
    for (i, p) in parts.iter().enumerate() {
        let t = p.trim();
        let n: usize = t.parse().map_err(|_| {
            if !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()) {
                // A whole number, only too large for any size.
                format!("`{s}`: {} is {t}; allowed 1 to 1048576", names[i])
            } else {
                format!(
                    "`{s}`: {} `{p}` is not a whole number; allowed 1 to 1048576",
                    names[i]
                )
            }
        })?;
        if !(1..=1 << 20).contains(&n) {
            return Err(format!("`{s}`: {} is {n}; allowed 1 to 1048576", names[i]));
        }
        v.push(n);
    }
    Ok(Size(v))
}

/// Parse a comma-separated list of finite numbers.
pub fn parse_list(s: &str) -> Result<List, String> {
    let mut v = Vec::new();
    for p in s.split(',') {
        let x: f64 = p
            .trim()
            .parse()
            .map_err(|_| format!("`{p}` is not a number (give e.g. 0,0 or 128.5,-64)"))?;
        if !x.is_finite() {
            return Err(format!("`{p}` is not finite; allowed any finite number"));
        }
        v.push(x);
    }
    if v.is_empty() || v.len() > 4 {
        return Err(format!("`{s}` has {} values; allowed 1 to 4", v.len()));
    }
    Ok(List(v))
}
