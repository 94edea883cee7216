//! Scoring candidates: a handful of per-photo normalised features of a box against the ring of
//! wall around it, scored by two forests (appearance, then repetition), then greedy non-maximum
//! suppression.
//!
//! The forests were fitted on the first half of the CMP development set (cmp_b0001-0060) by
//! `scripts/train_elements.py` from the candidates `facade build PHOTO --dump-candidates FILE`
//! writes; every feature is relative to the photo's own statistics, so they carry over to
//! other photos (the second half is the held-out report, see the README).

use super::candidates::{Candidate, Source};
use super::contrast::Contrast;
use super::segment::{WorkBox, median, round_px};
use super::work::WorkImage;

/// Number of features.
pub(crate) const N_FEATURES: usize = 18;

/// Number of second-stage (repetition) features.
pub(crate) const N_FEATURES2: usize = 6;

/// First-stage score of the seeds: confident elements the repetition features refer to.
const SEED_SCORE: f64 = 0.5;
/// On a facade whose windows the appearance forest doubts (a style unlike the training
/// photos'), the seeds are the boxes within this share of the photo's best first-stage score,
/// so the repetition still has boxes to refer to.
const SEED_RELATIVE: f64 = 0.8;

/// A photo whose best second-stage score is below this is one the forests doubt (a style
/// unlike the training photos', where the true windows still rank above the rest): its
/// threshold is scaled by its best score over this ([`photo_min_score`]). Chosen on
/// cmp_b0001-0060 as 0.43 of the best score at the default threshold of 0.35.
const CONFIDENT_BEST: f64 = super::ElementParams::DEFAULT_MIN_SCORE / 0.43;
/// The threshold is relative only on a photo with a box the forests believe, one scoring at
/// least this: where no box does (a plain wall, noise), the scores are no ranking of windows
/// and the given threshold holds. On cmp-dev every photo's best box scores more (no result
/// changes between 0.45 and 0.55); a plain wall of noise scores less.
const BELIEVED_BEST: f64 = 0.5;

/// An empty grid cell scoring at least this in the second stage is restored.
const GRID_MIN_SCORE: f64 = 0.5;
/// A candidate overlapping an accepted one by more than this share of the smaller box is
/// suppressed.
const MAX_OVERLAP: f64 = 0.3;

/// A row or column of a box with less than this share of contrast pixels is wall.
const WALL_BAND_ON: f64 = 0.3;

/// Summed-area tables of `N` row-major `w` x `h` images, interleaved: `(w + 1) x (h + 1)`
/// entries of `N` sums each, so the corners of a box in every table are one cache line each
/// (the features read most tables at the same corners).
struct Sat<const N: usize> {
    w: usize,
    s: Vec<[f64; N]>,
}

impl<const N: usize> Sat<N> {
    /// The tables of the images whose pixel `i` (row-major) is `value(x, y)`, built in
    /// `storage` (what it holds is overwritten). Each table gets the same additions in
    /// the same order as it would alone; the tables' running row sums are independent chains
    /// the processor overlaps.
    fn build(
        w: usize,
        h: usize,
        mut storage: Vec<[f64; N]>,
        mut value: impl FnMut(usize, usize) -> [f32; N],
    ) -> Self {
        // The storage keeps its length from the last photo, so a photo of a similar size
        // writes its tables over the last ones' (no fill first); every entry is written.
        let stride = w + 1;
        storage.resize(stride * (h + 1), [0.0; N]);
        storage[..stride].fill([0.0; N]);
        for y in 0..h {
            // Row `y + 1` of the tables from row `y`, written in place: the loop over the
            // pixels makes no call, so what `value` keeps (the statistics summed alongside)
            // can stay in registers.
            let (done, rest) = storage.split_at_mut((y + 1) * stride);
            let (above, here) = (&done[y * stride..], &mut rest[..stride]);
            here[0] = [0.0; N];
            let mut row = [0.0f64; N];
            for (x, (h, up)) in here[1..].iter_mut().zip(&above[1..]).enumerate() {
                let v = value(x, y);
                for k in 0..N {
                    row[k] += f64::from(v[k]);
                    h[k] = up[k] + row[k];
                }
            }
        }
        Self { w, s: storage }
    }

    /// Mean of table `k` over the box `(x0, y0, x1, y1)`, 0 when it is empty.
    fn mean(&self, k: usize, b: (usize, usize, usize, usize)) -> f64 {
        let n = (b.2.saturating_sub(b.0) * b.3.saturating_sub(b.1)) as f64;
        if n == 0.0 {
            return 0.0;
        }
        self.sum(k, b.0, b.1, b.2, b.3) / n
    }

    /// Sum of table `k` over `[x0, x1) x [y0, y1)` (clamped, integer pixels).
    fn sum(&self, k: usize, x0: usize, y0: usize, x1: usize, y1: usize) -> f64 {
        let w = self.w + 1;
        self.s[y1 * w + x1][k] - self.s[y0 * w + x1][k] - self.s[y1 * w + x0][k]
            + self.s[y0 * w + x0][k]
    }
}

/// The tables of [`Tables`], in this order.
mod table {
    pub const LUMA: usize = 0;
    pub const LUMA2: usize = 1;
    pub const ON: usize = 2;
    pub const BLUE_RED: usize = 3;
    pub const SATURATION: usize = 4;
    pub const GRAD_X: usize = 5;
    pub const GRAD_Y: usize = 6;
    pub const VALID: usize = 7;
    pub const COUNT: usize = 8;
}

thread_local! {
    /// The storage of the last photo's tables, for the next photo on this thread (a batch
    /// builds one photo after another: fresh megabytes would be page-faulted in again for
    /// each). Kept only up to [`SPARE_MAX`] entries.
    static SPARE: std::cell::RefCell<Vec<[f64; table::COUNT]>> =
        const { std::cell::RefCell::new(Vec::new()) };
    /// The same for the luma table alone.
    static SPARE_LUMA: std::cell::RefCell<Vec<[f64; 1]>> =
        const { std::cell::RefCell::new(Vec::new()) };
    /// The same for the window network's table.
    static SPARE_WINDOW: std::cell::RefCell<Vec<[f64; 1]>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// Takes the storage `spare` holds, leaving it empty.
fn take_spare<const N: usize>(
    spare: &'static std::thread::LocalKey<std::cell::RefCell<Vec<[f64; N]>>>,
) -> Vec<[f64; N]> {
    spare
        .try_with(|spare| std::mem::take(&mut *spare.borrow_mut()))
        .unwrap_or_default()
}

/// Keeps `storage` in `spare` for the next photo when it is small enough and larger than
/// what `spare` holds.
fn keep_spare<const N: usize>(
    spare: &'static std::thread::LocalKey<std::cell::RefCell<Vec<[f64; N]>>>,
    storage: Vec<[f64; N]>,
) {
    if storage.capacity() <= SPARE_MAX {
        // Not at all while the thread's locals are being torn down.
        let _ = spare.try_with(|spare| {
            let mut spare = spare.borrow_mut();
            if spare.capacity() < storage.capacity() {
                *spare = storage;
            }
        });
    }
}

/// The largest table storage kept for the next photo (entries of 64 bytes: 32 MiB; a
/// working image of the default size needs well under 200 000).
const SPARE_MAX: usize = 1 << 19;

/// Per-photo tables and statistics the features read.
pub(crate) struct Tables {
    w: usize,
    h: usize,
    /// Luma, luma squared, contrast pixels, blue minus red, saturation, |dx| and |dy| of the
    /// luma (0 at the last column and row), photo pixels: see [`table`].
    sat: Sat<{ table::COUNT }>,
    /// The luma table again on its own, for the descriptors, which read only it (an eighth
    /// of the memory the interleaved tables take for it).
    luma: Sat<1>,
    /// The window network's probability ([`super::cnn`]) on the working grid.
    window: Sat<1>,
    /// Contrast pixels before each column of each row (`h` rows of `w + 1` counts), and
    /// before each row of each column (`w` columns of `h + 1`): a line's count across a box
    /// is two reads of a compact table ([`Tables::wall_band`] reads every line of a box).
    on_rows: Vec<u32>,
    on_cols: Vec<u32>,
    stats: [f64; 6],
}

impl Drop for Tables {
    fn drop(&mut self) {
        keep_spare(&SPARE, std::mem::take(&mut self.sat.s));
        keep_spare(&SPARE_LUMA, std::mem::take(&mut self.luma.s));
        keep_spare(&SPARE_WINDOW, std::mem::take(&mut self.window.s));
    }
}

impl Tables {
    pub fn new(work: &WorkImage, c: &Contrast, map: &[f32]) -> Self {
        let (w, h) = (work.width, work.height);
        let luma = &work.luma;
        // Mean and standard deviation over the photo's pixels of luma, blue-red, saturation
        // and both gradients, summed in pixel order in the same pass as the tables.
        let (mut n, mut sum, mut sum2) = (0.0f64, [0.0f64; 5], [0.0f64; 5]);
        let sat = Sat::build(w, h, take_spare(&SPARE), |x, y| {
            let i = y * w + x;
            let gx = if x + 1 < w {
                (luma[i + 1] - luma[i]).abs()
            } else {
                0.0
            };
            let gy = if y + 1 < h {
                (luma[i + w] - luma[i]).abs()
            } else {
                0.0
            };
            let (l, br, sat) = (luma[i], work.blue_red[i], work.saturation[i]);
            if work.valid[i] {
                n += 1.0;
                for (k, v) in [l, br, sat, gx, gy].into_iter().enumerate() {
                    let v = f64::from(v);
                    sum[k] += v;
                    sum2[k] += v * v;
                }
            }
            [
                l,
                l * l,
                f32::from(u8::from(c.on[i])),
                br,
                sat,
                gx,
                gy,
                f32::from(u8::from(work.valid[i])),
            ]
        });
        let [(lm, ls), (_, brs), (_, sats), (gm, _), (gym, _)]: [(f64, f64); 5] =
            std::array::from_fn(|k| {
                let mean = sum[k] / f64::max(n, 1.0);
                let var = (sum2[k] / f64::max(n, 1.0) - mean * mean).max(0.0);
                (mean, var.sqrt())
            });
        let luma = Sat::build(w, h, take_spare(&SPARE_LUMA), |x, y| [luma[y * w + x]]);
        let window = Sat::build(w, h, take_spare(&SPARE_WINDOW), |x, y| [map[y * w + x]]);
        let mut on_rows = Vec::with_capacity(h * (w + 1));
        let mut on_cols = vec![0u32; w * (h + 1)];
        for (y, row) in c.on.chunks_exact(w.max(1)).take(h).enumerate() {
            let mut n = 0u32;
            on_rows.push(0);
            for (x, &on) in row.iter().enumerate() {
                n += u32::from(on);
                on_rows.push(n);
                on_cols[x * (h + 1) + y + 1] = on_cols[x * (h + 1) + y] + u32::from(on);
            }
        }
        Self {
            w,
            h,
            sat,
            luma,
            window,
            on_rows,
            on_cols,
            stats: [
                lm,
                ls.max(1e-3),
                brs.max(1e-3),
                sats.max(1e-3),
                gm.max(1e-4),
                gym.max(1e-4),
            ],
        }
    }

    fn clamp_box(&self, b: &WorkBox) -> (usize, usize, usize, usize) {
        b.pixels(self.w, self.h)
    }

    /// Mean of `t` over the box, 0 when it is empty.
    fn mean(&self, t: usize, b: (usize, usize, usize, usize)) -> f64 {
        self.sat.mean(t, b)
    }

    /// The longest run of rows (`rows`, else columns) of the box that are mostly wall (under
    /// [`WALL_BAND_ON`] contrast pixels), as a share of the box's height (width): a thin
    /// transom or mullion inside a window is short, the wall between two stacked or
    /// side-by-side windows is long, and so are margins of wall a box took in.
    fn wall_band(&self, b: (usize, usize, usize, usize), rows: bool) -> f64 {
        let (x0, y0, x1, y1) = b;
        let (len, across) = if rows {
            (y1 - y0, x1 - x0)
        } else {
            (x1 - x0, y1 - y0)
        };
        if across == 0 {
            // Every line is empty: mean 0, wall.
            return if len == 0 { 0.0 } else { 1.0 };
        }
        // The contrast pixels of line i across the box, from the line's running counts.
        let (line, stride, lo, hi, start) = if rows {
            (&self.on_rows, self.w + 1, x0, x1, y0)
        } else {
            (&self.on_cols, self.h + 1, y0, y1, x0)
        };
        let (mut best, mut run) = (0usize, 0usize);
        for i in start..start + len {
            let counts = &line[i * stride..(i + 1) * stride];
            let on = f64::from(counts[hi] - counts[lo]);
            if on / (across as f64) < WALL_BAND_ON {
                run += 1;
                best = best.max(run);
            } else {
                run = 0;
            }
        }
        best as f64 / len.max(1) as f64
    }

    /// Mean of `t` over the ring between the box and the box grown by `m` pixels.
    fn ring_mean(&self, t: usize, inner: (usize, usize, usize, usize), m: usize) -> f64 {
        self.ring_mean_of(&self.sat, t, inner, m)
    }

    /// [`Tables::ring_mean`] of table `t` of `sat`.
    fn ring_mean_of<const N: usize>(
        &self,
        sat: &Sat<N>,
        t: usize,
        inner: (usize, usize, usize, usize),
        m: usize,
    ) -> f64 {
        let outer = (
            inner.0.saturating_sub(m),
            inner.1.saturating_sub(m),
            (inner.2 + m).min(self.w),
            (inner.3 + m).min(self.h),
        );
        let (so, no) = (
            sat.sum(t, outer.0, outer.1, outer.2, outer.3),
            ((outer.2 - outer.0) * (outer.3 - outer.1)) as f64,
        );
        let (si, ni) = (
            sat.sum(t, inner.0, inner.1, inner.2, inner.3),
            ((inner.2 - inner.0) * (inner.3 - inner.1)) as f64,
        );
        if no - ni <= 0.0 {
            0.0
        } else {
            (so - si) / (no - ni)
        }
    }
}

/// Cells across and down the patch a [`Seeds`] descriptor averages.
const DESC_CELLS: usize = 9;
/// The patch is the box grown by this share of its size on each side (its frame and the wall
/// around it).
const DESC_MARGIN: f64 = 0.25;
/// A seed is compared with boxes whose aspect ratio is within this factor of its own.
const DESC_MAX_ASPECT: f64 = 1.35;

impl Tables {
    /// The appearance of a box on a grid of its own size: the mean luma of
    /// [`DESC_CELLS`] x [`DESC_CELLS`] cells of the box grown by [`DESC_MARGIN`], zero-mean and
    /// of unit length (all zeros for a patch of one level), so two boxes of different sizes
    /// compare by the dot product of their descriptors (their normalised correlation).
    fn descriptor(&self, b: &WorkBox) -> [f32; DESC_CELLS * DESC_CELLS] {
        let mut d = [0.0f32; DESC_CELLS * DESC_CELLS];
        let (mx, my) = (DESC_MARGIN * b.width(), DESC_MARGIN * b.height());
        let (x0, y0) = (b.x0 - mx, b.y0 - my);
        let (cw, ch) = (
            (b.width() + 2.0 * mx) / DESC_CELLS as f64,
            (b.height() + 2.0 * my) / DESC_CELLS as f64,
        );
        // A cell's pixel range along one axis, as `WorkBox::pixels` rounds and clamps it; a
        // cell thinner than a pixel reads the pixel it lies on. Both axes are separable, so
        // the ranges are computed once per axis.
        let range = |a: f64, z: f64, len: usize| {
            let c = |v: f64| round_px(v).min(len);
            let (lo, hi) = (c(a), c(z));
            let hi = hi.max((lo + 1).min(len));
            (lo.min(hi.saturating_sub(1)), hi)
        };
        let xs: [(usize, usize); DESC_CELLS] =
            std::array::from_fn(|i| range(x0 + i as f64 * cw, x0 + (i + 1) as f64 * cw, self.w));
        let ys: [(usize, usize); DESC_CELLS] =
            std::array::from_fn(|j| range(y0 + j as f64 * ch, y0 + (j + 1) as f64 * ch, self.h));
        for (j, &(cy0, cy1)) in ys.iter().enumerate() {
            for (i, &(cx0, cx1)) in xs.iter().enumerate() {
                d[j * DESC_CELLS + i] = self.luma.mean(0, (cx0, cy0, cx1, cy1)) as f32;
            }
        }
        let mean = d.iter().sum::<f32>() / d.len() as f32;
        d.iter_mut().for_each(|v| *v -= mean);
        let norm = d.iter().map(|v| v * v).sum::<f32>().sqrt();
        if norm > 1e-4 {
            d.iter_mut().for_each(|v| *v /= norm);
        } else {
            d = [0.0; DESC_CELLS * DESC_CELLS];
        }
        d
    }
}

/// The boxes the repetition features refer to, with their appearance descriptors.
pub(crate) struct Seeds {
    boxes: Vec<WorkBox>,
    /// The descriptors four boxes at a time, transposed: `groups[g][k][l]` is cell `k` of
    /// box `4 g + l` (zeros past the last box), so one box's cell is a lane of a vector and
    /// four dot products run as one.
    groups: Vec<[[f32; 4]; DESC_CELLS * DESC_CELLS]>,
    /// The median of the boxes' areas (0 when there are none).
    median_area: f64,
}

impl Seeds {
    fn new(t: &Tables, boxes: Vec<WorkBox>) -> Self {
        let mut groups = vec![[[0.0f32; 4]; DESC_CELLS * DESC_CELLS]; boxes.len().div_ceil(4)];
        for (i, b) in boxes.iter().enumerate() {
            for (k, &v) in t.descriptor(b).iter().enumerate() {
                groups[i / 4][k][i % 4] = v;
            }
        }
        let areas: Vec<f64> = boxes.iter().map(|o| o.width() * o.height()).collect();
        let median_area = if boxes.is_empty() {
            0.0
        } else {
            median(&areas)
        };
        Self {
            boxes,
            groups,
            median_area,
        }
    }

    /// How much `b` looks like a seed elsewhere: the best normalised correlation of its
    /// descriptor with those of the seeds of a similar shape that it does not overlap (so a
    /// seed is not its own twin), 0 when there is none. On a facade whose windows the
    /// appearance forest doubts, the few seeds still say what a window looks like here.
    fn likeness(&self, t: &Tables, b: &WorkBox) -> f64 {
        let aspect = b.width() / b.height().max(1e-9);
        let like: Vec<bool> = self
            .boxes
            .iter()
            .map(|s| {
                let ratio = aspect / (s.width() / s.height().max(1e-9));
                (1.0 / DESC_MAX_ASPECT..=DESC_MAX_ASPECT).contains(&ratio)
                    && overlap(s, b) <= MAX_OVERLAP
            })
            .collect();
        if !like.contains(&true) {
            return 0.0;
        }
        let d = t.descriptor(b);
        // Every seed's dot product, four at a time (each adds its terms in order from -0.0,
        // as a lone `Sum` would), the best over the seeds alike (a maximum, in any order).
        let mut best = 0.0f32;
        for (g, group) in self.groups.iter().enumerate() {
            let alike = &like[4 * g..(4 * g + 4).min(like.len())];
            if !alike.contains(&true) {
                continue;
            }
            let mut acc = [-0.0f32; 4];
            for (&p, cell) in d.iter().zip(group) {
                for (a, &v) in acc.iter_mut().zip(cell) {
                    *a += p * v;
                }
            }
            for (&a, _) in acc.iter().zip(alike).filter(|(_, ok)| **ok) {
                best = best.max(a);
            }
        }
        f64::from(best)
    }
}

/// The features of candidate `b`, which has `twins` twins among the candidates: see the order
/// in the code.
pub(crate) fn features(
    t: &Tables,
    b: &WorkBox,
    source: Source,
    twins: usize,
    typical_area: f64,
) -> [f64; N_FEATURES] {
    let ib = t.clamp_box(b);
    if ib.2 <= ib.0 || ib.3 <= ib.1 {
        return [0.0; N_FEATURES];
    }
    let [lm, ls, brs, sats, gxm, gym] = t.stats;
    let m = round_px(b.width().min(b.height()) * 0.3).max(1);
    let l_in = t.mean(table::LUMA, ib);
    let l2_in = t.mean(table::LUMA2, ib);
    let on_in = t.mean(table::ON, ib);
    let br_in = t.mean(table::BLUE_RED, ib);
    let sat_in = t.mean(table::SATURATION, ib);
    let valid_in = t.mean(table::VALID, ib);
    let l_ring = t.ring_mean(table::LUMA, ib, m);
    let on_ring = t.ring_mean(table::ON, ib, m);
    let br_ring = t.ring_mean(table::BLUE_RED, ib, m);
    let sat_ring = t.ring_mean(table::SATURATION, ib, m);
    let std_in = (l2_in - l_in * l_in).max(0.0).sqrt();
    // Edge strength across each side: |dy| in a 2-px band at the top and bottom edges,
    // |dx| at the left and right, relative to the photo's mean.
    let band = |y: usize| (y.saturating_sub(1), (y + 1).min(t.h));
    let bandx = |x: usize| (x.saturating_sub(1), (x + 1).min(t.w));
    let (ty0, ty1) = band(ib.1);
    let (by0, by1) = band(ib.3);
    let (lx0, lx1) = bandx(ib.0);
    let (rx0, rx1) = bandx(ib.2);
    let top = t.mean(table::GRAD_Y, (ib.0, ty0, ib.2, ty1)) / gym;
    let bottom = t.mean(table::GRAD_Y, (ib.0, by0, ib.2, by1)) / gym;
    let left = t.mean(table::GRAD_X, (lx0, ib.1, lx1, ib.3)) / gxm;
    let right = t.mean(table::GRAD_X, (rx0, ib.1, rx1, ib.3)) / gxm;
    let edges = [top, bottom, left, right];
    let edge_mean = edges.iter().sum::<f64>() / 4.0;
    let edge_min = edges.iter().copied().fold(f64::INFINITY, f64::min);
    let typical = typical_area.max(1e-9);
    let twins = twins as f64;
    let f = [
        on_in,
        (l_ring - l_in) / ls,
        (br_in - br_ring) / brs,
        (sat_in - sat_ring) / sats,
        edge_mean.ln_1p(),
        edge_min.ln_1p(),
        std_in / ls,
        (b.width() / b.height()).ln(),
        (b.width() * b.height() / typical).ln(),
        twins.ln_1p(),
        on_ring,
        (l_in - lm) / ls,
        f64::from(u8::from(source == Source::Blob)),
        1.0 - valid_in,
        t.wall_band(ib, true),
        t.wall_band(ib, false),
        t.window.mean(0, ib),
        t.ring_mean_of(&t.window, 0, ib, m),
    ];
    f.map(|v| {
        if v.is_finite() {
            v.clamp(-20.0, 20.0)
        } else {
            0.0
        }
    })
}

/// The first-stage (appearance) score of a feature vector, 0..=1.
pub(crate) fn score(f: &[f64; N_FEATURES]) -> f64 {
    super::forest::APPEARANCE.predict(f)
}

/// The second-stage score: the forest over the appearance and the repetition features, 0..=1.
fn score2(f1: &[f64; N_FEATURES], f2: &[f64; N_FEATURES2]) -> f64 {
    super::forest::REPETITION.predict(&joined(f1, f2))
}

/// The second forest's input: the appearance, then the repetition features.
fn joined(f1: &[f64; N_FEATURES], f2: &[f64; N_FEATURES2]) -> [f64; N_FEATURES + N_FEATURES2] {
    let mut x = [0.0; N_FEATURES + N_FEATURES2];
    x[..N_FEATURES].copy_from_slice(f1);
    x[N_FEATURES..].copy_from_slice(f2);
    x
}

/// `o` is a twin of `b`: another box of its size (widths and heights within 15 %) in its row or
/// its column (top or left within 15 % of `b`'s size).
fn is_twin(o: &WorkBox, b: &WorkBox) -> bool {
    let close = |p: f64, q: f64| (p - q).abs() <= 0.15 * p.max(q);
    close(o.width(), b.width())
        && close(o.height(), b.height())
        && (same_row(o, b) || (o.x0 - b.x0).abs() <= 0.15 * b.width())
        && (o.x0 - b.x0).abs() + (o.y0 - b.y0).abs() > 0.5
}

/// `o`'s top is within 15 % of `b`'s height of `b`'s (the row part of [`is_twin`]).
fn same_row(o: &WorkBox, b: &WorkBox) -> bool {
    (o.y0 - b.y0).abs() <= 0.15 * b.height()
}

/// The boxes of one size bucket, sorted by top and by left edge, so a box's twins among them
/// are found in two runs: those of its row, then those of its column outside its row.
#[derive(Default)]
struct SizeGroup {
    by_y0: Vec<WorkBox>,
    by_x0: Vec<WorkBox>,
}

impl SizeGroup {
    fn insert(&mut self, b: WorkBox) {
        let at = self.by_y0.partition_point(|o| o.y0 < b.y0);
        self.by_y0.insert(at, b);
        let at = self.by_x0.partition_point(|o| o.x0 < b.x0);
        self.by_x0.insert(at, b);
    }

    /// How many of the group are twins of `b` (finite sides, so finite edges): each twin is
    /// in `b`'s row ([`same_row`]) or, outside it, in its column, and the runs searched hold
    /// those (with slack for rounding), so each is counted once.
    fn twins(&self, b: &WorkBox) -> usize {
        let (ty, tx) = (0.15 * b.height(), 0.15 * b.width());
        let (sy, sx) = (
            1e-9 * (1.0 + b.y0.abs() + ty),
            1e-9 * (1.0 + b.x0.abs() + tx),
        );
        let lo = self.by_y0.partition_point(|o| o.y0 < b.y0 - ty - sy);
        let row = self.by_y0[lo..]
            .iter()
            .take_while(|o| o.y0 <= b.y0 + ty + sy)
            .filter(|o| same_row(o, b) && is_twin(o, b))
            .count();
        let lo = self.by_x0.partition_point(|o| o.x0 < b.x0 - tx - sx);
        let column = self.by_x0[lo..]
            .iter()
            .take_while(|o| o.x0 <= b.x0 + tx + sx)
            .filter(|o| !same_row(o, b) && is_twin(o, b))
            .count();
        row + column
    }
}

/// Items grouped by a sorted key: adding an item to an existing group is a push (a sorted
/// vector of the items themselves moved its whole tail for every copy added), and the groups
/// of a key range are contiguous.
struct Buckets<K, G> {
    keys: Vec<K>,
    items: Vec<G>,
}

impl<K, G> Default for Buckets<K, G> {
    fn default() -> Self {
        Self {
            keys: Vec::new(),
            items: Vec::new(),
        }
    }
}

impl<K: Ord + Copy, V> Buckets<K, Vec<V>> {
    fn insert(&mut self, key: K, item: V) {
        self.group(key).push(item);
    }

    /// The items of the keys in `lo..=hi`.
    fn range(&self, lo: K, hi: K) -> impl Iterator<Item = &V> {
        self.groups(lo, hi).iter().flatten()
    }
}

impl<K: Ord + Copy, G: Default> Buckets<K, G> {
    /// The group of `key`, a new empty one if there was none.
    fn group(&mut self, key: K) -> &mut G {
        let i = match self.keys.binary_search(&key) {
            Ok(i) => i,
            Err(i) => {
                self.keys.insert(i, key);
                self.items.insert(i, G::default());
                i
            }
        };
        &mut self.items[i]
    }

    /// The groups of the keys in `lo..=hi`.
    fn groups(&self, lo: K, hi: K) -> &[G] {
        let a = self.keys.partition_point(|k| *k < lo);
        let b = self.keys.partition_point(|k| *k <= hi);
        &self.items[a..b.max(a)]
    }
}

/// Boxes by the integer part of their left edge: a box's duplicates
/// ([`same_box`](super::candidates::same_box): left edges within 0.5) are in the two buckets
/// around its own, where a scan of every box was quadratic over a photo's candidates.
#[derive(Default)]
pub(crate) struct SameIndex(Buckets<i64, Vec<WorkBox>>);

impl SameIndex {
    pub(crate) fn insert(&mut self, b: &WorkBox) {
        self.0.insert(b.x0.floor() as i64, *b);
    }

    /// Some indexed box is [`same_box`](super::candidates::same_box) as `b`.
    pub(crate) fn has_same(&self, b: &WorkBox) -> bool {
        // With slack for the rounding of the bounds.
        let (lo, hi) = (
            (b.x0 - 0.5 - 1e-9).floor() as i64,
            (b.x0 + 0.5 + 1e-9).floor() as i64,
        );
        self.0
            .range(lo, hi)
            .any(|o| super::candidates::same_box(o, b))
    }
}

/// The candidates grouped by left edge and by size, so the duplicate and twin checks of a
/// new box look only at the boxes that can match ([`same_box`](super::candidates::same_box):
/// left edges within 0.5; [`is_twin`]: widths and heights within 15 %).
struct BoxIndex {
    /// By the integer part of the left edge.
    by_x0: SameIndex,
    /// By (width bucket, height bucket) ([`size_bucket`]): a twin's buckets are within one of
    /// the box's along each side.
    by_size: Buckets<(i64, i64), SizeGroup>,
    /// Boxes with an infinite or NaN side, outside the buckets: an infinite side is "within
    /// 15 %" of every positive one, so these are checked against every box.
    odd: Vec<WorkBox>,
}

/// Both sides are finite (the size buckets hold the box's twins).
fn finite_size(b: &WorkBox) -> bool {
    b.width().is_finite() && b.height().is_finite()
}

/// The bucket of a side on a log scale of steps a little wider than the 15 % that
/// [`is_twin`] allows: two sides within 15 % (|ln p - ln q| <= -ln 0.85) are at most one
/// bucket apart. Sides under 1e-9 share the lowest bucket (so 0 meets 0).
fn size_bucket(side: f64) -> i64 {
    const STEP: f64 = 1.05 * 0.162_518_929_497_774_9; // -ln(0.85), with 5 % slack
    (side.max(1e-9).ln() / STEP).floor() as i64
}

impl BoxIndex {
    fn new(boxes: &[WorkBox]) -> Self {
        let mut index = Self {
            by_x0: SameIndex::default(),
            by_size: Buckets::default(),
            odd: Vec::new(),
        };
        for b in boxes {
            index.insert(b);
        }
        index
    }

    fn insert(&mut self, b: &WorkBox) {
        self.by_x0.insert(b);
        if finite_size(b) {
            self.by_size
                .group((size_bucket(b.width()), size_bucket(b.height())))
                .insert(*b);
        } else {
            self.odd.push(*b);
        }
    }

    /// Some indexed box is [`same_box`](super::candidates::same_box) as `b`.
    fn has_same(&self, b: &WorkBox) -> bool {
        self.by_x0.has_same(b)
    }

    /// How many indexed boxes are twins of `b` ([`is_twin`]): those of the 3 x 3 size
    /// buckets around its own. A count, so the order the boxes are visited in does not
    /// matter.
    fn twins(&self, b: &WorkBox) -> usize {
        let odd = self.odd.iter().filter(|o| is_twin(o, b)).count();
        if !finite_size(b) {
            let all = self.by_size.items.iter().flat_map(|g| &g.by_y0);
            return odd + all.filter(|o| is_twin(o, b)).count();
        }
        let (bw, bh) = (size_bucket(b.width()), size_bucket(b.height()));
        let (h0, h1) = (bh.saturating_sub(1), bh.saturating_add(1));
        let near: usize = (bw.saturating_sub(1)..=bw.saturating_add(1))
            .map(|w| {
                self.by_size
                    .groups((w, h0), (w, h1))
                    .iter()
                    .map(|g| g.twins(b))
                    .sum::<usize>()
            })
            .sum();
        odd + near
    }
}

fn overlap(a: &WorkBox, b: &WorkBox) -> f64 {
    let ix = (a.x1.min(b.x1) - a.x0.max(b.x0)).max(0.0);
    let iy = (a.y1.min(b.y1) - a.y0.max(b.y0)).max(0.0);
    ix * iy
        / (a.width() * a.height())
            .min(b.width() * b.height())
            .max(1e-9)
}

/// The second-stage score a box of this photo needs: `min_score`, scaled down on a photo whose
/// best box scores `best` below [`CONFIDENT_BEST`] (but at least [`BELIEVED_BEST`]) by
/// `best / CONFIDENT_BEST`; never above `min_score`.
fn photo_min_score(min_score: f64, best: f64) -> f64 {
    if best < BELIEVED_BEST {
        return min_score;
    }
    min_score * (best / CONFIDENT_BEST).min(1.0)
}

/// A kept box with a band of wall across it of at least this share of its height (or width)
/// is two elements taken as one when confident parts on both sides of the band exist
/// ([`split_at_wall`]). A transom or mullion is a thin band.
const SPLIT_WALL_BAND: f64 = 0.2;
/// The parts must score at least this share of the box's own score.
const SPLIT_PART_SHARE: f64 = 0.8;

/// The kept boxes (`kept`, indices into `boxes`, best first), each box that spans a band of
/// wall ([`SPLIT_WALL_BAND`]: two stacked windows and the wall between them, which a box
/// trained to overlap one window may still score above the two) replaced by its parts: the
/// best disjoint candidates inside it, a part at most 60 % of its area, each scoring at least
/// `min_score` and [`SPLIT_PART_SHARE`] of the box, when there are two or more of them.
fn split_at_wall(
    t: &Tables,
    boxes: &[WorkBox],
    scores: &[f64],
    kept: &[usize],
    min_score: f64,
) -> Vec<WorkBox> {
    let mut out = Vec::with_capacity(kept.len());
    for &k in kept {
        let b = &boxes[k];
        let ib = t.clamp_box(b);
        let banded = ib.2 > ib.0
            && ib.3 > ib.1
            && (t.wall_band(ib, true) >= SPLIT_WALL_BAND
                || t.wall_band(ib, false) >= SPLIT_WALL_BAND);
        if !banded {
            out.push(*b);
            continue;
        }
        let area = b.width() * b.height();
        let floor = min_score.max(SPLIT_PART_SHARE * scores[k]);
        let mut inside: Vec<usize> = (0..boxes.len())
            .filter(|&j| {
                let c = &boxes[j];
                scores[j] >= floor && c.width() * c.height() <= 0.6 * area && overlap(c, b) >= 0.9
            })
            .collect();
        inside.sort_by(|&i, &j| scores[j].total_cmp(&scores[i]));
        let mut parts: Vec<WorkBox> = Vec::new();
        for j in inside {
            if parts.iter().all(|p| overlap(p, &boxes[j]) <= MAX_OVERLAP) {
                parts.push(boxes[j]);
            }
        }
        if parts.len() >= 2 {
            out.extend(parts);
        } else {
            out.push(*b);
        }
    }
    out
}

/// Greedy non-maximum suppression: indices of the best non-overlapping candidates scoring at
/// least `min_score`, best first.
fn suppress(boxes: &[WorkBox], scores: &[f64], min_score: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..boxes.len()).collect();
    order.sort_by(|&i, &j| scores[j].total_cmp(&scores[i]));
    let mut kept: Vec<usize> = Vec::new();
    for i in order {
        if scores[i] < min_score {
            break;
        }
        if kept
            .iter()
            .all(|&k| overlap(&boxes[k], &boxes[i]) <= MAX_OVERLAP)
        {
            kept.push(i);
        }
    }
    kept
}

/// How `b` agrees with the facade's repetition as the seeds show it: its first-stage score
/// (as a logit), the seeds of its size in its row or column, how far its top and bottom are
/// from the nearest seed row's, its left and right from the nearest seed column's (in its own
/// height and width, at most 1), how far its area is from the seeds' median (log ratio), and
/// how much its patch looks like a seed's elsewhere ([`Seeds::likeness`]).
pub(crate) fn repetition_features(
    t: &Tables,
    b: &WorkBox,
    s1: f64,
    seed_set: &Seeds,
) -> [f64; N_FEATURES2] {
    let seeds = &seed_set.boxes;
    let logit = (s1.clamp(1e-6, 1.0 - 1e-6) / (1.0 - s1.clamp(1e-6, 1.0 - 1e-6))).ln();
    let twins = seeds.iter().filter(|o| is_twin(o, b)).count() as f64;
    let row = seeds
        .iter()
        .map(|o| ((o.y0 - b.y0).abs() + (o.y1 - b.y1).abs()) / b.height().max(1e-9))
        .fold(1.0, f64::min);
    let col = seeds
        .iter()
        .map(|o| ((o.x0 - b.x0).abs() + (o.x1 - b.x1).abs()) / b.width().max(1e-9))
        .fold(1.0, f64::min);
    let size = if seeds.is_empty() {
        1.0
    } else {
        (b.width() * b.height() / seed_set.median_area.max(1e-9))
            .ln()
            .abs()
            .min(3.0)
    };
    [
        logit.clamp(-20.0, 20.0),
        twins.ln_1p(),
        row,
        col,
        size,
        seed_set.likeness(t, b),
    ]
}

/// What [`select`] kept and how it decided.
pub(crate) struct Selected {
    pub kept: Vec<WorkBox>,
    /// Every candidate with its features and second-stage score, for the training dump.
    pub dumped: Vec<Dumped>,
    /// The photo's best second-stage score.
    pub best_score: f64,
    /// The second-stage score a box needed on this photo ([`photo_min_score`]).
    pub score_threshold: f64,
}

/// Features of every candidate, for the training dump.
pub(crate) type Dumped = (WorkBox, [f64; N_FEATURES], [f64; N_FEATURES2], f64);

/// Scores every candidate in two stages (appearance, then agreement with the confident ones'
/// repetition) and keeps the best non-overlapping ones scoring at least the photo's threshold
/// ([`photo_min_score`] of `min_score`).
pub(crate) fn select(
    work: &WorkImage,
    c: &Contrast,
    map: &[f32],
    cands: &[Candidate],
    min_score: f64,
) -> Selected {
    let t = Tables::new(work, c, map);
    let areas: Vec<f64> = cands.iter().map(|c| c.b.width() * c.b.height()).collect();
    let typical = median(&areas);
    let mut boxes: Vec<WorkBox> = cands.iter().map(|c| c.b).collect();
    let mut index = BoxIndex::new(&boxes);
    let mut f1: Vec<[f64; N_FEATURES]> = cands
        .iter()
        .map(|cand| {
            let twins = index.twins(&cand.b);
            features(&t, &cand.b, cand.source, twins, typical)
        })
        .collect();
    let mut s1: Vec<f64> = super::forest::APPEARANCE.predict_all(&f1);
    let best = s1.iter().copied().fold(0.0, f64::max);
    let seeds: Vec<WorkBox> = suppress(&boxes, &s1, SEED_SCORE.min(SEED_RELATIVE * best))
        .into_iter()
        .map(|i| boxes[i])
        .collect();
    // Copies of the seeds where the split lines found no tile: scored like the rest.
    for b in super::repeat::repeats(work, &seeds) {
        if index.has_same(&b) || !super::candidates::plausible(&b, work) {
            continue;
        }
        let twins = index.twins(&b);
        let f = features(&t, &b, Source::Repeat, twins, typical);
        s1.push(score(&f));
        f1.push(f);
        index.insert(&b);
        boxes.push(b);
    }
    let seed_set = Seeds::new(&t, seeds);
    let f2: Vec<[f64; N_FEATURES2]> = boxes
        .iter()
        .zip(&s1)
        .map(|(b, &s)| repetition_features(&t, b, s, &seed_set))
        .collect();
    let s2: Vec<f64> = super::forest::REPETITION.predict_all(
        &f1.iter()
            .zip(&f2)
            .map(|(a, b)| joined(a, b))
            .collect::<Vec<_>>(),
    );
    let best2 = s2.iter().copied().fold(0.0, f64::max);
    let min_score = photo_min_score(min_score, best2);
    let mut kept: Vec<WorkBox> = split_at_wall(
        &t,
        &boxes,
        &s2,
        &suppress(&boxes, &s2, min_score),
        min_score,
    );
    // Consensus over the grid: an empty cell of the kept rows and columns (a window an
    // occluder or a reflection spoiled) is scored as a candidate of its own.
    let kept_set = Seeds::new(&t, kept.clone());
    for cell in grid_cells(&kept) {
        let twins = index.twins(&cell);
        let f = features(&t, &cell, Source::Union, twins, typical);
        let s = score2(&f, &repetition_features(&t, &cell, score(&f), &kept_set));
        if s >= GRID_MIN_SCORE && kept.iter().all(|k| overlap(k, &cell) <= MAX_OVERLAP) {
            kept.push(cell);
        }
    }
    let dumped = boxes
        .into_iter()
        .zip(f1)
        .zip(f2)
        .zip(s2)
        .map(|(((b, a), c), s)| (b, a, c, s))
        .collect();
    Selected {
        kept,
        dumped,
        best_score: best2,
        score_threshold: min_score,
    }
}

/// The empty cells of the grid the kept boxes form: rows are boxes of one top and bottom
/// (within 15 % of their height), columns of one left and right (15 % of their width), both
/// with at least two boxes; a cell is a row's median top and bottom by a column's median left
/// and right where no kept box is.
fn grid_cells(kept: &[WorkBox]) -> Vec<WorkBox> {
    let cluster = |key: &dyn Fn(&WorkBox) -> (f64, f64, f64)| -> Vec<(f64, f64)> {
        let mut groups: Vec<Vec<WorkBox>> = Vec::new();
        for b in kept {
            let (a, z, size) = key(b);
            match groups.iter_mut().find(|g| {
                let (ga, gz, _) = key(&g[0]);
                (ga - a).abs() <= 0.15 * size && (gz - z).abs() <= 0.15 * size
            }) {
                Some(g) => g.push(*b),
                None => groups.push(vec![*b]),
            }
        }
        groups
            .into_iter()
            .filter(|g| g.len() >= 2)
            .map(|g| {
                let a: Vec<f64> = g.iter().map(|b| key(b).0).collect();
                let z: Vec<f64> = g.iter().map(|b| key(b).1).collect();
                (median(&a), median(&z))
            })
            .collect()
    };
    let rows = cluster(&|b: &WorkBox| (b.y0, b.y1, b.height()));
    let cols = cluster(&|b: &WorkBox| (b.x0, b.x1, b.width()));
    let mut cells = Vec::new();
    for &(y0, y1) in &rows {
        for &(x0, x1) in &cols {
            let cell = WorkBox { x0, y0, x1, y1 };
            if x1 > x0 && y1 > y0 && kept.iter().all(|k| overlap(k, &cell) <= MAX_OVERLAP) {
                cells.push(cell);
            }
        }
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tables of a working image, with the embedded network's map.
    fn tables(work: &WorkImage, c: &Contrast) -> Tables {
        let map = super::super::cnn::Net::embedded().window_map(work);
        Tables::new(work, c, &map.upsampled(work.width, work.height))
    }

    #[test]
    fn a_doubtful_photos_threshold_is_relative_to_its_best_box_within_bounds() {
        // A confident photo keeps the given threshold; one whose best box scores low gets
        // the threshold scaled by its best; one without a believable box keeps the given one.
        assert_eq!(photo_min_score(0.35, 0.9), 0.35);
        assert_eq!(photo_min_score(0.6, 1.0), 0.6);
        let doubtful = photo_min_score(0.35, 0.6);
        assert!((doubtful - 0.43 * 0.6).abs() < 1e-12, "{doubtful}");
        let doubtful = photo_min_score(0.5, 0.6);
        assert!(
            (doubtful - 0.5 * 0.6 / CONFIDENT_BEST).abs() < 1e-12,
            "{doubtful}"
        );
        assert_eq!(photo_min_score(0.35, 0.49), 0.35);
        assert_eq!(photo_min_score(0.35, 0.0), 0.35);
        for (m, b) in [(0.0, 0.0), (1.0, 1.0), (0.5, 0.2), (0.2, 0.7), (1.0, 0.5)] {
            let t = photo_min_score(m, b);
            assert!(
                t.is_finite() && t <= m && t >= m * BELIEVED_BEST / CONFIDENT_BEST,
                "{m} {b}: {t}"
            );
        }
    }

    #[test]
    fn summed_area_tables_match_direct_sums() {
        let (w, h) = (37usize, 23usize);
        let mut rng = crate::synth::Rng::new(3);
        let a: Vec<f32> = (0..w * h).map(|_| rng.unit() as f32).collect();
        let b: Vec<f32> = (0..w * h)
            .map(|_| (rng.unit() * 100.0).floor() as f32)
            .collect();
        let sat = Sat::build(w, h, Vec::new(), |x, y| [a[y * w + x], b[y * w + x]]);
        // Storage kept from a larger photo, full of its sums, gives the same tables.
        let used = vec![[f64::NAN, 7.0]; 3 * (w + 1) * (h + 1)];
        let again = Sat::build(w, h, used, |x, y| [a[y * w + x], b[y * w + x]]);
        assert_eq!(again.s.len(), sat.s.len());
        assert!(again.s.iter().zip(&sat.s).all(|(p, q)| p == q));
        for _ in 0..200 {
            let (x0, y0) = (
                (rng.unit() * w as f64) as usize,
                (rng.unit() * h as f64) as usize,
            );
            let x1 = x0 + ((rng.unit() * (w - x0) as f64) as usize);
            let y1 = y0 + ((rng.unit() * (h - y0) as f64) as usize);
            let direct = |v: &[f32]| -> f64 {
                (y0..y1)
                    .flat_map(|y| (x0..x1).map(move |x| f64::from(v[y * w + x])))
                    .sum()
            };
            assert!((sat.sum(0, x0, y0, x1, y1) - direct(&a)).abs() < 1e-9);
            // Whole numbers stay exact.
            assert_eq!(sat.sum(1, x0, y0, x1, y1), direct(&b));
        }
        assert_eq!(
            sat.sum(0, 0, 0, w, h),
            a.iter().map(|&v| f64::from(v)).sum::<f64>()
        );
    }

    #[test]
    fn box_index_matches_the_pairwise_checks() {
        let mut rng = crate::synth::Rng::new(9);
        let mut boxes: Vec<WorkBox> = (0..200)
            .map(|_| {
                let (x0, y0) = (
                    (rng.unit() * 40.0).round() * 0.5,
                    (rng.unit() * 8.0).round() * 10.0,
                );
                let w = 8.0 + (rng.unit() * 5.0).floor() * 1.3;
                WorkBox {
                    x0,
                    y0,
                    x1: x0 + w,
                    y1: y0 + 12.0 + (rng.unit() * 3.0).floor(),
                }
            })
            .collect();
        let queries: Vec<WorkBox> = boxes.split_off(150);
        let mut index = BoxIndex::new(&boxes[..100]);
        for b in boxes.iter().skip(100) {
            index.insert(b);
        }
        let (mut same, mut twins) = (0, 0);
        for q in queries.iter().chain(&boxes) {
            let slow_same = boxes
                .iter()
                .any(|o| super::super::candidates::same_box(o, q));
            let slow_twins = boxes.iter().filter(|o| is_twin(o, q)).count();
            assert_eq!(index.has_same(q), slow_same, "{q:?}");
            assert_eq!(index.twins(q), slow_twins, "{q:?}");
            same += usize::from(slow_same);
            twins += slow_twins;
        }
        // The test needs both outcomes.
        assert!(same > 50 && same < 200 && twins > 100, "{same} {twins}");
    }

    #[test]
    fn wall_bands_match_the_line_by_line_definition() {
        // A wall with dark windows and a transom, so boxes hold runs of wall and of contrast.
        let (w, h) = (120usize, 90usize);
        let mut px = vec![170u8; w * h];
        for y in 0..h {
            for x in 0..w {
                if (x % 30) >= 8 && (x % 30) < 24 && (y % 30) >= 6 && (y % 30) < 26 && y % 30 != 15
                {
                    px[y * w + x] = 40;
                }
            }
        }
        let image = crate::LumaRef::from_u8(w as u32, h as u32, &px).unwrap();
        let work = WorkImage::new(image, None, 120);
        let c = Contrast::new(&work, 0.08);
        let t = tables(&work, &c);
        let line_wall = |x0: usize, y0: usize, x1: usize, y1: usize| {
            let on = (y0..y1)
                .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                .filter(|&(x, y)| c.on[y * w + x])
                .count();
            let n = (x1 - x0) * (y1 - y0);
            n == 0 || (on as f64 / n as f64) < WALL_BAND_ON
        };
        let mut rng = crate::synth::Rng::new(4);
        let mut seen = std::collections::HashSet::new();
        for _ in 0..300 {
            let (x0, y0) = (
                (rng.unit() * w as f64) as usize,
                (rng.unit() * h as f64) as usize,
            );
            let x1 = (x0 + 1 + (rng.unit() * 40.0) as usize).min(w);
            let y1 = (y0 + 1 + (rng.unit() * 40.0) as usize).min(h);
            for rows in [true, false] {
                let (len, lines): (usize, Vec<bool>) = if rows {
                    (
                        y1 - y0,
                        (y0..y1).map(|y| line_wall(x0, y, x1, y + 1)).collect(),
                    )
                } else {
                    (
                        x1 - x0,
                        (x0..x1).map(|x| line_wall(x, y0, x + 1, y1)).collect(),
                    )
                };
                let (mut best, mut run) = (0, 0);
                for wall in lines {
                    run = if wall { run + 1 } else { 0 };
                    best = best.max(run);
                }
                let want = best as f64 / len as f64;
                let got = t.wall_band((x0, y0, x1, y1), rows);
                assert_eq!(got, want, "{:?} rows {rows}", (x0, y0, x1, y1));
                seen.insert((want * 4.0).round() as i32);
            }
        }
        assert!(seen.len() >= 3, "the boxes need varied bands: {seen:?}");
    }

    #[test]
    fn twins_of_the_index_match_the_pairwise_count() {
        let mut rng = crate::synth::Rng::new(5);
        let boxes: Vec<WorkBox> = (0..300)
            .map(|_| {
                let (x0, y0) = (rng.unit() * 200.0, rng.unit() * 200.0);
                // Few distinct sizes, so many pairs are twins or near the 15 % limits.
                let w = 10.0 + (rng.unit() * 6.0).floor() * 1.6;
                let h = 12.0 + (rng.unit() * 4.0).floor() * 2.0;
                WorkBox {
                    x0: x0.round(),
                    y0: (y0 / 20.0).round() * 20.0,
                    x1: x0.round() + w,
                    y1: (y0 / 20.0).round() * 20.0 + h,
                }
            })
            .collect();
        // An infinite side is within 15 % of every positive one; NaN of none.
        let mut boxes = boxes;
        for (x0, y0, x1, y1) in [
            (0.0, 0.0, 10.0, f64::INFINITY),
            (20.0, 0.0, 30.0, 12.0),
            (0.0, 40.0, f64::INFINITY, 52.0),
            (5.0, 40.0, f64::NAN, 52.0),
        ] {
            boxes.push(WorkBox { x0, y0, x1, y1 });
        }
        let index = BoxIndex::new(&boxes);
        let fast: Vec<usize> = boxes.iter().map(|b| index.twins(b)).collect();
        let slow: Vec<usize> = boxes
            .iter()
            .map(|b| boxes.iter().filter(|o| is_twin(o, b)).count())
            .collect();
        assert_eq!(fast, slow);
        assert!(slow.iter().sum::<usize>() > 300, "the test needs twins");
    }

    #[test]
    fn likeness_is_the_best_dot_product_over_the_seeds_alike() {
        // A facade of windows, seeds of several shapes (some overlapping the queries).
        let (w, h) = (160usize, 120usize);
        let mut px = vec![170u8; w * h];
        for y in 0..h {
            for x in 0..w {
                if (x % 20) >= 5 && (x % 20) < 15 && (y % 30) >= 6 && (y % 30) < 24 {
                    px[y * w + x] = (40 + (x * 7 + y * 3) % 50) as u8;
                }
            }
        }
        let image = crate::LumaRef::from_u8(w as u32, h as u32, &px).unwrap();
        let work = WorkImage::new(image, None, 160);
        let c = Contrast::new(&work, 0.08);
        let t = tables(&work, &c);
        let mut rng = crate::synth::Rng::new(8);
        let random_box = |rng: &mut crate::synth::Rng| {
            let (x0, y0) = (rng.unit() * 140.0, rng.unit() * 100.0);
            let (bw, bh) = (4.0 + rng.unit() * 16.0, 6.0 + rng.unit() * 20.0);
            WorkBox {
                x0,
                y0,
                x1: x0 + bw,
                y1: y0 + bh,
            }
        };
        let seeds: Vec<WorkBox> = (0..11).map(|_| random_box(&mut rng)).collect();
        let set = Seeds::new(&t, seeds.clone());
        let mut nonzero = 0;
        for _ in 0..200 {
            let b = random_box(&mut rng);
            let aspect = b.width() / b.height().max(1e-9);
            let d = t.descriptor(&b);
            let want = seeds
                .iter()
                .filter(|s| {
                    let ratio = aspect / (s.width() / s.height().max(1e-9));
                    (1.0 / DESC_MAX_ASPECT..=DESC_MAX_ASPECT).contains(&ratio)
                        && overlap(s, &b) <= MAX_OVERLAP
                })
                .map(|s| {
                    let sd = t.descriptor(s);
                    let mut dot = -0.0f32;
                    for k in 0..d.len() {
                        dot += d[k] * sd[k];
                    }
                    dot
                })
                .fold(0.0f32, f32::max);
            let got = set.likeness(&t, &b);
            assert_eq!(got, f64::from(want), "{b:?}");
            nonzero += usize::from(got > 0.0);
        }
        assert!(nonzero > 20, "the test needs alike seeds: {nonzero}");
    }
}
