//! Rectification: generated facades seen by turned cameras come back fronto-parallel; hard
//! cases (already rectified, no lines, bad corners, huge outputs, rotated photos) behave.

use facade_split::rectify::{
    self, FocalSource, Homography, Image8, OutputLimits, RectifyOptions, camera_turn,
    similarity_residual, valid_area,
};
use facade_split::synth::{SynthSpec, generate};
use facade_split::{LumaRef, SplitError};

fn facade(seed: u64) -> Image8 {
    let f = generate(&SynthSpec {
        width_px: 640,
        height_px: 480,
        seed,
        floors: 5,
        columns: 6,
        ..SynthSpec::default()
    });
    Image8::from(f.rgb)
}

fn grey(img: &Image8) -> facade_split::Luma {
    facade_split::luma_of_rgb8(img.width_px, img.height_px, &img.data).unwrap()
}

fn corners(img: &Image8) -> [(f64, f64); 4] {
    let (w, h) = (f64::from(img.width_px), f64::from(img.height_px));
    [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
}

fn diag(img: &Image8) -> f64 {
    f64::from(img.width_px).hypot(f64::from(img.height_px))
}

/// The photo seen by a turned camera, cropped to its valid area, and the map to that crop.
fn turned(src: &Image8, focal: f64, yaw: f64, pitch: f64, roll: f64) -> (Image8, Homography) {
    let (w, h) = (src.width_px, src.height_px);
    let turn = camera_turn(w, h, focal * f64::from(w.max(h)), yaw, pitch, roll);
    rectify::warp_to_crop(src, &turn, valid_area(&turn, w, h).expect("a valid area"))
}

fn estimate(img: &Image8) -> Result<rectify::Rectification, SplitError> {
    let g = grey(img);
    rectify::estimate(g.view(), &RectifyOptions::default())
}

#[test]
fn turned_cameras_are_undone_to_a_similarity() {
    let src = facade(3);
    for (yaw, pitch, roll) in [(25.0, 12.0, 3.0), (-30.0, -8.0, -2.0), (15.0, 18.0, 0.0)] {
        let (warped, known) = turned(&src, 1.0, yaw, pitch, roll);
        let r = estimate(&warped).expect("rectifies");
        assert!(
            !r.unchanged,
            "yaw {yaw}: a turned photo is not rectified already"
        );
        let composed = known.then(&r.homography);
        let err = similarity_residual(&composed, &corners(&src)).unwrap() / diag(&src);
        assert!(
            err <= 0.01,
            "yaw {yaw} pitch {pitch} roll {roll}: composed map is {:.2} % of the diagonal from a similarity",
            100.0 * err
        );
        // Without the rectification the same measure fails: the test can fail.
        let raw = similarity_residual(&known, &corners(&src)).unwrap() / diag(&src);
        assert!(raw > 0.03, "the warp itself is {:.2} %", 100.0 * raw);
        // The output keeps about the input's resolution on the facade.
        let (iw, ih) = (f64::from(warped.width_px), f64::from(warped.height_px));
        let ratio = f64::from(r.out_width_px) * f64::from(r.out_height_px) / (iw * ih);
        assert!(
            (0.4..=1.6).contains(&ratio),
            "output/input pixel ratio {ratio:.2}"
        );
    }
}

#[test]
fn a_rectified_photo_comes_back_unchanged() {
    let src = facade(5);
    let r = estimate(&src).expect("rectifies");
    assert!(r.unchanged, "{:?}", r.notes);
    assert_eq!(r.homography, Homography::IDENTITY);
    assert_eq!(
        (r.out_width_px, r.out_height_px),
        (src.width_px, src.height_px)
    );
    for (x, y) in corners(&src) {
        let (u, v) = r.homography.apply(x, y).unwrap();
        assert!((u - x).abs() <= 0.5 && (v - y).abs() <= 0.5);
    }
}

#[test]
fn a_photo_without_lines_is_refused_with_a_hint() {
    let (w, h) = (320u32, 240u32);
    let flat = vec![128u8; (w * h) as usize];
    let mut state = 0x1234_5678_9ABC_DEF1u64;
    let noise: Vec<u8> = (0..w * h)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 56) as u8
        })
        .collect();
    for px in [flat, noise] {
        let err = rectify::estimate(
            LumaRef::from_u8(w, h, &px).unwrap(),
            &RectifyOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(err, SplitError::NoLines { .. }), "{err}");
        assert!(err.is_bad_input());
        assert!(err.to_string().contains("--corners"), "{err}");
    }
}

#[test]
fn corners_in_any_order_map_exactly_to_the_output_corners() {
    let src = facade(7);
    let (warped, known) = turned(&src, 1.2, 20.0, 10.0, 2.0);
    // The facade's corners in the warped photo are the original corners mapped: some fall
    // outside the crop, which is allowed within one photo size.
    let c = corners(&src).map(|(x, y)| known.apply(x, y).unwrap());
    let shuffled = [c[2], c[0], c[3], c[1]];
    let r = rectify::from_corners(
        warped.width_px,
        warped.height_px,
        shuffled,
        &RectifyOptions::default(),
    )
    .expect("corners rectify");
    let (ow, oh) = (f64::from(r.out_width_px), f64::from(r.out_height_px));
    let want = [(0.0, 0.0), (ow, 0.0), (ow, oh), (0.0, oh)];
    for (p, q) in c.iter().zip(want) {
        let m = r.homography.apply(p.0, p.1).unwrap();
        assert!(
            (m.0 - q.0).abs() < 1e-6 && (m.1 - q.1).abs() < 1e-6,
            "{m:?} vs {q:?}"
        );
    }
    // The aspect ratio comes from the vanishing points: 640 x 480 within 2 %.
    let aspect = ow / oh;
    assert!(
        (aspect / (640.0 / 480.0) - 1.0).abs() < 0.02,
        "aspect {aspect:.3}"
    );
    assert_eq!(r.focal_source, FocalSource::Estimated);
}

#[test]
fn collinear_crossing_and_far_corners_are_refused() {
    let opts = RectifyOptions::default();
    let bad = [
        [(0.0, 0.0), (10.0, 10.0), (20.0, 20.0), (30.0, 30.0)],
        [(0.0, 0.0), (100.0, 0.0), (50.0, 10.0), (50.0, 100.0)],
        [(5.0, 5.0), (5.0, 5.0), (90.0, 80.0), (5.0, 80.0)],
        [(0.0, 0.0), (f64::NAN, 0.0), (100.0, 100.0), (0.0, 100.0)],
        [(0.0, 0.0), (1e9, 0.0), (100.0, 100.0), (0.0, 100.0)],
    ];
    for c in bad {
        let err = rectify::from_corners(100, 100, c, &opts).unwrap_err();
        assert!(matches!(err, SplitError::BadCorners { .. }), "{c:?}: {err}");
        assert!(err.is_bad_input());
    }
    // A bow-tie order is just sorted.
    let bowtie = [(0.0, 0.0), (100.0, 100.0), (100.0, 0.0), (0.0, 100.0)];
    assert!(rectify::from_corners(100, 100, bowtie, &opts).is_ok());
}

#[test]
fn an_output_over_the_limits_is_refused_before_allocating() {
    // A thin sliver of corners: the output would need a huge magnification on one side.
    let opts = RectifyOptions {
        limits: OutputLimits {
            max_side_px: 2000,
            max_pixels: 1_000_000,
        },
        ..RectifyOptions::default()
    };
    let c = [(0.0, 0.0), (4000.0, 0.0), (4000.0, 3000.0), (0.0, 3000.0)];
    let err = rectify::from_corners(4000, 3000, c, &opts).unwrap_err();
    assert!(matches!(err, SplitError::RectifyTooLarge { .. }), "{err}");
}

#[test]
fn a_rotated_photo_is_rectified_up_to_the_quarter_turn() {
    let src = facade(9);
    let (warped, known) = turned(&src, 1.0, 20.0, 10.0, 1.0);
    // Rotate the warped photo 90 degrees clockwise.
    let (w, h) = (warped.width_px, warped.height_px);
    let mut data = vec![0u8; warped.data.len()];
    for y in 0..h {
        for x in 0..w {
            let (nx, ny) = (h - 1 - y, x);
            let (s, d) = (((y * w + x) * 3) as usize, ((ny * h + nx) * 3) as usize);
            data[d..d + 3].copy_from_slice(&warped.data[s..s + 3]);
        }
    }
    let rotated = Image8 {
        width_px: h,
        height_px: w,
        channels: 3,
        data,
    };
    let rot = Homography([0.0, -1.0, f64::from(h), 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    let r = estimate(&rotated).expect("rectifies");
    let composed = known.then(&rot).then(&r.homography);
    let err = similarity_residual(&composed, &corners(&src)).unwrap() / diag(&src);
    assert!(err <= 0.01, "{:.2} %", 100.0 * err);
}

#[test]
fn degenerate_inputs_give_errors_or_finite_maps_never_panics() {
    let opts = RectifyOptions::default();
    for (w, h) in [(2u32, 2u32), (3, 500), (500, 3), (7, 7)] {
        let px: Vec<u8> = (0..w * h)
            .map(|i| if (i % w) < w / 2 { 0 } else { 255 })
            .collect();
        match rectify::estimate(LumaRef::from_u8(w, h, &px).unwrap(), &opts) {
            Ok(r) => {
                assert!(r.homography.is_finite());
                assert!(r.out_width_px >= 2 && r.out_height_px >= 2);
            }
            Err(e) => assert!(e.is_bad_input(), "{e}"),
        }
    }
    // One strong line only: a direction is missing, and the result says what it assumed.
    let (w, h) = (400u32, 300u32);
    let px: Vec<u8> = (0..w * h)
        .map(|i| {
            if (i % w) as f64 > 150.0 + 0.2 * f64::from(i / w) {
                200
            } else {
                40
            }
        })
        .collect();
    match rectify::estimate(LumaRef::from_u8(w, h, &px).unwrap(), &opts) {
        Ok(r) => {
            assert!(r.homography.is_finite());
            assert!(!r.notes.is_empty(), "an assumption must be stated");
        }
        Err(e) => assert!(e.is_bad_input(), "{e}"),
    }
}

#[test]
fn the_facade_crop_keeps_more_of_the_facade_and_the_inscribed_one_only_photo_pixels() {
    let src = facade(11);
    let (warped, known) = turned(&src, 1.0, 30.0, 15.0, 2.0);
    let g = grey(&warped);
    let view = g.view();
    let run = |crop| {
        rectify::estimate(
            view,
            &RectifyOptions {
                crop,
                ..RectifyOptions::default()
            },
        )
        .expect("rectifies")
    };
    let (facade_crop, inscribed) = (run(rectify::Crop::Facade), run(rectify::Crop::Inscribed));
    // Share of a grid over the original facade that lands inside each output.
    let kept = |r: &rectify::Rectification| {
        let m = known.then(&r.homography);
        let (ow, oh) = (f64::from(r.out_width_px), f64::from(r.out_height_px));
        let mut n = 0;
        for i in 0..40 {
            for j in 0..30 {
                let (x, y) = (16.0 * f64::from(i) + 8.0, 16.0 * f64::from(j) + 8.0);
                if let Some((u, v)) = m.apply(x, y)
                    && (0.0..ow).contains(&u)
                    && (0.0..oh).contains(&v)
                {
                    n += 1;
                }
            }
        }
        f64::from(n) / 1200.0
    };
    let (kf, ki) = (kept(&facade_crop), kept(&inscribed));
    assert!(
        kf > ki + 0.05,
        "facade crop keeps {kf:.2}, inscribed {ki:.2}"
    );
    // Every inscribed output pixel comes from the photo.
    let inv = inscribed.homography.inverse().unwrap();
    let (w, h) = (f64::from(warped.width_px), f64::from(warped.height_px));
    for (u, v) in [
        (0.5, 0.5),
        (f64::from(inscribed.out_width_px) - 0.5, 0.5),
        (0.5, f64::from(inscribed.out_height_px) - 0.5),
        (
            f64::from(inscribed.out_width_px) - 0.5,
            f64::from(inscribed.out_height_px) - 0.5,
        ),
    ] {
        let (x, y) = inv.apply(u, v).unwrap();
        assert!(
            (-1.0..=w + 1.0).contains(&x) && (-1.0..=h + 1.0).contains(&y),
            "({x}, {y})"
        );
    }
    // The same map either way, up to the output frame.
    let a = similarity_residual(&known.then(&facade_crop.homography), &corners(&src)).unwrap();
    let b = similarity_residual(&known.then(&inscribed.homography), &corners(&src)).unwrap();
    assert!(
        (a - b).abs() < 1e-6 * diag(&src) + 0.01 * a.max(b),
        "{a} vs {b}"
    );
}
