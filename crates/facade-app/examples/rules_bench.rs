//! Rules on real photos: `cargo run --release -p facade-app --example rules_bench -- DIR
//! [--first N] [--last N]`. Builds every photo of DIR (sorted), extracts its rules, resizes the
//! document to its own size (windows kept, F1 at IoU >= 0.5, and the largest leaf error), the
//! grammar alone to the same size (mean sizes), and the document to 1.5 x its width, and
//! prints a table and the medians.

#![expect(
    clippy::print_stdout,
    reason = "a benchmark prints its table on stdout"
)]

#[path = "../../../tests/support/rules_check.rs"]
mod rules_check;

use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = PathBuf::from(
        args.first()
            .map_or("../shared/datasets/cmp-dev", String::as_str),
    );
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse::<usize>().ok())
    };
    let mut photos: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("jpg") || e.eq_ignore_ascii_case("png"))
        })
        .collect();
    photos.sort();
    if let Some(n) = flag("--first") {
        photos.truncate(n);
    }
    if let Some(n) = flag("--last") {
        photos = photos.split_off(photos.len().saturating_sub(n));
    }
    println!(
        "{:<16} {:>6} {:>5} {:>5} {:>4} {:>7} {:>7} {:>8} {:>5} {:>8} {:>8}",
        "photo",
        "leaves",
        "wins",
        "rules",
        "reps",
        "F1 doc",
        "err px",
        "F1 rules",
        "1.5x",
        "ext ms",
        "rsz ms"
    );
    let mut rows = Vec::new();
    for p in &photos {
        match rules_check::check_photo(p) {
            Ok(c) => {
                println!(
                    "{:<16} {:>6} {:>5} {:>5} {:>4} {:>7.3} {:>7.2} {:>8.3} {:>5} {:>8.1} {:>8.1}",
                    p.file_name()
                        .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
                    c.leaves,
                    c.windows,
                    c.rules,
                    c.repeats,
                    c.f1_document,
                    c.max_error_px,
                    c.f1_rules,
                    if c.wider_ok { "ok" } else { "FAIL" },
                    c.extract_ms,
                    c.resize_ms
                );
                rows.push(c);
            }
            Err(e) => println!("{}: {e:#}", p.display()),
        }
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let n = rows.len();
    println!();
    println!("photos: {n}");
    println!(
        "F1 doc >= 0.95: {} of {n}; min {:.3}",
        rows.iter().filter(|c| c.f1_document >= 0.95).count(),
        rows.iter().map(|c| c.f1_document).fold(1.0, f64::min)
    );
    println!(
        "F1 rules alone: median {:.3}, mean {:.3}, min {:.3}",
        median(rows.iter().map(|c| c.f1_rules).collect()),
        rows.iter().map(|c| c.f1_rules).sum::<f64>() / n.max(1) as f64,
        rows.iter().map(|c| c.f1_rules).fold(1.0, f64::min)
    );
    println!(
        "rules per leaf: mean {:.3} (lower: more sharing)",
        rows.iter()
            .map(|c| c.rules as f64 / c.leaves.max(1) as f64)
            .sum::<f64>()
            / n.max(1) as f64
    );
    println!(
        "1.5x wider valid: {} of {n}",
        rows.iter().filter(|c| c.wider_ok).count()
    );
    println!(
        "with repeats: {} of {n}; median rules {:.0}, repeats {:.0}",
        rows.iter().filter(|c| c.repeats > 0).count(),
        median(rows.iter().map(|c| c.rules as f64).collect()),
        median(rows.iter().map(|c| c.repeats as f64).collect())
    );
    println!(
        "median extract {:.2} ms, resize {:.2} ms",
        median(rows.iter().map(|c| c.extract_ms).collect()),
        median(rows.iter().map(|c| c.resize_ms).collect())
    );
    Ok(())
}
