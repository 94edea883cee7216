//! Command-line parsing (clap), dispatch and exit codes: 0 success, 1 runtime failure, 2 bad
//! input or usage. Errors are printed once, here, with their cause chain.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::cmd_doc::{CheckArgs, NewArgs};

/// Facade: turn a photo of a building facade into an editable, rendered 3D facade.
#[derive(Debug, Parser)]
#[command(name = "facade", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Make a new document from a photo (one shape covering the whole photo).
    New(NewArgs),
    /// Validate a document and its photo, and print a summary.
    Check(CheckArgs),
}

/// An error caused by the user's input (a bad file, an impossible value): exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

/// Parses the command line, runs the command and maps the outcome to an exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let result = match &cli.command {
        Some(Command::New(args)) => crate::cmd_doc::new(args),
        Some(Command::Check(args)) => crate::cmd_doc::check(args),
        None => Err(anyhow::Error::new(BadInput(
            "the editor window is not built yet; use a subcommand (see `facade --help`)".into(),
        ))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_code(&e))
        }
    }
}

/// 2 when any cause in the chain is bad input (a document, photo or value the user gave), else 1.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    let bad_input = e.chain().any(|c| {
        c.is::<BadInput>()
            || c.is::<facade_core::PhotoError>()
            || c.is::<facade_core::EditError>()
            || c.downcast_ref::<facade_core::DocumentError>()
                .is_some_and(|d| !matches!(d, facade_core::DocumentError::Write { .. }))
            || c.downcast_ref::<crate::photo::PhotoReadError>().is_some_and(|p| p.is_bad_input())
    });
    if bad_input { 2 } else { 1 }
}
