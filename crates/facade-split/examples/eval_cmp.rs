//! Runs the detector on every image of a folder and writes prediction JSONL for
//! `shared/eval/split_eval.py`.
//!
//! `cargo run --release -p facade-split --example eval_cmp -- DATASET_DIR OUT.jsonl [KEY=VALUE...]`
//! where KEY is a [`facade_split::Params`] field (`threshold=1.2`).

use std::io::Write;
use std::path::PathBuf;

use facade_split::{LoadLimits, Params, load_luma};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [dir, out, rest @ ..] = args.as_slice() else {
        return Err("usage: eval_cmp DATASET_DIR OUT.jsonl [KEY=VALUE...]".into());
    };
    let mut params = Params::default();
    for kv in rest {
        let (k, v) = kv.split_once('=').ok_or("expected KEY=VALUE")?;
        set(&mut params, k, v)?;
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("jpg" | "png")))
        .collect();
    files.sort();
    let mut out = std::io::BufWriter::new(std::fs::File::create(out)?);
    let mut total_ms = 0.0;
    for path in &files {
        let luma = load_luma(path, LoadLimits::default())?;
        let t = std::time::Instant::now();
        let s = facade_split::top_level_splits(luma.view(), &params)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        total_ms += ms;
        let line = serde_json::json!({
            "image": path.file_name().map(|n| n.to_string_lossy()),
            "width": luma.width_px(), "height": luma.height_px(),
            "splits_x": s.x.positions_px(), "splits_y": s.y.positions_px(), "detect_ms": ms,
        });
        writeln!(out, "{line}")?;
    }
    eprintln!(
        "{} images, mean detect {:.2} ms",
        files.len(),
        total_ms / files.len().max(1) as f64
    );
    Ok(())
}

fn set(p: &mut Params, k: &str, v: &str) -> Result<(), Box<dyn std::error::Error>> {
    match k {
        "max_work_px" => p.max_work_px = v.parse()?,
        "factor" => p.factor = Some(v.parse()?),
        "sigma_frac" => p.sigma_frac = v.parse()?,
        "spacing_frac" => p.spacing_frac = v.parse()?,
        "threshold" => p.threshold = v.parse()?,
        "refine" => p.refine = v.parse()?,
        "min_step" => p.min_step = v.parse()?,
        "outer_edges" => p.outer_edges = v.parse()?,
        "step_frac" => p.step_frac = v.parse()?,
        _ => return Err(format!("unknown parameter {k}").into()),
    }
    Ok(())
}
