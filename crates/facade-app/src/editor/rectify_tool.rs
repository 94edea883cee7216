//! The Rectify tool: the source photo with the facade's quadrilateral (automatic, or the one
//! the document recorded), four draggable corners, a live preview of the rectified photo, and
//! Apply, which writes the rectified photo beside the document and replaces the document with
//! one over it as one undo step.

use std::path::{Path, PathBuf};

use facade_core::Facade;
use facade_split::rectify::{self, Image8, OutputLimits, RectifyOptions};

use super::UiCommand;
use crate::service::{self, RectifyRequest};

/// Space around the source photo for the corner handles (screen points).
const HANDLE_MARGIN: f32 = 12.0;

/// Accessibility label of the source view (its corner handles are "Corner 1" .. "Corner 4").
pub const SOURCE_LABEL: &str = "Rectify source";
/// Longer side of the preview, pixels.
const PREVIEW_PX: u32 = 480;

/// The open tool.
pub struct RectifyTool {
    pub source_path: PathBuf,
    pixels: service::Pixels,
    /// The source downscaled for the preview, and preview pixels per source pixel.
    small: Image8,
    small_scale: f64,
    /// Facade corners in source pixels: top-left, top-right, bottom-right, bottom-left.
    pub corners: [(f64, f64); 4],
    /// The automatic quadrilateral, when the photo's lines gave one.
    pub automatic: Option<[(f64, f64); 4]>,
    source_tex: Option<egui::TextureHandle>,
    preview_tex: Option<egui::TextureHandle>,
    preview_dirty: bool,
    /// The last problem with the corners (shown under the preview).
    pub problem: Option<String>,
    /// The corner being dragged and its offset from the pointer, in source pixels.
    grab: Option<(usize, (f64, f64))>,
}

/// The source photo of `doc` (the original when it was rectified) and the corners to start
/// from: the recorded ones, the recorded map's, or the automatic ones.
pub fn open(
    doc: &Facade,
    doc_path: Option<&Path>,
    photo_path: &Path,
) -> anyhow::Result<RectifyTool> {
    let original = doc.original_photo_path(doc_path.unwrap_or(Path::new("")));
    let (source_path, recorded) = match (doc.rectified_from(), original) {
        (Some(from), Some(path)) => {
            let corners = match from.corners {
                Some(c) => Some(c.map(|[x, y]| (x, y))),
                // The document photo's corners mapped back through the recorded map.
                None => rectify::Homography(from.homography)
                    .inverse()
                    .and_then(|inv| {
                        let (w, h) = (
                            f64::from(doc.photo().width_px),
                            f64::from(doc.photo().height_px),
                        );
                        let c = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)];
                        let m: Vec<(f64, f64)> =
                            c.iter().filter_map(|p| inv.apply(p.0, p.1)).collect();
                        (m.len() == 4).then(|| [m[0], m[1], m[2], m[3]])
                    }),
            };
            (path, corners)
        }
        _ => (photo_path.to_owned(), None),
    };
    let pixels = service::read_pixels(&source_path)?;
    let (w, h) = (pixels.image.width_px, pixels.image.height_px);
    let automatic = automatic_corners(&pixels);
    let full = [
        (0.0, 0.0),
        (f64::from(w), 0.0),
        (f64::from(w), f64::from(h)),
        (0.0, f64::from(h)),
    ];
    let corners = recorded.or(automatic).unwrap_or(full);
    let small_scale = (f64::from(PREVIEW_PX) / f64::from(w.max(h))).min(1.0);
    let (sw, sh) = (
        ((f64::from(w) * small_scale).round() as u32).max(2),
        ((f64::from(h) * small_scale).round() as u32).max(2),
    );
    let small = rectify::warp(
        &pixels.image,
        &rectify::Homography::scale_translate(
            f64::from(sw) / f64::from(w),
            f64::from(sh) / f64::from(h),
            0.0,
            0.0,
        ),
        sw,
        sh,
    );
    Ok(RectifyTool {
        source_path,
        pixels,
        small_scale: f64::from(sw) / f64::from(w),
        small,
        corners: rectify::sort_corners(corners),
        automatic,
        source_tex: None,
        preview_tex: None,
        preview_dirty: true,
        problem: None,
        grab: None,
    })
}

/// The automatic rectification's output corners mapped back into the source.
fn automatic_corners(pixels: &service::Pixels) -> Option<[(f64, f64); 4]> {
    let options = RectifyOptions {
        focal_px: pixels.exif_focal_px,
        ..RectifyOptions::default()
    };
    let r = rectify::estimate(pixels.luma.view(), &options).ok()?;
    let inv = r.homography.inverse()?;
    let (w, h) = (f64::from(r.out_width_px), f64::from(r.out_height_px));
    let m: Vec<(f64, f64)> = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
        .iter()
        .filter_map(|p| inv.apply(p.0, p.1))
        .collect();
    (m.len() == 4).then(|| [m[0], m[1], m[2], m[3]])
}

fn texture(ctx: &egui::Context, name: &str, img: &Image8) -> egui::TextureHandle {
    let size = [img.width_px as usize, img.height_px as usize];
    let rgba: Vec<u8> = img
        .data
        .chunks(usize::from(img.channels))
        .flat_map(|p| {
            if p.len() >= 3 {
                [p[0], p[1], p[2], 255]
            } else {
                [p[0], p[0], p[0], 255]
            }
        })
        .collect();
    ctx.load_texture(
        name,
        egui::ColorImage::from_rgba_unmultiplied(size, &rgba),
        egui::TextureOptions::LINEAR,
    )
}

impl RectifyTool {
    /// Moves corner `index` to `to` (source pixels, kept within one photo size of it).
    pub fn set_corner(&mut self, index: usize, to: (f64, f64)) {
        let (w, h) = (
            f64::from(self.pixels.image.width_px),
            f64::from(self.pixels.image.height_px),
        );
        self.corners[index] = (to.0.clamp(-w, 2.0 * w), to.1.clamp(-h, 2.0 * h));
        self.preview_dirty = true;
    }

    pub fn use_automatic(&mut self) {
        if let Some(a) = self.automatic {
            self.corners = a;
            self.preview_dirty = true;
        }
    }

    /// Redraws the preview when the corners moved; a problem with them is kept for the UI.
    fn refresh_preview(&mut self, ctx: &egui::Context) {
        if !self.preview_dirty {
            return;
        }
        self.preview_dirty = false;
        let s = self.small_scale;
        let small_corners = self.corners.map(|(x, y)| (x * s, y * s));
        let options = RectifyOptions {
            limits: OutputLimits {
                max_side_px: 2 * PREVIEW_PX,
                max_pixels: u64::from(PREVIEW_PX) * u64::from(PREVIEW_PX) * 4,
            },
            ..RectifyOptions::default()
        };
        match rectify::from_corners(
            self.small.width_px,
            self.small.height_px,
            small_corners,
            &options,
        ) {
            Ok(r) => {
                let img =
                    rectify::warp(&self.small, &r.homography, r.out_width_px, r.out_height_px);
                self.preview_tex = Some(texture(ctx, "rectify preview", &img));
                self.problem = None;
            }
            Err(e) => self.problem = Some(e.to_string()),
        }
    }

    /// Draws the tool's window, pushing what the user asked for to `cmds`; `replaces` says
    /// what applying would replace in the document (its shapes, groups and edits are made for
    /// the old photo), shown beside the Apply button.
    pub fn ui(&mut self, ctx: &egui::Context, replaces: Option<&str>, cmds: &mut Vec<UiCommand>) {
        if self.source_tex.is_none() {
            self.source_tex = Some(texture(ctx, "rectify source", &self.small));
        }
        self.refresh_preview(ctx);
        let mut open = true;
        egui::Window::new("Rectify photo")
            .open(&mut open)
            .default_size([900.0, 520.0])
            .collapsible(false)
            .show(ctx, |ui| {
                ui.label(format!(
                    "{}: drag the four corners onto the facade's corners; the preview shows the result.",
                    self.source_path.display()
                ));
                ui.columns(2, |cols| {
                    self.source_view(&mut cols[0]);
                    match &self.preview_tex {
                        Some(tex) => {
                            let size = fit(tex.size_vec2(), cols[1].available_size());
                            cols[1].add(egui::Image::new((tex.id(), size)));
                        }
                        None => {
                            cols[1].label("no preview");
                        }
                    }
                });
                if let Some(p) = &self.problem {
                    ui.colored_label(ui.visuals().error_fg_color, p);
                }
                if let Some(note) = replaces {
                    ui.colored_label(ui.visuals().warn_fg_color, note);
                }
                ui.horizontal(|ui| {
                    let apply = ui.add_enabled(self.problem.is_none(), egui::Button::new("Apply rectification"));
                    if apply.clicked() {
                        cmds.push(UiCommand::ApplyRectify);
                    }
                    if ui
                        .add_enabled(self.automatic.is_some(), egui::Button::new("Automatic corners"))
                        .on_disabled_hover_text("the photo's lines gave no automatic rectification")
                        .clicked()
                    {
                        self.use_automatic();
                    }
                    if ui.button("Cancel rectification").clicked() {
                        cmds.push(UiCommand::CloseRectify);
                    }
                });
            });
        if !open {
            cmds.push(UiCommand::CloseRectify);
        }
    }

    fn source_view(&mut self, ui: &mut egui::Ui) {
        let Some(tex) = &self.source_tex else { return };
        // A margin around the photo, so a handle on its edge lies inside this view and not on
        // the window's border (where the window's resize grip would take the press).
        let margin = HANDLE_MARGIN;
        let size = fit(
            tex.size_vec2(),
            (ui.available_size() - egui::vec2(2.0 * margin, 2.0 * margin))
                .max(egui::vec2(1.0, 1.0)),
        );
        let (outer, response) = ui.allocate_exact_size(
            size + egui::vec2(2.0 * margin, 2.0 * margin),
            egui::Sense::hover(),
        );
        let rect = outer.shrink(margin);
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, SOURCE_LABEL));
        let painter = ui.painter_at(outer);
        painter.image(
            tex.id(),
            rect,
            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
            egui::Color32::WHITE,
        );
        // Screen pixels per source pixel.
        let k = f64::from(rect.width()) / f64::from(self.pixels.image.width_px);
        let to_screen = |(x, y): (f64, f64)| rect.min + egui::vec2((x * k) as f32, (y * k) as f32);
        let pts: Vec<egui::Pos2> = self.corners.iter().map(|&c| to_screen(c)).collect();
        let stroke = egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 200, 0));
        for i in 0..4 {
            painter.line_segment([pts[i], pts[(i + 1) % 4]], stroke);
        }
        for (i, &pt) in pts.iter().enumerate() {
            let handle = egui::Rect::from_center_size(pt, egui::vec2(16.0, 16.0));
            let id = ui.scope_id().with(("rectify corner", i));
            let r = ui.interact(handle, id, egui::Sense::drag());
            r.widget_info(|| {
                egui::WidgetInfo::labeled(egui::Role::Button, true, format!("Corner {}", i + 1))
            });
            // The corner follows the pointer, kept at the offset it was grabbed at: placed
            // from the pointer's position, not summed from per-frame moves, so a fast drag
            // over slow frames (or a view that moved) cannot lose or throw the corner.
            let to_source = |p: egui::Pos2| {
                (
                    f64::from(p.x - rect.min.x) / k,
                    f64::from(p.y - rect.min.y) / k,
                )
            };
            if r.drag_started() {
                let origin = ui
                    .input(|inp| inp.pointer.press_origin())
                    .or(r.interact_pointer_pos());
                if let Some(o) = origin {
                    let (ox, oy) = to_source(o);
                    let (x, y) = self.corners[i];
                    self.grab = Some((i, (x - ox, y - oy)));
                }
            }
            if r.dragged()
                && let (Some((g, (dx, dy))), Some(p)) = (self.grab, r.interact_pointer_pos())
                && g == i
            {
                let (px, py) = to_source(p);
                self.set_corner(i, (px + dx, py + dy));
            }
            if r.drag_stopped() {
                self.grab = None;
            }
            let fill = if r.hovered() || r.dragged() {
                egui::Color32::from_rgb(255, 230, 120)
            } else {
                egui::Color32::from_rgb(255, 200, 0)
            };
            painter.circle(pt, 6.0, fill, egui::Stroke::new(1.0, egui::Color32::BLACK));
        }
    }

    /// Rectifies the full-resolution source from the corners, writes the photo (a new file
    /// beside the document, never replacing one) and returns the new document over it.
    pub fn apply(
        &self,
        doc: &Facade,
        doc_path: Option<&Path>,
        state_dir: &Path,
    ) -> anyhow::Result<(Facade, PathBuf)> {
        let request = RectifyRequest::Corners(self.corners);
        let r = service::rectify_pixels(&self.source_path, &self.pixels, &request)?;
        // Beside the document; an untitled one's beside its photo, as `facade rectify` writes
        // it, where the user finds it (in the state folder only when that folder cannot be
        // written).
        let beside = service::rectified_png_beside(doc_path.unwrap_or(&self.source_path));
        let png = match write_new(&beside, &r.png) {
            Ok(png) => png,
            Err(e) if doc_path.is_none() && facade_core::file_error_is_users(e.kind()) => {
                tracing::info!(
                    target: "facade_app::editor",
                    "cannot write the rectified photo beside {} ({e}): writing it to {}",
                    self.source_path.display(),
                    state_dir.display()
                );
                write_new(&state_dir.join("untitled.rectified.png"), &r.png)?
            }
            Err(e) => return Err(e.into()),
        };
        let png = std::path::absolute(&png)?;
        let photo = facade_core::PhotoRef {
            path: png.clone(),
            width_px: r.image.width_px,
            height_px: r.image.height_px,
            content_hash: facade_core::content_hash_of(&r.png),
        };
        let mut from = service::rectified_from(&r, &self.source_path, &png, &request)?;
        from.path = std::path::absolute(&self.source_path)?;
        let mut new_doc = Facade::new(photo, doc.metres_per_px())?;
        new_doc.set_rectified_from(Some(from))?;
        Ok((new_doc, png))
    }
}

/// Writes `bytes` at [`unused_path`] of `base` (its folder made when missing), never over a
/// file; returns the path written.
fn write_new(base: &Path, bytes: &[u8]) -> std::io::Result<PathBuf> {
    let png = unused_path(base);
    if let Some(dir) = png.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir)?;
    }
    facade_core::write_atomic(&png, bytes)?;
    Ok(png)
}

/// `base`, or `STEM-2.png`, `STEM-3.png`, ... : the first that does not exist.
pub(super) fn unused_path(base: &Path) -> PathBuf {
    if !base.exists() {
        return base.to_owned();
    }
    let stem = base
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    (2..)
        .map(|n| base.with_file_name(format!("{stem}-{n}.png")))
        .find(|p| !p.exists())
        .unwrap_or_else(|| base.to_owned())
}

/// `size` scaled to fit `room`, keeping its aspect.
fn fit(size: egui::Vec2, room: egui::Vec2) -> egui::Vec2 {
    let room = egui::vec2(room.x.max(64.0), room.y.clamp(64.0, 420.0));
    let s = (room.x / size.x).min(room.y / size.y);
    size * s
}
