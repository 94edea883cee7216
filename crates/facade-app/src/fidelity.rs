//! Photo fidelity: how close a head-on render stays to its photo, and whether glass reflects
//! more at a grazing view (`facade bench fidelity DOC`).
//!
//! The head-on view looks straight at the wall through a narrow lens (5 degrees, from far away,
//! so the frame is close to orthographic) framed to the facade exactly, at the photo's aspect;
//! the photo is resized to the frame and both are compared in sRGB (0..1), the mean over
//! channels of the absolute difference. Pixels are told apart by the frame's shape-id layer:
//! glass is every leaf whose material is glass, wall every other leaf. The oblique view turns
//! the camera `oblique_deg` about the vertical and looks from the pavement (or the facade's
//! mid-height), as close as frames the wall ([`oblique_camera`]); its mean glass luma is compared
//! with the head-on one (the reflection must grow with the angle). At that angle the reveals of a window's recess are in view and carry the
//! window's shape id, so the oblique glass is the glass leaves' pixels that face the street
//! (the panes).

use std::collections::HashSet;

use facade_core::{Facade, OrbitCamera, RenderSettings};
use facade_render::{FrameInput, PhotoImage, RenderContext, Renderer, SkySource};

/// What the bench reads back of one frame.
struct Frame {
    color: image::RgbaImage,
    shape_id: Vec<u32>,
    /// View normal xyz and depth per pixel (the data layer).
    normal_depth: Vec<[f32; 4]>,
}

/// The largest angle between a pane's world normal and the street (+z), degrees: a window's
/// pane faces the street, the reveals of its recess (which carry its shape id too) do not.
const PANE_DEG: f64 = 25.0;

/// Whether each pixel of `frame`, seen through `camera`, shows a face turned to the street.
fn faces_street(frame: &Frame, camera: &OrbitCamera) -> Vec<bool> {
    let (right, up, back) = facade_render::camera::camera_basis(camera);
    let min_cos = PANE_DEG.to_radians().cos();
    frame
        .normal_depth
        .iter()
        .map(|n| {
            right.z * f64::from(n[0]) + up.z * f64::from(n[1]) + back.z * f64::from(n[2]) > min_cos
        })
        .collect()
}

/// Targets of the issue: the head-on glass and overall differences at the default settings.
pub const GLASS_TARGET: f64 = 0.10;
pub const OVERALL_TARGET: f64 = 0.05;

/// The eye height of the default oblique view: a person standing on the pavement, metres.
pub const STREET_EYE_M: f64 = 1.6;

/// What [`measure`] renders.
#[derive(Clone, Debug)]
pub struct FidelityOptions {
    /// The longer side of the head-on frame, pixels (the photo's aspect is kept).
    pub max_side_px: u32,
    /// The oblique view's angle from the wall normal, degrees.
    pub oblique_deg: f64,
    /// The oblique view's eye height above the facade's foot, metres: a person on the
    /// pavement ([`STREET_EYE_M`]); `None` puts the eye at the facade's mid-height.
    pub oblique_eye_m: Option<f64>,
    pub settings: RenderSettings,
}

impl Default for FidelityOptions {
    fn default() -> Self {
        Self {
            max_side_px: 768,
            oblique_deg: 70.0,
            oblique_eye_m: Some(STREET_EYE_M),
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
    /// the oblique view (there of the panes only, not the reveals).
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
    /// panes brighter at the oblique view than head-on, with the reflection adding more.
    pub fn passes(&self) -> bool {
        self.glass <= GLASS_TARGET
            && self.overall <= OVERALL_TARGET
            && self.glass_luma_oblique > self.glass_luma_head_on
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

/// The oblique camera: turned `yaw_deg` about the vertical from the wall normal, looking at the
/// centre of the wall rectangle from `eye_m` above its foot (the facade's mid-height when
/// `None`, looking level), through a 40-degree lens, as close as lets the wall's four corners
/// fill the frame with a 2 % margin. From the pavement the windows above the eye mirror the
/// sky; from mid-height the lower half mirrors the ground.
pub fn oblique_camera(doc: &Facade, yaw_deg: f64, eye_m: Option<f64>, aspect: f64) -> OrbitCamera {
    use facade_render::glam::DVec3;
    let (lo, hi) = doc.bounds_m();
    let target = DVec3::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, 0.0);
    let corners = [
        DVec3::new(lo.x, lo.y, 0.0),
        DVec3::new(hi.x, lo.y, 0.0),
        DVec3::new(lo.x, hi.y, 0.0),
        DVec3::new(hi.x, hi.y, 0.0),
    ];
    let camera_at = |distance_m: f64| {
        let pitch_deg = eye_m.map_or(0.0, |e| {
            ((lo.y + e - target.y) / distance_m)
                .clamp(-1.0, 1.0)
                .asin()
                .to_degrees()
        });
        OrbitCamera {
            target_m: target,
            yaw_deg,
            pitch_deg,
            distance_m,
            fov_y_deg: 40.0,
        }
    };
    let fits = |distance_m: f64| {
        let cam = camera_at(distance_m);
        let w = 1000u32;
        let h = ((1000.0 / aspect.clamp(1e-3, 1e3)).round() as u32).max(1);
        let view = facade_render::camera::ViewProjection::new(&cam, w, h, (lo, hi), false);
        corners.iter().all(|&p| {
            let n = view.ndc(p);
            view.view_depth_m(p) > 0.0 && n.x.abs() <= 0.98 && n.y.abs() <= 0.98
        })
    };
    // The corners fit from far enough away; bisect (geometrically) for the nearest distance.
    let size = (hi - lo).length().max(1e-3);
    let (mut near, mut far) = (size * 1e-3, size * 1e3);
    if !fits(far) {
        return camera_at(far);
    }
    for _ in 0..60 {
        let mid = (near * far).sqrt();
        if fits(mid) {
            far = mid;
        } else {
            near = mid;
        }
    }
    camera_at(far)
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
            let (shape_id, normal_depth) = renderer
                .read_layers(ctx)?
                .map(|l| (l.shape_id, l.normal_depth))
                .unwrap_or_default();
            Ok((
                Frame {
                    color,
                    shape_id,
                    normal_depth,
                },
                stats.wall_ms,
            ))
        };
    let head_cam = head_on_camera(doc);
    let (head, head_on_ms) = render(&head_cam, &options.settings)?;
    let (head_matte, _) = render(&head_cam, &no_reflections)?;
    let oblique_cam = oblique_camera(
        doc,
        options.oblique_deg,
        options.oblique_eye_m,
        f64::from(w) / f64::from(h),
    );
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
    let panes = faces_street(&oblique, &oblique_cam);
    for (i, r) in oblique.color.pixels().enumerate() {
        let pane = panes.get(i).copied().unwrap_or(false);
        if pane && oblique_ids.get(i).is_some_and(|id| glass.contains(id)) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_oblique_camera_frames_the_wall_tightly_from_the_pavement() {
        let dir = tempfile::tempdir().unwrap();
        let (doc, _) = crate::sample::build(dir.path()).unwrap();
        let (lo, hi) = doc.bounds_m();
        for eye in [Some(STREET_EYE_M), None] {
            let cam = oblique_camera(&doc, 70.0, eye, 0.75);
            let eye_y = cam.eye_m().y;
            match eye {
                Some(e) => assert!((eye_y - (lo.y + e)).abs() < 1e-6, "{eye_y}"),
                None => assert!((eye_y - (lo.y + hi.y) / 2.0).abs() < 1e-6, "{eye_y}"),
            }
            let max_ndc = |c: &OrbitCamera| {
                let view =
                    facade_render::camera::ViewProjection::new(c, 750, 1000, (lo, hi), false);
                [(lo.x, lo.y), (hi.x, lo.y), (lo.x, hi.y), (hi.x, hi.y)]
                    .iter()
                    .map(|&(x, y)| {
                        let n = view.ndc(facade_render::glam::DVec3::new(x, y, 0.0));
                        n.x.abs().max(n.y.abs())
                    })
                    .fold(0.0, f64::max)
            };
            let m = max_ndc(&cam);
            assert!((0.97..=0.98).contains(&m), "{eye:?}: {m}");
        }
    }

    #[test]
    fn the_sample_keeps_its_photo_head_on_and_its_glass_reflects_more_at_70_degrees() {
        let dir = tempfile::tempdir().unwrap();
        let (doc, _) = crate::sample::build(dir.path()).unwrap();
        let photo = PhotoImage::load(&doc, dir.path(), false).unwrap();
        let ctx = RenderContext::new(&facade_render::ContextOptions::default()).unwrap();
        let options = FidelityOptions {
            max_side_px: 320,
            ..FidelityOptions::default()
        };
        let r = measure(&ctx, &doc, &photo, &options).unwrap();
        assert!(
            r.glass_pixels > 1000 && r.oblique_glass_pixels > 100,
            "{r:?}"
        );
        assert!(r.overall <= OVERALL_TARGET, "overall {}", r.overall);
        assert!(r.glass <= GLASS_TARGET, "glass {}", r.glass);
        assert!(
            r.glass_luma_oblique > r.glass_luma_head_on + 0.02,
            "glass luma {} head-on, {} at 70 degrees",
            r.glass_luma_head_on,
            r.glass_luma_oblique
        );
        assert!(r.passes());
        assert!(
            r.reflection_oblique > r.reflection_head_on * 1.5,
            "reflection {} head-on, {} at 70 degrees",
            r.reflection_head_on,
            r.reflection_oblique
        );
    }
}
