//! Command-line parsing (clap), dispatch and exit codes: 0 success, 1 runtime failure, 2 bad
//! input or usage. Errors are printed once, here, with their cause chain.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::cmd_bench::BenchCommand;
use crate::cmd_build::BuildArgs;
use crate::cmd_demo::DemoArgs;
use crate::cmd_doc::{CheckArgs, NewArgs};
use crate::cmd_edit::EditArgs;
use crate::cmd_export::ExportArgs;
use crate::cmd_rectify::RectifyArgs;
use crate::cmd_render::RenderArgs;
use crate::cmd_resize::ResizeArgs;
use crate::cmd_rules::RulesArgs;
use crate::cmd_split::SplitArgs;

/// Facade: turn a photo of a building facade into an editable, rendered 3D facade.
#[derive(Debug, Parser)]
#[command(name = "facade", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// With no subcommand: close the editor after this many frames (for scripts).
    #[arg(long, value_name = "N")]
    pub exit_after_frames: Option<u64>,
    /// With no subcommand: shrink the window to zero size and back while running (smoke tests).
    #[arg(long, hide = true)]
    pub smoke_resize: bool,
    /// CLI commands: also print the log's information lines on stderr (the scale a build
    /// chose and why, a lowered element threshold, ...). The editor shows them in its log
    /// panel.
    #[arg(long, short, global = true)]
    pub verbose: bool,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The main job on the built-in sample: generate, split, recess windows, write the results.
    Demo(DemoArgs),
    /// Open the editor on a document or a photo (the default with no subcommand: the sample).
    Edit(EditArgs),
    /// Make a new document from a photo (one shape covering the whole photo).
    New(NewArgs),
    /// Validate a document and its photo, and print a summary.
    Check(CheckArgs),
    /// Build modeled facades from photos: split lines, windows and doors, depths and glass.
    Build(BuildArgs),
    /// Rectify a photo taken from the street: the facade seen head-on (from its lines, or
    /// from four corners).
    Rectify(RectifyArgs),
    /// Detect split lines in photos (JSON lines), or split a photo into a document.
    Split(SplitArgs),
    /// The facade's rules (a split grammar) as CityEngine CGA or JSON.
    Rules(RulesArgs),
    /// Resize a facade by its rules: repeats gain or lose copies, fixed parts keep their size.
    Resize(ResizeArgs),
    /// Render a document to PNG (and a multilayer EXR).
    Render(RenderArgs),
    /// Export a document as binary glTF.
    Export(ExportArgs),
    /// Benchmarks: `facade bench accuracy DOC` (lighting error against cost).
    Bench {
        #[command(subcommand)]
        cmd: BenchCommand,
    },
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
    if cli.verbose && !matches!(cli.command, None | Some(Command::Edit(_))) {
        crate::logging::init_cli_verbose();
    }
    let result = match &cli.command {
        Some(Command::Demo(args)) => crate::cmd_demo::run(args),
        Some(Command::New(args)) => crate::cmd_doc::new(args),
        Some(Command::Check(args)) => crate::cmd_doc::check(args),
        Some(Command::Edit(args)) => crate::cmd_edit::run(args),
        Some(Command::Build(args)) => crate::cmd_build::run(args),
        Some(Command::Rectify(args)) => crate::cmd_rectify::run(args),
        Some(Command::Split(args)) => crate::cmd_split::run(args),
        Some(Command::Rules(args)) => crate::cmd_rules::run(args),
        Some(Command::Resize(args)) => crate::cmd_resize::run(args),
        Some(Command::Render(args)) => crate::cmd_render::run(args),
        Some(Command::Export(args)) => crate::cmd_export::run(args),
        Some(Command::Bench { cmd }) => crate::cmd_bench::run(cmd),
        None => crate::cmd_edit::run(&EditArgs {
            file: None,
            exit_after_frames: cli.exit_after_frames,
            smoke_resize: cli.smoke_resize,
        }),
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
            || c.downcast_ref::<facade_core::OutputError>()
                .is_some_and(facade_core::OutputError::is_bad_input)
            || c.is::<facade_core::InputError>()
            || c.downcast_ref::<facade_split::SplitError>()
                .is_some_and(facade_split::SplitError::is_bad_input)
            || c.downcast_ref::<facade_render::RenderError>()
                .is_some_and(facade_render::RenderError::is_bad_input)
            || c.downcast_ref::<facade_core::DocumentError>()
                .is_some_and(|d| !matches!(d, facade_core::DocumentError::Write { .. }))
            || c.downcast_ref::<crate::photo::PhotoReadError>()
                .is_some_and(|p| p.is_bad_input())
            || c.downcast_ref::<std::io::Error>()
                .is_some_and(|e| facade_core::file_error_is_users(e.kind()))
    });
    if bad_input { 2 } else { 1 }
}

#[cfg(test)]
mod tests {
    use clap::Parser as _;

    use super::{Cli, Command};
    use crate::cmd_bench::BenchCommand;

    #[test]
    fn negative_angles_parse_as_numbers() {
        let cli = Cli::try_parse_from(["facade", "bench", "accuracy", "d.facade", "--yaw", "-28"])
            .expect("a negative yaw is a number, not a flag");
        let Some(Command::Bench {
            cmd: BenchCommand::Accuracy(args),
        }) = cli.command
        else {
            panic!("bench accuracy");
        };
        assert_eq!(args.yaw, Some(-28.0));
        let cli = Cli::try_parse_from(["facade", "render", "d.facade", "--exposure", "-1.5"])
            .expect("a negative exposure is a number");
        assert!(matches!(cli.command, Some(Command::Render(_))));
    }

    /// Every command that writes one file takes `-o` for it (export also `--out`), as rectify,
    /// new, rules and resize did; and the command line has no clashing flags.
    #[test]
    fn every_single_output_takes_dash_o() {
        use clap::CommandFactory as _;
        Cli::command().debug_assert();
        let out = |args: &[&str]| -> Option<std::path::PathBuf> {
            let cli = Cli::try_parse_from(args).unwrap_or_else(|e| panic!("{args:?}: {e}"));
            match cli.command {
                Some(Command::Build(a)) => a.out,
                Some(Command::Render(a)) => a.out,
                Some(Command::Split(a)) => a.out,
                Some(Command::Export(a)) => Some(a.gltf),
                Some(Command::New(a)) => a.out,
                Some(Command::Rectify(a)) => a.out,
                Some(Command::Rules(a)) => a.out,
                Some(Command::Resize(a)) => Some(a.out),
                _ => None,
            }
        };
        for args in [
            &["facade", "build", "a.jpg", "-o", "x"][..],
            &["facade", "render", "d.facade", "-o", "x"],
            &["facade", "split", "a.jpg", "-o", "x"],
            &["facade", "export", "d.facade", "-o", "x"],
            &["facade", "export", "d.facade", "--out", "x"],
            &["facade", "export", "d.facade", "--gltf", "x"],
            &["facade", "new", "a.jpg", "-o", "x"],
            &["facade", "rectify", "a.jpg", "-o", "x"],
            &["facade", "rules", "d.facade", "-o", "x"],
            &["facade", "resize", "d.facade", "--width-m", "9", "-o", "x"],
        ] {
            assert_eq!(out(args), Some("x".into()), "{args:?}");
        }
    }

    /// A path the user cannot write to, or a folder that is not there, is theirs to fix (exit
    /// 2); a full disk is not.
    #[test]
    fn file_errors_the_user_fixes_exit_2() {
        let io = |kind| anyhow::Error::from(std::io::Error::from(kind)).context("cannot write x");
        assert_eq!(
            super::exit_code(&io(std::io::ErrorKind::PermissionDenied)),
            2
        );
        assert_eq!(super::exit_code(&io(std::io::ErrorKind::NotFound)), 2);
        assert_eq!(
            super::exit_code(&io(std::io::ErrorKind::ReadOnlyFilesystem)),
            2
        );
        assert_eq!(super::exit_code(&io(std::io::ErrorKind::StorageFull)), 1);
        assert_eq!(super::exit_code(&io(std::io::ErrorKind::BrokenPipe)), 1);
        // A folder the probe could not write to: the user's when denied, not when full.
        let probe = |kind| {
            anyhow::Error::from(facade_core::OutputError::Unwritable {
                path: "d/x.png".into(),
                folder: "d".into(),
                detail: String::new(),
                kind,
            })
        };
        assert_eq!(
            super::exit_code(&probe(std::io::ErrorKind::PermissionDenied)),
            2
        );
        assert_eq!(super::exit_code(&probe(std::io::ErrorKind::StorageFull)), 1);
    }
}
