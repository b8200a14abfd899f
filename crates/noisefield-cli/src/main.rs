//! The `noisefield` command; everything lives in the `noisefield_cli` library.

/// Out of memory is a message and exit 2 (`noisefield_cli::alloc`).
#[global_allocator]
static ALLOCATOR: noisefield_cli::alloc::ExitOnOom = noisefield_cli::alloc::ExitOnOom;

fn main() {
    std::process::exit(noisefield_cli::main_with_args(std::env::args_os()));
}
