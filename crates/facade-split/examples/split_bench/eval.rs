//! The scoring rules of `shared/eval/split_eval.py`, for the bench: ground-truth lines are
//! clusters of window top/bottom (left/right) edges shared by at least two windows; predictions
//! match one to one, nearest first, within max(3 px, 1 % of the size); F1 per axis averaged
//! over images.

use std::path::Path;

use facade_split::{LoadLimits, Luma, Params, load_luma, top_level_splits};

pub struct Dataset {
    images: Vec<(Luma, Vec<f64>, Vec<f64>)>,
}

fn tolerance(size: f64) -> f64 {
    (0.01 * size).max(3.0)
}

/// Values of every `<tag>` inside `text`.
fn values(text: &str, tag: &str) -> Vec<f64> {
    let (open, close) = (format!("<{tag}>"), format!("</{tag}>"));
    text.split(&open)
        .skip(1)
        .filter_map(|s| s.split(&close).next()?.trim().parse().ok())
        .collect()
}

/// Window boxes (left, top, right, bottom) in pixels. CMP stores `<x>` as the normalised row.
fn windows(xml: &str, w: f64, h: f64) -> Vec<[f64; 4]> {
    xml.split("<object>")
        .skip(1)
        .filter(|o| {
            let label = o
                .split("<labelname>")
                .nth(1)
                .and_then(|s| s.split("</labelname>").next());
            label.is_some_and(|l| l.trim() == "window")
        })
        .filter_map(|o| {
            let (xs, ys) = (values(o, "x"), values(o, "y"));
            let (t, b) = (xs.first()? * h, xs.get(1)? * h);
            let (l, r) = (ys.first()? * w, ys.get(1)? * w);
            Some([l.min(r), t.min(b), l.max(r), t.max(b)])
        })
        .collect()
}

fn cluster(mut v: Vec<f64>, tol: f64) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    let (mut out, mut group): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let flush = |g: &mut Vec<f64>, out: &mut Vec<f64>| {
        if g.len() >= 2 {
            out.push(g.iter().sum::<f64>() / g.len() as f64);
        }
        g.clear();
    };
    for x in v {
        if group.last().is_some_and(|&l| x - l > tol) {
            flush(&mut group, &mut out);
        }
        group.push(x);
    }
    flush(&mut group, &mut out);
    out
}

fn f1(pred: &[f64], gt: &[f64], tol: f64) -> f64 {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, p) in pred.iter().enumerate() {
        for (j, g) in gt.iter().enumerate() {
            if (p - g).abs() <= tol {
                pairs.push(((p - g).abs(), i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let (mut up, mut ug, mut hits) = (vec![false; pred.len()], vec![false; gt.len()], 0.0);
    for (_, i, j) in pairs {
        if !up[i] && !ug[j] {
            (up[i], ug[j]) = (true, true);
            hits += 1.0;
        }
    }
    let p = if pred.is_empty() {
        if gt.is_empty() { 1.0 } else { 0.0 }
    } else {
        hits / pred.len() as f64
    };
    let r = if gt.is_empty() {
        1.0
    } else {
        hits / gt.len() as f64
    };
    if p + r > 0.0 {
        2.0 * p * r / (p + r)
    } else {
        0.0
    }
}

impl Dataset {
    pub fn load(dir: &Path) -> Result<Self, Box<dyn std::error::Error>> {
        let mut xmls: Vec<_> = std::fs::read_dir(dir)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "xml"))
            .collect();
        xmls.sort();
        let mut images = Vec::new();
        for xml in xmls {
            let img = ["jpg", "png"]
                .iter()
                .map(|e| xml.with_extension(e))
                .find(|p| p.exists());
            let Some(img) = img else { continue };
            let luma = load_luma(&img, LoadLimits::default())?;
            let (w, h) = (f64::from(luma.width_px()), f64::from(luma.height_px()));
            let boxes = windows(&std::fs::read_to_string(&xml)?, w, h);
            let side = |i: usize, tol: f64| cluster(boxes.iter().map(|b| b[i]).collect(), tol);
            let mut gx = [side(0, tolerance(w)), side(2, tolerance(w))].concat();
            let mut gy = [side(1, tolerance(h)), side(3, tolerance(h))].concat();
            gx.sort_by(f64::total_cmp);
            gy.sort_by(f64::total_cmp);
            images.push((luma, gx, gy));
        }
        Ok(Self { images })
    }

    /// Mean F1 of x and y and the mean detection time in ms.
    pub fn score(&self, p: &Params) -> Result<(f64, f64, f64), facade_split::SplitError> {
        let (mut fx, mut fy, mut ms) = (0.0, 0.0, 0.0);
        for (luma, gx, gy) in &self.images {
            let t = std::time::Instant::now();
            let s = top_level_splits(luma.view(), p)?;
            ms += t.elapsed().as_secs_f64() * 1e3;
            fx += f1(
                &s.x.positions_px(),
                gx,
                tolerance(f64::from(luma.width_px())),
            );
            fy += f1(
                &s.y.positions_px(),
                gy,
                tolerance(f64::from(luma.height_px())),
            );
        }
        let n = self.images.len().max(1) as f64;
        Ok((fx / n, fy / n, ms / n))
    }
}
