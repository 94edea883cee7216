//! `facade` / `facade edit [FILE]`: the editor window.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use facade_core::Facade;

use crate::cli::BadInput;
use crate::editor::EditorApp;

#[derive(Debug, Default, clap::Args)]
pub struct EditArgs {
    /// A document (.facade) or a photo to start a new document from [default: the built-in sample].
    pub file: Option<PathBuf>,
    /// Close the window after this many frames (for scripts and smoke tests).
    #[arg(long, value_name = "N")]
    pub exit_after_frames: Option<u64>,
    /// Shrink the window to zero size and back while running (smoke tests).
    #[arg(long, hide = true)]
    pub smoke_resize: bool,
}

/// Why the editor cannot open a window.
#[derive(Debug, thiserror::Error)]
#[error(
    "no display: neither DISPLAY nor WAYLAND_DISPLAY is set, so the editor cannot open a window. \
     Use the command-line tool instead (`facade --help`: split, render, export), or run the \
     editor under a virtual display (`xvfb-run facade`)"
)]
pub struct NoDisplay;

/// A window that failed to open because the display named in the environment is not there
/// (no X server or compositor answers) is reported like [`NoDisplay`] (exit 1), naming the
/// display;
/// other failures keep the toolkit's message.
fn window_error(message: &str) -> anyhow::Error {
    let unreachable = [
        "Failed to open connection to X server",
        "failed to open connection to X server",
        "XOpenDisplayFailed",
        "NoWaylandLib",
        "WaylandError",
        "Connection refused",
    ];
    if unreachable.iter().any(|m| message.contains(m)) {
        let display = std::env::var("WAYLAND_DISPLAY")
            .or_else(|_| std::env::var("DISPLAY"))
            .unwrap_or_default();
        return anyhow::anyhow!(
            "cannot open a window on the display {display:?}: no X server or Wayland compositor \
             answers there. Use the command-line tool instead (`facade --help`: build, render, \
             export), or run the editor under a virtual display (`xvfb-run facade`)"
        );
    }
    anyhow::anyhow!("the editor window failed: {message}")
}

/// The document, its path (None when untitled) and its photo, from the command line.
fn initial_document(file: Option<&Path>) -> anyhow::Result<(Facade, Option<PathBuf>, PathBuf)> {
    let Some(file) = file else {
        let dir = crate::editor::state_dir().join("sample");
        let (doc, photo) = crate::sample::build(&dir).context("cannot make the built-in sample")?;
        return Ok((doc, None, photo));
    };
    if crate::service::extension_of(file).as_deref() == Some(facade_core::DOCUMENT_EXTENSION) {
        let doc = Facade::load(file)?;
        let photo = match doc.verify_photo(file) {
            Ok(p) => p,
            Err(e @ facade_core::PhotoError::Changed { .. }) => {
                tracing::warn!("{e}");
                doc.photo_path(file)
            }
            Err(e) => return Err(e.into()),
        };
        return Ok((doc, Some(file.to_owned()), photo));
    }
    if !file.exists() {
        return Err(BadInput(format!("{} does not exist", file.display())).into());
    }
    let mut photo_ref =
        crate::service::photo_ref(file, &file.with_extension(facade_core::DOCUMENT_EXTENSION))?;
    photo_ref.path = std::path::absolute(file)?;
    Ok((
        Facade::new(photo_ref, Facade::DEFAULT_METRES_PER_PX)?,
        None,
        file.to_owned(),
    ))
}

pub fn run(args: &EditArgs) -> anyhow::Result<()> {
    crate::logging::init();
    let no_display =
        std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none();
    // A file given is read first, so a bad one is named (exit 2) wherever it is opened; the
    // built-in sample is made only when a window can show it.
    if no_display && args.file.is_none() {
        return Err(NoDisplay.into());
    }
    let (doc, doc_path, photo) = initial_document(args.file.as_deref())?;
    if no_display {
        return Err(NoDisplay.into());
    }
    let mut app = EditorApp::new(doc, doc_path, photo);
    app.exit_after_frames = args.exit_after_frames;
    app.smoke_resize = args.smoke_resize;
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1400.0, 860.0])
            // Below this the three panels leave the views too little room.
            .with_min_inner_size([800.0, 560.0])
            .with_title(app.title()),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    tracing::info!("opening the editor window");
    eframe::run_native("Facade", options, Box::new(|_cc| Ok(Box::new(app))))
        .map_err(|e| window_error(&e.to_string()))?;
    let errors = crate::logging::buffer().count_at_least(tracing::Level::ERROR);
    if errors > 0 {
        anyhow::bail!("the editor logged {errors} error(s); see above");
    }
    Ok(())
}
