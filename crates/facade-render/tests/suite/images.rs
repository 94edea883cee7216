//! Offscreen image tests on software adapters (lavapipe through Vulkan, llvmpipe through GL),
//! compared with the reference PNGs in tests/references/.
//!
//! Threshold for every image here: at most 1 % of the pixels may differ from the reference by
//! more than 16 levels (of 255) in any channel. lavapipe and llvmpipe (Mesa 22.3) agree to 1 level
//! except for 0.07 % of wireframe pixels (line rasterization); the slack absorbs other adapters
//! and driver versions.
//!
//! `FACADE_UPDATE_REFERENCES=1` rewrites the references from the first backend's images.
//! Each run writes what it rendered to `$CARGO_TARGET_TMPDIR/facade-render-images/`.
//! `FACADE_TEST_BACKENDS` picks the backends (default `vulkan,gl`); a missing one fails the test.

use facade_core::{Facade, OrbitCamera, RenderSettings};
use facade_render::{OffscreenRequest, PassKind, SkySource, render_offscreen};

use crate::common;

const WIDTH: u32 = 128;
const HEIGHT: u32 = 96;
const TOLERANCE: u8 = 16;
const MAX_SHARE: f64 = 0.01;

fn camera(doc: &Facade, yaw_deg: f64, pitch_deg: f64) -> OrbitCamera {
    let mut cam = OrbitCamera {
        yaw_deg,
        pitch_deg,
        fov_y_deg: 45.0,
        ..Default::default()
    };
    let boxes: Vec<_> = doc
        .leaf_boxes()
        .iter()
        .map(|b| (b.min_m, b.max_m))
        .collect();
    facade_render::camera::focus(&mut cam, &boxes, f64::from(WIDTH) / f64::from(HEIGHT), 0.05);
    cam
}

/// Renders on every test backend and compares with `tests/references/{name}.png`.
fn check(
    name: &str,
    doc: &Facade,
    cam: &OrbitCamera,
    settings: &RenderSettings,
    expect_passes: &[PassKind],
) {
    let photo = common::photo_image();
    let out_dir =
        std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("facade-render-images");
    std::fs::create_dir_all(&out_dir).expect("output dir");
    let reference_path = common::references_dir().join(format!("{name}.png"));
    let update = std::env::var_os("FACADE_UPDATE_REFERENCES").is_some();
    for (i, backend) in common::test_backends().into_iter().enumerate() {
        let ctx = common::context(backend);
        let req = OffscreenRequest {
            doc,
            photo: &photo,
            camera: cam,
            settings,
            sky: &SkySource::Procedural,
            width_px: WIDTH,
            height_px: HEIGHT,
            layers: false,
        };
        let frame = render_offscreen(ctx, &req)
            .unwrap_or_else(|e| panic!("{name} on {}: {e}", ctx.describe()));
        assert_eq!(frame.stats.ran(), expect_passes, "{name}: passes that ran");
        assert!(
            frame
                .stats
                .passes
                .iter()
                .all(|p| p.ms.is_finite() && p.ms >= 0.0),
            "pass times {:?}",
            frame.stats
        );
        assert!(frame.stats.wall_ms > 0.0);
        let actual_path = out_dir.join(format!("{name}-{backend:?}.png").to_lowercase());
        frame.color.save(&actual_path).expect("save actual");
        if update && i == 0 {
            frame.color.save(&reference_path).expect("save reference");
        }
        let reference = image::open(&reference_path)
            .unwrap_or_else(|e| {
                panic!(
                    "{}: {e}; run with FACADE_UPDATE_REFERENCES=1 to make it",
                    reference_path.display()
                )
            })
            .to_rgba8();
        let (share, worst) = common::differing_share(&frame.color, &reference, TOLERANCE);
        assert!(
            share <= MAX_SHARE,
            "{name} on {}: {:.2} % of pixels differ by more than {TOLERANCE} (worst {worst}); see {}",
            ctx.describe(),
            share * 100.0,
            actual_path.display()
        );
    }
}

fn plain_settings() -> RenderSettings {
    RenderSettings {
        wireframe: false,
        ..RenderSettings::default()
    }
}

#[test]
fn single_box() {
    let doc = common::single_box();
    let cam = camera(&doc, 35.0, 20.0);
    check(
        "single_box",
        &doc,
        &cam,
        &plain_settings(),
        &[
            PassKind::SHADOW,
            PassKind::GBUFFER,
            PassKind::SSAO,
            PassKind::BLUR,
            PassKind::SKY,
            PassKind::COMPOSE,
            PassKind::TONEMAP,
        ],
    );
}

#[test]
fn recessed_window_grid() {
    let (doc, _) = common::window_grid(-0.6);
    let cam = camera(&doc, -30.0, 15.0);
    check(
        "window_grid",
        &doc,
        &cam,
        &plain_settings(),
        &[
            PassKind::SHADOW,
            PassKind::GBUFFER,
            PassKind::SSAO,
            PassKind::BLUR,
            PassKind::SKY,
            PassKind::COMPOSE,
            PassKind::TONEMAP,
        ],
    );
}

#[test]
fn glass_reflects_the_sky() {
    let doc = common::glass_grid();
    let cam = camera(&doc, 25.0, -5.0);
    check(
        "glass_sky",
        &doc,
        &cam,
        &plain_settings(),
        &[
            PassKind::SHADOW,
            PassKind::GBUFFER,
            PassKind::SSAO,
            PassKind::BLUR,
            PassKind::SKY,
            PassKind::COMPOSE,
            PassKind::GLASS,
            PassKind::TONEMAP,
        ],
    );
}

#[test]
fn wireframe_on_and_off() {
    let (doc, _) = common::window_grid(-0.6);
    let cam = camera(&doc, -30.0, 15.0);
    let on = RenderSettings {
        wireframe: true,
        ..RenderSettings::default()
    };
    check(
        "wireframe_on",
        &doc,
        &cam,
        &on,
        &[
            PassKind::SHADOW,
            PassKind::GBUFFER,
            PassKind::SSAO,
            PassKind::BLUR,
            PassKind::SKY,
            PassKind::COMPOSE,
            PassKind::TONEMAP,
            PassKind::WIREFRAME,
        ],
    );
    // Off is the recessed_window_grid image (same document and camera): the lines must show.
    let on_img = image::open(common::references_dir().join("wireframe_on.png"))
        .expect("reference")
        .to_rgba8();
    let off_img = image::open(common::references_dir().join("window_grid.png"))
        .expect("reference")
        .to_rgba8();
    let (share, _) = common::differing_share(&on_img, &off_img, 40);
    assert!(
        share > 0.02,
        "the wireframe changes only {:.2} % of the pixels",
        share * 100.0
    );
}

#[test]
fn sizes_of_zero_or_beyond_the_device_limit_are_refused() {
    let ctx = common::context(common::test_backends()[0]);
    let doc = common::single_box();
    let photo = common::photo_image();
    let settings = RenderSettings::default();
    let max = ctx.max_texture_side_px();
    for (w, h) in [(0, 10), (10, 0), (max + 1, 10)] {
        let req = OffscreenRequest {
            doc: &doc,
            photo: &photo,
            camera: doc.camera(),
            settings: &settings,
            sky: &SkySource::Procedural,
            width_px: w,
            height_px: h,
            layers: false,
        };
        let err = render_offscreen(ctx, &req).expect_err("bad size");
        assert!(
            matches!(err, facade_render::RenderError::InvalidSize { .. }) && err.is_bad_input(),
            "{err}"
        );
    }
}

#[test]
fn layers_hold_depth_in_metres_and_view_normals() {
    let doc = common::single_box();
    let photo = common::photo_image();
    let settings = RenderSettings::default();
    let (lo, hi) = doc.bounds_m();
    let cam = OrbitCamera {
        target_m: (lo + hi) / 2.0,
        yaw_deg: 0.0,
        pitch_deg: 0.0,
        distance_m: 10.0,
        fov_y_deg: 45.0,
    };
    for backend in common::test_backends() {
        let ctx = common::context(backend);
        let req = OffscreenRequest {
            doc: &doc,
            photo: &photo,
            camera: &cam,
            settings: &settings,
            sky: &SkySource::Procedural,
            width_px: 64,
            height_px: 48,
            layers: true,
        };
        let frame = render_offscreen(ctx, &req).expect("render");
        assert_eq!(frame.stats.ran().last(), Some(&PassKind::LAYERS));
        let layers = frame.layers.expect("layers");
        let centre = layers.normal_depth[(24 * 64 + 32) as usize];
        // Eye at z = 0.4 + 10, front face at z = 0.8: depth 9.6 m, normal towards the eye.
        // 32-bit layers are exact to float rounding; 16-bit ones (some GL drivers) to 2^-10.
        let tolerance = if layers.full_precision {
            1e-4
        } else {
            9.6 / 1024.0
        };
        assert!(
            (centre[3] - 9.6).abs() < tolerance,
            "{}: depth {} m",
            ctx.describe(),
            centre[3]
        );
        assert!(
            (centre[2] - 1.0).abs() < 1e-3 && centre[0].abs() < 1e-3,
            "normal {centre:?}"
        );
        assert_eq!(layers.normal_depth[0][3], 0.0, "sky pixels have depth 0");
        // The shape id of the box under the centre, none on the sky; the matte likewise.
        let root = doc.tree().root();
        let centre_px = (24 * 64 + 32) as usize;
        assert_ne!(root.0, 0, "0 means no shape");
        assert_eq!(layers.shape_id[centre_px] as u64, root.0, "the box's id");
        assert_eq!(layers.shape_id[0], 0, "no shape on the sky");
        assert_eq!((layers.color[centre_px][3], layers.color[0][3]), (1.0, 0.0));
        // The linear colour is the image's before its sRGB encoding.
        let srgb = frame.color.get_pixel(32, 24).0;
        for (c, &encoded) in srgb.iter().take(3).enumerate() {
            let want = facade_render::srgb_to_linear(f32::from(encoded) / 255.0);
            assert!(
                (layers.color[centre_px][c] - want).abs() < 0.01,
                "{}: channel {c}: linear {} against the image's {want}",
                ctx.describe(),
                layers.color[centre_px][c]
            );
        }
    }
}

#[test]
fn see_through_leaves_show_what_is_behind() {
    let (mut doc, windows) = common::window_grid(-0.6);
    doc.set_opacity(&windows, 0.35).expect("opacity");
    let cam = camera(&doc, -30.0, 15.0);
    check(
        "translucent",
        &doc,
        &cam,
        &plain_settings(),
        &[
            PassKind::SHADOW,
            PassKind::GBUFFER,
            PassKind::SSAO,
            PassKind::BLUR,
            PassKind::SKY,
            PassKind::COMPOSE,
            PassKind::TONEMAP,
        ],
    );
}

#[test]
fn frame_stats_report_passes_with_gpu_or_cpu_times() {
    use facade_render::{FrameInput, Renderer, Scene, SkyCube, TimingSource};
    let ctx = common::context(common::test_backends()[0]);
    let doc = common::glass_grid();
    let scene = Scene::from_facade(&doc);
    let mut renderer = Renderer::new(ctx).expect("renderer");
    let gpu = renderer
        .upload(
            ctx,
            &scene,
            &common::photo_image(),
            &SkyCube::procedural(glam::Vec3::Y),
        )
        .expect("upload");
    let settings = RenderSettings {
        wireframe: true,
        ..RenderSettings::default()
    };
    let input = FrameInput {
        camera: doc.camera(),
        light: doc.light(),
        settings: &settings,
        width_px: 32,
        height_px: 24,
        layers: true,
    };
    let all = [
        PassKind::SHADOW,
        PassKind::GBUFFER,
        PassKind::SSAO,
        PassKind::BLUR,
        PassKind::SKY,
        PassKind::COMPOSE,
        PassKind::GLASS,
        PassKind::TONEMAP,
        PassKind::WIREFRAME,
        PassKind::LAYERS,
    ];
    let gpu_stats = renderer.render(ctx, &gpu, &input).expect("frame");
    assert_eq!(gpu_stats.ran(), all);
    if ctx.timestamps {
        assert_eq!(gpu_stats.timing, TimingSource::GpuTimestamps);
    }
    renderer.set_gpu_timestamps(ctx, false);
    let cpu_stats = renderer.render(ctx, &gpu, &input).expect("frame");
    // The second frame reuses the shadow map: nothing it depends on changed.
    assert_eq!(
        (cpu_stats.ran(), cpu_stats.timing),
        (all[1..].to_vec(), TimingSource::CpuWait)
    );
    assert!(cpu_stats.passes.iter().all(|p| p.ms > 0.0));
    let json = cpu_stats.to_json();
    assert_eq!(json["passes"][8]["pass"], "layers");
}
