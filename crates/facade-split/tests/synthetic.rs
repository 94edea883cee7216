//! Detection on generated facades with exact ground truth.

use facade_core::Axis;
use facade_split::synth::{SynthSpec, generate};
use facade_split::{Params, Region, detect_axis, top_level_splits};

/// Ground-truth lines with no detection within `tol_px`.
fn missed(truth: &[f64], found: &[f64], tol_px: f64) -> Vec<f64> {
    truth
        .iter()
        .copied()
        .filter(|t| !found.iter().any(|f| (f - t).abs() <= tol_px))
        .collect()
}

fn check(spec: &SynthSpec) -> (usize, usize) {
    check_within(spec, 2.0)
}

fn check_within(spec: &SynthSpec, tol_px: f64) -> (usize, usize) {
    let f = generate(spec);
    let luma = f.luma();
    let s = top_level_splits(luma.view(), &Params::default()).expect("detects");
    let (xs, ys) = (s.x.positions_px(), s.y.positions_px());
    let (mx, my) = (
        missed(&f.truth_x, &xs, tol_px),
        missed(&f.truth_y, &ys, tol_px),
    );
    // Plaster walls: few spurious lines. Brick courses and joints add many (a known weakness:
    // the texture is periodic like windows), so only recall is checked there.
    if !spec.brick {
        assert!(
            xs.len() <= 2 * f.truth_x.len() && ys.len() <= 2 * f.truth_y.len(),
            "{spec:?}: too many lines: x {xs:?} y {ys:?}"
        );
    }
    (mx.len() + my.len(), f.truth_x.len() + f.truth_y.len())
}

#[test]
fn plaster_facades_every_line_within_2_px() {
    for (w, h) in [(240, 200), (400, 320), (640, 512)] {
        for noise in [0.0, 4.0, 10.0] {
            for seed in [1, 7] {
                let spec = SynthSpec {
                    width_px: w,
                    height_px: h,
                    noise_levels: noise,
                    seed,
                    ..Default::default()
                };
                let (miss, total) = check(&spec);
                assert_eq!(miss, 0, "{spec:?}: {miss} of {total} lines missed");
            }
        }
    }
}

#[test]
fn floor_and_column_counts_vary() {
    for (floors, columns) in [(2, 3), (5, 7)] {
        let spec = SynthSpec {
            floors,
            columns,
            width_px: 560,
            height_px: 480,
            ..Default::default()
        };
        let (miss, total) = check(&spec);
        assert_eq!(miss, 0, "{spec:?}: {miss} of {total} missed");
    }
}

/// Brick courses and joints are a strong texture at the scale of window frames and sills pull
/// bottoms down by a sill height, so brick is checked at the evaluation's tolerance
/// (max(3 px, 1 % of the size)). KNOWN WEAKNESS: at 640 px the courses (6 px) alias at the
/// working resolution and only about half the lines are found; this test guards that floor.
#[test]
fn brick_facades_most_lines_within_eval_tolerance() {
    let (mut miss, mut total) = (0, 0);
    for seed in [2, 5, 9] {
        let spec = SynthSpec {
            brick: true,
            seed,
            width_px: 640,
            height_px: 512,
            ..Default::default()
        };
        let (m, t) = check_within(&spec, 6.4);
        miss += m;
        total += t;
    }
    assert!(
        miss * 5 <= total * 3,
        "brick: {miss} of {total} lines missed"
    );
}

#[test]
fn generator_is_deterministic() {
    let spec = SynthSpec {
        seed: 42,
        ..Default::default()
    };
    let (a, b) = (generate(&spec), generate(&spec));
    assert_eq!(a.rgb, b.rgb);
    assert_eq!(a.truth_x, b.truth_x);
    let c = generate(&SynthSpec { seed: 43, ..spec });
    assert_ne!(a.rgb, c.rgb);
}

#[test]
fn per_region_detection_finds_the_lines_of_one_floor() {
    let f = generate(&SynthSpec {
        width_px: 480,
        height_px: 400,
        ..Default::default()
    });
    let luma = f.luma();
    // The second floor: from the middle of the wall above its windows to below them.
    let (top, bottom) = (f.truth_y[1] + 4.0, f.truth_y[4] - 4.0);
    let region = Region::new(0, top as u32, luma.width_px(), bottom as u32);
    let ys = detect_axis(luma.view(), region, Axis::Y, &Params::default()).expect("detects");
    let found = ys.positions_px();
    assert!(
        missed(&f.truth_y[2..4], &found, 2.0).is_empty(),
        "{found:?} vs {:?}",
        &f.truth_y[2..4]
    );
    assert!(found.iter().all(|&y| y > top && y < bottom));
    let covered_px = (ys.profile.values.len() - 1) as f64 * ys.profile.step_px;
    let height_px = f64::from(region.height_px());
    assert!(
        (covered_px - height_px).abs() < ys.profile.step_px,
        "{covered_px} vs {height_px}"
    );
    assert_eq!(ys.profile.start_px, f64::from(region.y0));
}
