//! Element candidates: the tiles of the split-line subdivision, the unions of tiles that one
//! element spans (stacked across a transom line, side by side across a mullion line), the
//! contrast blobs, and the inner parts of trimmed tiles and blobs between their strongest
//! interior vertical edges (a window between the dark shutters the contrast took in). Scoring
//! (`score.rs`) decides which are elements.

use super::blobs::segment_blobs;
use super::contrast::Contrast;
use super::score::SameIndex;
use super::segment::{MAX_ASPECT, MIN_ASPECT, WorkBox, stretched_work_px};
use super::work::WorkImage;
use crate::{LumaRef, Params, Region, detect_axis};
use facade_core::Axis;

/// Where a candidate came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Source {
    Tile,
    Union,
    Blob,
    /// A copy of a seed elsewhere on the facade (`repeat.rs`).
    Repeat,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Candidate {
    pub b: WorkBox,
    pub source: Source,
}

/// The subdivision's tiles in working pixels, strip by strip (top to bottom), each strip's
/// tiles left to right.
fn tile_grid(image: LumaRef<'_>, work: &WorkImage) -> Vec<Vec<WorkBox>> {
    let base = Params::default();
    let split = Params {
        max_work_px: stretched_work_px(base.max_work_px, image.width_px(), image.height_px()),
        ..base
    };
    let full = Region::new(0, 0, image.width_px(), image.height_px());
    let mut ys = vec![0.0];
    // The floors alone: the full photo's vertical lines are not used (each strip has its own).
    if let Ok(floors) = detect_axis(image, full, Axis::Y, &split) {
        ys.extend(floors.positions_px());
    }
    ys.push(f64::from(image.height_px()));
    let mut strips = Vec::new();
    for pair in ys.windows(2) {
        let (y0, y1) = (pair[0].round() as u32, pair[1].round() as u32);
        if y1 <= y0 + 1 {
            continue;
        }
        let strip = Region::new(0, y0, image.width_px(), y1);
        let mut xs = vec![0.0];
        if let Ok(a) = detect_axis(image, strip, Axis::X, &split) {
            xs.extend(a.positions_px());
        }
        xs.push(f64::from(image.width_px()));
        let tiles = xs
            .windows(2)
            .map(|xp| WorkBox {
                x0: xp[0] / work.factor,
                x1: xp[1] / work.factor,
                y0: pair[0] / work.factor,
                y1: pair[1] / work.factor,
            })
            .collect();
        strips.push(tiles);
    }
    strips
}

pub(crate) fn plausible(b: &WorkBox, work: &WorkImage) -> bool {
    let aspect = b.width() / b.height().max(1e-9);
    (MIN_ASPECT..=MAX_ASPECT).contains(&aspect)
        && b.width() >= (MIN_SIDE_FRAC * work.width as f64).max(2.0)
        && b.height() >= (MIN_SIDE_FRAC * work.height as f64).max(2.0)
        && b.width() <= MAX_SIDE_FRAC * work.width as f64
        && b.height() <= MAX_SIDE_FRAC * work.height as f64
}

/// Smallest and largest candidate side as a fraction of the image side along it.
const MIN_SIDE_FRAC: f64 = 0.012;
const MAX_SIDE_FRAC: f64 = 0.7;
/// A blob grown by this share of its size on each side is a candidate too (the frame).
const FRAME_FRAC: f64 = 0.1;
/// Up to this many consecutive tiles (of one column, or of one strip) form a union.
const MAX_UNION: usize = 3;

/// All candidates of a photo.
pub(crate) fn candidates(
    image: LumaRef<'_>,
    work: &WorkImage,
    c: &Contrast,
    window_map: &[f32],
) -> Vec<Candidate> {
    let strips = tile_grid(image, work);
    let mut out = Distinct::default();
    let push = |b: WorkBox, source: Source, out: &mut Distinct| {
        if plausible(&b, work) && !out.has_same(&b) {
            out.push(Candidate { b, source });
        }
    };
    for (si, strip) in strips.iter().enumerate() {
        for (ti, t) in strip.iter().enumerate() {
            push(*t, Source::Tile, &mut out);
            if let Some(trimmed) = trim(c, work, t) {
                push(trimmed, Source::Tile, &mut out);
                if let Some(inner) = inner_x(work, &trimmed) {
                    push(inner, Source::Tile, &mut out);
                }
            }
            // Side by side: tiles ti..ti+n of this strip.
            let mut u = *t;
            for next in strip.iter().skip(ti + 1).take(MAX_UNION - 1) {
                u.x1 = next.x1;
                push(u, Source::Union, &mut out);
            }
            // Stacked: the tile and the matching tiles of the next strips.
            let mut u = *t;
            for below in strips.iter().skip(si + 1).take(MAX_UNION - 1) {
                let Some(m) = below.iter().find(|b| {
                    (b.x0 - u.x0).abs() <= 0.15 * u.width()
                        && (b.x1 - u.x1).abs() <= 0.15 * u.width()
                }) else {
                    break;
                };
                u.y1 = m.y1;
                push(u, Source::Union, &mut out);
            }
        }
    }
    for b in segment_blobs(work, c) {
        push(b, Source::Blob, &mut out);
        if let Some(inner) = inner_x(work, &b) {
            push(inner, Source::Blob, &mut out);
        }
        // Blobs hug the glass; the element includes its frame.
        let (gx, gy) = (FRAME_FRAC * b.width(), FRAME_FRAC * b.height());
        let grown = WorkBox {
            x0: (b.x0 - gx).max(0.0),
            y0: (b.y0 - gy).max(0.0),
            x1: (b.x1 + gx).min(work.width as f64),
            y1: (b.y1 + gy).min(work.height as f64),
        };
        push(grown, Source::Blob, &mut out);
    }
    // The regions the window network believes in (more than one half), as they are.
    let believed: Vec<bool> = window_map.iter().map(|&p| p > 0.5).collect();
    for (b, n) in super::blobs::mask_components(&believed, work.width, work.height) {
        if n >= NETWORK_MIN_PX {
            push(b, Source::Blob, &mut out);
        }
    }
    out.candidates
}

/// A region of the window network's map smaller than this many working pixels is no
/// candidate.
const NETWORK_MIN_PX: usize = 6;

/// The candidates so far, with an index of their left edges for the duplicate check.
#[derive(Default)]
struct Distinct {
    candidates: Vec<Candidate>,
    index: SameIndex,
}

impl Distinct {
    fn has_same(&self, b: &WorkBox) -> bool {
        self.index.has_same(b)
    }

    fn push(&mut self, c: Candidate) {
        self.index.insert(&c.b);
        self.candidates.push(c);
    }
}

pub(crate) fn same_box(a: &WorkBox, b: &WorkBox) -> bool {
    (a.x0 - b.x0).abs() < 0.5
        && (a.x1 - b.x1).abs() < 0.5
        && (a.y0 - b.y0).abs() < 0.5
        && (a.y1 - b.y1).abs() < 0.5
}

/// The box with its outer rows and columns that hold little contrast (under a third of its
/// best row or column) removed: a tile shrunk to the element inside it.
fn trim(c: &Contrast, work: &WorkImage, b: &WorkBox) -> Option<WorkBox> {
    let w = work.width;
    let (x0, y0, x1, y1) = b.pixels(w, work.height);
    if x1 <= x0 + 1 || y1 <= y0 + 1 {
        return None;
    }
    let rows: Vec<f64> = (y0..y1).map(|y| c.share(w, x0, x1, y, y + 1)).collect();
    let cols: Vec<f64> = (x0..x1).map(|x| c.share(w, x, x + 1, y0, y1)).collect();
    let span = |v: &[f64]| {
        let best = v.iter().copied().fold(0.0, f64::max);
        let keep = |s: &f64| *s >= best / 3.0 && best > 0.0;
        Some((v.iter().position(keep)?, v.iter().rposition(keep)? + 1))
    };
    let (r0, r1) = span(&rows)?;
    let (c0, c1) = span(&cols)?;
    Some(WorkBox {
        x0: (x0 + c0) as f64,
        x1: (x0 + c1) as f64,
        y0: (y0 + r0) as f64,
        y1: (y0 + r1) as f64,
    })
}

/// Interior edges bound the inner part of a box this far from its sides at most and at
/// least, as shares of its width.
const INNER_MAX: f64 = 0.4;
const INNER_MIN: f64 = 0.08;
/// An interior edge is a column whose summed |dx| is at least this many times the box's
/// median column.
const INNER_EDGE: f64 = 2.0;

/// The part of a box between its strongest interior vertical edge in its left part and the
/// one in its right part (each [`INNER_MIN`] to [`INNER_MAX`] of the width from its side): a
/// window between its shutters, when the contrast took the dark shutters in with it.
fn inner_x(work: &WorkImage, b: &WorkBox) -> Option<WorkBox> {
    let w = work.width;
    let (x0, y0, x1, y1) = b.pixels(w, work.height);
    if x1 < x0 + 8 || y1 <= y0 {
        return None;
    }
    // Column k: the summed |dx| between pixel x0 + k and x0 + k + 1 over the box's rows.
    let cols: Vec<f32> = (x0..x1 - 1)
        .map(|x| {
            (y0..y1)
                .map(|y| (work.luma[y * w + x + 1] - work.luma[y * w + x]).abs())
                .sum()
        })
        .collect();
    let mut sorted = cols.clone();
    sorted.sort_by(f32::total_cmp);
    let typical = f64::from(sorted[sorted.len() / 2]).max(1e-6);
    let width = (x1 - x0) as f64;
    let strongest = |from: f64, to: f64| -> Option<usize> {
        let (a, z) = (from.round() as usize, (to.round() as usize).min(cols.len()));
        (a..z)
            .max_by(|&i, &j| cols[i].total_cmp(&cols[j]))
            .filter(|&i| f64::from(cols[i]) >= INNER_EDGE * typical)
    };
    let left = strongest(INNER_MIN * width, INNER_MAX * width)?;
    let right = strongest(
        (1.0 - INNER_MAX) * width - 1.0,
        (1.0 - INNER_MIN) * width - 1.0,
    )?;
    // Edge k lies between pixels k and k + 1: the inner part starts after the left one and
    // ends after the right one.
    let (ix0, ix1) = ((x0 + left + 1) as f64, (x0 + right + 1) as f64);
    (ix1 - ix0 >= 0.2 * width).then_some(WorkBox {
        x0: ix0,
        x1: ix1,
        ..*b
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_indexed_duplicates_are_the_scanned_ones() {
        // Boxes on a coarse lattice of edges (many exact and near duplicates, differences of
        // exactly 0.5 and just under), added when no earlier one is the same box, both ways.
        let mut rng = crate::synth::Rng::new(21);
        let mut distinct = Distinct::default();
        let mut scanned: Vec<WorkBox> = Vec::new();
        for _ in 0..4000 {
            let edge = |rng: &mut crate::synth::Rng| {
                let base = (rng.unit() * 40.0).floor() * 0.25 - 2.0;
                base + [0.0, 1e-12, -1e-12, 0.499_999_999][(rng.unit() * 4.0) as usize % 4]
            };
            let (x0, y0) = (edge(&mut rng), edge(&mut rng));
            let b = WorkBox {
                x0,
                y0,
                x1: x0 + 1.0 + (rng.unit() * 3.0).floor() * 0.5,
                y1: y0 + 1.0 + (rng.unit() * 3.0).floor() * 0.5,
            };
            let seen = scanned.iter().any(|o| same_box(o, &b));
            assert_eq!(distinct.has_same(&b), seen, "{b:?}");
            if !seen {
                scanned.push(b);
                distinct.push(Candidate {
                    b,
                    source: Source::Tile,
                });
            }
        }
        assert!(
            scanned.len() > 100 && scanned.len() < 3000,
            "{}",
            scanned.len()
        );
        let got: Vec<WorkBox> = distinct.candidates.iter().map(|c| c.b).collect();
        assert_eq!(got, scanned);
    }

    /// A 120 x 80 wall (grey 160) with, at x 30..90, y 20..60, a window at 45..75 (light, 200)
    /// between two dark shutters (40) when `shutters`, else plain wall there.
    fn image(shutters: bool) -> WorkImage {
        let (w, h) = (120usize, 80usize);
        let px: Vec<u8> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                match (shutters, (30..90).contains(&x) && (20..60).contains(&y)) {
                    (true, true) if (45..75).contains(&x) => 200,
                    (true, true) => 40,
                    _ => 160,
                }
            })
            .collect();
        WorkImage::new(LumaRef::from_u8(120, 80, &px).unwrap(), None, 120)
    }

    #[test]
    fn the_inner_part_is_the_window_between_its_shutters() {
        let b = WorkBox {
            x0: 30.0,
            x1: 90.0,
            y0: 20.0,
            y1: 60.0,
        };
        let work = image(true);
        assert_eq!(work.width, 120);
        let inner = inner_x(&work, &b).expect("shutters found");
        assert_eq!(
            (inner.x0, inner.x1, inner.y0, inner.y1),
            (45.0, 75.0, 20.0, 60.0)
        );
        // Plain wall has no interior edge; a box too narrow to hold one gives nothing.
        assert_eq!(inner_x(&image(false), &b), None);
        let narrow = WorkBox { x1: 36.0, ..b };
        assert_eq!(inner_x(&work, &narrow), None);
    }
}
