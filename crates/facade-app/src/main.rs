//! The `facade` binary: the editor with no arguments, the CLI with a subcommand.

fn main() -> std::process::ExitCode {
    facade_app::cli::main()
}
