//! Accuracy/cost table and speed benchmark.
//!
//! `cargo run --release -p facade-split --example split_bench -- [DATASET_DIR]`
//!
//! 1. With a dataset (CMP-style folder), F1 and detection time per working resolution (full,
//!    1/2, 1/4 of the photo and the default gradient scale) and smoothing setting, scored by the
//!    same rules as `shared/eval/split_eval.py` (re-implemented in `eval.rs`).
//! 2. Speed on a large generated photo: the detector (downsampling, gradients, profiles, peaks;
//!    one core) at full resolution and at the default scale, against a straightforward float
//!    Sobel-then-sum projection in the same run, in ms per megapixel.

#![expect(
    clippy::print_stdout,
    reason = "a benchmark whose output is its Markdown table"
)]

use std::time::Instant;

use facade_split::synth::{SynthSpec, generate};
use facade_split::{Luma, LumaRef, Params, Samples, top_level_splits};

mod eval;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    if let Some(dir) = std::env::args().nth(1) {
        accuracy_table(std::path::Path::new(&dir))?;
    }
    speed_table();
    Ok(())
}

fn accuracy_table(dir: &std::path::Path) -> Result<(), Box<dyn std::error::Error>> {
    let set = eval::Dataset::load(dir)?;
    let d = Params::default();
    println!("| working resolution | sigma_frac | mean F1 | F1 x | F1 y | ms / image |");
    println!("|---|---|---|---|---|---|");
    let rows: [(&str, Option<u32>, u32, f64); 7] = [
        ("full (factor 1)", Some(1), d.max_work_px, d.sigma_frac),
        ("1/2", Some(2), d.max_work_px, d.sigma_frac),
        ("1/4", Some(4), d.max_work_px, d.sigma_frac),
        ("long side <= 256 (default)", None, 256, d.sigma_frac),
        ("long side <= 256", None, 256, 0.003),
        ("long side <= 256", None, 256, 0.012),
        ("long side <= 512", None, 512, d.sigma_frac),
    ];
    for (name, factor, max_work_px, sigma_frac) in rows {
        let p = Params {
            factor,
            max_work_px,
            sigma_frac,
            ..d.clone()
        };
        let (f1x, f1y, ms) = set.score(&p)?;
        println!(
            "| {name} | {sigma_frac} | {:.3} | {f1x:.3} | {f1y:.3} | {ms:.2} |",
            (f1x + f1y) / 2.0
        );
    }
    println!();
    Ok(())
}

/// Straightforward reference: float luminance, 3x3 Sobel, full-size gradient images, then
/// |gy| summed per row and |gx| summed per column, Gaussian smoothing and local maxima.
fn naive_float_sobel(l: LumaRef<'_>, samples: &[u8]) -> (Vec<f64>, Vec<f64>) {
    let (w, h) = (l.width_px() as usize, l.height_px() as usize);
    let f: Vec<f32> = samples.iter().map(|&v| f32::from(v)).collect();
    let mut gx = vec![0f32; w * h];
    let mut gy = vec![0f32; w * h];
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let p = |dx: usize, dy: usize| f[(y + dy - 1) * w + x + dx - 1];
            gx[y * w + x] =
                (p(2, 0) + 2.0 * p(2, 1) + p(2, 2)) - (p(0, 0) + 2.0 * p(0, 1) + p(0, 2));
            gy[y * w + x] =
                (p(0, 2) + 2.0 * p(1, 2) + p(2, 2)) - (p(0, 0) + 2.0 * p(1, 0) + p(2, 0));
        }
    }
    let mut col = vec![0f64; w];
    let mut row = vec![0f64; h];
    for y in 0..h {
        for x in 0..w {
            row[y] += f64::from(gy[y * w + x].abs());
            col[x] += f64::from(gx[y * w + x].abs());
        }
    }
    let smooth = |v: &[f64]| -> Vec<f64> {
        let k = [0.25, 0.5, 0.25];
        (0..v.len())
            .map(|i| {
                (0..3)
                    .map(|j| k[j] * v[(i + j).clamp(1, v.len()) - 1])
                    .sum()
            })
            .collect()
    };
    let (c, r) = (smooth(&col), smooth(&row));
    let peaks = |v: &[f64]| -> Vec<f64> {
        (1..v.len() - 1)
            .filter(|&i| v[i] > v[i - 1] && v[i] >= v[i + 1])
            .map(|i| i as f64)
            .collect()
    };
    (peaks(&c), peaks(&r))
}

fn time_ms(mut f: impl FnMut(), reps: u32) -> f64 {
    f();
    let t = Instant::now();
    for _ in 0..reps {
        f();
    }
    t.elapsed().as_secs_f64() * 1e3 / f64::from(reps)
}

fn speed_table() {
    let spec = SynthSpec {
        width_px: 4000,
        height_px: 3000,
        floors: 8,
        columns: 12,
        ..Default::default()
    };
    let rgb = generate(&spec).rgb;
    let grey = image::DynamicImage::ImageRgb8(rgb).into_luma8();
    let (w, h) = grey.dimensions();
    let luma = Luma::from_u8(w, h, grey.into_raw()).expect("sizes");
    let Samples::U8(samples) = luma.samples() else {
        unreachable!("8-bit")
    };
    let mp = f64::from(w) * f64::from(h) / 1e6;
    let naive = time_ms(
        || {
            drop(std::hint::black_box(naive_float_sobel(
                luma.view(),
                samples,
            )))
        },
        3,
    );
    println!("Speed on a generated {w} x {h} photo ({mp:.1} MP), one core:\n");
    println!("| method | ms | ms / MP | vs float Sobel |");
    println!("|---|---|---|---|");
    println!(
        "| float Sobel then sum (reference) | {naive:.1} | {:.2} | 1.00 |",
        naive / mp
    );
    for (name, p) in [
        (
            "facade-split, full resolution",
            Params {
                factor: Some(1),
                refine: false,
                ..Params::default()
            },
        ),
        (
            "facade-split, default (long side <= 256)",
            Params::default(),
        ),
    ] {
        let ms = time_ms(
            || drop(std::hint::black_box(top_level_splits(luma.view(), &p))),
            10,
        );
        println!("| {name} | {ms:.1} | {:.3} | {:.3} |", ms / mp, ms / naive);
    }
}
