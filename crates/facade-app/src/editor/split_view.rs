//! The 2D split view: the photo with the shape tree drawn over it; zoom (wheel or pinch) and pan
//! (right or middle drag); click selects, Shift/Ctrl-click extends; the split tools add a line at
//! the cursor; split lines are dragged to move them and selected to delete them.

use std::path::Path;

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2};
use facade_core::{Axis, Edit, EditSession, ShapeId, ShapeState};

use super::UiCommand;

/// The active tool of the 2D view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tool {
    #[default]
    Select,
    /// Click adds a vertical split line (a split along x).
    SplitX,
    /// Click adds a horizontal split line (a split along y).
    SplitY,
}

/// View state of the 2D view.
#[derive(Clone, Debug)]
pub struct SplitViewState {
    pub tool: Tool,
    /// Zoom relative to fitting the photo in the view, 0.05..=64.
    pub zoom: f32,
    /// Pan in screen points.
    pub pan: Vec2,
    /// The split line clicked last: (split shape, line index). Delete removes it.
    pub selected_line: Option<(ShapeId, usize)>,
    dragging: Option<(ShapeId, usize)>,
    /// Shapes outlined in green: the tiles of the group suggestion under the pointer.
    pub highlighted: Vec<ShapeId>,
}

impl Default for SplitViewState {
    fn default() -> Self {
        Self {
            tool: Tool::Select,
            zoom: 1.0,
            pan: Vec2::ZERO,
            selected_line: None,
            dragging: None,
            highlighted: Vec::new(),
        }
    }
}

/// The photo as a texture (downscaled to at most [`PhotoTexture::MAX_SIDE`] per side).
pub struct PhotoTexture {
    tex: egui::TextureHandle,
}

impl PhotoTexture {
    /// Largest texture side for the 2D view.
    pub const MAX_SIDE: u32 = 4096;

    /// Decodes the photo; the error names the file.
    pub fn load(ctx: &egui::Context, path: &Path) -> Result<Self, String> {
        let img = image::open(path)
            .map_err(|e| format!("cannot show the photo {}: {e}", path.display()))?;
        let img = if img.width().max(img.height()) > Self::MAX_SIDE {
            img.resize(
                Self::MAX_SIDE,
                Self::MAX_SIDE,
                image::imageops::FilterType::Triangle,
            )
        } else {
            img
        };
        let rgba = img.to_rgba8();
        let size = [rgba.width() as usize, rgba.height() as usize];
        let color = egui::ColorImage::from_rgba_unmultiplied(size, rgba.as_raw());
        Ok(Self {
            tex: ctx.load_texture("photo", color, egui::TextureOptions::LINEAR),
        })
    }
}

pub fn toolbar(ui: &mut egui::Ui, state: &mut SplitViewState) {
    ui.selectable_value(&mut state.tool, Tool::Select, "Select")
        .on_hover_text("V");
    ui.selectable_value(&mut state.tool, Tool::SplitX, "Split X")
        .on_hover_text("X: click adds a vertical line");
    ui.selectable_value(&mut state.tool, Tool::SplitY, "Split Y")
        .on_hover_text("Y: click adds a horizontal line");
    if ui.button("Fit").clicked() {
        state.zoom = 1.0;
        state.pan = Vec2::ZERO;
    }
}

/// The accessibility label of the 2D view.
pub const VIEW_LABEL: &str = "2D split view";

/// Where photo pixel `(x, y)` appears on screen, for a view occupying `view`.
pub fn screen_of_photo(view: Rect, photo_px: Vec2, state: &SplitViewState, x: f64, y: f64) -> Pos2 {
    Mapping::new(view, photo_px, state).screen(x, y)
}

/// Photo-to-screen mapping of the view.
#[derive(Clone, Copy)]
struct Mapping {
    origin: Pos2,
    scale: f32,
}

impl Mapping {
    fn new(view: Rect, photo_px: Vec2, state: &SplitViewState) -> Self {
        let fit = (view.width() / photo_px.x).min(view.height() / photo_px.y) * 0.95;
        let scale = (fit * state.zoom).max(1e-6);
        Self {
            origin: view.center() - photo_px * scale / 2.0 + state.pan,
            scale,
        }
    }
    fn screen(&self, x: f64, y: f64) -> Pos2 {
        self.origin + Vec2::new(x as f32, y as f32) * self.scale
    }
    fn photo(&self, p: Pos2) -> (f64, f64) {
        let v = (p - self.origin) / self.scale;
        (f64::from(v.x), f64::from(v.y))
    }
    fn rect(&self, r: &facade_core::Rect) -> Rect {
        Rect::from_min_max(self.screen(r.x0, r.y0), self.screen(r.x1, r.y1))
    }
}

/// The split line under `pos` (within 5 points), preferring the innermost shape.
fn line_at(session: &EditSession, m: &Mapping, pos: Pos2) -> Option<(ShapeId, usize)> {
    let tree = session.doc().tree();
    let mut best: Option<((ShapeId, usize), f64)> = None;
    for s in tree.shapes() {
        let Some(axis) = s.split_axis() else { continue };
        let Ok(lines) = tree.split_lines(s.id) else {
            continue;
        };
        let r = m.rect(&s.rect);
        for (i, p) in lines.iter().enumerate() {
            let hit = match axis {
                Axis::X => {
                    (m.screen(*p, 0.0).x - pos.x).abs() < 5.0
                        && (r.top()..=r.bottom()).contains(&pos.y)
                }
                Axis::Y => {
                    (m.screen(0.0, *p).y - pos.y).abs() < 5.0
                        && (r.left()..=r.right()).contains(&pos.x)
                }
            };
            if hit && best.is_none_or(|(_, area)| s.rect.area() < area) {
                best = Some(((s.id, i), s.rect.area()));
            }
        }
    }
    best.map(|(l, _)| l)
}

pub fn ui(
    ui: &mut egui::Ui,
    state: &mut SplitViewState,
    session: &EditSession,
    photo: Option<&Result<PhotoTexture, String>>,
    profiles: Option<(&mut super::profiles::Profiles, &Path)>,
    cmds: &mut Vec<UiCommand>,
) {
    let (view, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, VIEW_LABEL));
    let doc = &session.doc();
    let photo_px = Vec2::new(doc.photo().width_px as f32, doc.photo().height_px as f32);
    navigate(ui, state, &response, view, photo_px);
    let m = Mapping::new(view, photo_px, state);
    let pointer = response.hover_pos();
    let hovered_line = state
        .dragging
        .or_else(|| pointer.and_then(|p| line_at(session, &m, p)));
    interact(state, session, &response, &m, hovered_line, cmds);

    let painter = ui.painter_at(view);
    painter.rect_filled(view, 0.0, Color32::from_gray(30));
    let full = m.rect(&facade_core::Rect::new(
        0.0,
        0.0,
        photo_px.x.into(),
        photo_px.y.into(),
    ));
    match photo {
        Some(Ok(p)) => {
            let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
            painter.image(p.tex.id(), full, uv, Color32::WHITE);
        }
        Some(Err(e)) => {
            painter.rect_filled(full, 0.0, Color32::from_gray(90));
            painter.text(
                full.center(),
                egui::Align2::CENTER_CENTER,
                e,
                egui::FontId::default(),
                Color32::WHITE,
            );
        }
        None => {}
    }
    draw_shapes(
        &painter,
        session,
        &m,
        (hovered_line, state.selected_line),
        &state.highlighted,
    );
    if let Some((profiles, photo_path)) = profiles {
        let tree = doc.tree();
        let shape = session
            .selection
            .selected
            .iter()
            .next()
            .copied()
            .unwrap_or(tree.root());
        if let Some(s) = tree.get(shape) {
            match profiles.get(photo_path, shape, s.rect) {
                Ok(p) => {
                    super::profiles::draw(&painter, p, m.rect(&s.rect), |axis, v| match axis {
                        Axis::X => m.screen(v, 0.0).x,
                        Axis::Y => m.screen(0.0, v).y,
                    })
                }
                Err(e) => {
                    painter.text(
                        view.left_top(),
                        egui::Align2::LEFT_TOP,
                        e,
                        egui::FontId::default(),
                        Color32::RED,
                    );
                }
            }
        }
    }
    if let (Some(p), Tool::SplitX | Tool::SplitY) = (pointer, state.tool) {
        let (x, y) = m.photo(p);
        if let Some(leaf) = doc.tree().leaf_at(x, y) {
            let r = m.rect(&doc.tree().get(leaf).expect("leaf").rect);
            let (a, b) = match state.tool {
                Tool::SplitX => (Pos2::new(p.x, r.top()), Pos2::new(p.x, r.bottom())),
                _ => (Pos2::new(r.left(), p.y), Pos2::new(r.right(), p.y)),
            };
            painter.line_segment([a, b], Stroke::new(1.5, Color32::from_rgb(80, 220, 120)));
        }
    }
    if hovered_line.is_some() {
        ui.ctx().set_cursor_icon(egui::CursorIcon::Grab);
    }
}

/// Zoom about the cursor with the wheel or a pinch; pan with a right or middle drag.
fn navigate(
    ui: &egui::Ui,
    state: &mut SplitViewState,
    response: &egui::Response,
    view: Rect,
    photo_px: Vec2,
) {
    if let Some(pos) = response.hover_pos() {
        let (scroll, pinch) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let factor = (scroll * 0.002).exp() * pinch;
        if (factor - 1.0).abs() > 1e-4 {
            let before = Mapping::new(view, photo_px, state);
            let anchor = before.photo(pos);
            state.zoom = (state.zoom * factor).clamp(0.05, 64.0);
            let after = Mapping::new(view, photo_px, state);
            state.pan += pos - after.screen(anchor.0, anchor.1);
        }
    }
    if response.dragged_by(egui::PointerButton::Secondary)
        || response.dragged_by(egui::PointerButton::Middle)
    {
        state.pan += response.drag_delta();
    }
}

fn interact(
    state: &mut SplitViewState,
    session: &EditSession,
    response: &egui::Response,
    m: &Mapping,
    hovered_line: Option<(ShapeId, usize)>,
    cmds: &mut Vec<UiCommand>,
) {
    let tree = session.doc().tree();
    let under = response.hover_pos().and_then(|p| {
        let (x, y) = m.photo(p);
        tree.leaf_at(x, y)
    });
    if under != session.selection.hovered {
        cmds.push(UiCommand::Hover(under));
    }
    if response.drag_started_by(egui::PointerButton::Primary) && state.tool == Tool::Select {
        // The line under the press, not under the pointer now: egui reports a drag once the
        // pointer has moved some pixels (or, on a slow frame, further), by when a normal-speed
        // drag has left the thin line and used to fall through to the shape beside it.
        let press = response.ctx.input(|i| i.pointer.press_origin());
        let pressed_line = press.and_then(|p| line_at(session, m, p));
        state.dragging = pressed_line.or(hovered_line);
        let hovered_line = state.dragging;
        // The dragged line is the selected one: Delete right after the drag removes it.
        if hovered_line.is_some() {
            state.selected_line = hovered_line;
        }
    }
    if let (Some((shape, line)), Some(p)) = (state.dragging, response.interact_pointer_pos())
        && response.dragged_by(egui::PointerButton::Primary)
    {
        let axis = tree
            .get(shape)
            .and_then(facade_core::Shape::split_axis)
            .unwrap_or(Axis::X);
        let (x, y) = m.photo(p);
        let position = (if axis == Axis::X { x } else { y }).round();
        cmds.push(UiCommand::Edit(Edit::MoveSplit {
            shape,
            line,
            position,
        }));
    }
    if response.drag_stopped() && state.dragging.take().is_some() {
        cmds.push(UiCommand::EndGesture);
    }
    if !response.clicked() {
        return;
    }
    let Some(p) = response.interact_pointer_pos() else {
        return;
    };
    let (x, y) = m.photo(p);
    let extend = response
        .ctx
        .input(|i| i.modifiers.shift || i.modifiers.command);
    match (state.tool, under) {
        (Tool::SplitX | Tool::SplitY, Some(leaf)) => {
            let (axis, position) = if state.tool == Tool::SplitX {
                (Axis::X, x.round())
            } else {
                (Axis::Y, y.round())
            };
            cmds.push(UiCommand::Edit(Edit::Split {
                shape: leaf,
                axis,
                positions: vec![position],
            }));
        }
        (Tool::Select, _) if hovered_line.is_some() => state.selected_line = hovered_line,
        (Tool::Select, Some(leaf)) => {
            state.selected_line = None;
            cmds.push(UiCommand::Select {
                shape: leaf,
                extend,
            });
        }
        _ => {
            state.selected_line = None;
            cmds.push(UiCommand::ClearSelection);
        }
    }
}

/// A split line: its split shape and the line's index.
type LineRef = (ShapeId, usize);

fn draw_shapes(
    painter: &egui::Painter,
    session: &EditSession,
    m: &Mapping,
    (hovered_line, selected_line): (Option<LineRef>, Option<LineRef>),
    highlighted: &[ShapeId],
) {
    let doc = &session.doc();
    let highlighted: std::collections::BTreeSet<ShapeId> = highlighted
        .iter()
        .flat_map(|s| doc.tree().leaves_under(*s))
        .collect();
    // Tint the group twins of the selected or hovered shapes, so a group's reach is visible.
    let focus = session
        .selection
        .selected
        .iter()
        .chain(session.selection.hovered.iter());
    let twins: std::collections::BTreeSet<ShapeId> = focus
        .filter_map(|s| doc.group_of(*s))
        .flat_map(|g| g.members.iter().flat_map(|m| doc.tree().leaves_under(*m)))
        .collect();
    for leaf in doc.tree().leaves() {
        let r = m.rect(&leaf.rect);
        match session.selection.state(leaf.id) {
            ShapeState::Selected => {
                painter.rect_filled(r, 0.0, Color32::from_rgba_unmultiplied(60, 140, 255, 90));
            }
            ShapeState::Hovered => {
                painter.rect_stroke(
                    r,
                    0.0,
                    Stroke::new(2.0, Color32::YELLOW),
                    egui::StrokeKind::Inside,
                );
            }
            ShapeState::None if twins.contains(&leaf.id) => {
                painter.rect_filled(r, 0.0, Color32::from_rgba_unmultiplied(255, 160, 40, 40));
            }
            ShapeState::None => {}
        }
        if highlighted.contains(&leaf.id) {
            painter.rect_stroke(
                r.shrink(2.0),
                0.0,
                Stroke::new(3.0, Color32::from_rgb(80, 230, 120)),
                egui::StrokeKind::Inside,
            );
        }
        // Modeled elements stay visible: recessed leaves are outlined, glass in cyan, other
        // recesses (doors) in magenta.
        if let Some(a) = leaf.leaf().filter(|a| a.depth_m < 0.0) {
            let glass = doc
                .material(a.material)
                .is_some_and(facade_core::Material::is_glass);
            let color = if glass {
                Color32::from_rgb(60, 220, 255)
            } else {
                Color32::from_rgb(240, 80, 200)
            };
            painter.rect_stroke(
                r.shrink(1.0),
                0.0,
                Stroke::new(1.5, color),
                egui::StrokeKind::Inside,
            );
        }
    }
    // A selected split node (a floor, the root) has no leaf of its own to tint: its outline
    // shows what is selected.
    for id in &session.selection.selected {
        if let Some(s) = doc.tree().get(*id).filter(|s| s.split_axis().is_some()) {
            painter.rect_stroke(
                m.rect(&s.rect),
                0.0,
                Stroke::new(3.0, Color32::from_rgb(60, 140, 255)),
                egui::StrokeKind::Inside,
            );
        }
    }
    for s in doc.tree().shapes() {
        let Some(axis) = s.split_axis() else { continue };
        let Ok(lines) = doc.tree().split_lines(s.id) else {
            continue;
        };
        let r = m.rect(&s.rect);
        for (i, p) in lines.iter().enumerate() {
            let (a, b) = match axis {
                Axis::X => (
                    Pos2::new(m.screen(*p, 0.0).x, r.top()),
                    Pos2::new(m.screen(*p, 0.0).x, r.bottom()),
                ),
                Axis::Y => (
                    Pos2::new(r.left(), m.screen(0.0, *p).y),
                    Pos2::new(r.right(), m.screen(0.0, *p).y),
                ),
            };
            let (width, color) = if selected_line == Some((s.id, i)) {
                (3.0, Color32::from_rgb(255, 70, 70))
            } else if hovered_line == Some((s.id, i)) {
                (3.0, Color32::from_rgb(255, 170, 0))
            } else {
                (1.0, Color32::WHITE)
            };
            painter.line_segment(
                [a, b],
                Stroke::new(width + 1.5, Color32::from_black_alpha(140)),
            );
            painter.line_segment([a, b], Stroke::new(width, color));
        }
    }
    let root = doc.tree().get(doc.tree().root()).expect("root");
    painter.rect_stroke(
        m.rect(&root.rect),
        0.0,
        Stroke::new(1.0, Color32::WHITE),
        egui::StrokeKind::Outside,
    );
}
