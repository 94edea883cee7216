//! The sweep's rows as a Markdown table and as CSV.

use std::fmt::Write;

use super::AccuracyRow;

/// A Markdown table, one line per row: knob, setting, metric, error, p95, mean_abs, ms.
pub fn to_markdown(rows: &[AccuracyRow]) -> String {
    let mut out = String::from(
        "| knob | setting | metric | error | p95 | mean_abs | ms |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let p95 = r.p95.map_or(String::new(), |p| format!("{p:.4}"));
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.4} | {p95} | {:.4} | {:.3} |",
            r.knob, r.setting, r.metric, r.error, r.mean_abs, r.ms
        );
    }
    out
}

/// CSV with a header line `knob,setting,metric,error,p95,mean_abs,ms` and one line per row;
/// `p95` is empty for shadow rows. Numbers at full precision.
pub fn to_csv(rows: &[AccuracyRow]) -> String {
    let mut out = String::from("knob,setting,metric,error,p95,mean_abs,ms\n");
    for r in rows {
        let p95 = r.p95.map_or(String::new(), |p| p.to_string());
        let _ = writeln!(
            out,
            "{},{},{},{},{p95},{},{}",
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
        }
    }

    #[test]
    fn csv_quotes_fields_and_leaves_missing_p95_empty() {
        let csv = to_csv(&[row("a,b", Some(0.25)), row("c", None)]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "knob,setting,metric,error,p95,mean_abs,ms");
        assert_eq!(lines[1], "\"a,b\",4,ao_rmse,0.125,0.25,0.0625,0.5");
        assert_eq!(lines[2], "c,4,ao_rmse,0.125,,0.0625,0.5");
    }

    #[test]
    fn markdown_has_a_header_and_one_line_per_row() {
        let md = to_markdown(&[row("a", None), row("b", Some(0.5))]);
        assert_eq!(md.lines().count(), 4);
        assert!(md.lines().all(|l| l.starts_with('|') && l.ends_with('|')));
    }
}
