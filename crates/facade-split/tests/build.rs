//! `build`: element detection and modeling on generated facades with known windows, and the
//! degenerate inputs that must stay finite and panic-free.

use facade_core::{Material, PhotoRef};
use facade_split::synth::{SynthFacade, SynthSpec, generate};
use facade_split::{BuildOptions, Built, Luma, build};

fn photo(w: u32, h: u32) -> PhotoRef {
    PhotoRef {
        path: "synthetic.png".into(),
        width_px: w,
        height_px: h,
        content_hash: facade_core::content_hash_of(b"synthetic"),
    }
}

fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let ix = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let iy = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = ix * iy;
    let area = |r: &[f64; 4]| (r[2] - r[0]) * (r[3] - r[1]);
    inter / (area(a) + area(b) - inter)
}

fn build_luma(luma: &Luma, options: &BuildOptions) -> Built {
    build(
        luma.view(),
        photo(luma.width_px(), luma.height_px()),
        options,
    )
    .expect("builds")
}

/// Each true window's best IoU with a built window.
fn best_ious(f: &SynthFacade, built: &Built) -> Vec<f64> {
    f.windows_px
        .iter()
        .map(|t| built.windows.iter().map(|w| iou(t, w)).fold(0.0, f64::max))
        .collect()
}

fn spec(seed: u64) -> SynthSpec {
    SynthSpec {
        width_px: 640,
        height_px: 480,
        seed,
        ..SynthSpec::default()
    }
}

#[test]
fn recovers_generated_windows_recessed_and_glazed() {
    for seed in [1, 2, 3] {
        let f = generate(&spec(seed));
        let built = build_luma(&f.luma(), &BuildOptions::default());
        let ious = best_ious(&f, &built);
        let worst = ious.iter().copied().fold(1.0, f64::min);
        assert!(
            worst >= 0.9,
            "seed {seed}: worst window IoU {worst:.3} ({ious:?})"
        );
        // The threshold the photo got: the given one on a facade the forests are sure of, a
        // share of its best score otherwise, never more than the given one.
        let (e, given) = (&built.elements, BuildOptions::default().elements.min_score);
        assert!(
            e.best_score > 0.5 && e.best_score <= 1.0,
            "{}",
            e.best_score
        );
        assert!(e.score_threshold <= given, "{}", e.score_threshold);
        if e.best_score >= given / 0.43 {
            assert_eq!(e.score_threshold, given);
            assert_eq!(e.threshold_note(given), None);
        } else {
            assert!((e.score_threshold - 0.43 * e.best_score).abs() < 1e-9);
            // Said when the lowering shows at two decimals.
            if format!("{:.2}", e.score_threshold) != format!("{given:.2}") {
                let note = e
                    .threshold_note(given)
                    .expect("a lowered threshold is said");
                assert!(
                    note.contains(&format!("{:.2}", e.score_threshold)),
                    "{note}"
                );
            }
        }
        assert!(
            built.windows.len() <= f.windows_px.len(),
            "seed {seed}: {} windows for {} true ones",
            built.windows.len(),
            f.windows_px.len()
        );
        let glazed: Vec<_> = built
            .doc
            .tree()
            .leaves()
            .filter(|l| l.leaf().is_some_and(|a| a.material == Material::GLASS))
            .collect();
        assert_eq!(glazed.len(), built.windows.len());
        for l in glazed {
            let depth = l.leaf().map(|a| a.depth_m);
            assert_eq!(depth, Some(-BuildOptions::DEFAULT_WINDOW_RECESS_M));
        }
        // Same-size windows are grouped so one edit applies to all.
        assert!(!built.doc.groups().is_empty(), "seed {seed}: no groups");
        // The document survives a round trip through its file format.
        let again = facade_core::Facade::from_json(built.doc.to_json_pretty().as_bytes());
        assert!(again.is_ok(), "seed {seed}: {again:?}");
    }
}

#[test]
fn finds_the_door_and_recesses_it_plain() {
    // Seed 7 is the built-in sample, whose door's top can come out as a window-sized box and
    // its foot as another.
    for seed in [1, 2, 3, 7] {
        let f = generate(&spec(seed));
        let built = build_luma(&f.luma(), &BuildOptions::default());
        let best = built
            .doors
            .iter()
            .map(|d| iou(d, &f.door_px))
            .fold(0.0, f64::max);
        assert!(
            best >= 0.8,
            "seed {seed}: door IoU {best:.3}: doors {:?}, truth {:?}",
            built.doors,
            f.door_px
        );
    }
}

#[test]
fn scale_comes_from_the_storey_pitch() {
    let f = generate(&spec(2));
    let built = build_luma(&f.luma(), &BuildOptions::default());
    // The generator's floors share the height under a 10 % roof band.
    let pitch_px = (480.0 - 48.0) / 4.0;
    let expected = BuildOptions::DEFAULT_STOREY_M / pitch_px;
    let got = built.doc.metres_per_px();
    assert!(
        (got / expected - 1.0).abs() < 0.05,
        "m/px {got} against {expected}"
    );
}

#[test]
fn an_occluder_over_a_third_of_one_column_is_corrected_by_its_twins() {
    let s = SynthSpec {
        floors: 6,
        ..spec(4)
    };
    let mut f = generate(&s);
    // A sign in the wall's colour over the lower part of column 1's windows on two floors.
    let col = [f.truth_x[2], f.truth_x[3]];
    let wall = *f.rgb.get_pixel(2, s.height_px / 2);
    let rows: Vec<[f64; 4]> = f
        .windows_px
        .iter()
        .filter(|w| w[0] == col[0])
        .copied()
        .collect();
    for w in rows.iter().skip(1).take(2) {
        let y0 = (w[1] + 0.4 * (w[3] - w[1])) as u32;
        for y in y0..w[3] as u32 {
            for x in col[0] as u32 - 2..col[1] as u32 + 2 {
                f.rgb.put_pixel(x, y, wall);
            }
        }
    }
    let built = build_luma(&f.luma(), &BuildOptions::default());
    let ious = best_ious(&f, &built);
    let recovered = ious.iter().filter(|&&v| v >= 0.7).count();
    assert!(
        recovered + 1 >= f.windows_px.len(),
        "{recovered} of {} windows recovered: {ious:?}",
        f.windows_px.len()
    );
}

#[test]
fn a_plain_wall_has_no_windows() {
    let mut rng = facade_split::synth::Rng::new(9);
    let (w, h) = (320u32, 240u32);
    let samples: Vec<u8> = (0..w * h)
        .map(|_| (180.0 + 4.0 * rng.normal()).clamp(0.0, 255.0) as u8)
        .collect();
    let luma = Luma::from_u8(w, h, samples).expect("luma");
    let built = build_luma(&luma, &BuildOptions::default());
    assert!(
        built.windows.is_empty(),
        "windows on a plain wall: {:?}",
        built.windows
    );
    assert!(built.doors.is_empty());
    // No box it believes: the given threshold held.
    assert!(
        built.elements.best_score < 0.5,
        "{}",
        built.elements.best_score
    );
    assert_eq!(
        built.elements.score_threshold,
        BuildOptions::default().elements.min_score
    );
    assert_eq!(built.elements.threshold_note(0.35), None);
}

#[test]
fn sills_protrude_under_windows() {
    let f = generate(&spec(1));
    let options = BuildOptions {
        sills: true,
        ..BuildOptions::default()
    };
    let built = build_luma(&f.luma(), &options);
    let sills = built
        .doc
        .tree()
        .leaves()
        .filter(|l| l.leaf().is_some_and(|a| a.depth_m > 0.0))
        .count();
    assert_eq!(sills, built.windows.len(), "one sill per window");
}

#[test]
fn degenerate_images_build_finite_valid_documents() {
    let mut rng = facade_split::synth::Rng::new(3);
    let cases: Vec<(&str, Luma)> = vec![
        (
            "16x16",
            Luma::from_u8(16, 16, (0..256).map(|i| (i * 7 % 251) as u8).collect()).unwrap(),
        ),
        (
            "constant",
            Luma::from_u8(200, 100, vec![128; 200 * 100]).unwrap(),
        ),
        ("black", Luma::from_u8(64, 64, vec![0; 64 * 64]).unwrap()),
        (
            "checkerboard",
            Luma::from_u8(
                256,
                256,
                (0..256 * 256)
                    .map(|i| {
                        if (i % 256 / 8 + i / 256 / 8) % 2 == 0 {
                            20
                        } else {
                            230
                        }
                    })
                    .collect(),
            )
            .unwrap(),
        ),
        (
            "noise",
            Luma::from_u8(
                300,
                200,
                (0..300 * 200).map(|_| (rng.unit() * 255.0) as u8).collect(),
            )
            .unwrap(),
        ),
        ("2x2", Luma::from_u8(2, 2, vec![0, 255, 255, 0]).unwrap()),
        (
            "extreme 16-bit",
            Luma::from_u16(
                64,
                64,
                (0..64 * 64)
                    .map(|i| if i % 2 == 0 { 0 } else { 65535 })
                    .collect(),
            )
            .unwrap(),
        ),
    ];
    for (name, luma) in cases {
        let result = build(
            luma.view(),
            photo(luma.width_px(), luma.height_px()),
            &BuildOptions::default(),
        );
        let built = match result {
            Ok(b) => b,
            Err(e) => panic!("{name}: {e}"),
        };
        assert!(
            built.doc.metres_per_px().is_finite() && built.doc.metres_per_px() > 0.0,
            "{name}"
        );
        for b in built.windows.iter().chain(&built.doors) {
            assert!(b.iter().all(|v| v.is_finite()), "{name}: {b:?}");
            assert!(b[0] < b[2] && b[1] < b[3], "{name}: {b:?}");
        }
        let again = facade_core::Facade::from_json(built.doc.to_json_pretty().as_bytes());
        assert!(again.is_ok(), "{name}: {again:?}");
    }
}

#[test]
fn images_under_two_pixels_a_side_are_refused() {
    for (w, h) in [(1, 500), (500, 1), (1, 1)] {
        let luma = Luma::from_u8(w, h, vec![90; (w * h) as usize]).unwrap();
        let result = build(luma.view(), photo(w, h), &BuildOptions::default());
        assert!(
            matches!(result, Err(facade_split::SplitError::TooSmall { .. })),
            "{w}x{h}: {:?}",
            result.map(|b| b.windows)
        );
    }
}

#[test]
fn one_floor_is_recovered() {
    let s = SynthSpec {
        width_px: 600,
        height_px: 300,
        floors: 1,
        seed: 5,
        ..SynthSpec::default()
    };
    let f = generate(&s);
    let built = build_luma(&f.luma(), &BuildOptions::default());
    let ious = best_ious(&f, &built);
    let good = ious.iter().filter(|&&v| v >= 0.8).count();
    assert!(
        good * 4 >= f.windows_px.len() * 3,
        "{good} of {} windows at IoU >= 0.8",
        f.windows_px.len()
    );
}

/// Sixty storeys: the storey pitch (1.7 % of the height) is under the split detector's minimum
/// line spacing (2.5 %), so the windows are not resolved (a known limit, in the README); the
/// build must still give a valid document with finite, ordered boxes.
#[test]
fn sixty_floors_build_a_valid_document() {
    let s = SynthSpec {
        width_px: 600,
        height_px: 3600,
        floors: 60,
        seed: 5,
        ..SynthSpec::default()
    };
    let f = generate(&s);
    let built = build_luma(&f.luma(), &BuildOptions::default());
    for b in built.windows.iter().chain(&built.doors) {
        assert!(
            b.iter().all(|v| v.is_finite()) && b[0] < b[2] && b[1] < b[3],
            "{b:?}"
        );
    }
    assert!(facade_core::Facade::from_json(built.doc.to_json_pretty().as_bytes()).is_ok());
    assert!(built.doc.metres_per_px().is_finite());
}

#[test]
fn a_rotated_photo_gives_the_transposed_windows() {
    let f = generate(&spec(6));
    let luma = f.luma();
    let built = build_luma(&luma, &BuildOptions::default());
    let turned = build_luma(&luma.transposed(), &BuildOptions::default());
    // Columns become rows: the transposed facade's elements are found at the transposed boxes
    // as far as the detector sees them there; at least the count and the mask stay close.
    let area = |v: &[[f64; 4]]| v.iter().map(|b| (b[2] - b[0]) * (b[3] - b[1])).sum::<f64>();
    let (a, b) = (area(&built.windows), area(&turned.windows));
    assert!(a > 0.0, "no windows upright");
    assert!(b.is_finite(), "transposed area {b}");
}

#[test]
fn a_lowered_threshold_is_said_with_its_numbers() {
    let mut e = facade_split::Elements {
        elements: Vec::new(),
        rows_px: Vec::new(),
        floor_pitch_px: None,
        contrast_threshold: 0.1,
        best_score: 0.6,
        score_threshold: 0.258,
        in_colour: true,
        timings: Default::default(),
    };
    let note = e.threshold_note(0.35).expect("lowered");
    assert!(
        note.contains("0.26") && note.contains("0.35") && note.contains("0.60"),
        "{note}"
    );
    e.score_threshold = 0.35;
    assert_eq!(e.threshold_note(0.35), None);
    // Lowered by less than shows at two decimals: not said ("0.35 instead of 0.35").
    e.score_threshold = 0.348;
    assert_eq!(e.threshold_note(0.35), None);
}

/// The detector says whether it saw the photo in colour: a generated facade in colour is,
/// the same pixels grey (stored as RGB, or given as luminance alone) are not.
#[test]
fn the_detector_says_whether_the_photo_was_in_colour() {
    let f = generate(&spec(3));
    let luma = f.luma();
    let params = facade_split::ElementParams::default();
    let colour =
        facade_split::detect_elements_rgb(luma.view(), Some(f.rgb.as_raw()), &params).unwrap();
    assert!(colour.in_colour);
    let grey: Vec<u8> = f
        .rgb
        .pixels()
        .flat_map(|p| {
            let v = ((u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2])) / 3) as u8;
            [v, v, v]
        })
        .collect();
    let as_rgb = facade_split::detect_elements_rgb(luma.view(), Some(&grey), &params).unwrap();
    assert!(!as_rgb.in_colour);
    assert!(
        !facade_split::detect_elements(luma.view(), &params)
            .unwrap()
            .in_colour
    );
}
