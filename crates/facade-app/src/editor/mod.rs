//! The egui editor: menu bar, shape tree, the 2D split view and the 3D view, property and
//! render-settings panels, the log panel and a status line. Panels return [`UiCommand`]s that are
//! applied in one place ([`EditorApp::apply`]).

mod autosplit;
mod browser;
mod commands;
mod files;
mod log_panel;
mod menu;
mod panels;
mod profiles;
mod rectify_tool;
mod rules_tool;
mod split_view;
mod tree_panel;
mod view3d;

use std::path::PathBuf;
use std::time::Instant;

use facade_core::{EditSession, Facade};

pub use commands::{PathAction, UiCommand};
pub use files::{autosave_path, state_dir, write_autosave};
pub use rectify_tool::{RectifyTool, SOURCE_LABEL as RECTIFY_SOURCE_LABEL};
pub use rules_tool::{HEIGHT_LABEL, RULES_TEXT_LABEL, RulesTool, WIDTH_LABEL};
pub use split_view::{SplitViewState, Tool, VIEW_LABEL, screen_of_photo};
pub use view3d::{VIEW_3D_LABEL, View3d};

/// A running export: its result channel, label and start time.
type ExportJob = (
    std::sync::mpsc::Receiver<Result<String, String>>,
    String,
    Instant,
);

/// How the centre area shows the two views.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CentreLayout {
    SideBySide,
    Only2d,
    Only3d,
}

/// A prompt for a file path (the editor's own file dialog, which also works in tests).
#[derive(Clone, Debug)]
pub struct PathPrompt {
    pub action: PathAction,
    pub text: String,
    /// The path field has had the keyboard focus (it takes it when the prompt opens).
    pub focused: bool,
    /// The browser's listing of the folder the path points into.
    pub listing: Option<browser::Listing>,
}

impl PathPrompt {
    pub fn new(action: PathAction, text: String) -> Self {
        Self {
            action,
            text,
            focused: false,
            listing: None,
        }
    }
}

/// The editor's whole state.
pub struct EditorApp {
    pub session: EditSession,
    /// Where the document is saved; `None` for an untitled document (the built-in sample).
    pub doc_path: Option<PathBuf>,
    /// The photo file of the document.
    pub photo_path: PathBuf,
    photo: Option<Result<split_view::PhotoTexture, String>>,
    pub view2d: SplitViewState,
    pub layout: CentreLayout,
    pub log_view: log_panel::LogView,
    pub prompt: Option<PathPrompt>,
    /// Close was requested with unsaved changes: ask.
    pub confirm_close: bool,
    /// Auto-subdivide would replace work (the whole document, or edited or grouped leaves of
    /// the selection): the warning shown while the user decides.
    pub confirm_replace: Option<String>,
    /// A file action that would lose unsaved changes (Open, New from photo) or replace an
    /// existing file (Save as, Export), with the question asked before it is carried out.
    pub confirm_file: Option<(PathAction, PathBuf, String)>,
    /// The auto-subdivide that waits for that answer.
    confirm_kind: Option<autosplit::AutoSplitKind>,
    /// An autosave newer than the document was found: offer it.
    pub recover_from: Option<PathBuf>,
    pub recent: Vec<PathBuf>,
    /// Folder for the recent-files list and untitled autosaves.
    pub state_dir: PathBuf,
    /// Frames drawn so far, and the count after which the window closes (`--exit-after-frames`).
    pub frames: u64,
    pub exit_after_frames: Option<u64>,
    /// Shrink the window to zero size at frame 5 and restore it at frame 10 (smoke tests).
    pub smoke_resize: bool,
    /// The last message for the status line.
    pub status: String,
    last_autosave: Instant,
    closing: bool,
    /// "Save and close" on an untitled document asked for a path: close once it is saved.
    close_after_save: bool,
    last_title: String,
    pub splitter: autosplit::AutoSplitter,
    splitter_label: Option<String>,
    pub view3d: View3d,
    pub profiles: profiles::Profiles,
    /// Groups of similar tiles proposed by facade-split, waiting to be accepted or rejected.
    pub suggested_groups: Vec<Vec<facade_core::ShapeId>>,
    /// A running export: its result, label and start.
    export: Option<ExportJob>,
    /// The open Rectify tool.
    pub rectify: Option<RectifyTool>,
    /// The open Rules and resize tool.
    pub rules: Option<RulesTool>,
    /// The photo reference the shown photo was loaded for: when undo, redo or a replaced
    /// document changes it, the photo is reloaded from the document's path.
    shown_photo: Option<facade_core::PhotoRef>,
}

impl EditorApp {
    /// The photo the document names now, resolved against the document's folder: what
    /// [`EditorApp::photo_path`] becomes once the view catches up with a changed document (a
    /// rectification, an undo across one).
    pub fn document_photo_path(&self) -> PathBuf {
        let doc_path = self.doc_path.as_deref().unwrap_or(std::path::Path::new(""));
        self.session.doc().photo_path(doc_path)
    }

    /// An editor on `doc`, whose photo is `photo_path` and which is saved at `doc_path`.
    pub fn new(doc: Facade, doc_path: Option<PathBuf>, photo_path: PathBuf) -> Self {
        let recover_from = doc_path.as_deref().and_then(files::newer_autosave);
        Self {
            session: EditSession::new(doc),
            doc_path,
            photo_path,
            photo: None,
            view2d: SplitViewState::default(),
            layout: CentreLayout::SideBySide,
            log_view: log_panel::LogView::default(),
            prompt: None,
            confirm_close: false,
            confirm_replace: None,
            confirm_file: None,
            confirm_kind: None,
            recover_from,
            recent: files::load_recent(&state_dir()),
            state_dir: state_dir(),
            frames: 0,
            exit_after_frames: None,
            smoke_resize: false,
            status: String::new(),
            last_autosave: Instant::now(),
            closing: false,
            close_after_save: false,
            last_title: String::new(),
            splitter: autosplit::AutoSplitter::default(),
            splitter_label: None,
            view3d: View3d::default(),
            profiles: profiles::Profiles::default(),
            suggested_groups: Vec::new(),
            export: None,
            rectify: None,
            rules: None,
            shown_photo: None,
        }
    }

    /// The window title: document name, and a bullet when there are unsaved changes.
    pub fn title(&self) -> String {
        let name = self
            .doc_path
            .as_ref()
            .and_then(|p| p.file_name())
            .map_or_else(
                || "untitled".to_owned(),
                |n| n.to_string_lossy().into_owned(),
            );
        let dirty = if self.session.is_dirty() {
            " \u{2022}"
        } else {
            ""
        };
        format!("{name}{dirty} \u{2014} Facade")
    }

    /// One frame of the whole editor.
    pub fn show(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        let ctx = ui.ctx().clone();
        let mut cmds = Vec::new();
        menu::shortcuts(&ctx, self, &mut cmds);
        egui::Panel::top("menu_bar").show(ui, |ui| menu::menu_bar(ui, self, &mut cmds));
        egui::Panel::bottom("status_line").show(ui, |ui| self.status_line(ui));
        egui::Panel::bottom("log_panel")
            .resizable(true)
            .default_size(140.0)
            .show(ui, |ui| {
                self.log_view.ui(ui, crate::logging::buffer());
            });
        egui::Panel::left("tree_panel")
            .resizable(true)
            .default_size(220.0)
            .show(ui, |ui| {
                let hovered = tree_panel::ui(ui, &self.session, &self.suggested_groups, &mut cmds);
                self.view2d.highlighted = hovered
                    .and_then(|i| self.suggested_groups.get(i))
                    .cloned()
                    .unwrap_or_default();
            });
        egui::Panel::right("properties_panel")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    panels::properties(ui, &self.session, &mut cmds);
                    ui.separator();
                    panels::render_settings(ui, self.session.doc().render_settings(), &mut cmds);
                    panels::last_frame(ui, self.view3d.last_stats.as_ref());
                    ui.separator();
                    panels::light_and_scale(ui, self.session.doc(), &mut cmds);
                });
            });
        egui::CentralPanel::default().show(ui, |ui| self.centre(ui, frame, &mut cmds));
        files::dialogs(&ctx, self, &mut cmds);
        if let Some(tool) = &mut self.rectify {
            let replaces = commands::replace_note(&self.session);
            tool.ui(&ctx, replaces.as_deref(), &mut cmds);
        }
        if let Some(tool) = &mut self.rules {
            tool.ui(&ctx, &self.session, &self.photo_path, &mut cmds);
            if let Some(preview) = tool.take_preview_for_3d() {
                self.view3d.set_preview(preview);
            }
        }
        for cmd in cmds {
            self.apply(&ctx, cmd);
        }
        self.after_frame(&ctx);
    }

    fn centre(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame, cmds: &mut Vec<UiCommand>) {
        // Wrapped: a row wider than the panel widened the panel's content instead, so on a
        // small window the views were laid out under the properties panel.
        ui.horizontal_wrapped(|ui| {
            ui.selectable_value(&mut self.layout, CentreLayout::SideBySide, "Side by side");
            ui.selectable_value(&mut self.layout, CentreLayout::Only2d, "2D only");
            ui.selectable_value(&mut self.layout, CentreLayout::Only3d, "3D only");
            ui.separator();
            split_view::toolbar(ui, &mut self.view2d);
            ui.toggle_value(&mut self.profiles.show, "Profiles")
                .on_hover_text("projection profiles of the selection");
        });
        let ctx = ui.ctx().clone();
        let current = self.session.doc().photo();
        match &self.shown_photo {
            Some(shown) if shown != current => {
                self.photo_path = self.document_photo_path();
                self.photo = None;
                self.shown_photo = Some(current.clone());
            }
            None => self.shown_photo = Some(current.clone()),
            _ => {}
        }
        if self.photo.is_none() {
            let loaded = split_view::PhotoTexture::load(&ctx, &self.photo_path);
            if let Err(e) = &loaded {
                tracing::warn!(target: "facade_app::editor", "{e}");
            }
            self.photo = Some(loaded);
        }
        match self.layout {
            CentreLayout::Only2d => self.view_2d(ui, cmds),
            CentreLayout::Only3d => self.view_3d(ui, frame, cmds),
            CentreLayout::SideBySide => {
                ui.columns(2, |cols| {
                    self.view_2d(&mut cols[0], cmds);
                    self.view_3d(&mut cols[1], frame, cmds);
                });
            }
        }
    }

    fn view_2d(&mut self, ui: &mut egui::Ui, cmds: &mut Vec<UiCommand>) {
        let profiles = self
            .profiles
            .show
            .then_some((&mut self.profiles, self.photo_path.as_path()));
        split_view::ui(
            ui,
            &mut self.view2d,
            &self.session,
            self.photo.as_ref(),
            profiles,
            cmds,
        );
    }

    fn view_3d(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame, cmds: &mut Vec<UiCommand>) {
        let doc_path = self
            .doc_path
            .clone()
            .unwrap_or_else(|| PathBuf::from("untitled.facade"));
        self.view3d.ui(ui, frame, &self.session, &doc_path, cmds);
    }

    fn status_line(&self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let d = self.session.doc();
            ui.label(format!(
                "{} shapes, {} leaves, {} groups",
                d.tree().len(),
                d.tree().leaves().count(),
                d.groups().len()
            ));
            ui.separator();
            if let Some(job) = &self.splitter.job {
                ui.spinner();
                ui.label(format!(
                    "{} \u{2026} {:.1} s",
                    job.label,
                    job.started.elapsed().as_secs_f32()
                ));
                ui.separator();
            }
            if let Some((_, label, start)) = &self.export {
                ui.spinner();
                ui.label(format!(
                    "{label} \u{2026} {:.1} s",
                    start.elapsed().as_secs_f32()
                ));
                ui.separator();
            }
            // The message first: it says what the user just did. Cut with an ellipsis when
            // the bar is narrow, whole on hover (it used to be cut mid-word after the frame).
            if !self.status.is_empty() {
                ui.add(egui::Label::new(&self.status).truncate());
                ui.separator();
            }
            if let Some(st) = &self.view3d.last_stats {
                let passes: Vec<String> = st
                    .passes
                    .iter()
                    .map(|p| match p.ms.is_finite() {
                        true => format!("{} {:.1} ms", p.pass.label(), p.ms),
                        false => p.pass.label().to_owned(),
                    })
                    .collect();
                let gpu = self
                    .view3d
                    .last_gpu_ms()
                    .map_or(String::new(), |ms| format!(" done within {ms:.1} ms"));
                let skipped: Vec<&str> = st.skipped.iter().map(|(p, _)| p.label()).collect();
                let why: Vec<String> = st
                    .skipped
                    .iter()
                    .map(|(p, reason)| format!("{}: {reason}", p.label()))
                    .collect();
                ui.add(
                    egui::Label::new(format!(
                        "frame {}x{}{gpu}: {}; skipped {}",
                        st.width_px,
                        st.height_px,
                        passes.join(", "),
                        if skipped.is_empty() {
                            "none".to_owned()
                        } else {
                            skipped.join(", ")
                        }
                    ))
                    .truncate(),
                )
                .on_hover_text(format!(
                    "Left out of this frame, and why:\n{}",
                    if why.is_empty() {
                        "nothing".to_owned()
                    } else {
                        why.join("\n")
                    }
                ));
            }
        });
    }

    fn after_frame(&mut self, ctx: &egui::Context) {
        self.frames += 1;
        if self.smoke_resize && (self.frames == 5 || self.frames == 10) {
            let size = if self.frames == 5 {
                egui::Vec2::ZERO
            } else {
                egui::vec2(1200.0, 800.0)
            };
            tracing::info!(target: "facade_app::editor", "smoke test: window size {size:?}");
            ctx.send_viewport_cmd(egui::ViewportCommand::InnerSize(size));
        }
        let title = self.title();
        if title != self.last_title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.last_title = title;
        }
        if self.exit_after_frames.is_some_and(|n| self.frames >= n) {
            self.closing = true;
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        if ctx.input(|i| i.viewport().close_requested()) && !self.closing && self.session.is_dirty()
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.confirm_close = true;
        }
        files::autosave_tick(self);
        match self.splitter.poll() {
            Some(Ok(result)) => {
                let label = self.splitter_label.take().unwrap_or_default();
                if let Some(doc) = result.doc {
                    if let Err(e) = self.session.replace_document(doc, &label) {
                        self.report(format!("{label}: {e}"));
                        return;
                    }
                    // Suggestions name shapes of the old tree: drop those that are gone.
                    let tree = self.session.doc().tree();
                    self.suggested_groups
                        .retain(|g| g.iter().all(|s| tree.get(*s).is_some_and(|x| x.is_leaf())));
                }
                if !result.suggestions.is_empty() {
                    self.suggested_groups = result.suggestions;
                }
                self.status = format!("{label}: {}", result.message);
                tracing::info!(target: "facade_app::editor", "{}", self.status);
            }
            Some(Err(e)) => {
                // Named by the job that failed (auto model, auto-subdivide, ...).
                let label = self
                    .splitter_label
                    .take()
                    .unwrap_or_else(|| "the automatic step".to_owned());
                self.report(format!("{label} failed: {e}"));
            }
            None => {}
        }
        if let Some((rx, label, _)) = &self.export
            && let Ok(result) = rx.try_recv()
        {
            let label = label.clone();
            self.export = None;
            match result {
                Ok(msg) => {
                    tracing::info!(target: "facade_app::editor", "{msg}");
                    self.status = msg;
                }
                Err(e) => self.report(format!("{label} failed: {e}")),
            }
        }
        if self.splitter.job.is_some() || self.export.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        if self.exit_after_frames.is_some() {
            ctx.request_repaint();
        } else {
            ctx.request_repaint_after(std::time::Duration::from_secs(30));
        }
    }
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.show(ui, frame);
    }
}
