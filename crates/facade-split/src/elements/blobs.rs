//! Element candidates as blobs: connected regions of contrast, closed across mullions and
//! opened against wires and railings, kept when they fill a box of an element's shape.

use super::contrast::Contrast;
use super::segment::{MAX_ASPECT, MIN_ASPECT, Row, WorkBox, median};
use super::work::WorkImage;

/// Closing radius (joins the panes of one window across its mullions) as a fraction of the
/// working image's longer side.
const CLOSE_FRAC: f64 = 0.006;
/// A blob must fill at least this share of its bounding box.
const MIN_FILL: f64 = 0.55;
/// Smallest blob side as a fraction of the image side along it.
const MIN_SIDE_FRAC: f64 = 0.012;

/// Binary morphology on a row-major mask: dilation (`grow`) or erosion with a square of
/// radius `r`, separably: prefix counts along rows, running column counts down the image
/// (constant time per pixel, row-major access only).
fn morph(mask: &[bool], w: usize, h: usize, r: usize, grow: bool) -> Vec<bool> {
    let decide = |count: u32, len: usize| {
        if grow {
            count > 0
        } else {
            count as usize == len
        }
    };
    let mut rows = vec![false; w * h];
    let mut prefix = vec![0u32; w + 1];
    for y in 0..h {
        let src = &mask[y * w..(y + 1) * w];
        for (i, &v) in src.iter().enumerate() {
            prefix[i + 1] = prefix[i] + u32::from(v);
        }
        for (i, out) in rows[y * w..(y + 1) * w].iter_mut().enumerate() {
            let (lo, hi) = (i.saturating_sub(r), (i + r).min(w - 1));
            *out = decide(prefix[hi + 1] - prefix[lo], hi + 1 - lo);
        }
    }
    let mut out = vec![false; w * h];
    let mut counts = vec![0u32; w];
    let (mut lo, mut hi) = (0usize, 0usize); // rows lo..hi are in `counts`
    for y in 0..h {
        let (want_lo, want_hi) = (y.saturating_sub(r), (y + r + 1).min(h));
        while hi < want_hi {
            for (c, &v) in counts.iter_mut().zip(&rows[hi * w..(hi + 1) * w]) {
                *c += u32::from(v);
            }
            hi += 1;
        }
        while lo < want_lo {
            for (c, &v) in counts.iter_mut().zip(&rows[lo * w..(lo + 1) * w]) {
                *c -= u32::from(v);
            }
            lo += 1;
        }
        for (o, &c) in out[y * w..(y + 1) * w].iter_mut().zip(&counts) {
            *o = decide(c, hi - lo);
        }
    }
    out
}

/// Bounding boxes and pixel counts of the 4-connected components of `mask`.
fn components(mask: &[bool], w: usize, h: usize) -> Vec<(WorkBox, usize)> {
    let mut label = vec![u32::MAX; w * h];
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for start in 0..w * h {
        if !mask[start] || label[start] != u32::MAX {
            continue;
        }
        let id = out.len() as u32;
        label[start] = id;
        stack.push(start);
        let (mut x0, mut y0, mut x1, mut y1, mut n) = (w, h, 0, 0, 0usize);
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            n += 1;
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
            let mut visit = |j: usize| {
                if mask[j] && label[j] == u32::MAX {
                    label[j] = id;
                    stack.push(j);
                }
            };
            if x > 0 {
                visit(i - 1);
            }
            if x + 1 < w {
                visit(i + 1);
            }
            if y > 0 {
                visit(i - w);
            }
            if y + 1 < h {
                visit(i + w);
            }
        }
        out.push((
            WorkBox {
                x0: x0 as f64,
                y0: y0 as f64,
                x1: (x1 + 1) as f64,
                y1: (y1 + 1) as f64,
            },
            n,
        ));
    }
    out
}

/// Masks the blobs are cut from: differing from the wall either way at the photo's threshold,
/// and darker than the wall at these multiples of it (glass at several exposures).
const DARK_MULTIPLES: [f64; 3] = [0.7, 1.0, 1.4];

/// Element boxes from the contrast blobs of every mask.
pub(crate) fn segment_blobs(work: &WorkImage, c: &Contrast) -> Vec<WorkBox> {
    let mut masks = vec![c.on.clone()];
    for k in DARK_MULTIPLES {
        let t = (k * c.threshold) as f32;
        masks.push(c.signed.iter().map(|&v| v > t).collect());
    }
    let mut boxes: Vec<WorkBox> = masks.iter().flat_map(|m| blobs_of(work, m)).collect();
    boxes.sort_by(|a, b| a.y0.total_cmp(&b.y0));
    boxes
}

/// Boxes of the blobs of one mask that fill a box of an element's shape.
fn blobs_of(work: &WorkImage, mask: &[bool]) -> Vec<WorkBox> {
    let (w, h) = (work.width, work.height);
    let r = ((CLOSE_FRAC * w.max(h) as f64).round() as usize).max(1);
    let closed = morph(&morph(mask, w, h, r, true), w, h, r, false);
    let opened = morph(&morph(&closed, w, h, 1, false), w, h, 1, true);
    let min_w = (MIN_SIDE_FRAC * w as f64).max(2.0);
    let min_h = (MIN_SIDE_FRAC * h as f64).max(2.0);
    components(&opened, w, h)
        .into_iter()
        .filter(|(b, n)| {
            let fill = *n as f64 / (b.width() * b.height());
            let aspect = b.width() / b.height();
            fill >= MIN_FILL
                && (MIN_ASPECT..=MAX_ASPECT).contains(&aspect)
                && b.width() >= min_w
                && b.height() >= min_h
                && b.width() < 0.5 * w as f64
        })
        .map(|(b, _)| b)
        .collect()
}

/// Rows: boxes whose vertical centre lies within the row's running extent.
pub(crate) fn rows_of(boxes: Vec<WorkBox>) -> Vec<Row> {
    let mut rows: Vec<Row> = Vec::new();
    for b in boxes {
        let cy = (b.y0 + b.y1) / 2.0;
        match rows.iter_mut().find(|r| {
            let hm = median(&r.boxes.iter().map(WorkBox::height).collect::<Vec<_>>());
            let ym = median(
                &r.boxes
                    .iter()
                    .map(|b| (b.y0 + b.y1) / 2.0)
                    .collect::<Vec<_>>(),
            );
            (cy - ym).abs() <= 0.3 * hm.max(b.height())
        }) {
            Some(r) => {
                r.y0 = r.y0.min(b.y0);
                r.y1 = r.y1.max(b.y1);
                r.boxes.push(b);
            }
            None => rows.push(Row {
                y0: b.y0,
                y1: b.y1,
                boxes: vec![b],
            }),
        }
    }
    rows.sort_by(|a, b| a.y0.total_cmp(&b.y0));
    for r in &mut rows {
        r.boxes.sort_by(|a, b| a.x0.total_cmp(&b.x0));
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(mask: &[bool], w: usize, h: usize, r: usize, grow: bool) -> Vec<bool> {
        (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let xs = x.saturating_sub(r)..=(x + r).min(w - 1);
                let ys = y.saturating_sub(r)..=(y + r).min(h - 1);
                let mut it = ys.flat_map(|yy| xs.clone().map(move |xx| mask[yy * w + xx]));
                if grow { it.any(|v| v) } else { it.all(|v| v) }
            })
            .collect()
    }

    #[test]
    fn morphology_matches_the_naive_square() {
        let (w, h) = (23, 17);
        let mask: Vec<bool> = (0..w * h).map(|i| (i * 7919 % 13) < 5).collect();
        for r in [0, 1, 2, 4, 30] {
            for grow in [true, false] {
                assert_eq!(
                    morph(&mask, w, h, r, grow),
                    naive(&mask, w, h, r, grow),
                    "r {r} grow {grow}"
                );
            }
        }
    }
}
