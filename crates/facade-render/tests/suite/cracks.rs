//! No cracks where shapes meet at T-junctions: a flat facade whose rows are split into columns
//! that do not line up (every row boundary is a long edge with the next row's corners on it)
//! rendered from many poses with no sky, ground or lighting passes. Nothing of the plain
//! background may show inside the facade's outline.

use facade_core::{Axis, Facade, OrbitCamera, RenderSettings};
use facade_render::{FrameInput, Renderer, Scene, SkyCube};
use glam::{DVec2, DVec3, DVec4};

use crate::common;

/// Rows of the flat test facade, each split into columns at offsets that differ per row.
fn misaligned_grid() -> Facade {
    let mut doc = common::flat_doc();
    let root = doc.tree().root();
    let rows = doc
        .split(root, Axis::Y, &[7.0, 13.0, 22.0, 29.0, 37.0, 41.0])
        .expect("rows");
    for (i, row) in rows.iter().enumerate() {
        let offset = 3.0 + 2.0 * i as f64;
        let cuts: Vec<f64> = (0..5).map(|k| offset + 9.7 * k as f64).collect();
        let cells = doc.split(*row, Axis::X, &cuts).expect("columns");
        if i % 2 == 1 {
            let recessed: Vec<_> = cells.iter().copied().skip(1).step_by(2).collect();
            doc.set_depth(&recessed, -0.3).expect("recess");
        }
    }
    doc
}

/// Whether `p` lies inside the convex screen polygon `corners` by at least `margin` pixels.
fn inside(p: DVec2, corners: &[DVec2; 4], margin: f64) -> bool {
    let signed = |a: DVec2, b: DVec2| {
        let e = b - a;
        (e.x * (p.y - a.y) - e.y * (p.x - a.x)) / e.length()
    };
    let d: Vec<f64> = (0..4)
        .map(|i| signed(corners[i], corners[(i + 1) % 4]))
        .collect();
    d.iter().all(|&v| v > margin) || d.iter().all(|&v| v < -margin)
}

#[test]
fn t_junctions_show_no_background_through_the_wall() {
    let doc = misaligned_grid();
    let mut settings = RenderSettings::default();
    (settings.sky, settings.ground, settings.reflections) = (false, false, false);
    (settings.ssao.enabled, settings.shadows.enabled) = (false, false);
    let backend = common::test_backends()[0];
    let ctx = common::context(backend);
    let mut renderer = Renderer::new(ctx).expect("renderer");
    let scene = Scene::from_facade_with(&doc, &settings);
    let gpu = renderer
        .upload(
            ctx,
            &scene,
            &common::photo_image(),
            &SkyCube::procedural(glam::Vec3::Y),
        )
        .expect("upload");
    let (lo, hi) = doc.bounds_m();
    let wall = [
        DVec3::new(lo.x, lo.y, 0.0),
        DVec3::new(hi.x, lo.y, 0.0),
        DVec3::new(hi.x, hi.y, 0.0),
        DVec3::new(lo.x, hi.y, 0.0),
    ];
    let mut cracks = Vec::new();
    let mut checked = 0usize;
    for (w, h) in [(320u32, 180u32), (331, 197), (640, 360)] {
        for yaw in [-50.0, -33.0, -17.0, 0.0, 11.0, 29.0, 47.0] {
            for pitch in [-8.0, 0.0, 13.0, 27.0] {
                let mut cam = OrbitCamera {
                    yaw_deg: yaw,
                    pitch_deg: pitch,
                    ..doc.camera().clone()
                };
                facade_render::camera::focus(
                    &mut cam,
                    &[(lo, hi)],
                    f64::from(w) / f64::from(h),
                    0.05,
                );
                let input = FrameInput {
                    camera: &cam,
                    light: doc.light(),
                    settings: &settings,
                    width_px: w,
                    height_px: h,
                    layers: false,
                };
                renderer.render(ctx, &gpu, &input).expect("render");
                let view = renderer.last_view().expect("view");
                let corners = wall.map(|c| {
                    let q = view.clip_from_world * DVec4::from((c, 1.0));
                    DVec2::new(
                        (q.x / q.w + 1.0) * 0.5 * f64::from(w),
                        (1.0 - q.y / q.w) * 0.5 * f64::from(h),
                    )
                });
                let image = renderer.read_output(ctx).expect("read");
                // The framing leaves a margin, so the corner shows the background.
                let background = image.get_pixel(0, 0).0;
                for (x, y, p) in image.enumerate_pixels() {
                    let centre = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                    if !inside(centre, &corners, 2.0) {
                        continue;
                    }
                    checked += 1;
                    if p.0 == background {
                        cracks.push((w, h, yaw, pitch, x, y));
                    }
                }
            }
        }
    }
    assert!(checked > 100_000, "only {checked} pixels inside the wall");
    assert!(
        cracks.is_empty(),
        "{} background pixels inside the wall, first {:?}",
        cracks.len(),
        &cracks[..cracks.len().min(5)]
    );
}
