//! The AO comparison picture of the sweep: the GPU's AO at the `MEDIUM` preset, the reference,
//! and their difference, side by side (what each panel is, [`AO_COMPARISON_CAPTION`] says).

use image::{Rgb, RgbImage};

use super::AccuracyReport;

/// Above the panels, a white band.
const LABEL_PX: u32 = 8;
/// Panels are scaled up (nearest neighbour) by a whole factor to at least this width.
const MIN_PANEL_WIDTH_PX: u32 = 480;
/// Gain of the difference panel: an error of 1 / `GAIN` is full colour.
pub const ERROR_GAIN: f32 = 4.0;

/// What the three panels of [`ao_comparison_png`] show, left to right.
pub const AO_COMPARISON_CAPTION: &str = "left: SSAO at the medium preset; middle: the ray-traced \
    reference; right: their difference x4 (red where SSAO is lighter, blue where it is darker)";

/// GPU AO | reference AO | difference (red where the GPU is lighter, blue where it is darker,
/// full colour at an error of 1 / [`ERROR_GAIN`]); black where nothing was drawn.
pub fn ao_comparison_png(report: &AccuracyReport) -> RgbImage {
    let (w, h) = (report.size.0.max(1), report.size.1.max(1));
    let scale = MIN_PANEL_WIDTH_PX.div_ceil(w).clamp(1, 16);
    let (pw, ph) = (w * scale, h * scale);
    let mut img = RgbImage::from_pixel(pw * 3 + 16, ph + LABEL_PX, Rgb([255, 255, 255]));
    let grey = |v: f32| {
        if v.is_finite() {
            let g = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
            Rgb([g, g, g])
        } else {
            Rgb([0, 0, 0])
        }
    };
    let diff = |g: f32, r: f32| {
        let d = g - r;
        if !d.is_finite() {
            return Rgb([0, 0, 0]);
        }
        let e = ((d.abs() * ERROR_GAIN).min(1.0) * 255.0).round() as u8;
        let rest = 255 - e;
        if d > 0.0 {
            Rgb([255, rest, rest])
        } else {
            Rgb([rest, rest, 255])
        }
    };
    let at = |v: &[f32], i: usize| v.get(i).copied().unwrap_or(f32::NAN);
    for y in 0..ph {
        for x in 0..pw {
            let i = ((y / scale) * w + x / scale) as usize;
            let (g, r) = (at(&report.ao_gpu, i), at(&report.ao_reference, i));
            // The GPU's AO target holds 1 where nothing was drawn; show that as the reference does.
            img.put_pixel(
                x,
                y + LABEL_PX,
                grey(if r.is_finite() { g } else { f32::NAN }),
            );
            img.put_pixel(x + pw + 8, y + LABEL_PX, grey(r));
            img.put_pixel(x + 2 * (pw + 8), y + LABEL_PX, diff(g, r));
        }
    }
    img
}
