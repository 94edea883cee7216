//! Photo fidelity: how close a head-on render stays to its photo, and whether glass reflects
//! more at a grazing view (`facade bench fidelity DOC`).
//!
//! The head-on view looks straight at the wall through a narrow lens (5 degrees, from far away,
//! so the frame is close to orthographic) framed to the facade exactly, at the photo's aspect;
//! the photo is resized to the frame and both are compared in sRGB (0..1), the mean over
//! channels of the absolute difference. Pixels are told apart by the frame's shape-id layer:
//! glass is every leaf whose material is glass, wall every other leaf. The oblique view turns
//! the camera `oblique_deg` about the vertical, at the facade's mid-height with a lens that frames
//! it whole; its mean glass luma is compared with the head-on one (the reflection must grow
//! with the angle).

use std::collections::HashSet;

use facade_core::{Facade, OrbitCamera, RenderSettings};
use facade_render::{FrameInput, PhotoImage, RenderContext, Renderer, SkySource};

/// What the bench reads back of one frame.
struct Frame {
    color: image::RgbaImage,
    shape_id: Vec<u32>,
}

/// Targets of the issue: the head-on glass and overall differences at the default settings.
pub const GLASS_TARGET: f64 = 0.10;
pub const OVERALL_TARGET: f64 = 0.05;

/// What [`measure`] renders.
#[derive(Clone, Debug)]
pub struct FidelityOptions {
    /// The longer side of the head-on frame, pixels (the photo's aspect is kept).
    pub max_side_px: u32,
    /// The oblique view's angle from the wall normal, degrees.
    pub oblique_deg: f64,
    pub settings: RenderSettings,
}

impl Default for FidelityOptions {
    fn default() -> Self {
        Self {
            max_side_px: 768,
            oblique_deg: 70.0,
            settings: RenderSettings::default(),
        }
    }
}

/// Mean differences (sRGB, 0..1) and pixel counts.
#[derive(Clone, Debug, PartialEq)]
pub struct FidelityReport {
    pub width_px: u32,
    pub height_px: u32,
    pub overall: f64,
    pub wall: f64,
    pub glass: f64,
    pub glass_pixels: usize,
    pub wall_pixels: usize,
    /// Mean Rec. 709 luma (sRGB-encoded values) of the glass pixels head-on, in the photo and in
    /// the oblique view.
    pub glass_luma_head_on: f64,
    pub glass_luma_photo: f64,
    pub glass_luma_oblique: f64,
    pub oblique_glass_pixels: usize,
    /// What the reflection adds to the glass's mean luma, head-on and oblique: the frame with
    /// reflections on minus the same frame with them off (at a grazing view the recess hides
    /// and shades part of the glass, which this difference leaves out).
    pub reflection_head_on: f64,
    pub reflection_oblique: f64,
    /// Times of the two frames (rendered and waited for, the scene already uploaded),
    /// milliseconds.
    pub head_on_ms: f64,
    pub oblique_ms: f64,
    /// The photo, the head-on frame and the oblique frame side by side.
    pub picture: image::RgbImage,
}

impl FidelityReport {
    /// Whether the targets hold: head-on glass and overall under their targets, and the
    /// reflection brightening the glass more at the oblique view than head-on.
    pub fn passes(&self) -> bool {
        self.glass <= GLASS_TARGET
            && self.overall <= OVERALL_TARGET
            && self.reflection_oblique > self.reflection_head_on
    }
}

/// Pixel `i` of `img` in row-major order (black past the end).
fn at(img: &image::RgbaImage, i: usize) -> [u8; 4] {
    let w = img.width().max(1) as usize;
    img.get_pixel_checked((i % w) as u32, (i / w) as u32)
        .map_or([0; 4], |p| p.0)
}

fn luma(p: [u8; 4]) -> f64 {
    (0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])) / 255.0
}

/// The head-on camera: looking along -z at the centre of the wall rectangle, 5 degrees, from
/// the distance at which the facade's height fills the frame.
pub fn head_on_camera(doc: &Facade) -> OrbitCamera {
    let (lo, hi) = doc.bounds_m();
    let fov = 5.0_f64;
    let half_h = (hi.y - lo.y) / 2.0;
    OrbitCamera {
        target_m: facade_render::glam::DVec3::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, 0.0),
        yaw_deg: 0.0,
        pitch_deg: 0.0,
        distance_m: (half_h / (fov.to_radians() / 2.0).tan()).clamp(1e-3, 1e7),
        fov_y_deg: fov,
    }
}

/// Renders `doc` head-on and at `oblique_deg` and measures it against its photo.
pub fn measure(
    ctx: &RenderContext,
    doc: &Facade,
    photo: &PhotoImage,
    options: &FidelityOptions,
) -> anyhow::Result<FidelityReport> {
    let (pw, ph) = photo.rgba.dimensions();
    let scale = f64::from(options.max_side_px.max(16)) / f64::from(pw.max(ph).max(1));
    let scale = scale.min(1.0);
    let w = ((f64::from(pw) * scale).round() as u32).max(2);
    let h = ((f64::from(ph) * scale).round() as u32).max(2);
    let boxes = doc.leaf_boxes();
    let leaves: HashSet<u32> = boxes.iter().map(|l| l.shape.0 as u32).collect();
    let glass: HashSet<u32> = doc.glass_leaves().iter().map(|s| s.0 as u32).collect();
    let no_reflections = RenderSettings {
        reflections: false,
        ..options.settings.clone()
    };
    // One upload for the four frames: they differ only in the camera and the reflections.
    let scene = facade_render::Scene::from_facade_with(doc, &options.settings);
    let to_sun = doc
        .light()
        .direction()
        .map_or(facade_render::glam::Vec3::Y, |d| -d.as_vec3());
    let sky = facade_render::SkyCube::load(&SkySource::Procedural, to_sun)?;
    let mut renderer = Renderer::new(ctx)?;
    let gpu = renderer.upload(ctx, &scene, photo, &sky)?;
    let mut render =
        |camera: &OrbitCamera, settings: &RenderSettings| -> anyhow::Result<(Frame, f64)> {
            let stats = renderer.render(
                ctx,
                &gpu,
                &FrameInput {
                    camera,
                    light: doc.light(),
                    settings,
                    width_px: w,
                    height_px: h,
                    layers: true,
                },
            )?;
            let color = renderer.read_output(ctx)?;
            let shape_id = renderer
                .read_layers(ctx)?
                .map(|l| l.shape_id)
                .unwrap_or_default();
            Ok((Frame { color, shape_id }, stats.wall_ms))
        };
    let head_cam = head_on_camera(doc);
    let (head, head_on_ms) = render(&head_cam, &options.settings)?;
    let (head_matte, _) = render(&head_cam, &no_reflections)?;
    // The oblique view stands off to the side at the facade's mid-height, its lens wide enough
    // to frame the whole facade: the upper windows then mirror the sky, the lower ones the
    // ground, as seen from across a street.
    let mut oblique_cam = OrbitCamera {
        yaw_deg: options.oblique_deg,
        pitch_deg: 0.0,
        fov_y_deg: 30.0,
        ..head_cam.clone()
    };
    let boxes: Vec<_> = boxes.iter().map(|l| (l.min_m, l.max_m)).collect();
    facade_render::camera::focus(&mut oblique_cam, &boxes, f64::from(w) / f64::from(h), 0.02);
    oblique_cam.target_m.z = 0.0;
    let (oblique, oblique_ms) = render(&oblique_cam, &options.settings)?;
    let (oblique_matte, _) = render(&oblique_cam, &no_reflections)?;
    let reference =
        image::imageops::resize(&photo.rgba, w, h, image::imageops::FilterType::Triangle);
    let (head_ids, oblique_ids) = (&head.shape_id, &oblique.shape_id);
    let mut sums = [0.0f64; 3]; // overall, wall, glass
    let mut counts = [0usize; 3];
    let (mut luma_head, mut luma_photo, mut gain_head) = (0.0, 0.0, 0.0);
    for (i, (r, p)) in head.color.pixels().zip(reference.pixels()).enumerate() {
        let id = head_ids.get(i).copied().unwrap_or(0);
        if !leaves.contains(&id) {
            continue;
        }
        let d = (0..3)
            .map(|c| (f64::from(r.0[c]) - f64::from(p.0[c])).abs() / 255.0)
            .sum::<f64>()
            / 3.0;
        let class = if glass.contains(&id) { 2 } else { 1 };
        for k in [0, class] {
            sums[k] += d;
            counts[k] += 1;
        }
        if class == 2 {
            luma_head += luma(r.0);
            luma_photo += luma(p.0);
            gain_head += luma(r.0) - luma(at(&head_matte.color, i));
        }
    }
    let (mut luma_oblique, mut gain_oblique, mut n_oblique) = (0.0, 0.0, 0usize);
    for (i, r) in oblique.color.pixels().enumerate() {
        if oblique_ids.get(i).is_some_and(|id| glass.contains(id)) {
            luma_oblique += luma(r.0);
            gain_oblique += luma(r.0) - luma(at(&oblique_matte.color, i));
            n_oblique += 1;
        }
    }
    let mean = |k: usize| sums[k] / counts[k].max(1) as f64;
    let per = |v: f64, n: usize| v / n.max(1) as f64;
    let mut picture = image::RgbImage::new(3 * w + 16, h);
    for (k, img) in [&reference, &head.color, &oblique.color]
        .into_iter()
        .enumerate()
    {
        let rgb = image::DynamicImage::ImageRgba8(img.clone()).to_rgb8();
        image::imageops::overlay(&mut picture, &rgb, i64::from(k as u32 * (w + 8)), 0);
    }
    Ok(FidelityReport {
        width_px: w,
        height_px: h,
        overall: mean(0),
        wall: mean(1),
        glass: mean(2),
        wall_pixels: counts[1],
        glass_pixels: counts[2],
        glass_luma_head_on: per(luma_head, counts[2]),
        glass_luma_photo: per(luma_photo, counts[2]),
        glass_luma_oblique: per(luma_oblique, n_oblique),
        reflection_head_on: per(gain_head, counts[2]),
        reflection_oblique: per(gain_oblique, n_oblique),
        oblique_glass_pixels: n_oblique,
        head_on_ms,
        oblique_ms,
        picture,
    })
}
