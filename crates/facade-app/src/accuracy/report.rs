//! The sweep's rows as a Markdown table and as CSV.

use std::fmt::Write;

use super::AccuracyRow;

/// The columns after `ms`: over the occluded pixels (AO rows) the RMSE, the bias and the share
/// of occlusion recovered; against the reference's shadowed pixels with no band (shadow rows)
/// the precision, the recall and the IoU. Empty where a row has none.
fn discriminating(r: &AccuracyRow) -> [Option<f64>; 6] {
    let (o, s) = (r.occluded, r.overlap);
    [
        o.map(|o| o.rmse),
        o.map(|o| o.bias),
        o.map(|o| o.recovered),
        s.map(|s| s.precision),
        s.map(|s| s.recall),
        s.map(|s| s.iou),
    ]
}

/// [`discriminating`] as text, empty where a row has none.
fn discriminating_text(r: &AccuracyRow, fmt: impl Fn(f64) -> String) -> [String; 6] {
    discriminating(r).map(|v| v.map_or(String::new(), &fmt))
}

/// The names of the columns [`discriminating`] fills.
const DISCRIMINATING: [&str; 6] = [
    "occluded_rmse",
    "occluded_bias",
    "recovered",
    "shadow_precision",
    "shadow_recall",
    "shadow_iou",
];

/// A Markdown table, one line per row: knob, setting, metric, error, p95, mean_abs, ms, then the
/// discriminating columns (see [`DISCRIMINATING`]).
pub fn to_markdown(rows: &[AccuracyRow]) -> String {
    let mut out = format!(
        "| knob | setting | metric | error | p95 | mean_abs | ms | {} |\n|{}\n",
        DISCRIMINATING.join(" | "),
        "---|".repeat(7 + DISCRIMINATING.len())
    );
    for r in rows {
        let p95 = r.p95.map_or(String::new(), |p| format!("{p:.4}"));
        let extra = discriminating_text(r, |v| format!("{v:.4}")).join(" | ");
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.4} | {p95} | {:.4} | {:.3} | {extra} |",
            r.knob, r.setting, r.metric, r.error, r.mean_abs, r.ms
        );
    }
    out
}

/// CSV with a header line `knob,setting,metric,error,p95,mean_abs,ms` and the discriminating
/// columns, one line per row; empty fields where a row has none. Numbers at full precision.
pub fn to_csv(rows: &[AccuracyRow]) -> String {
    let mut out = format!(
        "knob,setting,metric,error,p95,mean_abs,ms,{}\n",
        DISCRIMINATING.join(",")
    );
    for r in rows {
        let p95 = r.p95.map_or(String::new(), |p| p.to_string());
        let extra = discriminating_text(r, |v| v.to_string()).join(",");
        let _ = writeln!(
            out,
            "{},{},{},{},{p95},{},{},{extra}",
            field(&r.knob),
            field(&r.setting),
            r.metric,
            r.error,
            r.mean_abs,
            r.ms
        );
    }
    out
}

/// The rows as JSON objects (`knob`, `setting`, `metric`, `error`, `p95`, `mean_abs`, `ms` and
/// the discriminating columns, `null` where a row has none), for tools.
pub fn to_json(rows: &[AccuracyRow]) -> serde_json::Value {
    rows.iter()
        .map(|r| {
            let mut o = serde_json::json!({
                "knob": r.knob,
                "setting": r.setting,
                "metric": r.metric,
                "error": r.error,
                "p95": r.p95,
                "mean_abs": r.mean_abs,
                "ms": r.ms,
            });
            let values = discriminating(r);
            for (name, v) in DISCRIMINATING.iter().zip(values) {
                o[*name] = serde_json::json!(v);
            }
            o
        })
        .collect()
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(knob: &str, p95: Option<f64>) -> AccuracyRow {
        AccuracyRow {
            knob: knob.into(),
            setting: "4".into(),
            metric: "ao_rmse",
            error: 0.125,
            p95,
            mean_abs: 0.0625,
            ms: 0.5,
            occluded: None,
            overlap: None,
        }
    }

    #[test]
    fn csv_quotes_fields_and_leaves_missing_p95_empty() {
        let csv = to_csv(&[row("a,b", Some(0.25)), row("c", None)]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "knob,setting,metric,error,p95,mean_abs,ms,occluded_rmse,occluded_bias,recovered,\
             shadow_precision,shadow_recall,shadow_iou"
        );
        assert_eq!(lines[1], "\"a,b\",4,ao_rmse,0.125,0.25,0.0625,0.5,,,,,,");
        assert_eq!(lines[2], "c,4,ao_rmse,0.125,,0.0625,0.5,,,,,,");
    }

    #[test]
    fn markdown_has_a_header_and_one_line_per_row() {
        let md = to_markdown(&[row("a", None), row("b", Some(0.5))]);
        assert_eq!(md.lines().count(), 4);
        assert!(md.lines().all(|l| l.starts_with('|') && l.ends_with('|')));
    }
}
