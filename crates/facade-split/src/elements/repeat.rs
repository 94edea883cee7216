//! Candidates repeated from the seeds: a facade's windows repeat, so where the split lines
//! missed a window column or a whole floor, the window is still a copy of one already found.
//! The patch of a seed (its box with a margin of the wall around it) is looked for over the
//! whole working image by normalised cross-correlation, and every strong local maximum gives a
//! candidate of the seed's size there. Scoring (`score.rs`) then decides, like for any other
//! candidate, whether the copy is an element.

use super::segment::WorkBox;
use super::work::WorkImage;
use crate::simd::{Kernel, wide};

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
        // A block past the end: the correlation reads whole blocks of positions.
        let mut v = vec![0.0f32; w * h + BLOCK];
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

/// The correlation of a template's samples at every position where the patch lies inside
/// the coarse image, as (correlation, x, y) of the positions at [`MIN_NCC`] or more. It runs
/// in [`wide`], compiled for the widest vectors the processor has: the
/// same additions in the same order at any width, so the same results.
#[derive(Clone, Copy)]
struct Search<'a> {
    c: &'a Coarse,
    /// (offset x, offset y, zero-mean value) on the grid of offsets `sx` x `sy`.
    samples: &'a [(usize, usize, f32)],
    sx: &'a [usize],
    sy: &'a [usize],
    /// Positions along each axis.
    nx: usize,
    ny: usize,
    /// The template's norm (root of its summed squares).
    norm: f32,
}

/// Positions per block of the correlation's loops: a block's sums stay in registers (eight
/// AVX2 vectors of f32, or four of f64 for each of two sums) while the samples add to them.
const BLOCK: usize = 64;
const BLOCK64: usize = 16;

/// `out[x] = sum over (off, t) of t * v[off + x]`, the terms added in order, a block of
/// positions at a time; `out.len()` is a multiple of [`BLOCK`] and `v` holds `off + out.len()`
/// values for every `off`.
#[inline(always)]
fn weighted_sums(v: &[f32], terms: &[(usize, f32)], out: &mut [f32]) {
    for (i, o) in out.chunks_exact_mut(BLOCK).enumerate() {
        let x0 = i * BLOCK;
        let mut acc = [0.0f32; BLOCK];
        for &(off, t) in terms {
            let row = v[off + x0..]
                .first_chunk::<BLOCK>()
                .expect("the coarse image is padded by a block");
            for (a, &p) in acc.iter_mut().zip(row) {
                *a += t * p;
            }
        }
        o.copy_from_slice(&acc);
    }
}

/// `sum[x]` and `squares[x]`: the sums over `offs` of `v[off + x]` and of its square, in
/// f64, added in order, a block of [`BLOCK64`] positions at a time; `sum.len()` is a
/// multiple of it and `v` holds `off + sum.len()` values for every `off`.
#[inline(always)]
fn grid_sums(v: &[f32], offs: &[usize], sum: &mut [f64], squares: &mut [f64]) {
    for (i, (os, oq)) in sum
        .chunks_exact_mut(BLOCK64)
        .zip(squares.chunks_exact_mut(BLOCK64))
        .enumerate()
    {
        let x0 = i * BLOCK64;
        let (mut rs, mut rq) = ([0.0f64; BLOCK64], [0.0f64; BLOCK64]);
        for &off in offs {
            let row = v[off + x0..]
                .first_chunk::<BLOCK64>()
                .expect("the coarse image is padded by a block");
            for ((s, q), &p) in rs.iter_mut().zip(&mut rq).zip(row) {
                let p = f64::from(p);
                *s += p;
                *q += p * p;
            }
        }
        os.copy_from_slice(&rs);
        oq.copy_from_slice(&rq);
    }
}

/// `sa[x]` and `sb[x]`: the sums over `offs` of `a[off + x]` and `b[off + x]`, as in
/// [`grid_sums`].
#[inline(always)]
fn pair_sums(a: &[f64], b: &[f64], offs: &[usize], sa: &mut [f64], sb: &mut [f64]) {
    for (i, (oa, ob)) in sa
        .chunks_exact_mut(BLOCK64)
        .zip(sb.chunks_exact_mut(BLOCK64))
        .enumerate()
    {
        let x0 = i * BLOCK64;
        let (mut ra, mut rb) = ([0.0f64; BLOCK64], [0.0f64; BLOCK64]);
        for &off in offs {
            let (pa, pb) = (
                a[off + x0..].first_chunk::<BLOCK64>(),
                b[off + x0..].first_chunk::<BLOCK64>(),
            );
            let (pa, pb) = (
                pa.expect("the grid sums are padded by a block"),
                pb.expect("the grid sums are padded by a block"),
            );
            for (((ra, rb), &pa), &pb) in ra.iter_mut().zip(&mut rb).zip(pa).zip(pb) {
                *ra += pa;
                *rb += pb;
            }
        }
        oa.copy_from_slice(&ra);
        ob.copy_from_slice(&rb);
    }
}

impl Kernel for Search<'_> {
    type Output = Vec<(f32, usize, usize)>;

    #[inline(always)]
    fn run(self) -> Self::Output {
        let Self {
            c,
            samples,
            sx,
            sy,
            nx,
            ny,
            norm,
        } = self;
        let n64 = samples.len() as f64;
        // Positions rounded up to whole blocks: the sums at the extra ones are computed and
        // never read.
        let nxb = nx.next_multiple_of(BLOCK);
        // The image's sums under the sample grid at every position (for its mean and variance
        // there) do not depend on the template: sums of v and v^2 over the grid's columns for
        // every row (h1, h2), then over its rows, in f64 (the variance is a difference of sums).
        let (mut h1, mut h2) = (vec![0.0f64; c.h * nxb], vec![0.0f64; c.h * nxb]);
        let mut offs: Vec<usize> = Vec::with_capacity(sx.len().max(sy.len()));
        for r in 0..c.h {
            offs.clear();
            offs.extend(sx.iter().map(|&dx| r * c.w + dx));
            let row = r * nxb..(r + 1) * nxb;
            grid_sums(&c.v, &offs, &mut h1[row.clone()], &mut h2[row]);
        }
        // The grid sums' rows are read a block past the last one.
        h1.extend([0.0; BLOCK]);
        h2.extend([0.0; BLOCK]);
        let mut hits: Vec<(f32, usize, usize)> = Vec::new();
        // One row of positions at a time, each position's terms added in the order a loop over
        // the samples would.
        let (mut st, mut s1, mut s2) = (vec![0.0f32; nxb], vec![0.0f64; nxb], vec![0.0f64; nxb]);
        let mut ncc = vec![0.0f64; nx];
        let mut terms: Vec<(usize, f32)> = Vec::with_capacity(samples.len());
        for y in 0..ny {
            offs.clear();
            offs.extend(sy.iter().map(|&dy| (y + dy) * nxb));
            pair_sums(&h1, &h2, &offs, &mut s1, &mut s2);
            terms.clear();
            terms.extend(samples.iter().map(|&(dx, dy, t)| ((y + dy) * c.w + dx, t)));
            weighted_sums(&c.v, &terms, &mut st);
            // Every position's correlation first (a loop without branches, vectorised), the
            // flat ones (no variance) at minus infinity; then the hits.
            for (((r, &a), &q), &t) in ncc.iter_mut().zip(&s1).zip(&s2).zip(&st) {
                let var = q - a * a / n64;
                let v = f64::from(t) / (f64::from(norm) * var.sqrt());
                *r = if var <= 1e-6 * n64 {
                    f64::NEG_INFINITY
                } else {
                    v
                };
            }
            for (x, &v) in ncc.iter().enumerate() {
                if v >= MIN_NCC {
                    hits.push((v as f32, x, y));
                }
            }
        }
        hits
    }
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
    let search = Search {
        c,
        samples: &samples,
        sx: &sx,
        sy: &sy,
        nx,
        ny,
        norm,
    };
    let mut hits = wide(search);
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

    /// The correlation as its definition reads, one position at a time: each position's
    /// terms in the order of the samples, its grid sums row by row.
    fn correlate_one_by_one(search: &Search<'_>) -> Vec<(f32, usize, usize)> {
        let c = search.c;
        let n = search.samples.len() as f64;
        let mut hits = Vec::new();
        for y in 0..search.ny {
            for x in 0..search.nx {
                let mut st = 0.0f32;
                for &(dx, dy, t) in search.samples {
                    st += t * c.v[(y + dy) * c.w + dx + x];
                }
                let (mut s1, mut s2) = (0.0f64, 0.0f64);
                for &dy in search.sy {
                    let (mut a, mut q) = (0.0f64, 0.0f64);
                    for &dx in search.sx {
                        let v = f64::from(c.v[(y + dy) * c.w + dx + x]);
                        a += v;
                        q += v * v;
                    }
                    s1 += a;
                    s2 += q;
                }
                let var = s2 - s1 * s1 / n;
                if var <= 1e-6 * n {
                    continue;
                }
                let ncc = f64::from(st) / (f64::from(search.norm) * var.sqrt());
                if ncc >= MIN_NCC {
                    hits.push((ncc as f32, x, y));
                }
            }
        }
        hits
    }

    #[test]
    fn the_blocked_correlation_is_the_one_position_at_a_time_one() {
        let mut rng = crate::synth::Rng::new(7);
        // Widths around the blocks' sizes (positions 1, 15-17, 63-65, 129 and more per row).
        for (w, h, tw, th, stride) in [
            (12, 9, 12, 6, 1),
            (40, 30, 24, 12, 2),
            (70, 44, 6, 5, 1),
            (90, 60, 26, 20, 3),
            (200, 70, 72, 30, 4),
            (150, 120, 22, 31, 2),
        ] {
            // Noise with the patch at (3, 2) pasted again at a few places, so there are hits.
            let mut v: Vec<f32> = (0..w * h).map(|_| rng.unit() as f32).collect();
            let patch: Vec<f32> = (0..th)
                .flat_map(|y| (0..tw).map(move |x| (y, x)))
                .map(|(y, x)| v[(2 + y).min(h - 1) * w + (3 + x).min(w - 1)])
                .collect();
            for _ in 0..3 {
                let (ox, oy) = (
                    rng.range(0.0, (w - tw + 1) as f64) as usize,
                    rng.range(0.0, (h - th + 1) as f64) as usize,
                );
                for y in 0..th {
                    for x in 0..tw {
                        let noise = 0.2 * rng.unit() as f32;
                        v[(oy + y) * w + ox + x] = patch[y * tw + x] + noise;
                    }
                }
            }
            v.extend([0.0; BLOCK]);
            let c = Coarse {
                w,
                h,
                v,
                scale: 1.0,
            };
            let sx: Vec<usize> = (0..tw).step_by(stride).collect();
            let sy: Vec<usize> = (0..th).step_by(stride).collect();
            let mut samples: Vec<(usize, usize, f32)> = Vec::new();
            for &dy in &sy {
                for &dx in &sx {
                    samples.push((dx, dy, patch[dy * tw + dx]));
                }
            }
            let mean = samples.iter().map(|s| s.2).sum::<f32>() / samples.len() as f32;
            for s in &mut samples {
                s.2 -= mean;
            }
            let norm = samples.iter().map(|s| s.2 * s.2).sum::<f32>().sqrt();
            let search = Search {
                c: &c,
                samples: &samples,
                sx: &sx,
                sy: &sy,
                nx: w - tw + 1,
                ny: h - th + 1,
                norm,
            };
            let want = correlate_one_by_one(&search);
            assert!(!want.is_empty(), "{w} x {h}: the pasted copies correlate");
            // Compiled for the baseline, and for the widest vectors.
            assert_eq!(
                search.run(),
                want,
                "{w} x {h}, template {tw} x {th} / {stride}"
            );
            let got = wide(search);
            assert_eq!(got, want, "{w} x {h}, dispatched");
        }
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
