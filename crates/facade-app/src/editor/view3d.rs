//! The 3D view: the facade-render passes drawn into a texture on egui's own wgpu device and shown
//! as an image (no copy of the renderer here). Orbit with a left drag, pan with a right or
//! middle drag, zoom with the wheel or a pinch; a click picks a shape by ray. F focuses the
//! selection with a short camera animation while the other shapes fade; Esc returns.
//! A frame is rendered only when the scene, the camera, the settings or the size changed.

use std::collections::BTreeSet;
use std::path::Path;
use std::time::Instant;

use facade_core::{EditSession, Facade, OrbitCamera, Ray, Revisions, ShapeId};
use facade_render::glam::DVec3;
use facade_render::{
    FrameStats, LiveRequest, LiveScene, PhotoImage, RenderContext, Renderer, Scene,
};

use super::UiCommand;

/// Opacity of the shapes outside the focus.
pub const FADED_OPACITY: f64 = 0.2;
/// Length of the focus animation, seconds.
pub const FOCUS_ANIMATION_S: f32 = 0.35;

struct Gpu {
    ctx: RenderContext,
    renderer: Renderer,
    egui: std::sync::Arc<egui::mutex::RwLock<eframe::egui_wgpu::Renderer>>,
    /// The scene on the GPU; each part is uploaded again only when its revision moves.
    live: LiveScene,
    texture: Option<egui::TextureId>,
}

struct Animation {
    from: OrbitCamera,
    to: OrbitCamera,
    start: Instant,
}

/// State of the 3D view.
#[derive(Default)]
pub struct View3d {
    pub camera: Option<OrbitCamera>,
    /// The shapes in focus, and the camera to return to.
    pub focus: Option<(BTreeSet<ShapeId>, OrbitCamera)>,
    animation: Option<Animation>,
    gpu: Option<Result<Gpu, String>>,
    pub last_stats: Option<FrameStats>,
    /// A document shown instead of the edited one, with its photo and its revisions (the
    /// Resize preview).
    preview: Option<(Facade, PhotoImage, Revisions)>,
    /// The screen segments of the last frame's selection outline (the selected leaves' front
    /// faces, and where they meet the wall), in points.
    pub selection_outline: Vec<[egui::Pos2; 2]>,
    /// The scale (metres per pixel) the cameras above are for: a new scale (Auto model, the
    /// scale field, an undo) scales them with the facade, as the document's own camera is.
    scale: Option<f64>,
}

fn init_gpu(frame: &eframe::Frame) -> Result<Gpu, String> {
    let rs = frame
        .wgpu_render_state()
        .ok_or("the window has no wgpu device (the 3D view needs the wgpu renderer)")?;
    let info = rs.adapter.get_info();
    let ctx = RenderContext {
        instance: rs.instance.clone(),
        adapter: rs.adapter.clone(),
        device: rs.device.clone(),
        queue: rs.queue.clone(),
        info,
        // egui's device was created without timestamp queries: passes are timed on the CPU.
        timestamps: false,
    };
    let mut renderer = Renderer::new(&ctx).map_err(|e| e.to_string())?;
    // The UI thread never waits for the GPU: a frame is one submission, timed when done.
    renderer.set_blocking(false);
    tracing::info!(target: "facade_app::view3d", "3D view on {}", ctx.describe());
    Ok(Gpu {
        ctx,
        renderer,
        egui: rs.renderer.clone(),
        live: LiveScene::default(),
        texture: None,
    })
}

impl View3d {
    /// Focuses the selection (F): animate to fit it, fade the rest.
    pub fn focus_on(&mut self, doc: &Facade, shapes: &BTreeSet<ShapeId>, aspect: f64) {
        let Some(cam) = self.camera.clone() else {
            return;
        };
        let boxes: Vec<(DVec3, DVec3)> = doc
            .leaf_boxes()
            .into_iter()
            .filter(|b| {
                shapes
                    .iter()
                    .any(|s| doc.tree().is_ancestor_or_self(*s, b.shape))
            })
            .map(|b| (b.min_m, b.max_m))
            .collect();
        if boxes.is_empty() {
            return;
        }
        let mut to = cam.clone();
        facade_render::camera::focus(&mut to, &boxes, aspect, 0.25);
        let back = self.focus.take().map_or(cam.clone(), |(_, b)| b);
        self.focus = Some((shapes.clone(), back));
        self.animation = Some(Animation {
            from: cam,
            to,
            start: Instant::now(),
        });
    }

    /// Scales the view's cameras with the facade when the document's scale changed since they
    /// were set (they stayed on the old facade: after Auto model's scale the view showed a
    /// corner of the ground floor).
    fn follow_scale(&mut self, metres_per_px: f64) {
        if let Some(old) = self.scale.replace(metres_per_px)
            && old != metres_per_px
        {
            let k = metres_per_px / old;
            if let Some(c) = &mut self.camera {
                c.scale_with_facade(k);
            }
            if let Some((_, back)) = &mut self.focus {
                back.scale_with_facade(k);
            }
            if let Some(a) = &mut self.animation {
                a.from.scale_with_facade(k);
                a.to.scale_with_facade(k);
            }
        }
    }

    /// Forgets the camera, focus, photo and scene of the previous document (keeps the GPU).
    pub fn reset_document(&mut self) {
        self.camera = None;
        self.focus = None;
        self.animation = None;
        self.scale = None;
        if let Some(Ok(gpu)) = &mut self.gpu {
            gpu.live.reset();
        }
    }

    /// Shows `preview` (a document and its photo, never edited) instead of the edited document,
    /// or the edited document again with `None`.
    pub fn set_preview(&mut self, preview: Option<(Facade, PhotoImage)>) {
        self.preview = preview.map(|(doc, photo)| (doc, photo, Revisions::fresh()));
        self.reset_document();
    }

    /// The GPU time of the last finished frame (frames are not waited for).
    pub fn last_gpu_ms(&self) -> Option<f64> {
        match &self.gpu {
            Some(Ok(gpu)) => gpu.renderer.last_gpu_ms(),
            _ => None,
        }
    }

    /// Whether a preview is shown.
    pub fn has_preview(&self) -> bool {
        self.preview.is_some()
    }

    /// Leaves focus (Esc): animate back to the camera before focusing.
    pub fn leave_focus(&mut self) {
        if let (Some((_, back)), Some(cam)) = (self.focus.take(), self.camera.clone()) {
            self.animation = Some(Animation {
                from: cam,
                to: back,
                start: Instant::now(),
            });
        }
    }

    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        frame: &eframe::Frame,
        session: &EditSession,
        doc_path: &Path,
        cmds: &mut Vec<UiCommand>,
    ) {
        let scale = self
            .preview
            .as_ref()
            .map_or(session.doc(), |(d, _, _)| d)
            .metres_per_px();
        self.follow_scale(scale);
        let doc = self.preview.as_ref().map_or(session.doc(), |(d, _, _)| d);
        let revisions = self
            .preview
            .as_ref()
            .map_or(session.revisions(), |(_, _, r)| *r);
        let (rect, response) =
            ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, VIEW_3D_LABEL));
        let camera = self.camera.get_or_insert_with(|| {
            // Start from the document's camera, fitted so the whole facade is in view.
            let mut cam = doc.camera().clone();
            let boxes: Vec<(DVec3, DVec3)> = doc
                .leaf_boxes()
                .iter()
                .map(|b| (b.min_m, b.max_m))
                .collect();
            let aspect = f64::from(rect.width() / rect.height().max(1.0));
            facade_render::camera::focus(&mut cam, &boxes, aspect, 0.05);
            cam
        });
        navigate(ui, &response, camera, rect);
        if let Some(a) = &self.animation {
            let t = (a.start.elapsed().as_secs_f32() / FOCUS_ANIMATION_S).min(1.0);
            *camera = lerp_camera(&a.from, &a.to, f64::from(smooth(t)));
            if t >= 1.0 {
                self.animation = None;
            } else {
                ui.ctx().request_repaint();
            }
        }
        let gpu = match self.gpu.get_or_insert_with(|| init_gpu(frame)) {
            Ok(g) => g,
            Err(e) => {
                ui.put(rect, egui::Label::new(format!("3D view unavailable: {e}")));
                return;
            }
        };
        let ppp = ui.ctx().pixels_per_point();
        let size = (
            (rect.width() * ppp).round().max(1.0) as u32,
            (rect.height() * ppp).round().max(1.0) as u32,
        );
        let camera = camera.clone();
        let focus = self.focus.as_ref().map(|(s, _)| s.clone());
        let preview_photo = self.preview.as_ref().map(|(_, p, _)| p);
        let shown = Shown {
            doc,
            revisions,
            doc_path,
            preview_photo,
            focus,
        };
        match draw(gpu, &shown, &camera, size) {
            Ok(Some(stats)) => self.last_stats = Some(stats),
            Ok(None) => {}
            Err(e) => {
                ui.put(rect, egui::Label::new(format!("3D view: {e}")));
                return;
            }
        }
        if let Some(tex) = gpu.texture {
            let uv = egui::Rect::from_min_max(egui::Pos2::ZERO, egui::pos2(1.0, 1.0));
            ui.painter_at(rect)
                .image(tex, rect, uv, egui::Color32::WHITE);
        }
        self.selection_outline = match (gpu.renderer.last_view(), self.preview.is_none()) {
            (Some(v), true) => selection_segments(doc, session, v, rect),
            _ => Vec::new(),
        };
        let painter = ui.painter_at(rect);
        for seg in &self.selection_outline {
            painter.line_segment(
                *seg,
                egui::Stroke::new(3.5, egui::Color32::from_black_alpha(150)),
            );
            painter.line_segment(
                *seg,
                egui::Stroke::new(2.0, egui::Color32::from_rgb(90, 170, 255)),
            );
        }
        if response.clicked()
            && self.preview.is_none()
            && let Some(pos) = response.interact_pointer_pos()
        {
            let hit = gpu.renderer.last_view().and_then(|v| {
                let ndc_x = f64::from((pos.x - rect.left()) / rect.width() * 2.0 - 1.0);
                let ndc_y = f64::from(1.0 - (pos.y - rect.top()) / rect.height() * 2.0);
                let near = v
                    .world_from_clip
                    .project_point3(DVec3::new(ndc_x, ndc_y, 1.0));
                let mid = v
                    .world_from_clip
                    .project_point3(DVec3::new(ndc_x, ndc_y, 0.5));
                doc.pick(&Ray {
                    origin_m: v.eye_m,
                    dir: (mid - near).normalize_or_zero(),
                })
            });
            let extend = ui.input(|i| i.modifiers.shift || i.modifiers.command);
            cmds.push(match hit {
                Some(h) => UiCommand::Select {
                    shape: h.shape,
                    extend,
                },
                None => UiCommand::ClearSelection,
            });
        }
    }
}

/// The outline of the selected leaves as seen through `view` in `rect`: each leaf's front face,
/// and for a leaf off the wall also its rectangle on the wall and the four edges between. Edges
/// with an end behind the eye are left out.
fn selection_segments(
    doc: &Facade,
    session: &EditSession,
    view: &facade_render::camera::ViewProjection,
    rect: egui::Rect,
) -> Vec<[egui::Pos2; 2]> {
    let selected: BTreeSet<ShapeId> = session
        .selection
        .selected
        .iter()
        .flat_map(|s| doc.tree().leaves_under(*s))
        .collect();
    if selected.is_empty() {
        return Vec::new();
    }
    let screen = |p: DVec3| -> Option<egui::Pos2> {
        let c = view.clip_from_world * p.extend(1.0);
        (c.w > 1e-9).then(|| {
            let (x, y) = (c.x / c.w, c.y / c.w);
            egui::pos2(
                rect.left() + ((x + 1.0) / 2.0) as f32 * rect.width(),
                rect.top() + ((1.0 - y) / 2.0) as f32 * rect.height(),
            )
        })
    };
    let mut out = Vec::new();
    for leaf in doc
        .leaf_boxes()
        .iter()
        .filter(|l| selected.contains(&l.shape))
    {
        let (lo, hi) = (leaf.min_m, leaf.max_m);
        let corners = |z: f64| {
            [
                DVec3::new(lo.x, lo.y, z),
                DVec3::new(hi.x, lo.y, z),
                DVec3::new(hi.x, hi.y, z),
                DVec3::new(lo.x, hi.y, z),
            ]
        };
        let front = corners(leaf.depth_m);
        let mut edges: Vec<[DVec3; 2]> = (0..4).map(|i| [front[i], front[(i + 1) % 4]]).collect();
        if leaf.depth_m != 0.0 {
            let wall = corners(0.0);
            edges.extend((0..4).map(|i| [wall[i], wall[(i + 1) % 4]]));
            edges.extend((0..4).map(|i| [wall[i], front[i]]));
        }
        out.extend(
            edges
                .into_iter()
                .filter_map(|[a, b]| Some([screen(a)?, screen(b)?])),
        );
    }
    out
}

/// The accessibility label of the 3D view.
pub const VIEW_3D_LABEL: &str = "3D view";

/// What the 3D view shows.
struct Shown<'a> {
    doc: &'a Facade,
    revisions: Revisions,
    doc_path: &'a Path,
    preview_photo: Option<&'a PhotoImage>,
    focus: Option<BTreeSet<ShapeId>>,
}

/// Uploads what changed and renders a frame when something it shows changed (without waiting
/// for the GPU); returns the frame's stats.
fn draw(
    gpu: &mut Gpu,
    shown: &Shown<'_>,
    camera: &OrbitCamera,
    size: (u32, u32),
) -> Result<Option<FrameStats>, String> {
    let doc = shown.doc;
    let focus_key = shown.focus.as_ref().map_or(0, |f| {
        use std::hash::{Hash as _, Hasher as _};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        f.hash(&mut h);
        h.finish() | 1
    });
    let scene =
        || Scene::from_facade_with(&faded(doc, shown.focus.as_ref()), doc.render_settings());
    let photo = || match shown.preview_photo {
        Some(p) => Ok(PhotoImage::from_rgba(p.rgba.clone())),
        None => PhotoImage::load(doc, shown.doc_path, true),
    };
    let frame = gpu
        .live
        .frame(
            &gpu.ctx,
            &mut gpu.renderer,
            &LiveRequest {
                revisions: shown.revisions,
                shown: focus_key,
                light: doc.light(),
                settings: doc.render_settings(),
                camera,
                width_px: size.0,
                height_px: size.1,
                scene: &scene,
                photo: &photo,
            },
        )
        .map_err(|e| e.to_string())?;
    for w in &frame.warnings {
        tracing::warn!(target: "facade_app::view3d", "{w}");
    }
    let Some(stats) = frame.stats else {
        return Ok(None);
    };
    let texture = gpu
        .renderer
        .output()
        .ok_or("the renderer produced no output")?;
    let view = texture.create_view(&Default::default());
    let mut egui = gpu.egui.write();
    match gpu.texture {
        Some(id) => {
            egui.update_egui_texture_from_wgpu_texture(&gpu.ctx.device, &view, wgpu_filter(), id)
        }
        None => {
            gpu.texture = Some(egui.register_native_texture(&gpu.ctx.device, &view, wgpu_filter()))
        }
    }
    Ok(Some(stats))
}

fn wgpu_filter() -> eframe::wgpu::FilterMode {
    eframe::wgpu::FilterMode::Linear
}

/// `doc` with every leaf outside `focus` faded (for display only; never saved).
fn faded(doc: &Facade, focus: Option<&BTreeSet<ShapeId>>) -> Facade {
    let Some(focus) = focus else {
        return doc.clone();
    };
    let mut shown = doc.clone();
    let others: Vec<ShapeId> = doc
        .tree()
        .leaves()
        .filter(|l| {
            !focus
                .iter()
                .any(|f| doc.tree().is_ancestor_or_self(*f, l.id))
        })
        .map(|l| l.id)
        .collect();
    // Groups would spread the fade to the focused twins: fade on an ungrouped copy.
    for g in doc.groups() {
        let _ = shown.dissolve_group(g.id);
    }
    let _ = shown.set_opacity(&others, FADED_OPACITY);
    shown
}

fn navigate(ui: &egui::Ui, response: &egui::Response, camera: &mut OrbitCamera, rect: egui::Rect) {
    let d = response.drag_delta();
    if response.dragged_by(egui::PointerButton::Primary) {
        facade_render::camera::orbit(camera, f64::from(-d.x) * 0.3, f64::from(d.y) * 0.3);
    }
    if response.dragged_by(egui::PointerButton::Secondary)
        || response.dragged_by(egui::PointerButton::Middle)
    {
        facade_render::camera::pan(
            camera,
            f64::from(d.x),
            f64::from(d.y),
            f64::from(rect.height()),
        );
    }
    if response.hovered() {
        let (scroll, pinch) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let factor = f64::from((-scroll * 0.002).exp() / pinch.max(1e-3));
        if (factor - 1.0).abs() > 1e-6 {
            facade_render::camera::zoom(camera, factor);
        }
    }
}

fn smooth(t: f32) -> f32 {
    t * t * (3.0 - 2.0 * t)
}

fn lerp_camera(a: &OrbitCamera, b: &OrbitCamera, t: f64) -> OrbitCamera {
    let mut yaw = b.yaw_deg - a.yaw_deg;
    yaw -= 360.0 * (yaw / 360.0).round();
    OrbitCamera {
        target_m: a.target_m.lerp(b.target_m, t),
        yaw_deg: a.yaw_deg + yaw * t,
        pitch_deg: a.pitch_deg + (b.pitch_deg - a.pitch_deg) * t,
        distance_m: a.distance_m * (b.distance_m / a.distance_m).powf(t),
        fov_y_deg: a.fov_y_deg + (b.fov_y_deg - a.fov_y_deg) * t,
    }
}
