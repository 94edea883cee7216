//! Hard inputs and invariances: never panic, never NaN, splits unchanged by brightness changes,
//! transposition swaps axes exactly, 16-bit equals 8-bit.

use facade_core::Axis;
use facade_split::synth::{Rng, SynthSpec, generate};
use facade_split::{Luma, Params, RegionSplits, Samples, top_level_splits};

fn run(luma: &Luma) -> RegionSplits {
    let s = top_level_splits(luma.view(), &Params::default()).expect("detects");
    for a in [&s.x, &s.y] {
        assert!(
            a.profile.values.iter().all(|v| v.is_finite()),
            "non-finite profile"
        );
        assert!(
            a.splits
                .iter()
                .all(|p| p.position_px.is_finite() && p.strength.is_finite())
        );
    }
    s
}

fn facade_u8() -> Luma {
    let rgb = generate(&SynthSpec {
        width_px: 300,
        height_px: 240,
        ..Default::default()
    })
    .rgb;
    let grey = image::DynamicImage::ImageRgb8(rgb).into_luma8();
    let (w, h) = grey.dimensions();
    Luma::from_u8(w, h, grey.into_raw()).expect("sizes")
}

fn u8_samples(l: &Luma) -> &[u8] {
    match l.samples() {
        Samples::U8(v) => v,
        Samples::U16(_) => panic!("expected 8-bit"),
    }
}

#[test]
fn degenerate_images_give_no_splits() {
    let cases = [
        Luma::from_u8(1, 1, vec![7]).expect("1x1"),
        Luma::from_u8(1, 50, (0..50).map(|i| (i * 5) as u8).collect()).expect("1xN"),
        Luma::from_u8(50, 1, (0..50).map(|i| (i * 5) as u8).collect()).expect("Nx1"),
        Luma::from_u8(64, 48, vec![128; 64 * 48]).expect("constant"),
        Luma::from_u8(64, 48, vec![255; 64 * 48]).expect("saturated"),
        Luma::from_u16(64, 48, vec![0; 64 * 48]).expect("black"),
    ];
    for luma in &cases {
        let s = run(luma);
        let n = s.x.splits.len() + s.y.splits.len();
        assert_eq!(n, 0, "{}x{}: {s:?}", luma.width_px(), luma.height_px());
    }
}

#[test]
fn tiny_checkerboard_splits_only_in_the_middle() {
    let s = run(&Luma::from_u16(2, 2, vec![0, 65535, 65535, 0]).expect("2x2"));
    for a in [&s.x, &s.y] {
        assert!(
            a.splits
                .iter()
                .all(|p| p.position_px > 0.0 && p.position_px < 2.0),
            "{a:?}"
        );
    }
}

#[test]
fn noise_gives_few_splits() {
    let mut rng = Rng::new(3);
    let (w, h) = (200u32, 160u32);
    let noise: Vec<u8> = (0..w * h).map(|_| (rng.next_u64() & 0xff) as u8).collect();
    let s = run(&Luma::from_u8(w, h, noise).expect("sizes"));
    // Pure noise has no lines; a few chance peaks (under 1 per 10 % of the extent) are allowed.
    assert!(s.x.splits.len() <= 10 && s.y.splits.len() <= 10, "{s:?}");
}

#[test]
fn empty_and_mismatched_buffers_are_errors() {
    assert!(Luma::from_u8(0, 5, vec![]).is_err());
    assert!(Luma::from_u8(3, 3, vec![0; 8]).is_err());
    let luma = facade_u8();
    let outside = facade_split::Region::new(0, 0, luma.width_px() + 1, 10);
    assert!(facade_split::detect_axis(luma.view(), outside, Axis::X, &Params::default()).is_err());
}

#[test]
fn brightness_scale_and_offset_leave_splits_unchanged() {
    let base = facade_u8();
    let (w, h) = (base.width_px(), base.height_px());
    let v = u8_samples(&base);
    let reference = run(&base);
    assert!(!reference.x.splits.is_empty() && !reference.y.splits.is_empty());
    // Exact on the 16-bit scale: 128 v vs 64 v, and 128 v + 20,000.
    let wide = |f: &dyn Fn(u16) -> u16| {
        run(&Luma::from_u16(w, h, v.iter().map(|&s| f(u16::from(s))).collect()).expect("sizes"))
    };
    let (a, b, c) = (
        wide(&|s| s * 128),
        wide(&|s| s * 64),
        wide(&|s| s * 128 + 20_000),
    );
    assert_eq!(a.x.positions_px(), b.x.positions_px());
    assert_eq!(a.y.positions_px(), b.y.positions_px());
    assert_eq!(a.x.positions_px(), c.x.positions_px());
    assert_eq!(a.y.positions_px(), c.y.positions_px());
    // 8-bit x 0.5 (rounded): the same lines within 1 px.
    let half =
        run(&Luma::from_u8(w, h, v.iter().map(|&s| s.div_ceil(2)).collect()).expect("sizes"));
    for (p, q) in [(&reference.x, &half.x), (&reference.y, &half.y)] {
        let (p, q) = (p.positions_px(), q.positions_px());
        assert_eq!(p.len(), q.len(), "{p:?} vs {q:?}");
        assert!(
            p.iter().zip(&q).all(|(a, b)| (a - b).abs() <= 1.0),
            "{p:?} vs {q:?}"
        );
    }
}

#[test]
fn transposing_swaps_axes_exactly() {
    for luma in [
        facade_u8(),
        generate(&SynthSpec {
            width_px: 700,
            height_px: 380,
            seed: 4,
            ..Default::default()
        })
        .luma(),
    ] {
        let (a, b) = (run(&luma), run(&luma.transposed()));
        assert!(!a.x.splits.is_empty());
        assert_eq!(a.x.positions_px(), b.y.positions_px());
        assert_eq!(a.y.positions_px(), b.x.positions_px());
        assert_eq!(a.x.profile.values, b.y.profile.values);
    }
}

#[test]
fn sixteen_bit_matches_eight_bit() {
    let base = facade_u8();
    let wide: Vec<u16> = u8_samples(&base)
        .iter()
        .map(|&s| u16::from(s) * 257)
        .collect();
    let w16 = Luma::from_u16(base.width_px(), base.height_px(), wide).expect("sizes");
    assert_eq!(run(&base), run(&w16));
    // The same through PNG encoding and decoding, colour included.
    let rgb = generate(&SynthSpec {
        width_px: 200,
        height_px: 160,
        ..Default::default()
    })
    .rgb;
    let rgb16 = image::DynamicImage::ImageRgb8(rgb.clone()).into_rgb16();
    let (l8, l16) = (
        facade_split::luma_of(rgb.into()),
        facade_split::luma_of(rgb16.into()),
    );
    assert_eq!(run(&l8), run(&l16));
}
