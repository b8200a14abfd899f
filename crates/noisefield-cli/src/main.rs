//! The `noisefield` command; everything lives in the `noisefield_cli` library.
fn main() {
    std::process::exit(noisefield_cli::main_with_args(std::env::args_os()));
}
