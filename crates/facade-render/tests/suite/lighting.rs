//! Shadows, SSAO and blur: what the frame plan runs over several frames, and numerical stability
//! of the light's projection and of whole frames at extreme lights, sizes and cameras.

use facade_core::{Axis, DirectionalLight, Facade, OrbitCamera, RenderSettings};
use facade_render::light_view::LightProjection;
use facade_render::{FrameInput, FrameStats, PassKind, Renderer, Scene, SkyCube};
use glam::{DVec3, DVec4};

use crate::common;

/// Light directions the tests try: straight down and up (parallel to the up vector), along the
/// wall both ways, perpendicular to it, from below the ground, and an ordinary one.
const DIRECTIONS: [DVec3; 8] = [
    DVec3::NEG_Y,
    DVec3::Y,
    DVec3::X,
    DVec3::NEG_X,
    DVec3::NEG_Z,
    DVec3::new(0.3, 1.0, -0.2),
    DVec3::new(0.4, -0.8, -0.5),
    DVec3::new(0.0, -1.0, 1e-12),
];

fn light_along(direction: DVec3, centre: DVec3) -> DirectionalLight {
    DirectionalLight {
        position_m: centre - direction * 30.0,
        look_at_m: centre,
        ..DirectionalLight::default()
    }
}

fn corners(lo: DVec3, hi: DVec3) -> impl Iterator<Item = DVec3> {
    (0..8).map(move |i| {
        DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

#[test]
fn light_projection_is_finite_and_holds_the_box_for_every_direction_and_size() {
    let boxes = [
        (DVec3::new(0.0, 0.0, -0.6), DVec3::new(6.4, 4.8, 0.8)),
        (DVec3::ZERO, DVec3::new(6.4, 4.8, 0.0)), // flat facade
        (DVec3::ZERO, DVec3::new(0.01, 0.0075, 0.001)), // 1 cm facade
        (DVec3::ZERO, DVec3::new(10_000.0, 7_500.0, 20.0)), // 10 km facade
        (DVec3::new(5.0, 5.0, 0.0), DVec3::new(5.001, 5.001, 0.001)), // 1 mm leaf
        (DVec3::splat(2.0), DVec3::splat(2.0)),   // a point: near equals far
    ];
    for (lo, hi) in boxes {
        for d in DIRECTIONS {
            let p = LightProjection::fit(d, (lo, hi), 2048, 5);
            assert!(p.is_finite(), "{d} {lo} {hi}: {p:?}");
            assert!(p.clip_from_world.determinant().abs() > 0.0, "{d}: singular");
            for c in corners(lo, hi) {
                let q = p.clip_from_world * DVec4::from((c, 1.0));
                let ok = q.x.abs() <= 1.0 && q.y.abs() <= 1.0 && (0.0..=1.0).contains(&q.z);
                assert!(ok, "{d} {lo} {hi}: corner {c} maps to {q}");
            }
            // Depth grows along the light: a point further along it is deeper.
            let centre = (lo + hi) / 2.0;
            let z = |p_m: DVec3| (p.clip_from_world * DVec4::from((p_m, 1.0))).z;
            assert!(
                z(centre + p.direction * 1e-3) > z(centre),
                "{d}: depth order"
            );
        }
    }
    for bad in [DVec3::ZERO, DVec3::NAN, DVec3::INFINITY] {
        let p = LightProjection::fit(bad, (DVec3::ZERO, DVec3::ONE), 1024, 1);
        assert!(p.is_finite() && p.direction == DVec3::NEG_Y, "{bad}");
    }
}

/// A renderer with `doc` uploaded.
struct Bench {
    ctx: &'static facade_render::RenderContext,
    renderer: Renderer,
    gpu: facade_render::GpuScene,
    /// The frame's size, pixels (48 x 32 unless a test sets it).
    size_px: (u32, u32),
}

impl Bench {
    fn new(doc: &Facade, settings: &RenderSettings) -> Self {
        Self::on(common::test_backends()[0], doc, settings)
    }

    fn on(backend: facade_render::Backend, doc: &Facade, settings: &RenderSettings) -> Self {
        let ctx = common::context(backend);
        let renderer = Renderer::new(ctx).expect("renderer");
        let scene = Scene::from_facade_with(doc, settings);
        let sky = SkyCube::procedural(glam::Vec3::Y);
        let gpu = renderer
            .upload(ctx, &scene, &common::photo_image(), &sky)
            .expect("upload");
        Self {
            ctx,
            renderer,
            gpu,
            size_px: (48, 32),
        }
    }

    fn frame(
        &mut self,
        camera: &OrbitCamera,
        light: &DirectionalLight,
        settings: &RenderSettings,
        layers: bool,
    ) -> FrameStats {
        let input = FrameInput {
            camera,
            light,
            settings,
            width_px: self.size_px.0,
            height_px: self.size_px.1,
            layers,
        };
        self.renderer
            .render(self.ctx, &self.gpu, &input)
            .unwrap_or_else(|e| panic!("{}: {e}", self.ctx.describe()))
    }
}

fn shadow_renders(stats: &FrameStats) -> usize {
    usize::from(stats.ran().contains(&PassKind::SHADOW))
}

#[test]
fn the_shadow_map_is_rendered_once_while_the_camera_orbits() {
    let doc = common::single_box();
    // A fixed map size (one picked from the screen follows the camera's distance, below).
    let mut settings = RenderSettings::default();
    facade_render::SHADOW_SIZE_FROM_SCREEN.set(PassKind::SHADOW, &mut settings, 0.0);
    let mut bench = Bench::new(&doc, &settings);
    let mut cam = doc.camera().clone();
    let light = doc.light().clone();
    let mut renders = 0;
    for i in 0..10 {
        cam.yaw_deg = -40.0 + 8.0 * f64::from(i);
        cam.distance_m = 12.0 + f64::from(i);
        renders += shadow_renders(&bench.frame(&cam, &light, &settings, false));
    }
    assert_eq!(renders, 1, "ten orbit frames render the shadow map once");
    // Light, shadow settings and geometry each make it stale; AO and other settings do not.
    let mut moved = light.clone();
    moved.position_m.x += 0.5;
    assert_eq!(
        shadow_renders(&bench.frame(&cam, &moved, &settings, false)),
        1
    );
    assert_eq!(
        shadow_renders(&bench.frame(&cam, &moved, &settings, false)),
        0
    );
    let no_ao = RenderSettings {
        ssao: facade_core::SsaoSettings {
            enabled: false,
            ..settings.ssao.clone()
        },
        ..settings.clone()
    };
    assert_eq!(shadow_renders(&bench.frame(&cam, &moved, &no_ao, false)), 0);
    let mut sharper = settings.clone();
    sharper.shadows.map_size_px = 1024;
    assert_eq!(
        shadow_renders(&bench.frame(&cam, &moved, &sharper, false)),
        1
    );
    sharper.shadows.slope_bias_texels = 3.0;
    assert_eq!(
        shadow_renders(&bench.frame(&cam, &moved, &sharper, false)),
        1
    );
    let scene = Scene::from_facade_with(&doc, &sharper);
    bench.gpu = bench
        .renderer
        .upload(
            bench.ctx,
            &scene,
            &common::photo_image(),
            &SkyCube::procedural(glam::Vec3::Y),
        )
        .expect("upload");
    assert_eq!(
        shadow_renders(&bench.frame(&cam, &moved, &sharper, false)),
        1
    );
    sharper.shadows.enabled = false;
    assert_eq!(
        shadow_renders(&bench.frame(&cam, &moved, &sharper, false)),
        0
    );
}

/// By default the shadow map's size follows the screen: two texels a pixel across the lit
/// receivers, a power of two in 512..=4096. Twice the frame height, twice the map (until the
/// largest); orbiting at one distance keeps the size and the map; moving away halves it; and a
/// size the user fixed (the switch off) is used as it is. Degenerate views stay in range.
#[test]
fn the_shadow_map_size_follows_the_screen_unless_fixed() {
    let doc = common::single_box();
    let settings = RenderSettings::default();
    let mut bench = Bench::new(&doc, &settings);
    let light = doc.light().clone();
    let cam = doc.camera().clone();
    let size_at = |bench: &mut Bench, cam: &OrbitCamera, px: (u32, u32)| {
        bench.size_px = px;
        bench.frame(cam, &light, &settings, false);
        bench.renderer.last_shadow_map_px()
    };
    let (lo, hi) = facade_render::SCREEN_MAP_PX;
    let small = size_at(&mut bench, &cam, (640, 360));
    let large = size_at(&mut bench, &cam, (1280, 720));
    assert!(
        small.is_power_of_two() && (lo..=hi).contains(&small),
        "{small}"
    );
    assert!(
        small > lo && large == (2 * small).min(hi),
        "{small} px at 640x360, {large} px at 1280x720"
    );
    let mut orbit = cam.clone();
    let mut renders = 0;
    for yaw in [-40.0, -20.0, 0.0, 20.0, 40.0] {
        orbit.yaw_deg = yaw;
        bench.size_px = (1280, 720);
        renders += shadow_renders(&bench.frame(&orbit, &light, &settings, false));
        assert_eq!(bench.renderer.last_shadow_map_px(), large, "yaw {yaw}");
    }
    assert_eq!(
        renders, 0,
        "the map of the first 1280x720 frame is reused while orbiting"
    );
    let mut far = cam.clone();
    far.distance_m *= 2.0;
    let farther = size_at(&mut bench, &far, (1280, 720));
    assert!(
        farther == (large / 2).max(lo),
        "{large} px near, {farther} px twice as far"
    );
    // The presets keep their order: the high one's larger size asks for more texels a pixel.
    bench.size_px = (640, 360);
    bench.frame(&cam, &light, &RenderSettings::HIGH, false);
    assert_eq!(
        bench.renderer.last_shadow_map_px(),
        2 * small,
        "the high preset"
    );
    bench.frame(&cam, &light, &RenderSettings::LOW, false);
    assert_eq!(
        bench.renderer.last_shadow_map_px(),
        (small / 2).max(lo),
        "the low preset"
    );
    let mut fixed = settings.clone();
    facade_render::SHADOW_SIZE_FROM_SCREEN.set(PassKind::SHADOW, &mut fixed, 0.0);
    fixed.shadows.map_size_px = 768;
    bench.frame(&cam, &light, &fixed, false);
    assert_eq!(bench.renderer.last_shadow_map_px(), 768, "the user's size");
    // Degenerate views: the eye at the facade's centre, a point-sized box, a light along the wall.
    let bounds = doc.bounds_m();
    let view = *bench.renderer.last_view().expect("view");
    let centre = (bounds.0 + bounds.1) / 2.0;
    for (eye, b, d) in [
        (centre, bounds, light.look_at_m - light.position_m),
        (view.eye_m, (centre, centre), DVec3::new(0.0, -1.0, 0.0)),
        (view.eye_m, bounds, DVec3::new(1.0, 0.0, 0.0)),
        (view.eye_m, bounds, DVec3::ZERO),
    ] {
        let v = facade_render::camera::ViewProjection { eye_m: eye, ..view };
        for h in [0, 1, 100_000] {
            let n = facade_render::screen_map_size(&v, h, d, b, true, 2048);
            assert!(n.is_power_of_two() && (lo..=hi).contains(&n), "{n}");
        }
    }
}

#[test]
fn ao_off_removes_ssao_and_blur_and_glass_only_with_glass() {
    let doc = common::single_box();
    let mut settings = RenderSettings::default();
    let mut bench = Bench::new(&doc, &settings);
    let (cam, light) = (doc.camera().clone(), doc.light().clone());
    let ran = bench.frame(&cam, &light, &settings, false).ran();
    assert!(ran.contains(&PassKind::SSAO) && ran.contains(&PassKind::BLUR));
    assert!(
        !ran.contains(&PassKind::GLASS),
        "no glass in the scene: {ran:?}"
    );
    settings.ssao.blur = false;
    let ran = bench.frame(&cam, &light, &settings, false).ran();
    assert!(ran.contains(&PassKind::SSAO) && !ran.contains(&PassKind::BLUR));
    settings.ssao.enabled = false;
    settings.ssao.blur = true;
    let ran = bench.frame(&cam, &light, &settings, false).ran();
    assert!(!ran.contains(&PassKind::SSAO) && !ran.contains(&PassKind::BLUR));
    assert_eq!(
        ran,
        [
            PassKind::GBUFFER,
            PassKind::SKY,
            PassKind::COMPOSE,
            PassKind::TONEMAP
        ],
        "nothing but the G-buffer, sky and compose on an unchanged frame without AO"
    );
}

fn tiny_photo_doc(metres_per_px: f64, depth_m: f64) -> Facade {
    let mut doc = Facade::new(common::photo_ref(), metres_per_px).expect("document");
    let root = doc.tree().root();
    doc.set_depth(&[root], depth_m).expect("depth");
    doc
}

#[test]
fn extreme_lights_sizes_and_cameras_give_finite_frames() {
    let docs = [
        ("flat facade", common::flat_doc()),
        ("window grid", common::window_grid(-0.6).0),
        ("1 cm facade", tiny_photo_doc(0.01 / 64.0, 0.002)),
        ("10 km facade", tiny_photo_doc(10_000.0 / 64.0, 50.0)),
        ("1 mm leaf", tiny_photo_doc(1e-3 / 64.0, 1e-3)),
    ];
    let settings = RenderSettings::default();
    for (backend, (name, doc)) in common::test_backends()
        .into_iter()
        .flat_map(|b| docs.iter().map(move |d| (b, d)))
    {
        let mut bench = Bench::on(backend, doc, &settings);
        let (lo, hi) = doc.bounds_m();
        let centre = (lo + hi) / 2.0;
        let mut cam = doc.camera().clone();
        let boxes = [(lo, hi)];
        facade_render::camera::focus(&mut cam, &boxes, 1.5, 0.05);
        let at_centre = OrbitCamera {
            distance_m: 1e-4,
            ..cam.clone()
        };
        for d in DIRECTIONS {
            for camera in [&cam, &at_centre] {
                let stats = bench.frame(camera, &light_along(d, centre), &settings, true);
                assert!(stats.ran().contains(&PassKind::SSAO), "{name}");
                let r = &bench.renderer;
                let view = r.last_view().expect("view");
                assert!(
                    view.clip_from_world.is_finite() && view.world_from_clip.is_finite(),
                    "{name} {d}: camera matrices"
                );
                let light = r.last_light_projection().expect("light projection");
                assert!(light.is_finite(), "{name} {d}: light matrix {light:?}");
                let layers = r.read_layers(bench.ctx).expect("read").expect("layers");
                assert!(
                    layers.normal_depth.iter().flatten().all(|v| v.is_finite()),
                    "{name} {d}: NaN or infinity in the read-back layers"
                );
                // A NaN in a shader's colour or AO reads back as 0 in every channel; nothing in
                // these scenes is black (ambient light, sky or background everywhere).
                let image = r.read_output(bench.ctx).expect("read image");
                let black = image.pixels().filter(|p| p.0[..3] == [0, 0, 0]).count();
                assert_eq!(black, 0, "{name} {d}: black (NaN) pixels");
            }
        }
    }
}

/// Mean of the sRGB channels over the image.
fn mean_level(image: &image::RgbaImage) -> f64 {
    let sum: u64 = image
        .pixels()
        .map(|p| u64::from(p.0[0]) + u64::from(p.0[1]) + u64::from(p.0[2]))
        .sum();
    sum as f64 / (3 * image.width() * image.height()) as f64
}

#[test]
fn shadows_and_ao_darken_the_image_only_where_on() {
    let (doc, _) = common::window_grid(-0.6);
    let all_on = RenderSettings::default();
    let mut bench = Bench::new(&doc, &all_on);
    let cam = OrbitCamera {
        yaw_deg: -30.0,
        pitch_deg: 15.0,
        ..doc.camera().clone()
    };
    let light = doc.light().clone();
    let mut level = |settings: &RenderSettings| {
        bench.frame(&cam, &light, settings, false);
        mean_level(&bench.renderer.read_output(bench.ctx).expect("image"))
    };
    let lit = level(&all_on);
    let mut no_shadows = all_on.clone();
    no_shadows.shadows.enabled = false;
    let mut no_ao = all_on.clone();
    no_ao.ssao.enabled = false;
    let (without_shadows, without_ao) = (level(&no_shadows), level(&no_ao));
    assert!(
        without_shadows > lit + 0.05,
        "shadows darken: {lit:.3} vs {without_shadows:.3} without"
    );
    assert!(
        without_ao > lit + 0.05,
        "AO darkens: {lit:.3} vs {without_ao:.3} without"
    );
}

/// Mean of linear RGB per pixel of the last frame.
fn linear_levels(bench: &Bench) -> Vec<f32> {
    let lin = |c: u8| ((f32::from(c) / 255.0 + 0.055) / 1.055).powf(2.4);
    let image = bench.renderer.read_output(bench.ctx).expect("image");
    image
        .pixels()
        .map(|p| (lin(p.0[0]) + lin(p.0[1]) + lin(p.0[2])) / 3.0)
        .collect()
}

/// A frame of `bench` at `cam` under `light` with its data layers, the GPU's AO, and the
/// ray-traced reference of the same view (256 AO rays per pixel).
fn frame_and_reference(
    bench: &mut Bench,
    doc: &Facade,
    cam: &OrbitCamera,
    light: &DirectionalLight,
    settings: &RenderSettings,
) -> (
    facade_render::Layers,
    Vec<f32>,
    facade_render::reference::ReferenceImages,
) {
    use facade_render::reference::{ReferenceScene, TraceOptions, trace};
    bench.frame(cam, light, settings, true);
    let layers = bench
        .renderer
        .read_layers(bench.ctx)
        .expect("read")
        .expect("layers");
    let gpu_ao = bench
        .renderer
        .read_ao(bench.ctx)
        .expect("read")
        .expect("ao");
    let view = *bench.renderer.last_view().expect("view");
    let options = TraceOptions {
        light_dir: light.direction().expect("light"),
        radius_m: settings.ssao.radius_m,
        strength: settings.ssao.strength,
        ao_rays: 256,
        seed: 1,
    };
    let reference = trace(
        &ReferenceScene::new(&Scene::from_facade_with(doc, settings)),
        &view,
        &layers,
        &options,
    );
    (layers, gpu_ao, reference)
}

/// Mean of `gpu - reference` where both have a value.
fn mean_bias(gpu: &[f32], reference: &[f32]) -> f64 {
    let (sum, n) = gpu
        .iter()
        .zip(reference)
        .filter(|(g, r)| g.is_finite() && r.is_finite())
        .fold((0.0, 0u32), |(s, n), (g, r)| (s + f64::from(g - r), n + 1));
    sum / f64::from(n.max(1))
}

/// Against the ray-traced reference on the single box seen with its ground shadow: shadows
/// agree outside a band of two pixels around the reference's edges (bound 1 %; measured 0 % of
/// 1120 receiving pixels, 14 of them in shadow, on lavapipe), and the SSAO error is within the
/// project's target at the default preset (RMSE at most 0.06, mean bias at most 0.02; measured
/// 0.024 and 0.001 on lavapipe against a 256-ray reference; the earlier hemisphere-volume SSAO
/// measured an RMSE of 0.133 here).
#[test]
fn shadows_and_ao_match_the_ray_traced_reference_within_bounds() {
    use facade_render::reference::{ao_error, shadow_mismatch};
    let doc = common::single_box();
    let settings = RenderSettings::default();
    let mut bench = Bench::new(&doc, &settings);
    let cam = OrbitCamera {
        yaw_deg: 35.0,
        pitch_deg: 20.0,
        ..doc.camera().clone()
    };
    let mut light = doc.light().clone();
    let (layers, gpu_ao, reference) =
        frame_and_reference(&mut bench, &doc, &cam, &light, &settings);
    let (rmse, _) = ao_error(&gpu_ao, &reference.ao);
    assert!(rmse <= 0.06, "AO RMSE {rmse:.3}");
    let bias = mean_bias(&gpu_ao, &reference.ao);
    assert!(bias.abs() <= 0.02, "AO bias {bias:.3}");
    light.ambient = 0.0;
    let mut flat = settings.clone();
    (flat.ssao.enabled, flat.reflections, flat.shadows.enabled) = (false, false, false);
    bench.frame(&cam, &light, &flat, false);
    let unshadowed = linear_levels(&bench);
    flat.shadows.enabled = true;
    bench.frame(&cam, &light, &flat, false);
    let gpu: Vec<f32> = linear_levels(&bench)
        .iter()
        .zip(&unshadowed)
        .map(|(a, b)| if *b > 0.02 { a / b } else { f32::NAN })
        .collect();
    let band = vec![2; gpu.len()];
    let (mismatch, compared, dark) =
        shadow_mismatch(&gpu, &reference.shadow, layers.width_px, &band);
    assert!(
        dark >= 5 && compared > 200,
        "{dark} of {compared} pixels in shadow"
    );
    assert!(
        mismatch <= 0.01,
        "shadow mismatch {:.2} %",
        mismatch * 100.0
    );
    // Wide PCF kernels must not shadow slanted lit faces (receiver-plane depth bias): the mean
    // difference from the hard reference, soft edges included, stays small for every kernel
    // (measured 0.0004 for 1x1 to 0.0011 for 9x9 on lavapipe; 9x9 gave 0.026 before each tap
    // followed the receiver's plane).
    for pcf_kernel in [1, 3, 5, 9] {
        flat.shadows.pcf_kernel = pcf_kernel;
        bench.frame(&cam, &light, &flat, false);
        let (sum, n) = linear_levels(&bench)
            .iter()
            .zip(&unshadowed)
            .zip(&reference.shadow)
            .filter(|((_, b), r)| **b > 0.02 && r.is_finite())
            .fold((0.0, 0u32), |(s, n), ((a, b), r)| {
                (s + f64::from((a / b).min(1.0) - r).abs(), n + 1)
            });
        let mean_abs = sum / f64::from(n.max(1));
        assert!(
            mean_abs <= 0.005,
            "PCF {pcf_kernel}: mean abs error {mean_abs:.4}"
        );
    }
}

/// The extreme scenes of `extreme_lights_sizes_and_cameras_give_finite_frames`, framed from the
/// front-left under an ordinary light, against the reference at the default 0.5 m AO radius: AO
/// in 0..=1 everywhere, and an error bounded per scene (bounds, then measured RMSE / mean bias on
/// lavapipe):
/// * flat facade and 10 km facade: RMSE 0.06, bias 0.02 (0.035 / 0.002 and 0.000 / 0.000);
/// * 1 cm facade and 1 mm leaf: RMSE 0.1, bias 0.06 (0.032 / 0.003 and 0.051 / 0.031; 0.120 /
///   0.061 and 0.248 / 0.162 with the screen-space march, whose steps left the screen before
///   they met the facade). The radius is 50 to 500 times the scene; the relief's rays spread
///   their steps over the part of the ray inside the solid's bounding box, so the steps still
///   fall on the facade.
#[test]
fn extreme_scenes_keep_a_bounded_ao_error_against_the_reference() {
    use facade_render::reference::ao_error;
    let docs = [
        ("flat facade", common::flat_doc(), 0.06, 0.02),
        ("1 cm facade", tiny_photo_doc(0.01 / 64.0, 0.002), 0.1, 0.06),
        (
            "10 km facade",
            tiny_photo_doc(10_000.0 / 64.0, 50.0),
            0.06,
            0.02,
        ),
        ("1 mm leaf", tiny_photo_doc(1e-3 / 64.0, 1e-3), 0.1, 0.06),
    ];
    let settings = RenderSettings::default();
    for (name, doc, max_rmse, max_bias) in &docs {
        let mut bench = Bench::new(doc, &settings);
        let (lo, hi) = doc.bounds_m();
        let mut cam = OrbitCamera {
            yaw_deg: -30.0,
            pitch_deg: 15.0,
            ..doc.camera().clone()
        };
        facade_render::camera::focus(&mut cam, &[(lo, hi)], 1.5, 0.05);
        let light = light_along(DVec3::new(0.4, -0.8, -0.5), (lo + hi) / 2.0);
        let (_, gpu_ao, reference) = frame_and_reference(&mut bench, doc, &cam, &light, &settings);
        assert!(
            gpu_ao.iter().all(|v| (0.0..=1.0).contains(v)),
            "{name}: AO outside 0..=1"
        );
        let (rmse, _) = ao_error(&gpu_ao, &reference.ao);
        let bias = mean_bias(&gpu_ao, &reference.ao);
        assert!(
            rmse <= *max_rmse && bias.abs() <= *max_bias,
            "{name}: AO RMSE {rmse:.3}, bias {bias:.3}"
        );
    }
}

/// The AO finds occluders the camera does not see: a 1.5 m slab along a wall hides its
/// underside from above and its top from below, and a 1.5 m deep loggia seen from the side hides
/// its near wall. Over the pixels the reference finds occluded (160 x 120 frames, 32 rays, no
/// blur), the GPU AO recovers at least 94 % of the occlusion with a bias of at most 0.015, from
/// each of three cameras per scene. Measured on lavapipe: recovered 0.954-0.969, bias +0.007 to
/// +0.011. The screen-space march that this replaced measured 0.70-0.93 and +0.015 to +0.078
/// (loggia from the side and below: 0.70 / +0.078).
#[test]
fn ao_finds_occluders_hidden_from_the_camera() {
    use facade_render::reference::occluded_ao;
    let slab = {
        let mut doc = common::flat_doc();
        let root = doc.tree().root();
        let rows = doc.split(root, Axis::Y, &[20.0, 24.0]).expect("rows");
        doc.set_depth(&[rows[1]], 1.5).expect("depth");
        doc
    };
    let loggia = {
        let mut doc = common::flat_doc();
        let root = doc.tree().root();
        let rows = doc.split(root, Axis::Y, &[12.0, 36.0]).expect("rows");
        let cols = doc.split(rows[1], Axis::X, &[16.0, 48.0]).expect("cols");
        doc.set_depth(&[cols[1]], -1.5).expect("depth");
        doc
    };
    let mut settings = RenderSettings::default();
    settings.ssao.blur = false;
    settings.ssao.samples = 32;
    for (name, doc, yaw, pitch) in [
        ("slab", &slab, 10.0, 35.0),
        ("slab", &slab, 30.0, -10.0),
        ("slab", &slab, 50.0, 10.0),
        ("loggia", &loggia, 45.0, 5.0),
        ("loggia", &loggia, -28.0, 12.0),
        ("loggia", &loggia, 60.0, -8.0),
    ] {
        let mut bench = Bench::new(doc, &settings);
        bench.size_px = (160, 120);
        let (lo, hi) = doc.bounds_m();
        let mut cam = OrbitCamera {
            yaw_deg: yaw,
            pitch_deg: pitch,
            ..doc.camera().clone()
        };
        facade_render::camera::focus(&mut cam, &[(lo, hi)], 1.5, 0.05);
        let light = doc.light().clone();
        let (_, gpu_ao, reference) = frame_and_reference(&mut bench, doc, &cam, &light, &settings);
        let o = occluded_ao(&gpu_ao, &reference.ao);
        assert!(o.pixels > 50, "{name}: {o:?}");
        assert!(
            o.recovered >= 0.94 && o.bias.abs() <= 0.015,
            "{name} from yaw {yaw}, pitch {pitch}: recovered {:.3}, bias {:+.3}",
            o.recovered,
            o.bias
        );
    }
}

/// Half-resolution AO comes back at the frame's size, blurred or not, and stays close to the
/// full-resolution AO: on the window grid at 160 x 120, the blurred half-size AO differs from
/// the full-size one by a mean of at most 0.02 (measured 0.008 on lavapipe) and the unblurred
/// one, each value covering 2 x 2 pixels, by at most 0.05 (measured 0.009).
#[test]
fn half_resolution_ao_comes_back_full_size_and_close_to_full_resolution() {
    let (doc, _) = common::window_grid(-0.6);
    let mut full = RenderSettings::default();
    full.ssao.half_resolution = false;
    let mut bench = Bench::new(&doc, &full);
    bench.size_px = (160, 120);
    let cam = OrbitCamera {
        yaw_deg: 30.0,
        pitch_deg: 10.0,
        ..doc.camera().clone()
    };
    let light = doc.light().clone();
    for (blur, bound) in [(true, 0.02), (false, 0.05)] {
        let mut a = full.clone();
        a.ssao.blur = blur;
        let mut b = a.clone();
        b.ssao.half_resolution = true;
        // With layers: only such a frame keeps its blurred AO (the compose blurs as it reads).
        let mut ao = |settings: &RenderSettings| {
            let stats = bench.frame(&cam, &light, settings, true);
            assert!(stats.ran().contains(&PassKind::SSAO));
            bench
                .renderer
                .read_ao(bench.ctx)
                .expect("read")
                .expect("ao")
        };
        let (ao_full, ao_half) = (ao(&a), ao(&b));
        assert_eq!(ao_half.len(), 160 * 120);
        assert!(ao_half.iter().all(|v| (0.0..=1.0).contains(v)));
        let mean = ao_full
            .iter()
            .zip(&ao_half)
            .map(|(x, y)| f64::from((x - y).abs()))
            .sum::<f64>()
            / ao_full.len() as f64;
        assert!(mean <= bound, "blur {blur}: mean difference {mean:.4}");
        assert!(ao_half.iter().any(|v| *v < 0.9), "some occlusion");
    }
}

/// The blur does not bleed across depth discontinuities or creases: next to a silhouette or a
/// recess, every blurred AO value lies within the range of the unblurred values of its 5x5
/// neighbours on the same surface (off the centre's tangent plane by under 0.5 % of the depth,
/// normals within 15 degrees), up to 0.02 for
/// the 8-bit target. A plain 5x5 box blur of the same AO, computed here, breaks that bound (so
/// the scenes do hold discontinuities the test can see).
#[test]
fn the_blur_keeps_ao_from_bleeding_across_depth_edges() {
    let cases = [
        ("single box", common::single_box()),
        ("window grid", common::window_grid(-0.6).0),
    ];
    let mut naive_breaks = 0;
    for (name, doc) in &cases {
        let mut on = RenderSettings::default();
        on.ssao.blur = true;
        let mut off = on.clone();
        off.ssao.blur = false;
        let mut bench = Bench::new(doc, &on);
        let cam = OrbitCamera {
            yaw_deg: 35.0,
            pitch_deg: 20.0,
            ..doc.camera().clone()
        };
        let light = doc.light().clone();
        let read_ao = |bench: &mut Bench, settings: &RenderSettings| {
            bench.frame(&cam, &light, settings, true);
            bench
                .renderer
                .read_ao(bench.ctx)
                .expect("read")
                .expect("ao")
        };
        let raw = read_ao(&mut bench, &off);
        let blurred = read_ao(&mut bench, &on);
        let layers = bench
            .renderer
            .read_layers(bench.ctx)
            .expect("read")
            .expect("layers");
        let (w, h) = (layers.width_px as i64, layers.height_px as i64);
        let at = |x: i64, y: i64| (y * w + x) as usize;
        let view = *bench.renderer.last_view().expect("view");
        // View-space position of a pixel's surface.
        let position = |x: i64, y: i64| {
            let d = f64::from(layers.normal_depth[at(x, y)][3]);
            let ndc_x = (x as f64 + 0.5) / w as f64 * 2.0 - 1.0;
            let ndc_y = 1.0 - (y as f64 + 0.5) / h as f64 * 2.0;
            DVec3::new(
                ndc_x * d / view.clip_from_view.x_axis.x,
                ndc_y * d / view.clip_from_view.y_axis.y,
                -d,
            )
        };
        let mut edge_pixels = 0;
        for y in 0..h {
            for x in 0..w {
                let c = layers.normal_depth[at(x, y)];
                if c[3] <= 0.0 {
                    continue;
                }
                let (mut lo, mut hi, mut other, mut sum, mut n) = (1f32, 0f32, false, 0.0, 0.0);
                for (dx, dy) in (-2..=2).flat_map(|dy| (-2..=2).map(move |dx| (dx, dy))) {
                    let (qx, qy) = (x + dx, y + dy);
                    if qx < 0 || qy < 0 || qx >= w || qy >= h {
                        continue;
                    }
                    let q = layers.normal_depth[at(qx, qy)];
                    let v = raw[at(qx, qy)];
                    sum += v;
                    n += 1.0;
                    let facing = c[0] * q[0] + c[1] * q[1] + c[2] * q[2];
                    // Distance of the neighbour from the centre's tangent plane, relative to
                    // the centre's depth.
                    let normal = DVec3::new(f64::from(c[0]), f64::from(c[1]), f64::from(c[2]));
                    let off_plane =
                        (position(qx, qy) - position(x, y)).dot(normal).abs() / f64::from(c[3]);
                    if q[3] > 0.0 && off_plane < 0.005 && facing > 0.966 {
                        (lo, hi) = (lo.min(v), hi.max(v));
                    } else if q[3] <= 0.0 || off_plane > 0.05 || facing < 0.5 {
                        other = true;
                    }
                }
                if !other {
                    continue;
                }
                edge_pixels += 1;
                let b = blurred[at(x, y)];
                assert!(
                    b >= lo - 0.02 && b <= hi + 0.02,
                    "{name} at ({x}, {y}): blurred {b:.3} outside {lo:.3}..={hi:.3}"
                );
                let box_blur = sum / n;
                naive_breaks += usize::from(box_blur < lo - 0.02 || box_blur > hi + 0.02);
            }
        }
        assert!(edge_pixels > 20, "{name}: only {edge_pixels} edge pixels");
    }
    assert!(
        naive_breaks > 0,
        "no edge where a plain box blur would bleed"
    );
}

#[test]
fn a_flat_facade_without_ground_renders_without_shadow_or_ao_passes() {
    let doc = common::flat_doc();
    let mut settings = RenderSettings {
        ground: false,
        ..RenderSettings::default()
    };
    let mut bench = Bench::new(&doc, &settings);
    let stats = bench.frame(doc.camera(), doc.light(), &settings, false);
    let ran = stats.ran();
    for pass in [PassKind::SHADOW, PassKind::SSAO, PassKind::BLUR] {
        assert!(!ran.contains(&pass), "{pass:?} ran: {ran:?}");
        assert!(
            stats
                .skipped
                .contains(&(pass, facade_render::plan::FLAT_REASON)),
            "{:?}",
            stats.skipped
        );
    }
    let json = stats.to_json();
    assert!(
        json["skipped"]
            .as_array()
            .is_some_and(|s| s.iter().any(|x| x["pass"] == "ssao")),
        "{json}"
    );
    // With the ground on, the wall's shadow and the crease need both.
    settings.ground = true;
    let mut bench = Bench::new(&doc, &settings);
    let ran = bench
        .frame(doc.camera(), doc.light(), &settings, false)
        .ran();
    assert!(
        ran.contains(&PassKind::SHADOW) && ran.contains(&PassKind::SSAO),
        "{ran:?}"
    );
}
