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

/// A run of set pixels of one row, `[x0, x1)`.
type Run = (usize, usize);

/// A row-major binary mask, 64 pixels to a word (bit `i` of word `j` of a row is x = 64 j + i;
/// bits past the width stay 0).
#[derive(Clone, Debug, PartialEq)]
struct Bits {
    w: usize,
    h: usize,
    words: usize,
    data: Vec<u64>,
}

impl Bits {
    fn from_bools(mask: &[bool], w: usize, h: usize) -> Self {
        let words = w.div_ceil(64).max(1);
        let mut data = Vec::with_capacity(words * h);
        for y in 0..h {
            // Each word gathered in a register (or-ing each pixel into the word in memory
            // made every pixel wait for the one before).
            let row = &mask[y * w..(y + 1) * w];
            let start = data.len();
            data.extend(row.chunks(64).map(|chunk| {
                chunk
                    .iter()
                    .enumerate()
                    .fold(0u64, |word, (i, &v)| word | u64::from(v) << i)
            }));
            data.resize(start + words, 0);
        }
        Self { w, h, words, data }
    }

    #[cfg(test)]
    fn to_bools(&self) -> Vec<bool> {
        let mut out = vec![false; self.w * self.h];
        for y in 0..self.h {
            let row = &self.data[y * self.words..(y + 1) * self.words];
            for (x, o) in out[y * self.w..(y + 1) * self.w].iter_mut().enumerate() {
                *o = row[x / 64] >> (x % 64) & 1 == 1;
            }
        }
        out
    }

    /// The mask of the last word's pixels inside the width.
    fn tail(&self) -> u64 {
        match self.w % 64 {
            0 => u64::MAX,
            k => (1u64 << k) - 1,
        }
    }

    fn not(&self) -> Self {
        let tail = self.tail();
        let mut out = self.clone();
        for row in out.data.chunks_exact_mut(self.words) {
            for v in row.iter_mut() {
                *v = !*v;
            }
            row[self.words - 1] &= tail;
        }
        out
    }

    /// Dilation by a square of radius `r` (pixels outside the image are unset).
    fn dilate(&self, r: usize) -> Self {
        let (n, tail) = (self.words, self.tail());
        // Along rows: each pixel ORs its neighbours up to r either side, one shift at a time.
        let mut rows = self.clone();
        let (mut up, mut down) = (vec![0u64; n], vec![0u64; n]);
        for (dst, src) in rows.data.chunks_exact_mut(n).zip(self.data.chunks_exact(n)) {
            up.copy_from_slice(src);
            down.copy_from_slice(src);
            for _ in 0..r.min(self.w) {
                // x -> x + 1
                for j in (0..n).rev() {
                    let carry = if j > 0 { up[j - 1] >> 63 } else { 0 };
                    up[j] = up[j] << 1 | carry;
                }
                up[n - 1] &= tail;
                // x -> x - 1
                for j in 0..n {
                    let carry = if j + 1 < n { down[j + 1] << 63 } else { 0 };
                    down[j] = down[j] >> 1 | carry;
                }
                for ((d, u), v) in dst.iter_mut().zip(&up).zip(&down) {
                    *d |= u | v;
                }
            }
        }
        // Down the columns: OR of the rows up to r above and below.
        let mut out = Self {
            data: vec![0; self.data.len()],
            ..rows.clone()
        };
        for y in 0..self.h {
            let (lo, hi) = (y.saturating_sub(r), (y + r + 1).min(self.h));
            let dst = &mut out.data[y * n..(y + 1) * n];
            for yy in lo..hi {
                for (d, v) in dst.iter_mut().zip(&rows.data[yy * n..(yy + 1) * n]) {
                    *d |= v;
                }
            }
        }
        out
    }

    /// Erosion by a square of radius `r` (pixels outside the image count as set).
    fn erode(&self, r: usize) -> Self {
        self.not().dilate(r).not()
    }

    /// The runs of set pixels of row `y` as `[x0, x1)`, left to right.
    fn runs(&self, y: usize, out: &mut Vec<Run>) {
        out.clear();
        let mut start: Option<usize> = None;
        for (j, &word) in self.data[y * self.words..(y + 1) * self.words]
            .iter()
            .enumerate()
        {
            let (base, mut word, mut pos) = (64 * j, word, 0usize);
            loop {
                if start.is_none() {
                    if word == 0 {
                        break;
                    }
                    let zeros = word.trailing_zeros() as usize;
                    pos += zeros;
                    word >>= zeros;
                    start = Some(base + pos);
                }
                // Ones from here; zeros were shifted in at the top, so a run reaching the
                // word's end counts 64 - pos and goes on in the next word.
                let ones = (!word).trailing_zeros() as usize;
                if pos + ones >= 64 {
                    break;
                }
                pos += ones;
                word >>= ones;
                if let Some(s) = start.take() {
                    out.push((s, base + pos));
                }
            }
        }
        if let Some(s) = start {
            out.push((s, self.w));
        }
    }

    /// Bounding boxes and pixel counts of the 4-connected components, in the raster order of
    /// their first pixel: runs of each row joined to the overlapping runs of the row above
    /// (union-find), so the work follows the runs, not the pixels.
    fn components(&self) -> Vec<(WorkBox, usize)> {
        // Per run label: parent, and the stats of its runs [x0, x1, y0, y1, count, first].
        let mut parent: Vec<u32> = Vec::new();
        let mut stats: Vec<[usize; 6]> = Vec::new();
        fn find(parent: &mut [u32], mut i: u32) -> u32 {
            while parent[i as usize] != i {
                let p = parent[i as usize];
                parent[i as usize] = parent[p as usize];
                i = p;
            }
            i
        }
        let (mut above, mut here): (Vec<Run>, Vec<Run>) = (Vec::new(), Vec::new());
        let (mut above_labels, mut here_labels): (Vec<u32>, Vec<u32>) = (Vec::new(), Vec::new());
        for y in 0..self.h {
            self.runs(y, &mut here);
            here_labels.clear();
            let mut k = 0;
            for &(x0, x1) in &here {
                let id = parent.len() as u32;
                parent.push(id);
                stats.push([x0, x1 - 1, y, y, x1 - x0, y * self.w + x0]);
                here_labels.push(id);
                // Runs above that overlap [x0, x1): skip those ending at or before x0.
                while k < above.len() && above[k].1 <= x0 {
                    k += 1;
                }
                let mut m = k;
                while m < above.len() && above[m].0 < x1 {
                    let (a, b) = (find(&mut parent, above_labels[m]), find(&mut parent, id));
                    if a != b {
                        let (lo, hi) = (a.min(b), a.max(b));
                        parent[hi as usize] = lo;
                    }
                    m += 1;
                }
            }
            std::mem::swap(&mut above, &mut here);
            std::mem::swap(&mut above_labels, &mut here_labels);
        }
        // Fold every run's stats into its root (roots are the smallest label of a component,
        // whose first run comes first in raster order).
        let mut total: Vec<Option<[usize; 6]>> = vec![None; parent.len()];
        for (i, &s) in stats.iter().enumerate() {
            let r = find(&mut parent, i as u32) as usize;
            total[r] = Some(match total[r] {
                None => s,
                Some(t) => [
                    t[0].min(s[0]),
                    t[1].max(s[1]),
                    t[2].min(s[2]),
                    t[3].max(s[3]),
                    t[4] + s[4],
                    t[5].min(s[5]),
                ],
            });
        }
        let mut out: Vec<[usize; 6]> = total.into_iter().flatten().collect();
        out.sort_by_key(|t| t[5]);
        out.into_iter()
            .map(|[x0, x1, y0, y1, n, _]| {
                (
                    WorkBox {
                        x0: x0 as f64,
                        y0: y0 as f64,
                        x1: (x1 + 1) as f64,
                        y1: (y1 + 1) as f64,
                    },
                    n,
                )
            })
            .collect()
    }
}

/// Bounding boxes and pixel counts of the 4-connected components of a row-major mask, in the
/// raster order of their first pixel ([`Bits::components`]).
pub(super) fn mask_components(mask: &[bool], w: usize, h: usize) -> Vec<(WorkBox, usize)> {
    Bits::from_bools(mask, w, h).components()
}

/// Binary morphology on a row-major mask: dilation (`grow`) or erosion with a square of
/// radius `r` (see [`Bits`]).
#[cfg(test)]
fn morph(mask: &[bool], w: usize, h: usize, r: usize, grow: bool) -> Vec<bool> {
    let bits = Bits::from_bools(mask, w, h);
    if grow { bits.dilate(r) } else { bits.erode(r) }.to_bools()
}

/// Bounding boxes and pixel counts of the 4-connected components of `mask` by flood fill, in
/// the raster order of their first pixel: the definition [`Bits::components`] is tested against.
#[cfg(test)]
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
    let opened = Bits::from_bools(mask, w, h)
        .dilate(r)
        .erode(r)
        .erode(1)
        .dilate(1);
    let min_w = (MIN_SIDE_FRAC * w as f64).max(2.0);
    let min_h = (MIN_SIDE_FRAC * h as f64).max(2.0);
    opened
        .components()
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
    fn run_components_match_the_flood_fill() {
        // Random masks of several densities and widths (inside a word, exactly one, across
        // word boundaries), and the edge cases: empty, full, one column.
        let mut rng = crate::synth::Rng::new(11);
        for (w, h) in [(23, 17), (64, 9), (150, 40), (1, 5), (130, 1)] {
            for density in [0.0, 0.2, 0.5, 0.8, 1.0] {
                let mask: Vec<bool> = (0..w * h).map(|_| rng.unit() < density).collect();
                let bits = Bits::from_bools(&mask, w, h);
                assert_eq!(
                    bits.components(),
                    components(&mask, w, h),
                    "{w} x {h} at {density}"
                );
            }
        }
    }

    #[test]
    fn bits_hold_the_mask_and_nothing_past_the_width() {
        let mut rng = crate::synth::Rng::new(12);
        for (w, h) in [
            (1, 3),
            (23, 17),
            (63, 2),
            (64, 9),
            (65, 4),
            (150, 40),
            (0, 3),
        ] {
            let mask: Vec<bool> = (0..w * h).map(|_| rng.unit() < 0.5).collect();
            let bits = Bits::from_bools(&mask, w, h);
            assert_eq!(bits.data.len(), bits.words * h);
            assert_eq!(bits.to_bools(), mask, "{w} x {h}");
            for y in 0..h {
                let last = bits.data[y * bits.words + bits.words - 1];
                assert_eq!(last & !bits.tail(), 0, "{w} x {h}: bits past the width");
            }
        }
    }

    #[test]
    fn morphology_matches_the_naive_square() {
        // Widths inside one word, exactly one, and across word boundaries.
        for (w, h) in [(23, 17), (64, 9), (150, 13), (1, 5)] {
            let mask: Vec<bool> = (0..w * h).map(|i| (i * 7919 % 13) < 5).collect();
            for r in [0, 1, 2, 4, 30, 70] {
                for grow in [true, false] {
                    assert_eq!(
                        morph(&mask, w, h, r, grow),
                        naive(&mask, w, h, r, grow),
                        "{w} x {h}, r {r} grow {grow}"
                    );
                }
            }
        }
    }
}
