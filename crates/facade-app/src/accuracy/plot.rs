//! A plot of the sweep: one panel per metric, each with an error (y) against milliseconds of the
//! passes its knobs affect (x), since the two families cost very different times. The AO panel
//! (left) plots the RMSE over the occluded pixels (where the AO can be wrong; the all-pixel RMSE
//! is mostly open wall and ground); the shadow panel (right) plots 1 - IoU of the shadowed pixels
//! with no edge band, since outside the band the mismatch is usually zero at every setting and
//! the difference between settings lies at the edges. A row without those metrics falls back to
//! its all-pixel RMSE or its mean absolute error. One colour per knob, each knob's settings joined
//! in sweep order and labelled with their value. Both axes of a panel start at 0 and end at a
//! round number (1, 2 or 5 times a power of ten), with ten grid steps; the ends are labelled,
//! and [`plot_legend`] says the same in words.

use super::AccuracyRow;

const PANEL_WIDTH_PX: u32 = 520;
const HEIGHT_PX: u32 = 500;
/// Left (y labels), right, top, bottom (x labels) margins of each panel's plot area.
const MARGIN_PX: (u32, u32, u32, u32) = (56, 24, 0, 44);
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
        row.overlap.map_or(row.mean_abs, |o| 1.0 - o.iou)
    } else {
        row.occluded.map_or(row.error, |o| o.rmse)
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
        "ao_rmse" => "occluded-pixel AO RMSE against SSAO + blur ms".to_owned(),
        "shadow_mismatch" => "shadow 1 - IoU against shadow + gbuffer ms".to_owned(),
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
                    "1 - shadow_iou (shadowed pixels, no edge band)"
                } else {
                    "occluded_rmse"
                },
                axis_label(p.ends.1),
                axis_label(p.ends.0),
                colours.join(", ")
            )
        })
        .collect();
    format!("Plot: {}", parts.join(" "))
}

/// The plot as SVG (drawn with plotters): one 520x500 panel per metric, side by side, each
/// with its knobs' lines and points labelled by their setting, a legend, and axes from 0 to
/// round ends with ten grid steps.
pub fn plot_svg(rows: &[AccuracyRow]) -> String {
    use plotters::prelude::*;
    let panels = panels(rows);
    let count = panels.len().max(1) as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (PANEL_WIDTH_PX * count, HEIGHT_PX))
            .into_drawing_area();
        // Drawing into a string cannot fail for want of space; a failure leaves a partial plot,
        // which the caller still writes (the table and CSV hold the numbers).
        let _ = root.fill(&WHITE);
        let areas = root.split_evenly((1, count as usize));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let _ = draw_panel(area, panel, rows);
        }
        let _ = root.present();
    }
    svg
}

fn draw_panel<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel<'_>,
    all: &[AccuracyRow],
) -> Result<(), plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>> {
    use plotters::prelude::*;
    let (ms_max, error_max) = panel.ends;
    let (l, r, t, b) = MARGIN_PX;
    let mut chart = ChartBuilder::on(area)
        .caption(title(panel.metric), ("sans-serif", 15))
        .margin_left(8)
        .margin_right(r)
        .margin_top(8)
        .margin_bottom(8)
        .x_label_area_size(b)
        .y_label_area_size(l)
        .build_cartesian_2d(0.0..ms_max, 0.0..error_max)?;
    let _ = t;
    chart
        .configure_mesh()
        .x_labels(TICKS as usize + 1)
        .y_labels(TICKS as usize + 1)
        .x_desc("ms")
        .y_desc(if panel.metric == "shadow_mismatch" {
            "1 - IoU of the shadowed pixels"
        } else {
            "RMSE over the occluded pixels"
        })
        .light_line_style(RGBColor(230, 230, 230))
        .draw()?;
    let knobs: Vec<&str> = distinct(all, |r| &r.knob)
        .into_iter()
        .filter(|k| panel.rows.iter().any(|r| r.knob == *k))
        .collect();
    for knob in knobs {
        let [cr, cg, cb] = colour(all, knob).1;
        let c = RGBColor(cr, cg, cb);
        let rows: Vec<&&AccuracyRow> = panel
            .rows
            .iter()
            .filter(|row| row.knob == knob && row.ms.is_finite() && plotted(row).is_finite())
            .collect();
        let points: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.ms.min(ms_max), plotted(r).min(error_max)))
            .collect();
        chart
            .draw_series(LineSeries::new(points.clone(), c.stroke_width(2)))?
            .label(knob.replace('_', " "))
            .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 8, y + 4)], c.filled()));
        chart.draw_series(points.iter().zip(&rows).map(|(&p, row)| {
            EmptyElement::at(p)
                + Rectangle::new([(-3, -3), (3, 3)], c.filled())
                + Rectangle::new([(-3, -3), (3, 3)], BLACK.stroke_width(1))
                + Text::new(
                    row.setting.clone(),
                    (6, -12),
                    ("sans-serif", 11).into_font().color(&c),
                )
        }))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(RGBColor(200, 200, 200))
        .draw()?;
    Ok(())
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
