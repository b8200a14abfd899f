//! `gallery`.
use crate::{CliError, Common};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct GalleryArgs {
    /// Output folder.
    pub out_dir: PathBuf,
    /// Smaller images of the same figures.
    #[arg(long)]
    pub quick: bool,
}

pub fn gallery(_a: &GalleryArgs, _c: &Common) -> Result<(), CliError> {
    Ok(())
}
