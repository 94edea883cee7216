//! Cost of `facade build` per stage against `split` alone, in ms per megapixel (one core).
//!
//! `cargo run --release -p facade-split --example build_bench -- [DATASET_DIR [ROUNDS]]`
//!
//! On a generated 4000 x 3000 facade (12 MP, 9 runs, medians) and, with a CMP-style folder, on
//! every photo in it (totals over the folder; with ROUNDS, that many rounds over the folder, one
//! table row each, then the median round by build total). The photos are decoded first; the build
//! gets their colour, as `facade build` does. Stages: the working image (streaming box
//! downsampling, colour), contrast against the wall, the window network's map, candidates (split
//! lines, tiles, blobs) and their scoring, consensus, and modeling the document. `split` is `top_level_splits` on the
//! same photo.

#![expect(
    clippy::print_stdout,
    reason = "a benchmark whose output is its Markdown table"
)]

use std::time::Instant;

use facade_core::PhotoRef;
use facade_split::synth::{SynthSpec, generate};
use facade_split::{BuildOptions, Luma, Params, build_rgb, top_level_splits};

/// The columns of [`measure`]: the build's stages, then `split` alone.
const COLUMNS: usize = 7;

/// Per-stage milliseconds of one photo: work, contrast, network, tiles, consensus, model, split
/// alone.
fn measure(luma: &Luma, rgb: Option<&[u8]>) -> [f64; COLUMNS] {
    let photo = PhotoRef {
        path: "bench.png".into(),
        width_px: luma.width_px(),
        height_px: luma.height_px(),
        content_hash: facade_core::content_hash_of(b"bench"),
    };
    let built = build_rgb(luma.view(), rgb, photo, &BuildOptions::default()).expect("builds");
    let t = built.elements.timings;
    let start = Instant::now();
    let _ = top_level_splits(luma.view(), &Params::default()).expect("splits");
    let split_ms = start.elapsed().as_secs_f64() * 1e3;
    [
        t.work_ms,
        t.contrast_ms,
        t.network_ms,
        t.candidates_ms,
        t.consensus_ms,
        built.timings.model_ms,
        split_ms,
    ]
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The build's total per megapixel: every column but `split` alone.
fn total(mp: f64, per_stage: [f64; COLUMNS]) -> f64 {
    per_stage[..COLUMNS - 1].iter().sum::<f64>() / mp
}

fn table(name: &str, mp: f64, per_stage: [f64; COLUMNS]) {
    let [work, contrast, network, cands, consensus, model, split] = per_stage.map(|ms| ms / mp);
    let total = total(mp, per_stage);
    println!(
        "| {name} | {mp:.1} | {work:.2} | {contrast:.2} | {network:.2} | {cands:.2} | {consensus:.3} | {model:.3} | **{total:.2}** | {split:.2} |"
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("ms per megapixel, one core (build stages, then `split` alone on the same photo)");
    println!();
    println!(
        "| photos | MP | working image | contrast | network | candidates + scoring | consensus | model | build total | split alone |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let spec = SynthSpec {
        width_px: 4000,
        height_px: 3000,
        floors: 6,
        columns: 10,
        ..SynthSpec::default()
    };
    let facade = generate(&spec);
    let (luma, rgb) = (facade.luma(), facade.rgb.into_raw());
    let runs: Vec<[f64; COLUMNS]> = (0..9).map(|_| measure(&luma, Some(&rgb))).collect();
    let med = std::array::from_fn(|i| median(runs.iter().map(|r| r[i]).collect()));
    table("generated 4000 x 3000 (median of 9)", 12.0, med);
    let mut args = std::env::args().skip(1);
    if let Some(dir) = args.next() {
        let rounds: usize = match args.next() {
            Some(n) => n.parse().map_err(|e| format!("ROUNDS {n}: {e}"))?,
            None => 1,
        };
        let mut files: Vec<_> = std::fs::read_dir(&dir)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "jpg" || e == "png"))
            .collect();
        files.sort();
        let mut photos = Vec::with_capacity(files.len());
        for f in &files {
            let bytes = std::fs::read(f)?;
            photos.push(facade_split::decode_photo(
                &bytes,
                f,
                facade_split::LoadLimits::default(),
            )?);
        }
        let mp: f64 = photos
            .iter()
            .map(|(l, _)| f64::from(l.width_px()) * f64::from(l.height_px()) / 1e6)
            .sum();
        let mut sums = Vec::with_capacity(rounds);
        for round in 0..rounds.max(1) {
            let mut sum = [0.0; COLUMNS];
            for (luma, rgb) in &photos {
                let m = measure(luma, rgb.as_deref());
                for (s, v) in sum.iter_mut().zip(m) {
                    *s += v;
                }
            }
            if rounds > 1 {
                table(&format!("round {} of {rounds}", round + 1), mp, sum);
            }
            sums.push(sum);
        }
        sums.sort_by(|a, b| total(mp, *a).total_cmp(&total(mp, *b)));
        let label = if rounds > 1 {
            format!("{} photos of {dir} (total, median round)", files.len())
        } else {
            format!("{} photos of {dir} (total)", files.len())
        };
        table(&label, mp, sums[sums.len() / 2]);
    }
    Ok(())
}
