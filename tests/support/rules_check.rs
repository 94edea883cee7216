//! Build -> rules -> resize on one photo, shared by `tests/cli_rules.rs` and the
//! `rules_bench` example: how well the rules keep a built facade's windows.

use std::path::Path;
use std::time::Instant;

use facade_app::rules_service;
use facade_core::{Facade, Material, PhotoRef, Rect};

/// What one photo gave.
pub struct Check {
    pub leaves: usize,
    pub windows: usize,
    pub rules: usize,
    pub repeats: usize,
    /// Windows kept by a resize of the document to its own size (F1 at IoU >= 0.5).
    pub f1_document: f64,
    /// Largest leaf corner error of that resize, pixels.
    pub max_error_px: f64,
    /// Windows kept by a resize of the grammar alone (mean sizes) to the same size.
    pub f1_rules: f64,
    /// A resize to 1.5 x the width gave a valid document.
    pub wider_ok: bool,
    pub extract_ms: f64,
    pub resize_ms: f64,
}

/// The glass leaves of a document.
pub fn windows(doc: &Facade) -> Vec<Rect> {
    doc.tree()
        .leaves()
        .filter(|l| l.leaf().is_some_and(|a| a.material == Material::GLASS))
        .map(|l| l.rect)
        .collect()
}

fn iou(a: &Rect, b: &Rect) -> f64 {
    let ix = (a.x1.min(b.x1) - a.x0.max(b.x0)).max(0.0);
    let iy = (a.y1.min(b.y1) - a.y0.max(b.y0)).max(0.0);
    let inter = ix * iy;
    inter / (a.width() * a.height() + b.width() * b.height() - inter)
}

/// F1 of a one-to-one matching at IoU >= 0.5 (greedy, best pairs first); 1 when both are empty.
pub fn window_f1(truth: &[Rect], found: &[Rect]) -> f64 {
    if truth.is_empty() && found.is_empty() {
        return 1.0;
    }
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, t) in truth.iter().enumerate() {
        for (j, f) in found.iter().enumerate() {
            let v = iou(t, f);
            if v >= 0.5 {
                pairs.push((v, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (mut used_t, mut used_f) = (vec![false; truth.len()], vec![false; found.len()]);
    let mut matched = 0usize;
    for (_, i, j) in pairs {
        if !used_t[i] && !used_f[j] {
            used_t[i] = true;
            used_f[j] = true;
            matched += 1;
        }
    }
    2.0 * matched as f64 / (truth.len() + found.len()) as f64
}

/// Leaf rectangles in tree order.
pub fn leaf_rects(doc: &Facade) -> Vec<Rect> {
    let t = doc.tree();
    t.leaves_under(t.root())
        .into_iter()
        .filter_map(|l| t.get(l).map(|s| s.rect))
        .collect()
}

/// Builds `photo` with the default options and checks its rules.
pub fn check_photo(photo: &Path) -> anyhow::Result<Check> {
    let pixels = facade_app::service::read_pixels(photo)?;
    let source = rules_service::SourcePhoto::from_pixels(pixels);
    let (w, h) = source.size_px();
    let photo_ref = PhotoRef {
        path: photo.to_owned(),
        width_px: w,
        height_px: h,
        content_hash: facade_core::content_hash_of(b"check"),
    };
    let built = facade_split::build_rgb(
        source.luma.view(),
        Some(&source.rgb),
        photo_ref,
        &facade_split::BuildOptions::default(),
    )?;
    let doc = built.doc;
    let start = Instant::now();
    let e = rules_service::extract_rules(&doc, "check", photo.to_owned(), &source.luma)?;
    let extract_ms = start.elapsed().as_secs_f64() * 1e3;
    let (wm, hm) = doc.size_m();
    let start = Instant::now();
    let own = e.resize(wm, Some(hm), "own.png".into())?;
    let resize_ms = start.elapsed().as_secs_f64() * 1e3;
    let (a, b) = (leaf_rects(&doc), leaf_rects(&own.doc));
    let max_error_px = if a.len() == b.len() {
        a.iter()
            .zip(&b)
            .map(|(x, y)| {
                [x.x0 - y.x0, x.y0 - y.y0, x.x1 - y.x1, x.y1 - y.y1]
                    .iter()
                    .fold(0.0f64, |m, v| m.max(v.abs()))
            })
            .fold(0.0, f64::max)
    } else {
        f64::INFINITY
    };
    let truth = windows(&doc);
    let f1_rules = e
        .grammar
        .resize(wm, Some(hm), "rules.png".into())
        .map_or(0.0, |r| window_f1(&truth, &windows(&r.doc)));
    let wider_ok = e
        .resize(wm * 1.5, None, "wide.png".into())
        .is_ok_and(|r| facade_core::validate::check(&r.doc).is_ok());
    Ok(Check {
        leaves: a.len(),
        windows: truth.len(),
        rules: e.grammar.rules.len(),
        repeats: e.grammar.repeats(),
        f1_document: window_f1(&truth, &windows(&own.doc)),
        max_error_px,
        f1_rules,
        wider_ok,
        extract_ms,
        resize_ms,
    })
}
