//! Candidates repeated from the seeds: a facade's windows repeat, so where the split lines
//! missed a window column or a whole floor, the window is still a copy of one already found.
//! The patch of a seed (its box with a margin of the wall around it) is looked for over the
//! whole working image by normalised cross-correlation, and every strong local maximum gives a
//! candidate of the seed's size there. Scoring (`score.rs`) then decides, like for any other
//! candidate, whether the copy is an element.

use super::segment::WorkBox;
use super::work::WorkImage;

/// Normalised cross-correlation a position needs to give a candidate (chosen on
/// cmp_b0001-0060 from 0.4, 0.5, 0.6 and 0.7: window F1 0.711, 0.713, 0.706, 0.700).
const MIN_NCC: f64 = 0.5;
/// Templates: the best seeds, one per size (seeds of one size find each other's copies).
const MAX_TEMPLATES: usize = 4;
/// The patch is the box grown by this share of its size on each side: the frame and the wall
/// around a window tell it from a dark patch of wall.
const MARGIN_FRAC: f64 = 0.25;
/// Template samples: the patch is sampled at a stride that leaves at most this many.
const MAX_SAMPLES: usize = 192;
/// At most this many copies per template.
const MAX_COPIES: usize = 160;

/// The image the search runs on: the working luma averaged over 2x2 blocks (halves the
/// positions along each axis and smooths the noise the correlation would follow).
struct Coarse {
    w: usize,
    h: usize,
    v: Vec<f32>,
    /// Working pixels per coarse pixel.
    scale: f64,
}

impl Coarse {
    fn new(work: &WorkImage) -> Self {
        let scale = if work.width.min(work.height) >= 96 {
            2
        } else {
            1
        };
        let (w, h) = (work.width / scale, work.height / scale);
        let mut v = vec![0.0f32; w * h];
        let norm = 1.0 / (scale * scale) as f32;
        for y in 0..h {
            for x in 0..w {
                let mut s = 0.0;
                for dy in 0..scale {
                    let row = (y * scale + dy) * work.width + x * scale;
                    s += work.luma[row..row + scale].iter().sum::<f32>();
                }
                v[y * w + x] = s * norm;
            }
        }
        Self {
            w,
            h,
            v,
            scale: scale as f64,
        }
    }
}

/// Seeds of one size (widths and heights within 15 %) find each other's copies: the templates
/// are the first seeds (best first) of distinct sizes.
fn templates(seeds: &[WorkBox]) -> Vec<WorkBox> {
    let close = |p: f64, q: f64| (p - q).abs() <= 0.15 * p.max(q);
    let mut out: Vec<WorkBox> = Vec::new();
    for s in seeds {
        if out.len() == MAX_TEMPLATES {
            break;
        }
        if !out
            .iter()
            .any(|o| close(o.width(), s.width()) && close(o.height(), s.height()))
        {
            out.push(*s);
        }
    }
    out
}

/// The copies of the seeds (best first) over the working image, as boxes of their seed's
/// size; a copy is not the seed itself.
pub(crate) fn repeats(work: &WorkImage, seeds: &[WorkBox]) -> Vec<WorkBox> {
    let templates = templates(seeds);
    if templates.is_empty() {
        return Vec::new();
    }
    let coarse = Coarse::new(work);
    let mut out = Vec::new();
    for seed in templates {
        out.extend(copies(&coarse, work, &seed));
    }
    out
}

/// The copies of one seed.
fn copies(c: &Coarse, work: &WorkImage, seed: &WorkBox) -> Vec<WorkBox> {
    let k = c.scale;
    // The patch in coarse pixels, clamped to the image.
    let (mx, my) = (MARGIN_FRAC * seed.width(), MARGIN_FRAC * seed.height());
    let px0 = ((seed.x0 - mx) / k).floor().max(0.0) as usize;
    let py0 = ((seed.y0 - my) / k).floor().max(0.0) as usize;
    let px1 = (((seed.x1 + mx) / k).ceil() as usize).min(c.w);
    let py1 = (((seed.y1 + my) / k).ceil() as usize).min(c.h);
    if px1 < px0 + 4 || py1 < py0 + 4 {
        return Vec::new();
    }
    let (tw, th) = (px1 - px0, py1 - py0);
    let stride = ((tw * th) as f64 / MAX_SAMPLES as f64)
        .sqrt()
        .ceil()
        .max(1.0) as usize;
    // Template samples as (offset x, offset y, zero-mean value), on a grid of offsets.
    let sx: Vec<usize> = (0..tw).step_by(stride).collect();
    let sy: Vec<usize> = (0..th).step_by(stride).collect();
    let mut samples: Vec<(usize, usize, f32)> = Vec::with_capacity(sx.len() * sy.len());
    for &dy in &sy {
        for &dx in &sx {
            samples.push((dx, dy, c.v[(py0 + dy) * c.w + px0 + dx]));
        }
    }
    let n = samples.len() as f32;
    let mean = samples.iter().map(|s| s.2).sum::<f32>() / n;
    let mut norm = 0.0f32;
    for s in &mut samples {
        s.2 -= mean;
        norm += s.2 * s.2;
    }
    if norm <= 1e-6 * n || c.w < tw || c.h < th {
        return Vec::new();
    }
    let norm = norm.sqrt();
    // Correlation at every position where the patch lies inside the image.
    let (nx, ny) = (c.w - tw + 1, c.h - th + 1);
    // The image's sums under the sample grid at every position (for its mean and variance
    // there) do not depend on the template: sums of v and v^2 over the grid's columns for
    // every row (h1, h2), then over its rows, in f64 (the variance is a difference of sums).
    let (mut h1, mut h2) = (vec![0.0f64; c.h * nx], vec![0.0f64; c.h * nx]);
    for r in 0..c.h {
        let (a, q) = (&mut h1[r * nx..(r + 1) * nx], &mut h2[r * nx..(r + 1) * nx]);
        for &dx in &sx {
            let row = &c.v[r * c.w + dx..r * c.w + dx + nx];
            for ((a, q), &v) in a.iter_mut().zip(q.iter_mut()).zip(row) {
                let v = f64::from(v);
                *a += v;
                *q += v * v;
            }
        }
    }
    let mut hits: Vec<(f32, usize, usize)> = Vec::new();
    // One row of positions at a time, each sample adding to all of them: the inner loops run
    // over contiguous pixels (vectorised), in the same order per position as a loop over the
    // samples would.
    let (mut st, mut s1, mut s2) = (vec![0.0f32; nx], vec![0.0f64; nx], vec![0.0f64; nx]);
    let n64 = f64::from(n);
    for y in 0..ny {
        st.fill(0.0);
        s1.fill(0.0);
        s2.fill(0.0);
        for &dy in &sy {
            let r = (y + dy) * nx;
            for (((a, q), &u), &w) in s1
                .iter_mut()
                .zip(s2.iter_mut())
                .zip(&h1[r..r + nx])
                .zip(&h2[r..r + nx])
            {
                *a += u;
                *q += w;
            }
        }
        for &(dx, dy, t) in &samples {
            let start = (y + dy) * c.w + dx;
            let row = &c.v[start..start + nx];
            for (a, &v) in st.iter_mut().zip(row) {
                *a += t * v;
            }
        }
        for x in 0..nx {
            let var = s2[x] - s1[x] * s1[x] / n64;
            if var <= 1e-6 * n64 {
                continue;
            }
            let ncc = f64::from(st[x]) / (f64::from(norm) * var.sqrt());
            if ncc >= MIN_NCC {
                hits.push((ncc as f32, x, y));
            }
        }
    }
    // Local maxima: best first, each suppressing the positions within half the box of it.
    hits.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (rx, ry) = (
        (0.5 * seed.width() / k).max(1.0),
        (0.5 * seed.height() / k).max(1.0),
    );
    let mut picked: Vec<(usize, usize)> = Vec::new();
    for &(_, x, y) in &hits {
        if picked.len() == MAX_COPIES {
            break;
        }
        if picked
            .iter()
            .all(|&(px, py)| (px.abs_diff(x) as f64) >= rx || (py.abs_diff(y) as f64) >= ry)
        {
            picked.push((x, y));
        }
    }
    let (sx, sy) = (px0 as f64 * k, py0 as f64 * k);
    picked
        .into_iter()
        .map(|(x, y)| {
            let (ox, oy) = (x as f64 * k - sx, y as f64 * k - sy);
            WorkBox {
                x0: seed.x0 + ox,
                x1: seed.x1 + ox,
                y0: seed.y0 + oy,
                y1: seed.y1 + oy,
            }
        })
        .filter(|b| {
            b.x0 >= 0.0
                && b.y0 >= 0.0
                && b.x1 <= work.width as f64
                && b.y1 <= work.height as f64
                && ((b.x0 - seed.x0).abs() >= 1.0 || (b.y0 - seed.y0).abs() >= 1.0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LumaRef;

    /// A 320 x 240 wall (grey 150) with a 5 x 3 grid of windows: 24 x 36 px, a light frame
    /// of 3 px around dark glass split by a light mullion. Returns the image and the boxes.
    fn facade() -> (Vec<u8>, Vec<WorkBox>) {
        let (w, h) = (320usize, 240usize);
        let mut px = vec![150u8; w * h];
        let mut boxes = Vec::new();
        for row in 0..3 {
            for col in 0..5 {
                let (x0, y0) = (20 + col * 60, 20 + row * 75);
                for y in y0..y0 + 36 {
                    for x in x0..x0 + 24 {
                        let frame = x < x0 + 3 || x >= x0 + 21 || y < y0 + 3 || y >= y0 + 33;
                        let mullion = (x0 + 11..x0 + 13).contains(&x);
                        px[y * w + x] = if frame || mullion { 220 } else { 40 };
                    }
                }
                boxes.push(WorkBox {
                    x0: x0 as f64,
                    y0: y0 as f64,
                    x1: (x0 + 24) as f64,
                    y1: (y0 + 36) as f64,
                });
            }
        }
        (px, boxes)
    }

    #[test]
    fn one_seed_finds_its_copies_and_only_them() {
        let (px, boxes) = facade();
        let image = LumaRef::from_u8(320, 240, &px).unwrap();
        let work = WorkImage::new(image, None, 320);
        assert_eq!((work.width, work.height), (320, 240));
        let seed = boxes[7];
        let found = repeats(&work, &[seed]);
        // Every other window, to the coarse grid's 2 px, and nothing on the plain wall.
        for b in boxes.iter().filter(|b| **b != seed) {
            assert!(
                found
                    .iter()
                    .any(|f| (f.x0 - b.x0).abs() <= 2.0 && (f.y0 - b.y0).abs() <= 2.0),
                "{b:?} not found in {found:?}"
            );
        }
        assert_eq!(found.len(), boxes.len() - 1, "{found:?}");
        for f in &found {
            assert!((f.width() - seed.width()).abs() < 1e-9);
            assert!((f.height() - seed.height()).abs() < 1e-9);
        }
    }

    #[test]
    fn a_seed_of_plain_wall_or_at_the_border_gives_no_nonsense() {
        let (px, _) = facade();
        let image = LumaRef::from_u8(320, 240, &px).unwrap();
        let work = WorkImage::new(image, None, 320);
        // A patch of one level correlates with nothing.
        let wall = WorkBox {
            x0: 0.0,
            y0: 232.0,
            x1: 6.0,
            y1: 240.0,
        };
        assert!(repeats(&work, &[wall]).is_empty());
        // Seeds touching the border, thinner than the coarse grid, or empty: finite boxes
        // inside the image, never a panic.
        let odd = [
            WorkBox {
                x0: 300.0,
                y0: 200.0,
                x1: 320.0,
                y1: 240.0,
            },
            WorkBox {
                x0: 10.0,
                y0: 10.0,
                x1: 11.0,
                y1: 12.0,
            },
            WorkBox {
                x0: 5.0,
                y0: 5.0,
                x1: 5.0,
                y1: 5.0,
            },
        ];
        for b in repeats(&work, &odd) {
            assert!(
                b.x0 >= 0.0 && b.y0 >= 0.0 && b.x1 <= 320.0 && b.y1 <= 240.0,
                "{b:?}"
            );
        }
        assert!(repeats(&work, &[]).is_empty());
    }
}
