//! The Rules tool: the facade's grammar as CGA text (updated as the document changes), the
//! fixed/floating decision of the selected shapes with buttons that change it (an undoable
//! edit each), and Resize: width and height fields whose result is previewed live (the
//! synthesized photo with its shapes here, the model in the 3D view), then applied to the
//! document as one undo step or saved as a new document.

use std::path::{Path, PathBuf};

use facade_core::rules::{Extraction, Resized, Sizing, write_cga};
use facade_core::{Edit, EditSession, Facade};

use super::UiCommand;
use crate::rules_service::{self, ResizeSource, SourcePhoto};

/// Accessibility label of the grammar text.
pub const RULES_TEXT_LABEL: &str = "Rules text";
/// Accessibility labels of the resize fields.
pub const WIDTH_LABEL: &str = "Resize width (m)";
pub const HEIGHT_LABEL: &str = "Resize height (m)";
/// Accessibility label of the path "Save as new document" writes.
pub const SAVE_PATH_LABEL: &str = "Resized document path";
/// Longest side of the 2D preview texture, pixels.
const PREVIEW_PX: usize = 1024;

/// A resize result shown in the tool.
pub struct Preview {
    pub resized: Resized,
    rgb: Vec<u8>,
}

/// The open tool.
pub struct RulesTool {
    photo: SourcePhoto,
    photo_path: PathBuf,
    /// The document the rules were extracted from; re-extracted when the edited one differs.
    for_doc: Facade,
    pub extraction: Extraction,
    pub text: String,
    pub width_m: f64,
    pub height_m: f64,
    pub preview: Option<Preview>,
    preview_dirty: bool,
    /// Why the last resize was refused.
    pub problem: Option<String>,
    preview_tex: Option<egui::TextureHandle>,
    /// Show the resized model in the 3D view while the tool is open.
    pub show_in_3d: bool,
    /// The 3D view's preview is to be replaced (taken by the editor each frame).
    update_3d: bool,
    /// Where "Save as new document" writes.
    pub save_path: String,
}

/// Opens the tool on `doc`, whose photo is `photo_path`.
pub fn open(doc: &Facade, doc_path: Option<&Path>, photo_path: &Path) -> anyhow::Result<RulesTool> {
    let (photo, _) = rules_service::read_source_photo(photo_path, doc.photo(), false)?;
    let extraction = extract(doc, &photo, photo_path)?;
    let (w, h) = doc.size_m();
    let save = doc_path.map_or_else(
        || PathBuf::from("resized.facade"),
        |p| {
            let stem = p
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
            p.with_file_name(format!("{stem}-resized.facade"))
        },
    );
    Ok(RulesTool {
        text: write_cga(&extraction.grammar),
        photo,
        photo_path: photo_path.to_owned(),
        for_doc: doc.clone(),
        extraction,
        width_m: w,
        height_m: h,
        preview: None,
        preview_dirty: true,
        problem: None,
        preview_tex: None,
        show_in_3d: true,
        update_3d: false,
        save_path: save.display().to_string(),
    })
}

fn extract(doc: &Facade, photo: &SourcePhoto, photo_path: &Path) -> anyhow::Result<Extraction> {
    rules_service::extract_rules(
        doc,
        "the edited document",
        photo_path.to_owned(),
        &photo.luma,
    )
}

impl RulesTool {
    /// Follows the edited document, whose photo is `photo_path`: new rules (and a new
    /// preview) when it changed. A photo that cannot be read is reported once.
    pub fn sync(&mut self, doc: &Facade, photo_path: &Path) {
        if *doc == self.for_doc {
            return;
        }
        if doc.photo() != self.for_doc.photo() {
            match rules_service::read_source_photo(photo_path, doc.photo(), false) {
                Ok((p, _)) => {
                    self.photo = p;
                    self.photo_path = photo_path.to_owned();
                }
                Err(e) => {
                    self.problem = Some(format!("{e:#}"));
                    self.preview = None;
                    self.for_doc = doc.clone();
                    return;
                }
            }
        }
        match extract(doc, &self.photo, &self.photo_path) {
            Ok(e) => {
                self.text = write_cga(&e.grammar);
                self.extraction = e;
                self.for_doc = doc.clone();
                self.preview_dirty = true;
            }
            Err(e) => self.problem = Some(format!("{e:#}")),
        }
    }

    /// Sets the size asked for (metres); the preview follows.
    pub fn set_size(&mut self, width_m: f64, height_m: f64) {
        self.width_m = width_m;
        self.height_m = height_m;
        self.preview_dirty = true;
    }

    /// Resizes for the preview when the size or the rules changed.
    pub fn refresh(&mut self) {
        if !self.preview_dirty {
            return;
        }
        self.preview_dirty = false;
        self.preview_tex = None;
        let out = Path::new("preview.facade");
        match rules_service::resize_rgb(
            ResizeSource::Document(&self.extraction),
            &self.photo,
            self.width_m,
            Some(self.height_m),
            out,
            Path::new("preview.png"),
        ) {
            Ok((resized, rgb)) => {
                self.preview = Some(Preview { resized, rgb });
                self.problem = None;
            }
            Err(e) => {
                self.preview = None;
                self.problem = Some(format!("{e:#}"));
            }
        }
        self.update_3d = true;
    }

    /// The 3D view's new preview, when it is to change: `Some(None)` shows the document again.
    pub fn take_preview_for_3d(&mut self) -> Option<Option<(Facade, facade_render::PhotoImage)>> {
        if !std::mem::take(&mut self.update_3d) {
            return None;
        }
        Some(self.preview.as_ref().filter(|_| self.show_in_3d).map(|p| {
            let d = &p.resized.doc;
            let (w, h) = (d.photo().width_px, d.photo().height_px);
            let rgba = image::RgbImage::from_raw(w, h, p.rgb.clone())
                .map(|rgb| image::DynamicImage::ImageRgb8(rgb).to_rgba8())
                .unwrap_or_else(|| image::RgbaImage::new(w, h));
            (d.clone(), facade_render::PhotoImage::from_rgba(rgba))
        }))
    }

    /// The previewed resize with its photo written beside `document` (never replacing a
    /// file): for Apply (as one undo step) and Save as. The preview is brought up to date
    /// first; its document and pixels are used as they are, not computed again.
    pub fn write_result(&mut self, document: &Path) -> anyhow::Result<(Facade, PathBuf)> {
        self.refresh();
        let Some(p) = &self.preview else {
            anyhow::bail!(
                "nothing to write: {}",
                self.problem.as_deref().unwrap_or("no resize")
            );
        };
        let png = super::rectify_tool::unused_path(&rules_service::resized_photo_beside(document));
        if let Some(dir) = png.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        let png = std::path::absolute(&png)?;
        let mut doc = p.resized.doc.clone();
        let (w, h) = (doc.photo().width_px, doc.photo().height_px);
        let bytes = crate::service::encode_png_rgb(&p.rgb, w, h)?;
        facade_core::write_atomic(&png, &bytes)?;
        doc.set_photo(facade_core::PhotoRef {
            path: png.clone(),
            content_hash: facade_core::content_hash_of(&bytes),
            ..doc.photo().clone()
        })?;
        Ok((doc, png))
    }

    /// Draws the tool's window.
    pub fn ui(
        &mut self,
        ctx: &egui::Context,
        session: &EditSession,
        photo_path: &Path,
        cmds: &mut Vec<UiCommand>,
    ) {
        self.sync(session.doc(), photo_path);
        self.refresh();
        let mut open = true;
        egui::Window::new("Rules and resize")
            .open(&mut open)
            .default_size([820.0, 540.0])
            .collapsible(false)
            .show(ctx, |ui| {
                ui.columns(2, |cols| {
                    self.rules_column(&mut cols[0], session, cmds);
                    self.resize_column(&mut cols[1], cmds);
                });
            });
        if !open {
            cmds.push(UiCommand::CloseRules);
        }
    }

    fn rules_column(
        &mut self,
        ui: &mut egui::Ui,
        session: &EditSession,
        cmds: &mut Vec<UiCommand>,
    ) {
        let g = &self.extraction.grammar;
        ui.label(format!(
            "{}. \"~\" floats, no mark is fixed; split(y) reads bottom-up.",
            rules_service::summary(g)
        ));
        let selected: Vec<_> = session.selection.selected.iter().copied().collect();
        ui.horizontal_wrapped(|ui| match selected.as_slice() {
            [] => {
                ui.label("Select shapes to see and change whether they are fixed or floating.");
            }
            shapes => {
                let one = shapes[0];
                let symbol = self
                    .extraction
                    .symbol_of
                    .get(&one)
                    .map_or("(inside a terminal)", String::as_str);
                let sizing = self.extraction.sizing_of.get(&one).map_or_else(
                    || "no part of a split".to_owned(),
                    |(s, r)| format!("{} ({})", s.label(), r.describe()),
                );
                ui.label(format!("{one}: {symbol}, {sizing}"));
                let mut set = |sizing: Option<Sizing>| {
                    cmds.push(UiCommand::Edit(Edit::SetSizing {
                        shapes: shapes.to_vec(),
                        sizing,
                    }));
                };
                if ui.button("Fixed").clicked() {
                    set(Some(Sizing::Fixed));
                }
                if ui.button("Floating").clicked() {
                    set(Some(Sizing::Floating));
                }
                if ui.button("Automatic").clicked() {
                    set(None);
                }
            }
        });
        egui::ScrollArea::both().max_height(440.0).show(ui, |ui| {
            let r = ui.add(
                egui::TextEdit::multiline(&mut self.text.as_str())
                    .code_editor()
                    .desired_width(f32::INFINITY),
            );
            r.widget_info(|| {
                egui::WidgetInfo::labeled(egui::Role::TextInput, true, RULES_TEXT_LABEL)
            });
        });
    }

    fn resize_column(&mut self, ui: &mut egui::Ui, cmds: &mut Vec<UiCommand>) {
        let (mut w, mut h) = (self.width_m, self.height_m);
        ui.horizontal(|ui| {
            ui.label("Width m");
            ui.add(egui::DragValue::new(&mut w).speed(0.1).range(0.1..=2000.0))
                .widget_info(|| {
                    egui::WidgetInfo::labeled(egui::Role::SpinButton, true, WIDTH_LABEL)
                });
            ui.label("Height m");
            ui.add(egui::DragValue::new(&mut h).speed(0.1).range(0.1..=2000.0))
                .widget_info(|| {
                    egui::WidgetInfo::labeled(egui::Role::SpinButton, true, HEIGHT_LABEL)
                });
            if ui.button("Own size").clicked() {
                (w, h) = self.for_doc.size_m();
            }
            if ui.button("2x width").clicked() {
                w = 2.0 * self.for_doc.size_m().0;
            }
        });
        if (w, h) != (self.width_m, self.height_m) {
            self.set_size(w, h);
        }
        if ui
            .checkbox(&mut self.show_in_3d, "Preview in the 3D view")
            .changed()
        {
            self.update_3d = true;
        }
        match (&self.preview, &self.problem) {
            (Some(p), _) => {
                let d = &p.resized.doc;
                let changed = rules_service::changed_counts(&p.resized.repeat_counts);
                ui.label(format!(
                    "{} x {} px, {} leaves{}",
                    d.photo().width_px,
                    d.photo().height_px,
                    d.tree().leaves().count(),
                    if changed.is_empty() {
                        String::new()
                    } else {
                        format!("; copies {}", changed.join(", "))
                    }
                ));
                self.preview_image(ui, ctx_of(ui));
            }
            (None, Some(problem)) => {
                ui.colored_label(ui.visuals().error_fg_color, problem);
            }
            (None, None) => {}
        }
        ui.horizontal(|ui| {
            let ok = self.preview.is_some();
            if ui
                .add_enabled(ok, egui::Button::new("Apply resize"))
                .clicked()
            {
                cmds.push(UiCommand::ApplyResize);
            }
            ui.text_edit_singleline(&mut self.save_path)
                .widget_info(|| {
                    egui::WidgetInfo::labeled(egui::Role::TextInput, true, SAVE_PATH_LABEL)
                });
            if ui
                .add_enabled(ok, egui::Button::new("Save as new document"))
                .clicked()
            {
                cmds.push(UiCommand::SaveResized(PathBuf::from(&self.save_path)));
            }
            if ui.button("Close rules").clicked() {
                cmds.push(UiCommand::CloseRules);
            }
        });
    }

    /// The resized photo with the outlines of its leaves.
    fn preview_image(&mut self, ui: &mut egui::Ui, ctx: egui::Context) {
        let Some(p) = &self.preview else { return };
        let d = &p.resized.doc;
        let (w, h) = (d.photo().width_px as usize, d.photo().height_px as usize);
        let tex = self.preview_tex.get_or_insert_with(|| {
            let step = w.max(h).div_ceil(PREVIEW_PX).max(1);
            let (tw, th) = (w.div_ceil(step), h.div_ceil(step));
            let mut rgba = Vec::with_capacity(tw * th * 4);
            for y in 0..th {
                for x in 0..tw {
                    let i = 3 * ((y * step).min(h - 1) * w + (x * step).min(w - 1));
                    rgba.extend_from_slice(&[p.rgb[i], p.rgb[i + 1], p.rgb[i + 2], 255]);
                }
            }
            ctx.load_texture(
                "resize preview",
                egui::ColorImage::from_rgba_unmultiplied([tw, th], &rgba),
                egui::TextureOptions::LINEAR,
            )
        });
        let room = egui::vec2(ui.available_width().max(64.0), 380.0);
        let size = tex.size_vec2() * (room.x / tex.size_vec2().x).min(room.y / tex.size_vec2().y);
        let (rect, _) = ui.allocate_exact_size(size, egui::Sense::hover());
        let painter = ui.painter_at(rect);
        painter.image(
            tex.id(),
            rect,
            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
            egui::Color32::WHITE,
        );
        let k = rect.width() / w as f32;
        let stroke =
            egui::Stroke::new(1.0, egui::Color32::from_rgba_unmultiplied(255, 200, 0, 160));
        for leaf in d.tree().leaves() {
            let r = leaf.rect;
            let min = rect.min + egui::vec2(r.x0 as f32 * k, r.y0 as f32 * k);
            let max = rect.min + egui::vec2(r.x1 as f32 * k, r.y1 as f32 * k);
            painter.rect_stroke(
                egui::Rect::from_min_max(min, max),
                0.0,
                stroke,
                egui::StrokeKind::Inside,
            );
        }
    }
}

fn ctx_of(ui: &egui::Ui) -> egui::Context {
    ui.ctx().clone()
}
