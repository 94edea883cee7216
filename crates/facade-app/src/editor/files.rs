//! Opening, saving, autosave and recovery, the recent-files list, and the editor's own file
//! prompt and confirmation dialogs.

use std::path::{Path, PathBuf};
use std::time::Duration;

use facade_core::{EditSession, Facade};

use super::{EditorApp, PathAction, UiCommand};

/// How often unsaved work is written to the autosave file.
pub const AUTOSAVE_INTERVAL: Duration = Duration::from_secs(60);

/// Where the autosave of a document lives: `.NAME.autosave` beside it, or a per-user file for
/// untitled documents.
pub fn autosave_path(doc_path: Option<&Path>, state_dir: &Path) -> PathBuf {
    match doc_path {
        Some(p) => {
            let name = p
                .file_name()
                .map_or_else(|| "document".into(), |n| n.to_string_lossy().into_owned());
            p.with_file_name(format!(".{name}.autosave"))
        }
        None => state_dir.join("untitled.facade.autosave"),
    }
}

/// Per-user folder for recent files and untitled autosaves (`FACADE_STATE_DIR` overrides it).
pub fn state_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("FACADE_STATE_DIR") {
        return d.into();
    }
    let base = std::env::var_os("XDG_STATE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/state")))
        .unwrap_or_else(std::env::temp_dir);
    base.join("facade")
}

/// The autosave of `doc_path` if it is newer than the document.
pub fn newer_autosave(doc_path: &Path) -> Option<PathBuf> {
    let auto = autosave_path(Some(doc_path), Path::new(""));
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    match (modified(&auto), modified(doc_path)) {
        (Some(a), Some(d)) if a > d => Some(auto),
        (Some(_), None) => Some(auto),
        _ => None,
    }
}

pub fn load_recent(state_dir: &Path) -> Vec<PathBuf> {
    std::fs::read(state_dir.join("recent.json"))
        .ok()
        .and_then(|b| serde_json::from_slice::<Vec<PathBuf>>(&b).ok())
        .unwrap_or_default()
}

fn remember_recent(recent: &mut Vec<PathBuf>, path: &Path, dir: &Path) {
    recent.retain(|p| p != path);
    recent.insert(0, path.to_owned());
    recent.truncate(10);
    let json = serde_json::to_vec(recent).unwrap_or_default();
    if let Err(e) = std::fs::create_dir_all(dir)
        .and_then(|()| facade_core::write_atomic(&dir.join("recent.json"), &json))
    {
        tracing::debug!(target: "facade_app::editor", "cannot store the recent files list: {e}");
    }
}

/// A copy of `doc` whose photo path is given relative to `new_doc_path`'s folder (absolute when
/// the photo is not inside it), so the saved file finds its photo.
fn rebased(doc: &Facade, photo_abs: &Path, new_doc_path: &Path) -> Facade {
    let mut doc = doc.clone();
    let dir = std::path::absolute(new_doc_path.parent().unwrap_or(Path::new("."))).ok();
    let photo = std::path::absolute(photo_abs).unwrap_or_else(|_| photo_abs.to_owned());
    let rel = dir
        .and_then(|d| photo.strip_prefix(&d).ok().map(Path::to_path_buf))
        .unwrap_or(photo);
    let mut photo_ref = doc.photo().clone();
    photo_ref.path = rel;
    doc.set_photo(photo_ref).expect("same photo size");
    doc
}

impl EditorApp {
    pub(super) fn file_action(&mut self, ctx: &egui::Context, action: PathAction, path: PathBuf) {
        let result = match action {
            PathAction::Open => self.open(&path),
            PathAction::NewFromPhoto => self.new_from_photo(&path),
            PathAction::SaveAs => self.save_as(&path),
            PathAction::ExportPng | PathAction::ExportExr | PathAction::ExportGltf => {
                self.export(action, path)
            }
        };
        match result {
            Ok(msg) => {
                tracing::info!(target: "facade_app::editor", "{msg}");
                self.status = msg;
                if matches!(action, PathAction::Open | PathAction::NewFromPhoto) {
                    self.photo = None; // reloaded on the next frame
                    self.profiles.reset();
                    self.view3d.reset_document();
                    ctx.request_repaint();
                }
                if action == PathAction::SaveAs && std::mem::take(&mut self.close_after_save) {
                    self.closing = true;
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
            Err(e) => {
                self.close_after_save = false;
                self.report(format!("{e:#}"));
            }
        }
    }

    /// The photo shown and, for a rectified document, its original: files no output of the
    /// editor may replace (an untitled document's original is recorded by its absolute path).
    fn photos_in_use(&self) -> Vec<PathBuf> {
        let original = self
            .session
            .doc()
            .original_photo_path(self.doc_path.as_deref().unwrap_or(Path::new("")));
        std::iter::once(self.photo_path.clone())
            .chain(original)
            .collect()
    }

    /// What to ask before `action` on `path`, if anything: opening or making another document
    /// loses unsaved changes; saving or exporting onto an existing file (other than the
    /// document's own, for Save as) replaces it.
    pub(super) fn file_question(&self, action: PathAction, path: &Path) -> Option<String> {
        // A path the output policy refuses (the photo, the document's original) is refused by
        // the action itself, not offered for replacing.
        let photos = self.photos_in_use();
        let inputs: Vec<&Path> = photos.iter().map(PathBuf::as_path).collect();
        let replaceable = path.exists() && facade_core::check_output(path, &inputs, true).is_ok();
        let same = |a: &Path, b: &Path| {
            std::path::absolute(a)
                .ok()
                .is_some_and(|a| std::path::absolute(b).ok() == Some(a))
        };
        match action {
            PathAction::Open | PathAction::NewFromPhoto if self.session.is_dirty() => {
                let name = self
                    .doc_path
                    .as_deref()
                    .and_then(Path::file_name)
                    .map_or_else(
                        || "the untitled document".to_owned(),
                        |n| n.to_string_lossy().into_owned(),
                    );
                Some(format!(
                    "There are unsaved changes to {name}. {} {} and lose them?",
                    if action == PathAction::Open {
                        "Open"
                    } else {
                        "Make a new document from"
                    },
                    path.display()
                ))
            }
            PathAction::SaveAs
                if replaceable && !self.doc_path.as_deref().is_some_and(|d| same(d, path)) =>
            {
                Some(format!(
                    "{} exists. Replace it with this document?",
                    path.display()
                ))
            }
            PathAction::ExportPng | PathAction::ExportExr | PathAction::ExportGltf
                if replaceable =>
            {
                Some(format!(
                    "{} exists. Replace it with the export?",
                    path.display()
                ))
            }
            _ => None,
        }
    }

    fn open(&mut self, path: &Path) -> anyhow::Result<String> {
        let doc = crate::service::load_document(path)?;
        let photo_path = match doc.verify_photo(path) {
            Ok(p) => p,
            Err(e @ facade_core::PhotoError::Changed { .. }) => {
                tracing::warn!(target: "facade_app::editor", "{e}");
                doc.photo_path(path)
            }
            Err(e) => return Err(e.into()),
        };
        self.replace(doc, Some(path.to_owned()), photo_path);
        self.recover_from = newer_autosave(path);
        remember_recent(&mut self.recent, path, &self.state_dir);
        Ok(format!("opened {}", path.display()))
    }

    fn new_from_photo(&mut self, photo: &Path) -> anyhow::Result<String> {
        let photo_ref = crate::service::photo_ref(
            photo,
            &photo.with_extension(facade_core::DOCUMENT_EXTENSION),
        )?;
        let mut doc = Facade::new(photo_ref, Facade::DEFAULT_METRES_PER_PX)?;
        let mut p = doc.photo().clone();
        p.path = std::path::absolute(photo)?;
        doc.set_photo(p)?;
        self.replace(doc, None, photo.to_owned());
        Ok(format!("new document from {}", photo.display()))
    }

    fn save_as(&mut self, path: &Path) -> anyhow::Result<String> {
        crate::service::require_document_extension(path)?;
        let doc = rebased(self.session.doc(), &self.photo_path, path);
        doc.save(path)?;
        self.session.rebase(doc);
        let _ = std::fs::remove_file(autosave_path(self.doc_path.as_deref(), &self.state_dir));
        self.doc_path = Some(path.to_owned());
        remember_recent(&mut self.recent, path, &self.state_dir);
        Ok(format!("saved {}", path.display()))
    }

    /// Starts an export on a worker thread (its own headless GPU context); the status line
    /// shows progress and the result.
    fn export(&mut self, action: PathAction, out: PathBuf) -> anyhow::Result<String> {
        if self.export.is_some() {
            anyhow::bail!("an export is already running");
        }
        // Never over the photo or the document (an export may replace an earlier export).
        let ext = match action {
            PathAction::ExportPng => "png",
            PathAction::ExportExr => "exr",
            _ => "glb",
        };
        let photos = self.photos_in_use();
        let mut inputs: Vec<&Path> = photos.iter().map(PathBuf::as_path).collect();
        inputs.extend(self.doc_path.as_deref());
        crate::service::check_outputs_with_extensions(&[(Some(&out), ext)], &inputs, true)?;
        let doc = self.session.doc().clone();
        let photo_path = self.photo_path.clone();
        let camera = self
            .view3d
            .camera
            .clone()
            .unwrap_or_else(|| doc.camera().clone());
        let (tx, rx) = std::sync::mpsc::channel();
        let label = format!("{} to {}", action.title(), out.display());
        std::thread::Builder::new()
            .name("export".into())
            .spawn(move || {
                let result = export_job(&doc, &photo_path, &camera, action, &out)
                    .map_err(|e| format!("{e:#}"));
                let _ = tx.send(result.map(|()| format!("exported {}", out.display())));
            })?;
        self.export = Some((rx, label.clone(), std::time::Instant::now()));
        Ok(format!("started: {label}"))
    }

    fn replace(&mut self, doc: Facade, doc_path: Option<PathBuf>, photo_path: PathBuf) {
        self.session = EditSession::new(doc);
        // Suggestions name the old document's shapes.
        self.suggested_groups.clear();
        self.doc_path = doc_path;
        self.photo_path = photo_path;
    }

    pub(super) fn recover(&mut self, autosave: &Path) {
        match Facade::load(autosave) {
            Ok(doc) => {
                let photo_path = doc.photo_path(autosave);
                let doc_path = self.doc_path.clone();
                self.replace(doc, doc_path, photo_path);
                // Recovered work is not saved at the document's path yet.
                self.session.mark_dirty();
                self.photo = None;
                self.status = format!("recovered {}", autosave.display());
            }
            Err(e) => self.report(format!("cannot recover: {e}")),
        }
        self.recover_from = None;
    }

    /// What a file prompt starts from: the document's path for Save as, its folder for Open,
    /// the photo's folder for a new document, and the document's name with the format's
    /// extension for an export.
    pub fn prompt_default(&self, action: PathAction) -> String {
        let doc = self.save_as_default();
        let folder = |p: &Path| {
            let mut s = p
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."))
                .display()
                .to_string();
            if !s.ends_with(std::path::MAIN_SEPARATOR) {
                s.push(std::path::MAIN_SEPARATOR);
            }
            s
        };
        match action {
            PathAction::SaveAs => doc.display().to_string(),
            PathAction::Open => folder(&doc),
            PathAction::NewFromPhoto => folder(
                &std::path::absolute(&self.photo_path).unwrap_or_else(|_| self.photo_path.clone()),
            ),
            // "-render": a document named after its photo would otherwise propose the photo.
            PathAction::ExportPng => rendered_beside(&doc, "png"),
            PathAction::ExportExr => rendered_beside(&doc, "exr"),
            // A model, not a render: named like `facade export` and `demo` name it.
            PathAction::ExportGltf => doc.with_extension("glb").display().to_string(),
        }
    }

    /// Where Save as proposes to save: the document's path, or for an untitled document a
    /// `.facade` file named after the photo, beside it.
    pub fn save_as_default(&self) -> PathBuf {
        self.doc_path.clone().unwrap_or_else(|| {
            std::path::absolute(&self.photo_path)
                .unwrap_or_else(|_| self.photo_path.clone())
                .with_extension(facade_core::DOCUMENT_EXTENSION)
        })
    }

    /// Whether the editor is closing (its window was asked to close).
    pub fn is_closing(&self) -> bool {
        self.closing
    }

    /// Saves and closes; an untitled document asks for a path first and closes once it is
    /// saved there (Cancel keeps it open).
    pub(super) fn save_and_quit(&mut self, ctx: &egui::Context) {
        let Some(path) = self.doc_path.clone() else {
            self.prompt = Some(super::PathPrompt::new(
                PathAction::SaveAs,
                self.save_as_default().display().to_string(),
            ));
            self.close_after_save = true;
            return;
        };
        self.file_action(ctx, PathAction::SaveAs, path);
        if !self.session.is_dirty() {
            self.closing = true;
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }
}

fn export_job(
    doc: &Facade,
    photo_path: &Path,
    camera: &facade_core::OrbitCamera,
    action: PathAction,
    out: &Path,
) -> anyhow::Result<()> {
    // The photo path may be relative to a folder we do not know here: resolve it first.
    let mut doc = doc.clone();
    let mut photo_ref = doc.photo().clone();
    photo_ref.path = std::path::absolute(photo_path)?;
    doc.set_photo(photo_ref)?;
    let image = facade_render::PhotoImage::load(&doc, Path::new("/"), true)?;
    if action == PathAction::ExportGltf {
        return crate::service::export_glb(&doc, &image, photo_path, out, false);
    }
    let job = crate::service::RenderJob {
        doc: &doc,
        photo: &image,
        camera,
        settings: doc.render_settings(),
        sky: &facade_render::SkySource::Procedural,
        size: (1920, 1080),
        backend: facade_render::Backend::Auto,
        png: (action == PathAction::ExportPng).then_some(out),
        exr: (action == PathAction::ExportExr).then_some(out),
    };
    crate::service::render_to_files(&job).map(drop)
}

/// Writes the autosave when there are unsaved changes and the interval has passed.
pub(super) fn autosave_tick(app: &mut EditorApp) {
    if !app.session.is_dirty() || app.last_autosave.elapsed() < AUTOSAVE_INTERVAL {
        return;
    }
    app.last_autosave = std::time::Instant::now();
    write_autosave(app);
}

/// Writes the autosave now (photo path made absolute, so it opens from anywhere).
pub fn write_autosave(app: &EditorApp) {
    let path = autosave_path(app.doc_path.as_deref(), &app.state_dir);
    // The photo the document names now: the view's `photo_path` follows a changed document
    // (a rectification) only when it is next drawn, and an autosave written before that named
    // the old photo with the new one's size and hash.
    let named = app.document_photo_path();
    let photo = std::path::absolute(&named).unwrap_or(named);
    let doc = rebased(app.session.doc(), &photo, Path::new("/"));
    let result = path
        .parent()
        .map_or(Ok(()), std::fs::create_dir_all)
        .map_err(anyhow::Error::from);
    match result.and_then(|()| doc.save(&path).map_err(Into::into)) {
        Ok(()) => tracing::debug!(target: "facade_app::editor", "autosaved to {}", path.display()),
        Err(e) => tracing::warn!(target: "facade_app::editor", "autosave failed: {e:#}"),
    }
}

/// The file prompt, the unsaved-changes question and the recovery offer.
pub(super) fn dialogs(ctx: &egui::Context, app: &mut EditorApp, cmds: &mut Vec<UiCommand>) {
    if let Some(prompt) = &mut app.prompt {
        let mut done: Option<bool> = None;
        egui::Window::new(prompt.action.title())
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                let label = ui.label("Path");
                let edit = ui
                    .text_edit_singleline(&mut prompt.text)
                    .labelled_by(label.id);
                if !prompt.focused {
                    edit.request_focus();
                    prompt.focused = true;
                }
                let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                match super::browser::show(ui, prompt.action, &prompt.text, &mut prompt.listing) {
                    Some(super::browser::Picked::Text(t)) => prompt.text = t,
                    Some(super::browser::Picked::Confirm(t)) => {
                        prompt.text = t;
                        done = Some(true);
                    }
                    None => {}
                }
                ui.horizontal(|ui| {
                    let ok = match prompt.action {
                        PathAction::NewFromPhoto => "Create",
                        PathAction::Open => "Open",
                        PathAction::SaveAs => "Save",
                        PathAction::ExportPng | PathAction::ExportExr | PathAction::ExportGltf => {
                            "Export"
                        }
                    };
                    if ui.button(ok).clicked() || enter {
                        done = Some(true);
                    }
                    if ui.button("Cancel").clicked() {
                        done = Some(false);
                    }
                });
            });
        if let Some(ok) = done {
            if ok && !prompt.text.trim().is_empty() {
                cmds.push(UiCommand::File(
                    prompt.action,
                    PathBuf::from(prompt.text.trim()),
                ));
            } else {
                app.close_after_save = false;
            }
            app.prompt = None;
        }
    }
    if let Some((action, path, question)) = app.confirm_file.clone() {
        egui::Modal::new(egui::Id::unique("confirm_file")).show(ctx, |ui| {
            ui.label(question);
            ui.horizontal(|ui| {
                let (go, keep) = match action {
                    PathAction::Open | PathAction::NewFromPhoto => {
                        ("Discard changes", "Keep editing")
                    }
                    _ => ("Replace", "Cancel"),
                };
                if ui.button(go).clicked() {
                    cmds.push(UiCommand::FileConfirmed(action, path.clone()));
                    app.confirm_file = None;
                }
                if ui.button(keep).clicked() {
                    app.close_after_save = false;
                    app.confirm_file = None;
                }
            });
        });
    }
    if app.confirm_close {
        egui::Modal::new(egui::Id::unique("confirm_close")).show(ctx, |ui| {
            ui.label("There are unsaved changes. Save them before closing?");
            ui.horizontal(|ui| {
                if ui.button("Save and close").clicked() {
                    cmds.push(UiCommand::SaveAndQuit);
                    app.confirm_close = false;
                }
                if ui.button("Discard changes").clicked() {
                    cmds.push(UiCommand::QuitDiscarding);
                    app.confirm_close = false;
                }
                if ui.button("Keep editing").clicked() {
                    app.confirm_close = false;
                }
            });
        });
    }
    if let Some(warning) = app.confirm_replace.clone() {
        egui::Modal::new(egui::Id::unique("confirm_replace")).show(ctx, |ui| {
            ui.label(warning);
            ui.horizontal(|ui| {
                let whole = matches!(
                    app.confirm_kind,
                    None | Some(super::autosplit::AutoSplitKind::Subdivide)
                );
                let go = if whole {
                    "Replace the document"
                } else {
                    "Subdivide them"
                };
                if ui.button(go).clicked() {
                    cmds.push(UiCommand::ReplaceBySubdivide);
                }
                if ui.button("Cancel").clicked() {
                    app.confirm_replace = None;
                    app.confirm_kind = None;
                }
            });
        });
    }
    if let Some(auto) = app.recover_from.clone() {
        egui::Modal::new(egui::Id::unique("recover")).show(ctx, |ui| {
            // When it was saved, not "an earlier session": it may be this session's.
            let when = std::fs::metadata(&auto)
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .map_or_else(String::new, |age| {
                    format!(" (autosaved {} ago)", age_in_words(age.as_secs()))
                });
            ui.label(format!(
                "Unsaved work was found in {}{when}, newer than the document.",
                auto.display()
            ));
            ui.horizontal(|ui| {
                if ui.button("Recover").clicked() {
                    cmds.push(UiCommand::Recover(auto.clone()));
                }
                // Kept for later: offered again the next time the document opens.
                if ui.button("Ignore").clicked() {
                    app.recover_from = None;
                }
                // Gone for good, so it is not offered at every open.
                if ui.button("Delete the autosave").clicked() {
                    match std::fs::remove_file(&auto) {
                        Ok(()) => {
                            app.status = format!("deleted the autosave {}", auto.display());
                            tracing::info!(target: "facade_app::editor", "{}", app.status);
                        }
                        Err(e) => app.report(format!(
                            "cannot delete the autosave {}: {e}",
                            auto.display()
                        )),
                    }
                    app.recover_from = None;
                }
            });
        });
    }
}

/// `<document stem>-render.<ext>` beside the document.
fn rendered_beside(doc: &Path, ext: &str) -> String {
    let stem = doc
        .file_stem()
        .map_or("facade".into(), |s| s.to_string_lossy());
    doc.with_file_name(format!("{stem}-render.{ext}"))
        .display()
        .to_string()
}

/// `secs` as "12 s", "5 min", "3 h" or "2 days".
fn age_in_words(secs: u64) -> String {
    match secs {
        0..60 => format!("{secs} s"),
        60..3600 => format!("{} min", secs / 60),
        3600..86_400 => format!("{} h", secs / 3600),
        _ => format!("{} days", secs / 86_400),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn an_autosave_age_is_said_in_its_unit() {
        assert_eq!(super::age_in_words(5), "5 s");
        assert_eq!(super::age_in_words(125), "2 min");
        assert_eq!(super::age_in_words(7300), "2 h");
        assert_eq!(super::age_in_words(3 * 86_400 + 5), "3 days");
    }
}
