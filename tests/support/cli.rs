//! Running the `facade` binary from end-to-end tests.

use std::path::Path;
use std::process::{Command, Output};

/// Runs `facade ARGS` in `cwd`.
pub fn facade(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_facade"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run facade")
}

/// The command's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
