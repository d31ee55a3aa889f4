//! The `fvsc` command: `fvsc_cli::main_with` on the process's arguments.

fn main() {
    std::process::exit(fvsc_cli::main_with(
        std::env::args_os(),
        &fvsc_cli::Context::default(),
    ));
}
