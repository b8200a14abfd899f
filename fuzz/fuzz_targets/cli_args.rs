//! Arbitrary argument vectors (NUL-separated, any bytes) through the CLI's clap `Cli` type with
//! `try_parse_from`; an error must render without a panic. For the commands that take a recipe
//! the recipe is built with `RecipeFlags::build` and the command's own defaults, and for
//! `render` the grid of `--size`, `--origin` and `--step` is made and its first samples are
//! checked like every fuzzed field. No command is run and nothing is written; the recipe file
//! argument is dropped (the recipe targets read file text), so nothing is read either. Where no
//! `--seed` is given, `--seed 0` is added (a vector that then fails to parse is parsed as it
//! came), so that a run depends on its input only.

#![no_main]

use clap::Parser;
use libfuzzer_sys::fuzz_target;
use noisefield_cli::recipe_args::RecipeFlags;
use noisefield_cli::{Cli, Command, render};
use noisefield_fuzz::check_grid;
use std::ffi::OsString;
use std::os::unix::ffi::{OsStrExt, OsStringExt};

/// The flags without the recipe file.
fn offline(flags: &RecipeFlags) -> RecipeFlags {
    let mut f = flags.clone();
    f.recipe = None;
    f
}

/// `args` with `--seed 0` after the first word that names a recipe command, where no `--seed`
/// is given: the CLI draws a random seed otherwise, and a run must depend on its input only.
fn with_seed(args: &[OsString]) -> Option<Vec<OsString>> {
    let given = args.iter().any(|a| {
        let a = a.as_bytes();
        a == b"--seed" || a.starts_with(b"--seed=")
    });
    if given {
        return None;
    }
    let commands = ["render", "sample", "animate", "solid"];
    let i = args
        .iter()
        .position(|a| commands.iter().any(|c| a.as_bytes() == c.as_bytes()))?;
    let mut v = args.to_vec();
    v.splice(i + 1..i + 1, ["--seed".into(), "0".into()]);
    Some(v)
}

fuzz_target!(|data: &[u8]| {
    let mut args: Vec<OsString> = vec!["noisefield".into()];
    if !data.is_empty() {
        args.extend(
            data.split(|&b| b == 0)
                .take(64)
                .map(|a| OsString::from_vec(a.to_vec())),
        );
    }
    let seeded = with_seed(&args).and_then(|v| Cli::try_parse_from(v).ok());
    let cli = match seeded.map_or_else(|| Cli::try_parse_from(args), Ok) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.render().to_string();
            return;
        }
    };
    // A command's own default dims: render's from --size, sample's from the points file.
    let sample_dims = 1 + data.len() as u32 % 4;
    let (flags, dims, look) = match &cli.command {
        Command::Render(a) => (&a.recipe, a.size.len() as u32, &a.look),
        Command::Sample(a) => {
            let _ = offline(&a.recipe).build(sample_dims, "perlin");
            return;
        }
        Command::Animate(a) => (&a.recipe, 3, &a.look),
        Command::Solid(a) => (&a.recipe, 3, &a.look),
        Command::Gallery(_) | Command::Info(_) => return,
    };
    let _ = look.check();
    let _ = look.gradient();
    let built = match offline(flags).build(dims, "perlin") {
        Ok(b) => b,
        Err(e) => {
            assert!(!e.message.is_empty() && e.code == 2, "{e:?}");
            return;
        }
    };
    let Command::Render(a) = &cli.command else {
        return;
    };
    let field = &built.field;
    let Ok(grid) = render::make_grid(
        field.dims(),
        &a.size,
        a.origin.as_deref(),
        a.step.as_deref(),
    ) else {
        return;
    };
    // The first row's first samples (a partial SIMD batch included), one sample deep on the
    // other axes.
    let mut shape = vec![1usize; field.dims()];
    shape[0] = grid.shape()[0].min(19);
    let start = vec![0usize; field.dims()];
    let region = grid.region(&start, &shape).expect("inside the grid");
    check_grid(field, &region);
});
