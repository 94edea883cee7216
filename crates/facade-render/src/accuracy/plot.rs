//! A plot of the sweep without text: error (y) against milliseconds (x), one colour per knob,
//! each knob's settings joined in sweep order. Both axes start at 0 and end at a round number
//! (1, 2 or 5 times a power of ten) with ten tick marks; [`plot_legend`] names
//! the colours and the axis ends.

use image::{Rgb, RgbImage};

use super::AccuracyRow;

const WIDTH_PX: u32 = 640;
const HEIGHT_PX: u32 = 400;
/// Left, right, top, bottom margins around the plot area.
const MARGIN_PX: (u32, u32, u32, u32) = (40, 16, 16, 32);
const TICKS: u32 = 10;

/// Colours given to the knobs in the order they first appear in the rows (then repeating).
pub const PLOT_COLOURS: [(&str, [u8; 3]); 8] = [
    ("blue", [31, 119, 180]),
    ("orange", [255, 127, 14]),
    ("green", [44, 160, 44]),
    ("red", [214, 39, 40]),
    ("purple", [148, 103, 189]),
    ("brown", [140, 86, 75]),
    ("pink", [227, 119, 194]),
    ("grey", [127, 127, 127]),
];

/// The knobs in order of first appearance.
fn knobs(rows: &[AccuracyRow]) -> Vec<&str> {
    let mut knobs: Vec<&str> = Vec::new();
    for r in rows {
        if !knobs.contains(&r.knob.as_str()) {
            knobs.push(&r.knob);
        }
    }
    knobs
}

/// The smallest 1, 2 or 5 times a power of ten at or above `v` (1 for no positive value).
fn axis_max(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return 1.0;
    }
    let decade = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|m| *m >= v * (1.0 - 1e-12))
        .unwrap_or(10.0 * decade)
}

/// The ends of both axes: (ms, error).
fn ranges(rows: &[AccuracyRow]) -> (f64, f64) {
    let max = |f: fn(&AccuracyRow) -> f64| {
        rows.iter()
            .map(f)
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max)
    };
    (axis_max(max(|r| r.ms)), axis_max(max(|r| r.error)))
}

/// One line per knob, `knob: colour`, then the axis ends, for a caption.
pub fn plot_legend(rows: &[AccuracyRow]) -> String {
    let (ms_max, error_max) = ranges(rows);
    let colours: Vec<String> = knobs(rows)
        .iter()
        .enumerate()
        .map(|(i, k)| format!("{k}: {}", PLOT_COLOURS[i % PLOT_COLOURS.len()].0))
        .collect();
    format!(
        "Plot: error (y, 0 to {error_max}) against ms (x, 0 to {ms_max}), ten ticks per axis; {}.",
        colours.join(", ")
    )
}

/// Draws the plot, 640x400 pixels on white.
pub fn plot_png(rows: &[AccuracyRow]) -> RgbImage {
    let mut img = RgbImage::from_pixel(WIDTH_PX, HEIGHT_PX, Rgb([255, 255, 255]));
    let (l, r, t, b) = MARGIN_PX;
    let (x0, x1, y0, y1) = (l, WIDTH_PX - r, HEIGHT_PX - b, t);
    draw_axes(&mut img, (x0, x1, y0, y1));
    let (ms_max, error_max) = ranges(rows);
    let to_px = |row: &AccuracyRow| {
        let fx = (row.ms / ms_max).clamp(0.0, 1.0);
        let fy = (row.error / error_max).clamp(0.0, 1.0);
        (
            f64::from(x0) + fx * f64::from(x1 - x0),
            f64::from(y0) - fy * f64::from(y0 - y1),
        )
    };
    for (i, knob) in knobs(rows).into_iter().enumerate() {
        let colour = Rgb(PLOT_COLOURS[i % PLOT_COLOURS.len()].1);
        let points: Vec<(f64, f64)> = rows
            .iter()
            .filter(|row| row.knob == knob && row.ms.is_finite() && row.error.is_finite())
            .map(to_px)
            .collect();
        for pair in points.windows(2) {
            line(&mut img, pair[0], pair[1], colour);
        }
        for &p in &points {
            dot(&mut img, p, colour);
        }
    }
    img
}

/// Light grid lines, the two axes and tick marks (longer at the half-way tick).
fn draw_axes(img: &mut RgbImage, (x0, x1, y0, y1): (u32, u32, u32, u32)) {
    let (grid, axis) = (Rgb([230, 230, 230]), Rgb([0, 0, 0]));
    for i in 0..=TICKS {
        let x = x0 + (x1 - x0) * i / TICKS;
        let y = y0 - (y0 - y1) * i / TICKS;
        let tick = if i == TICKS / 2 { 8 } else { 4 };
        for yy in y1..=y0 {
            put(img, x, yy, grid);
        }
        for xx in x0..=x1 {
            put(img, xx, y, grid);
        }
        for d in 1..=tick {
            put(img, x, y0 + d, axis);
            put(img, x0 - d, y, axis);
        }
    }
    for x in x0..=x1 {
        put(img, x, y0, axis);
    }
    for y in y1..=y0 {
        put(img, x0, y, axis);
    }
}

fn put(img: &mut RgbImage, x: u32, y: u32, c: Rgb<u8>) {
    if x < img.width() && y < img.height() {
        img.put_pixel(x, y, c);
    }
}

/// A line two pixels wide from `a` to `b`.
fn line(img: &mut RgbImage, a: (f64, f64), b: (f64, f64), c: Rgb<u8>) {
    let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as u32;
    for s in 0..=steps {
        let f = f64::from(s) / f64::from(steps);
        let (x, y) = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
        for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)] {
            put(img, (x + dx) as u32, (y + dy) as u32, c);
        }
    }
}

/// A filled 7x7 square with a black outline centred on `p`.
fn dot(img: &mut RgbImage, p: (f64, f64), c: Rgb<u8>) {
    let (cx, cy) = (p.0.round() as i64, p.1.round() as i64);
    for dy in -3..=3i64 {
        for dx in -3..=3i64 {
            let edge = dx.abs() == 3 || dy.abs() == 3;
            let (x, y) = (cx + dx, cy + dy);
            if x >= 0 && y >= 0 {
                put(
                    img,
                    x as u32,
                    y as u32,
                    if edge { Rgb([0, 0, 0]) } else { c },
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_max_rounds_up_to_one_two_or_five() {
        for (v, want) in [(0.3, 0.5), (0.5, 0.5), (1.7, 2.0), (7.0, 10.0), (0.0, 1.0)] {
            let got = axis_max(v);
            assert!((got - want).abs() < 1e-12, "{v}: {got}");
        }
    }
}
