//! The `montelux` binary: the command line of `cli.rs`.

fn main() {
    std::process::exit(montelux_cli::main_with_args(std::env::args_os()));
}
