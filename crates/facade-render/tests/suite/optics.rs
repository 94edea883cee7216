//! The photo kept, glass by Fresnel, the sky and the tone curve, on the GPU against the CPU
//! formulas of `facade_render::optics` and the sky model.

use facade_core::{Facade, Material, OrbitCamera, RenderSettings, ToneMap};
use facade_render::optics::{fresnel_dielectric, inverse_tone_map, tone_map};
use facade_render::{OffscreenFrame, OffscreenRequest, SkyCube, SkySource, render_offscreen};

use crate::common;

/// Looking straight at the wall through a narrow lens framing the facade's height.
fn head_on(doc: &Facade, yaw_deg: f64) -> OrbitCamera {
    let (lo, hi) = doc.bounds_m();
    OrbitCamera {
        target_m: glam::DVec3::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, 0.0),
        yaw_deg,
        pitch_deg: 0.0,
        distance_m: (hi.y - lo.y) / 2.0 / 2.5f64.to_radians().tan(),
        fov_y_deg: 5.0,
    }
}

fn render(
    backend: facade_render::Backend,
    doc: &Facade,
    camera: &OrbitCamera,
    settings: &RenderSettings,
    sky: &SkySource,
) -> OffscreenFrame {
    let photo = common::photo_image();
    render_offscreen(
        common::context(backend),
        &OffscreenRequest {
            doc,
            photo: &photo,
            camera,
            settings,
            sky,
            width_px: common::PHOTO_W,
            height_px: common::PHOTO_H,
            layers: true,
        },
    )
    .expect("render")
}

/// [`render`] head-on under the procedural sky.
fn render_head_on(
    backend: facade_render::Backend,
    doc: &Facade,
    settings: &RenderSettings,
) -> OffscreenFrame {
    render(
        backend,
        doc,
        &head_on(doc, 0.0),
        settings,
        &SkySource::Procedural,
    )
}

#[test]
fn a_flat_facade_seen_head_on_is_its_photo_under_every_tone_curve() {
    // The sun on the wall, the sky's light, the exposure and the curve all cancel on a sunlit
    // wall: the frame is the photo again (up to 8-bit rounding and resampling at the edges).
    let doc = common::flat_doc();
    let photo = common::test_photo();
    for backend in common::test_backends() {
        for curve in ToneMap::ALL {
            let settings = RenderSettings {
                ground: false,
                tone_map: curve,
                ..RenderSettings::default()
            };
            let frame = render_head_on(backend, &doc, &settings);
            let (mut sum, mut n) = (0.0, 0usize);
            for y in 2..common::PHOTO_H - 2 {
                for x in 2..common::PHOTO_W - 2 {
                    let (a, b) = (frame.color.get_pixel(x, y).0, photo.get_pixel(x, y).0);
                    for c in 0..3 {
                        sum += (f64::from(a[c]) - f64::from(b[c])).abs() / 255.0;
                        n += 1;
                    }
                }
            }
            let mean = sum / n as f64;
            assert!(
                mean < 0.01,
                "{backend:?} {curve:?}: mean difference {mean:.4}"
            );
        }
    }
}

#[test]
fn glass_reflects_a_uniform_sky_by_the_fresnel_reflectance_of_its_angle() {
    // Everything glass, a grey sky of one colour everywhere, no sun and no ground: the glass's
    // linear colour is `(1 - F) * photo + F * sky`, so F = (with - without) / (sky - without).
    let dir = tempfile::tempdir().expect("tempdir");
    let grey = 188u8; // linear 0.5
    let faces: [std::path::PathBuf; 6] = std::array::from_fn(|i| {
        let p = dir.path().join(format!("face{i}.png"));
        image::RgbaImage::from_pixel(4, 4, image::Rgba([grey, grey, grey, 255]))
            .save(&p)
            .expect("face");
        p
    });
    let sky = SkySource::SixImages(faces);
    let sky_linear = f64::from(facade_render::srgb_to_linear(f32::from(grey) / 255.0));
    let mut doc = common::flat_doc();
    let root = doc.tree().root();
    doc.set_material(&[root], Material::GLASS).expect("glass");
    let mut light = doc.light().clone();
    (light.intensity, light.ambient) = (0.0, 1.0);
    doc.set_light(light).expect("light");
    let on = RenderSettings {
        ground: false,
        shadows: facade_core::ShadowSettings {
            enabled: false,
            ..RenderSettings::default().shadows
        },
        ..RenderSettings::default()
    };
    let off = RenderSettings {
        reflections: false,
        ..on.clone()
    };
    for backend in common::test_backends() {
        for yaw in [0.0, 45.0, 75.0] {
            let cam = head_on(&doc, yaw);
            let with = render(backend, &doc, &cam, &on, &sky);
            let without = render(backend, &doc, &cam, &off, &sky);
            let (w, h) = (common::PHOTO_W as usize, common::PHOTO_H as usize);
            let centre = h / 2 * w + w / 2;
            let (a, b) = (
                with.layers.as_ref().expect("layers").color[centre],
                without.layers.as_ref().expect("layers").color[centre],
            );
            // The channel furthest from the sky's grey measures F best.
            let c = (0..3)
                .max_by(|&i, &j| {
                    (sky_linear - f64::from(b[i]))
                        .abs()
                        .total_cmp(&(sky_linear - f64::from(b[j])).abs())
                })
                .expect("a channel");
            let measured = (f64::from(a[c]) - f64::from(b[c])) / (sky_linear - f64::from(b[c]));
            let want = fresnel_dielectric(yaw.to_radians().cos(), 1.5);
            assert!(
                (measured - want).abs() < 0.015,
                "{backend:?} at {yaw} deg: F {measured:.4}, the formula {want:.4}"
            );
        }
    }
}

#[test]
fn glass_at_opacity_0_is_not_drawn() {
    let (mut doc, windows) = common::window_grid(-0.4);
    doc.set_material(&windows, Material::GLASS).expect("glass");
    doc.set_opacity(&[windows[0]], 0.0).expect("opacity");
    let scene = facade_render::Scene::from_facade(&doc);
    assert!(scene.leaves.iter().all(|l| l.shape != windows[0]));
    let settings = RenderSettings {
        ground: false,
        ..RenderSettings::default()
    };
    for backend in common::test_backends() {
        let frame = render_head_on(backend, &doc, &settings);
        let layers = frame.layers.expect("layers");
        // The window's centre (photo pixel 16, 24) shows what is behind the hole: nothing.
        let at = 24 * common::PHOTO_W as usize + 16;
        assert_eq!(layers.shape_id[at], 0, "{backend:?}");
        assert_eq!(
            layers.color[at][3], 0.0,
            "{backend:?}: the sky matte is open there"
        );
        let other = 24 * common::PHOTO_W as usize + 48;
        assert_eq!(u64::from(layers.shape_id[other]), windows[1].0);
    }
}

#[test]
fn the_sky_is_finite_for_every_sun_and_warms_as_the_sun_sinks() {
    let mut last_night = None;
    for tenth in (-100..=900).step_by(25) {
        let elevation = (f64::from(tenth) / 10.0).to_radians() as f32;
        let to_sun = glam::Vec3::new(0.0, elevation.sin(), elevation.cos());
        let sky = SkyCube::procedural(to_sun);
        for face in &sky.faces {
            assert!(
                face.iter().flatten().all(|v| v.is_finite() && *v >= 0.0),
                "sun at {} deg",
                f64::from(tenth) / 10.0
            );
        }
        assert!(sky.ambient_tint.iter().all(|v| v.is_finite() && *v > 0.0));
        if tenth == -100 {
            last_night = Some(sky.upper_mean());
        }
    }
    let mean = |deg: f32| {
        SkyCube::procedural(glam::Vec3::new(
            0.0,
            deg.to_radians().sin(),
            deg.to_radians().cos(),
        ))
        .upper_mean()
    };
    let (noon, night) = (mean(60.0), last_night.expect("night"));
    assert!(
        facade_render::luminance(noon) > 5.0 * facade_render::luminance(night),
        "night is dark: {night} against {noon}"
    );
    // A clear sky is blue overhead; a low sun's light is warm.
    assert!(noon.z > noon.x, "{noon}");
    let warm = facade_render::sun_tint(glam::Vec3::new(0.0, 0.05, 1.0));
    let high = facade_render::sun_tint(glam::Vec3::new(0.0, 1.0, 0.0));
    assert!(
        warm[0] / warm[2] > 1.5 * high[0] / high[2],
        "{warm:?} against {high:?}"
    );
}

#[test]
fn the_cpu_tone_curves_are_the_gpu_ones() {
    // A flat facade under a light that does not reach the wall fully: ambient only, so the
    // frame is `tone(inverse_tone(photo) * ambient * exposure)`, computed here on the CPU.
    let mut doc = common::flat_doc();
    let mut light = doc.light().clone();
    (light.intensity, light.ambient) = (1.0, 0.2);
    light.position_m = glam::DVec3::new(0.0, 30.0, -40.0); // behind the wall
    doc.set_light(light).expect("light");
    let photo = common::test_photo();
    for curve in ToneMap::ALL {
        let settings = RenderSettings {
            ground: false,
            tone_map: curve,
            exposure_ev: 1.0,
            ..RenderSettings::default()
        };
        for backend in common::test_backends() {
            let frame = render_head_on(backend, &doc, &settings);
            // The sky's ambient tint colours the light; the exposure undoes it on a wall in full
            // light, here the wall gets 2^1 of the ambient over the calibration floor.
            let sky = SkyCube::procedural(-doc.light().direction().expect("dir").as_vec3());
            let ambient: [f64; 3] = sky.ambient_tint.map(|t| f64::from(t) * 0.2);
            let (x, y) = (32, 24);
            for (c, &light) in ambient.iter().enumerate() {
                let exposure = 2.0 / light.max(0.05);
                let p = f64::from(facade_render::srgb_to_linear(
                    f32::from(photo.get_pixel(x, y).0[c]) / 255.0,
                ));
                let want = tone_map(inverse_tone_map(p, curve) * light * exposure, curve);
                let got = f64::from(facade_render::srgb_to_linear(
                    f32::from(frame.color.get_pixel(x, y).0[c]) / 255.0,
                ));
                assert!(
                    (got - want).abs() < 0.02,
                    "{backend:?} {curve:?} channel {c}: {got:.4} against {want:.4}"
                );
            }
        }
    }
}

#[test]
fn a_frame_that_sees_no_glass_and_no_sky_skips_both_and_looks_the_same() {
    let doc = common::glass_grid();
    let (lo, hi) = doc.bounds_m();
    // Turned away from the facade, looking down at the ground in front of it.
    let down = OrbitCamera {
        target_m: glam::DVec3::new((lo.x + hi.x) / 2.0, 0.0, 15.0),
        yaw_deg: 180.0,
        pitch_deg: 60.0,
        distance_m: 5.0,
        fov_y_deg: 40.0,
    };
    let settings = RenderSettings::default();
    let off = RenderSettings {
        reflections: false,
        sky: false,
        ..settings.clone()
    };
    for backend in common::test_backends() {
        let frame = render(backend, &doc, &down, &settings, &SkySource::Procedural);
        let ran = frame.stats.ran();
        assert!(
            !ran.contains(&facade_render::PassKind::GLASS)
                && !ran.contains(&facade_render::PassKind::SKY),
            "{backend:?}: {ran:?}"
        );
        let reasons: Vec<&str> = frame.stats.skipped.iter().map(|s| s.1).collect();
        assert!(reasons.contains(&facade_render::plan::NO_GLASS_IN_VIEW_REASON));
        assert!(reasons.contains(&facade_render::plan::NO_SKY_IN_VIEW_REASON));
        let same = render(backend, &doc, &down, &off, &SkySource::Procedural);
        assert_eq!(
            frame.color, same.color,
            "{backend:?}: skipping changed nothing on screen"
        );
    }
}
