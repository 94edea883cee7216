//! The pass registry: what the descriptors declare holds together (no GPU), a document's pass
//! settings are checked against them, and the FXAA pass, added through the registry alone,
//! runs only when switched on and brings the image closer to a supersampled one (GPU).

use facade_core::{EffectValue, OrbitCamera, RenderSettings};
use facade_render::{
    OffscreenRequest, PassKind, REGISTRY, SettingError, SettingKind, SkySource, Storage,
    check_settings, render_offscreen,
};
use image::RgbaImage;

use crate::common;

const FXAA: PassKind = PassKind::named("fxaa");

#[test]
fn setting_names_are_unique_and_what_a_setting_needs_is_a_switch_that_exists() {
    let mut seen = std::collections::BTreeSet::new();
    for d in REGISTRY {
        for spec in d.settings {
            let name = match spec.storage {
                Storage::Field { .. } => spec.key.to_owned(),
                Storage::Effect { .. } => format!("effects.{}.{}", d.kind.label(), spec.key),
            };
            assert!(seen.insert(name.clone()), "{name} is declared twice");
            for &(pass, key) in spec.needs {
                let needed = facade_render::descriptor_of(pass)
                    .and_then(|n| n.setting(key))
                    .unwrap_or_else(|| {
                        panic!("{name} needs {}.{key}, which no pass has", pass.label())
                    });
                assert!(
                    matches!(needed.kind, SettingKind::Switch),
                    "{name} needs a non-switch"
                );
            }
        }
    }
    assert!(
        REGISTRY.iter().any(|d| d.kind == FXAA) && FXAA.is_registered(),
        "the FXAA pass is registered"
    );
}

#[test]
fn the_document_fields_a_pass_declares_share_their_ranges_with_document_validation() {
    let defaults = RenderSettings::default();
    for d in REGISTRY {
        for spec in d.settings {
            let Storage::Field { get, set } = spec.storage else {
                continue;
            };
            let what = format!("{}.{}", d.kind.label(), spec.key);
            // The getter reads the field the setter writes, and the default is the document's.
            assert_eq!(spec.get(d.kind, &defaults), get(&defaults), "{what}");
            let mut s = defaults.clone();
            let probe = match spec.kind {
                SettingKind::Switch => f64::from(u8::from(get(&defaults) == 0.0)),
                SettingKind::Number { bounds, .. } | SettingKind::Whole { bounds } => bounds.max,
                SettingKind::Choice { options } => options[options.len() - 1].0,
            };
            set(&mut s, probe);
            assert_eq!(get(&s), probe, "{what}");
            assert!(
                facade_core::validate::render(&s).is_ok(),
                "{what} = {probe}, inside its declared range, is a valid document"
            );
            match spec.kind {
                SettingKind::Number { bounds, .. } | SettingKind::Whole { bounds } => {
                    // Just past the declared range, the document's own validation refuses it:
                    // both read the one range.
                    let mut past = defaults.clone();
                    set(&mut past, bounds.max + bounds.max.abs().max(1.0));
                    assert!(
                        facade_core::validate::render(&past).is_err(),
                        "{what} past {} must be refused",
                        bounds.max
                    );
                    // The descriptor brings any value into the range.
                    let mut clamped = defaults.clone();
                    spec.set(d.kind, &mut clamped, bounds.max * 10.0 + 10.0);
                    assert_eq!(get(&clamped), bounds.max, "{what}");
                }
                SettingKind::Choice { options } => {
                    for &(value, label) in options {
                        let mut s = defaults.clone();
                        set(&mut s, value);
                        assert!(facade_core::validate::render(&s).is_ok(), "{what} {label}");
                    }
                }
                SettingKind::Switch => {}
            }
        }
    }
}

#[test]
fn a_documents_pass_settings_are_checked_against_the_declarations() {
    let with = |pass: &str, key: &str, value: EffectValue| {
        let mut s = RenderSettings::default();
        s.set_effect(pass, key, value);
        check_settings(&s)
    };
    assert_eq!(check_settings(&RenderSettings::default()), Ok(()));
    assert_eq!(with("fxaa", "enabled", EffectValue::Switch(true)), Ok(()));
    assert_eq!(
        with("fxaa", "edge_threshold", EffectValue::Number(0.2)),
        Ok(())
    );
    assert!(matches!(
        with("bloom", "enabled", EffectValue::Switch(true)),
        Err(SettingError::UnknownPass { .. })
    ));
    assert!(matches!(
        with("fxaa", "strength", EffectValue::Number(1.0)),
        Err(SettingError::UnknownSetting { .. })
    ));
    // A field the format names is not a pass setting kept under effects.
    assert!(matches!(
        with("ssao", "ssao.samples", EffectValue::Number(8.0)),
        Err(SettingError::UnknownSetting { .. })
    ));
    for bad in [
        with("fxaa", "enabled", EffectValue::Number(1.0)),
        with("fxaa", "edge_threshold", EffectValue::Switch(true)),
        with("fxaa", "edge_threshold", EffectValue::Number(0.9)),
    ] {
        let err = bad.expect_err("refused");
        assert!(matches!(err, SettingError::BadValue { .. }), "{err}");
        assert!(err.to_string().contains("effects.fxaa."), "{err}");
    }
    // Set through the descriptor, a value is stored in range, survives JSON and reads back.
    let spec = facade_render::descriptor_of(FXAA)
        .and_then(|d| d.setting("edge_threshold"))
        .expect("declared");
    let mut s = RenderSettings::default();
    assert_eq!(spec.get(FXAA, &s), 0.125, "the declared default");
    spec.set(FXAA, &mut s, 7.0);
    assert_eq!(check_settings(&s), Ok(()));
    let back: RenderSettings =
        serde_json::from_str(&serde_json::to_string(&s).expect("json")).expect("parse");
    assert_eq!(
        spec.get(FXAA, &back),
        0.5,
        "clamped to the declared maximum"
    );
}

/// The window grid seen from the side, so its edges are slanted and step.
fn oblique() -> OrbitCamera {
    OrbitCamera {
        target_m: glam::DVec3::new(3.2, 2.4, 0.0),
        yaw_deg: 27.0,
        pitch_deg: 11.0,
        distance_m: 9.0,
        fov_y_deg: 45.0,
    }
}

fn render(settings: &RenderSettings, w: u32, h: u32) -> facade_render::OffscreenFrame {
    render_frame(settings, w, h, false)
}

fn render_with_layers(settings: &RenderSettings, w: u32, h: u32) -> facade_render::OffscreenFrame {
    render_frame(settings, w, h, true)
}

fn render_frame(
    settings: &RenderSettings,
    w: u32,
    h: u32,
    layers: bool,
) -> facade_render::OffscreenFrame {
    let (doc, _) = common::window_grid(-0.4);
    let photo = common::photo_image();
    let backend = common::test_backends()[0];
    render_offscreen(
        common::context(backend),
        &OffscreenRequest {
            doc: &doc,
            photo: &photo,
            camera: &oblique(),
            settings,
            sky: &SkySource::Procedural,
            width_px: w,
            height_px: h,
            layers,
        },
    )
    .expect("render")
}

/// `big` box-filtered down by `k` along each axis.
fn downsample(big: &RgbaImage, k: u32) -> RgbaImage {
    RgbaImage::from_fn(big.width() / k, big.height() / k, |x, y| {
        let mut sum = [0u32; 4];
        for dy in 0..k {
            for dx in 0..k {
                let p = big.get_pixel(x * k + dx, y * k + dy).0;
                for c in 0..4 {
                    sum[c] += u32::from(p[c]);
                }
            }
        }
        image::Rgba(sum.map(|s| ((s + k * k / 2) / (k * k)) as u8))
    })
}

/// Mean absolute difference (0..255, RGB) over the pixels where `mask` holds.
fn mean_error(a: &RgbaImage, b: &RgbaImage, mask: &[bool]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for ((pa, pb), &m) in a.pixels().zip(b.pixels()).zip(mask) {
        if m {
            sum += (0..3)
                .map(|c| f64::from(pa[c].abs_diff(pb[c])))
                .sum::<f64>()
                / 3.0;
            n += 1;
        }
    }
    sum / n.max(1) as f64
}

#[test]
fn fxaa_runs_only_when_on_and_brings_edges_closer_to_a_supersampled_frame() {
    let (w, h, k) = (160, 120, 4);
    let off = RenderSettings::default();
    let mut on = off.clone();
    on.set_effect("fxaa", "enabled", EffectValue::Switch(true));
    let plain = render(&off, w, h);
    assert!(
        plain.stats.skipped.contains(&(FXAA, "FXAA off")),
        "{:?}",
        plain.stats.skipped
    );
    let filtered = render(&on, w, h);
    assert_eq!(
        filtered.stats.ran().last(),
        Some(&FXAA),
        "FXAA runs last, after the wireframe"
    );
    let big = render_with_layers(&off, w * k, h * k);
    let truth = downsample(&big.color, k);
    // The geometric edges, from the supersampled frame alone (so neither candidate picks
    // them): pixels whose k x k samples there see more than one shape (or a shape and the
    // background).
    let ids = big.layers.expect("layers").shape_id;
    let edges: Vec<bool> = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let first = ids[(y * k * w * k + x * k) as usize];
            (0..k * k).any(|j| ids[((y * k + j / k) * w * k + x * k + j % k) as usize] != first)
        })
        .collect();
    let share = edges.iter().filter(|&&e| e).count() as f64 / edges.len() as f64;
    assert!(share > 0.02, "the oblique view has edges ({share})");
    assert!(share < 0.3, "edges are a minority of the pixels ({share})");
    let everywhere = vec![true; edges.len()];
    eprintln!(
        "FXAA over all pixels: {:.2} -> {:.2}",
        mean_error(&plain.color, &truth, &everywhere),
        mean_error(&filtered.color, &truth, &everywhere)
    );
    if let Ok(dir) = std::env::var("FXAA_DUMP") {
        plain.color.save(format!("{dir}/plain.png")).unwrap();
        filtered.color.save(format!("{dir}/fxaa.png")).unwrap();
        truth.save(format!("{dir}/truth.png")).unwrap();
    }
    let before = mean_error(&plain.color, &truth, &edges);
    let after = mean_error(&filtered.color, &truth, &edges);
    eprintln!(
        "FXAA at the edges: {before:.2} -> {after:.2} (of 255), {:.1} % of the pixels",
        share * 100.0
    );
    assert!(
        after < 0.85 * before,
        "FXAA brings the edges closer to the supersampled frame: {before:.2} -> {after:.2}"
    );
    // Flat parts of the image are left as they are: a pixel whose own and 4-neighbours' luma
    // differ by less than the minimum contrast keeps its value exactly.
    let luma = |p: &image::Rgba<u8>| {
        (0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2])) / 255.0
    };
    let img = &plain.color;
    let mut flat = 0;
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let l = [(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)].map(|(dx, dy): (i32, i32)| {
                luma(img.get_pixel((x as i32 + dx) as u32, (y as i32 + dy) as u32))
            });
            let range = l.iter().copied().fold(f64::MIN, f64::max)
                - l.iter().copied().fold(f64::MAX, f64::min);
            if range < 0.02 {
                flat += 1;
                assert_eq!(
                    img.get_pixel(x, y),
                    filtered.color.get_pixel(x, y),
                    "flat pixel {x},{y} changed"
                );
            }
        }
    }
    assert!(flat > (w * h / 4) as usize, "{flat} flat pixels checked");
}
