//! Projection profiles drawn along the edges of the 2D view, on demand: the line evidence of the
//! selected shape (or the whole photo) along x above it and along y to its left, with the
//! detected split lines marked.

use std::sync::Arc;

use egui::{Color32, Pos2, Rect, Stroke};
use facade_core::{Axis, ShapeId};
use facade_split::{AxisSplits, Luma, Params, Region};

/// Cached profiles of one shape.
pub struct ShapeProfiles {
    key: (ShapeId, [f64; 4]),
    pub x: AxisSplits,
    pub y: AxisSplits,
}

/// The profiles state of the editor.
#[derive(Default)]
pub struct Profiles {
    pub show: bool,
    luma: Option<Result<Arc<Luma>, String>>,
    cached: Option<ShapeProfiles>,
}

impl Profiles {
    /// The profiles of `shape`, computed when it or its rectangle changed.
    pub fn get(
        &mut self,
        photo: &std::path::Path,
        shape: ShapeId,
        rect: facade_core::Rect,
    ) -> Result<&ShapeProfiles, String> {
        let luma = self
            .luma
            .get_or_insert_with(|| {
                crate::service::read_luma(photo)
                    .map(Arc::new)
                    .map_err(|e| format!("{e:#}"))
            })
            .clone()?;
        let key = (shape, <[f64; 4]>::from(rect));
        if self.cached.as_ref().is_none_or(|c| c.key != key) {
            let image = luma.view();
            let region = Region::from_rect(rect, image.width_px(), image.height_px());
            let params = Params::default();
            let x = facade_split::detect_axis(image, region, Axis::X, &params)
                .map_err(|e| e.to_string())?;
            let y = facade_split::detect_axis(image, region, Axis::Y, &params)
                .map_err(|e| e.to_string())?;
            self.cached = Some(ShapeProfiles { key, x, y });
        }
        Ok(self.cached.as_ref().expect("computed above"))
    }

    /// Forgets the photo (after opening another document).
    pub fn reset(&mut self) {
        self.luma = None;
        self.cached = None;
    }
}

/// Draws `p` along the top (x) and left (y) edges of `shape_rect` (screen), `to_screen` mapping
/// photo coordinates along the axis to screen coordinates.
pub fn draw(
    painter: &egui::Painter,
    p: &ShapeProfiles,
    shape_rect: Rect,
    to_screen: impl Fn(Axis, f64) -> f32,
) {
    const BAND: f32 = 36.0;
    let color = Color32::from_rgb(120, 230, 255);
    for (axis, splits) in [(Axis::X, &p.x), (Axis::Y, &p.y)] {
        let prof = &splits.profile;
        let max = prof.values.iter().copied().fold(1e-6f32, f32::max);
        let points: Vec<Pos2> = prof
            .values
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let s = to_screen(axis, prof.start_px + i as f64 * prof.step_px);
                let h = (v / max).clamp(0.0, 1.0) * BAND;
                match axis {
                    Axis::X => Pos2::new(s, shape_rect.top() - 2.0 - h),
                    Axis::Y => Pos2::new(shape_rect.left() - 2.0 - h, s),
                }
            })
            .collect();
        painter.add(egui::Shape::line(points, Stroke::new(1.0, color)));
        for sp in &splits.splits {
            let s = to_screen(axis, sp.position_px);
            let (a, b) = match axis {
                Axis::X => (
                    Pos2::new(s, shape_rect.top() - BAND - 2.0),
                    Pos2::new(s, shape_rect.top()),
                ),
                Axis::Y => (
                    Pos2::new(shape_rect.left() - BAND - 2.0, s),
                    Pos2::new(shape_rect.left(), s),
                ),
            };
            painter.line_segment([a, b], Stroke::new(1.0, Color32::from_rgb(255, 120, 200)));
        }
    }
}
