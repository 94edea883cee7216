//! Starts the real editor window under Xvfb, lets it draw frames (`--exit-after-frames`), shrinks
//! the window to zero size and back, and checks it exits cleanly without wgpu validation errors.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// An Xvfb server on a free display number, killed on drop.
struct Xvfb {
    child: Child,
    display: String,
    number: u32,
}

impl Xvfb {
    fn start() -> Self {
        for n in 90..140 {
            // A display is taken while its socket or its lock file exists.
            if std::path::Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
                || std::path::Path::new(&format!("/tmp/.X{n}-lock")).exists()
            {
                continue;
            }
            let display = format!(":{n}");
            let mut child = Command::new("Xvfb")
                .args([display.as_str(), "-screen", "0", "1600x1000x24", "-nolisten", "tcp"])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap_or_else(|e| panic!("cannot start Xvfb ({e}); install it with `apt-get install xvfb` (scripts/setup does)"));
            let start = Instant::now();
            while start.elapsed() < Duration::from_secs(10) {
                if std::path::Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() {
                    return Self {
                        child,
                        display,
                        number: n,
                    };
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = child.kill();
            let _ = child.wait();
            panic!("Xvfb did not start on {display}");
        }
        panic!("no free X display number");
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        // Killed, the server leaves its lock file and socket behind: remove them, or every run
        // would use up a display number until none is left.
        let n = self.number;
        let _ = std::fs::remove_file(format!("/tmp/.X{n}-lock"));
        let _ = std::fs::remove_file(format!("/tmp/.X11-unix/X{n}"));
    }
}

#[test]
fn editor_window_draws_frames_and_exits_cleanly() {
    let x = Xvfb::start();
    let state = tempfile::tempdir().unwrap();
    let runtime = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_facade"))
        .args(["--exit-after-frames", "40", "--smoke-resize"])
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", runtime.path())
        .env("FACADE_STATE_DIR", state.path())
        .env("RUST_LOG", "warn")
        .output()
        .expect("run facade");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "the editor failed ({:?}):\n{stderr}",
        out.status
    );
    assert!(
        !stderr.contains("Validation Error") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

#[test]
fn without_a_display_it_points_to_the_cli() {
    let state = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_facade"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env("FACADE_STATE_DIR", state.path())
        .output()
        .expect("run facade");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("no display") && stderr.contains("facade --help"),
        "{stderr}"
    );
}

/// Issue 13, finding 10c: a display that is named but not there gets the same plain advice,
/// not the windowing library's error.
#[test]
fn with_an_unreachable_display_it_points_to_the_cli() {
    let state = tempfile::tempdir().unwrap();
    let runtime = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_facade"))
        .env("DISPLAY", ":4187")
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", runtime.path())
        .env("FACADE_STATE_DIR", state.path())
        .output()
        .expect("run facade");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(":4187")
            && stderr.contains("no X server")
            && stderr.contains("facade --help"),
        "{stderr}"
    );
    assert!(!stderr.contains("winit"), "{stderr}");
}
