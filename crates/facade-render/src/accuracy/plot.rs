//! A plot of the sweep: one panel per metric, each with an error (y) against milliseconds of the
//! passes its knobs affect (x), since the two families cost very different times. The AO panel
//! (left) plots the RMSE; the shadow panel (right) plots the mean absolute error with the edges
//! included, since outside the edge band the mismatch is usually zero at every setting and the
//! difference between settings lies at the edges. One colour per knob, each knob's settings joined
//! in sweep order and labelled with their value. Both axes of a panel start at 0 and end at a
//! round number (1, 2 or 5 times a power of ten), with ten grid steps; the ends are labelled,
//! and [`plot_legend`] says the same in words.

use image::{Rgb, RgbImage};

use super::AccuracyRow;
use super::font;

const PANEL_WIDTH_PX: u32 = 520;
const HEIGHT_PX: u32 = 500;
/// Left, right, top, bottom margins around each panel's plot area (the title and the legend,
/// up to four knobs, sit above it).
const MARGIN_PX: (u32, u32, u32, u32) = (56, 24, 100, 44);
/// Legend rows per column.
const LEGEND_ROWS: usize = 4;
const TICKS: u32 = 10;
const TEXT: Rgb<u8> = Rgb([40, 40, 40]);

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

/// Distinct values of `key` in order of first appearance.
fn distinct(rows: &[AccuracyRow], key: fn(&AccuracyRow) -> &str) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for r in rows {
        if !out.contains(&key(r)) {
            out.push(key(r));
        }
    }
    out
}

/// The knobs in order of first appearance.
fn knobs(rows: &[AccuracyRow]) -> Vec<&str> {
    distinct(rows, |r| &r.knob)
}

/// The colour of `knob`, by its place among all the rows' knobs.
fn colour(rows: &[AccuracyRow], knob: &str) -> (&'static str, [u8; 3]) {
    let i = knobs(rows).iter().position(|k| *k == knob).unwrap_or(0);
    PLOT_COLOURS[i % PLOT_COLOURS.len()]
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

/// A round axis end as text, with just the decimals it needs (0.05, 0.2, 100).
fn axis_label(v: f64) -> String {
    let decimals = (-v.log10().floor()).clamp(0.0, 12.0) as usize;
    format!("{v:.decimals$}")
}

/// What one panel shows: the rows of one metric.
struct Panel<'r> {
    metric: &'r str,
    rows: Vec<&'r AccuracyRow>,
    /// Ends of the axes: (ms, error).
    ends: (f64, f64),
}

/// The value a row's panel plots (see the module documentation).
fn plotted(row: &AccuracyRow) -> f64 {
    if row.metric == "shadow_mismatch" {
        row.mean_abs
    } else {
        row.error
    }
}

fn panels(rows: &[AccuracyRow]) -> Vec<Panel<'_>> {
    distinct(rows, |r| r.metric)
        .into_iter()
        .map(|metric| {
            let rows: Vec<&AccuracyRow> = rows.iter().filter(|r| r.metric == metric).collect();
            let max = |f: fn(&AccuracyRow) -> f64| {
                rows.iter()
                    .map(|r| f(r))
                    .filter(|v| v.is_finite())
                    .fold(0.0, f64::max)
            };
            let ends = (axis_max(max(|r| r.ms)), axis_max(max(plotted)));
            Panel { metric, rows, ends }
        })
        .collect()
}

/// A panel's title: the metric and the passes its time covers.
fn title(metric: &str) -> String {
    match metric {
        "ao_rmse" => "AO RMSE against SSAO + blur ms".to_owned(),
        "shadow_mismatch" => "shadow mean abs error against shadow + gbuffer ms".to_owned(),
        other => format!("{other} against ms"),
    }
}

/// One sentence per panel naming its axes' ends and the knobs' colours, for a caption.
pub fn plot_legend(rows: &[AccuracyRow]) -> String {
    let sides = ["left", "right"];
    let parts: Vec<String> = panels(rows)
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let colours: Vec<String> = distinct(rows, |r| &r.knob)
                .into_iter()
                .filter(|k| p.rows.iter().any(|r| r.knob == *k))
                .map(|k| format!("{k}: {}", colour(rows, k).0))
                .collect();
            format!(
                "{} panel: {} (y, 0 to {}) against ms (x, 0 to {}); {}.",
                sides.get(i).copied().unwrap_or("next"),
                if p.metric == "shadow_mismatch" {
                    "shadow mean_abs (edges included)"
                } else {
                    p.metric
                },
                axis_label(p.ends.1),
                axis_label(p.ends.0),
                colours.join(", ")
            )
        })
        .collect();
    format!("Plot: {}", parts.join(" "))
}

/// Draws the plot on white: one 520x500 panel per metric, side by side.
pub fn plot_png(rows: &[AccuracyRow]) -> RgbImage {
    let panels = panels(rows);
    let count = panels.len().max(1) as u32;
    let mut img = RgbImage::from_pixel(PANEL_WIDTH_PX * count, HEIGHT_PX, Rgb([255, 255, 255]));
    for (i, panel) in panels.iter().enumerate() {
        draw_panel(&mut img, PANEL_WIDTH_PX * i as u32, panel, rows);
    }
    img
}

fn draw_panel(img: &mut RgbImage, left: u32, panel: &Panel<'_>, all: &[AccuracyRow]) {
    let (l, r, t, b) = MARGIN_PX;
    let (x0, x1, y0, y1) = (left + l, left + PANEL_WIDTH_PX - r, HEIGHT_PX - b, t);
    draw_axes(img, (x0, x1, y0, y1));
    let (ms_max, error_max) = panel.ends;
    let text = |img: &mut RgbImage, x: u32, y: u32, s: &str| {
        font::draw(img, i64::from(x), i64::from(y), s, TEXT);
    };
    text(img, x0, 12, &title(panel.metric));
    let y_end = axis_label(error_max);
    text(
        img,
        x0 - 10 - font::width_px(&y_end),
        y1 - font::HEIGHT_PX / 2,
        &y_end,
    );
    text(
        img,
        x0 - 10 - font::width_px("0"),
        y0 - font::HEIGHT_PX / 2,
        "0",
    );
    let x_end = axis_label(ms_max);
    text(img, x1 - font::width_px(&x_end) / 2, y0 + 12, &x_end);
    text(img, x0 - font::width_px("0") / 2, y0 + 12, "0");
    text(img, (x0 + x1 - font::width_px("ms")) / 2, y0 + 26, "ms");
    let to_px = |row: &AccuracyRow| {
        let fx = (row.ms / ms_max).clamp(0.0, 1.0);
        let fy = (plotted(row) / error_max).clamp(0.0, 1.0);
        (
            f64::from(x0) + fx * f64::from(x1 - x0),
            f64::from(y0) - fy * f64::from(y0 - y1),
        )
    };
    let knobs = distinct(all, |r| &r.knob);
    let knobs: Vec<&str> = knobs
        .into_iter()
        .filter(|k| panel.rows.iter().any(|r| r.knob == *k))
        .collect();
    for (i, knob) in knobs.iter().enumerate() {
        let c = Rgb(colour(all, knob).1);
        let rows: Vec<&&AccuracyRow> = panel
            .rows
            .iter()
            .filter(|row| row.knob == *knob && row.ms.is_finite() && plotted(row).is_finite())
            .collect();
        let points: Vec<(f64, f64)> = rows.iter().map(|r| to_px(r)).collect();
        for pair in points.windows(2) {
            line(img, pair[0], pair[1], c);
        }
        for (&p, row) in points.iter().zip(&rows) {
            dot(img, p, c);
            // Right of the dot, or left of it where the panel would cut the label off.
            let width = i64::from(font::width_px(&row.setting));
            let right_edge = i64::from(left + PANEL_WIDTH_PX);
            let lx = if p.0 as i64 + 6 + width < right_edge {
                p.0 as i64 + 6
            } else {
                p.0 as i64 - 6 - width
            };
            font::draw(img, lx, p.1 as i64 - 12, &row.setting, c);
        }
        // Legend, between the title and the plot area.
        let label = knob.replace('_', " ");
        let (column, row) = ((i / LEGEND_ROWS) as u32, (i % LEGEND_ROWS) as u32);
        let (lx, ly) = (x0 + 6 + column * 230, 32 + row * (font::HEIGHT_PX + 6));
        dot(img, (f64::from(lx), f64::from(ly + font::HEIGHT_PX / 2)), c);
        text(img, lx + 8, ly, &label);
    }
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
