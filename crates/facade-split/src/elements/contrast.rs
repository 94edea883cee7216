//! Contrast against the wall: how much darker than the wall around it each working pixel is.

use super::work::WorkImage;

/// Histogram bins of the row wall level.
const BINS: usize = 128;
/// Rows around a row that estimate its wall level, as a fraction of the image height.
const WALL_WINDOW_FRAC: f64 = 0.04;
/// Contrast is relative to the photo's median luminance, never taken darker than this (0..=1),
/// so it stays bounded.
const MIN_WALL_LEVEL: f32 = 0.05;

/// The counts of `bins` (each under `B`) in four partial histograms added at the end: a run
/// of one bin (a plain wall) would otherwise make each increment wait for the one before.
fn histogram<const B: usize>(bins: impl Iterator<Item = usize>) -> [u64; B] {
    let mut parts = [[0u64; B]; 4];
    for (i, b) in bins.enumerate() {
        parts[i & 3][b] += 1;
    }
    std::array::from_fn(|b| parts.iter().map(|p| p[b]).sum())
}

/// Median luminance of the photo's own pixels.
fn median_luma(work: &WorkImage) -> f32 {
    let hist: [u64; 256] = histogram(
        work.luma
            .iter()
            .zip(&work.valid)
            .filter(|(_, v)| **v)
            .map(|(l, _)| ((l * 255.0) as usize).min(255)),
    );
    let n: u64 = hist.iter().sum();
    let mut seen = 0;
    for (b, c) in hist.iter().enumerate() {
        seen += c;
        if seen * 2 >= n {
            return b as f32 / 255.0;
        }
    }
    0.5
}

pub(crate) struct Contrast {
    /// Row-major signed contrast `(wall - luma) / median luma`: positive where darker than the
    /// row band's wall level; 0 outside the photo.
    pub signed: Vec<f32>,
    /// Row-major: the pixel differs from the wall (either way) by at least the threshold.
    pub on: Vec<bool>,
    pub threshold: f64,
}

impl Contrast {
    pub fn new(work: &WorkImage, min_contrast: f64) -> Self {
        let (w, h) = (work.width, work.height);
        let mut signed = vec![0.0f32; w * h];
        let wall = wall_levels(work);
        let scale = median_luma(work).max(MIN_WALL_LEVEL);
        for (y, &level) in wall.iter().enumerate() {
            let row = y * w..(y + 1) * w;
            let pixels = work.luma[row.clone()].iter().zip(&work.valid[row.clone()]);
            // Every pixel's quotient (finite: the scale is positive), then the valid ones kept:
            // a select, so it runs four to a vector, where a conditional store did not.
            for (s, (&l, &valid)) in signed[row].iter_mut().zip(pixels) {
                let c = (level - l) / scale;
                *s = if valid { c } else { 0.0 };
            }
        }
        let samples = signed
            .iter()
            .zip(&work.valid)
            .filter(|(_, v)| **v)
            .map(|(c, _)| f64::from(c.abs()));
        let threshold = otsu(samples).max(min_contrast);
        let on = signed
            .iter()
            .zip(&work.valid)
            .map(|(&c, &v)| v && f64::from(c.abs()) > threshold)
            .collect();
        Self {
            signed,
            on,
            threshold,
        }
    }

    /// Share of element pixels in `[x0, x1) x [y0, y1)` (working pixels), 0 when empty.
    pub fn share(&self, w: usize, x0: usize, x1: usize, y0: usize, y1: usize) -> f64 {
        let mut n = 0usize;
        let mut on = 0usize;
        for y in y0..y1 {
            for x in x0..x1 {
                n += 1;
                on += usize::from(self.on[y * w + x]);
            }
        }
        if n == 0 { 0.0 } else { on as f64 / n as f64 }
    }
}

/// Per row, the median valid luminance of the rows within [`WALL_WINDOW_FRAC`] of it.
fn wall_levels(work: &WorkImage) -> Vec<f32> {
    let (w, h) = (work.width, work.height);
    let hist: Vec<[u64; BINS]> = (0..h)
        .map(|y| {
            let row = y * w..(y + 1) * w;
            histogram(
                work.luma[row.clone()]
                    .iter()
                    .zip(&work.valid[row])
                    .filter(|(_, v)| **v)
                    .map(|(l, _)| ((l * BINS as f32) as usize).min(BINS - 1)),
            )
        })
        .collect();
    let radius = ((WALL_WINDOW_FRAC * h as f64).round() as usize).max(2);
    let mut levels = vec![0.5f32; h];
    let mut acc = [0u64; BINS];
    let add = |acc: &mut [u64; BINS], row: &[u64; BINS], sign: i64| {
        for (a, &c) in acc.iter_mut().zip(row) {
            *a = (*a as i64 + sign * c as i64) as u64;
        }
    };
    for row in hist.iter().take(radius.min(h)) {
        add(&mut acc, row, 1);
    }
    for (y, level) in levels.iter_mut().enumerate() {
        if y + radius < h {
            add(&mut acc, &hist[y + radius], 1);
        }
        if y > radius {
            add(&mut acc, &hist[y - radius - 1], -1);
        }
        let total: u64 = acc.iter().sum();
        if total == 0 {
            continue;
        }
        // The wall is the median level of the band: over this many rows, wall bands and the
        // piers between windows outnumber the openings, and a lighting gradient across the
        // facade widens the wall's histogram without moving its median much.
        let target = total.div_ceil(2);
        let mut seen = 0u64;
        for (b, &c) in acc.iter().enumerate() {
            seen += c;
            if seen >= target {
                *level = (b as f32 + 0.5) / BINS as f32;
                break;
            }
        }
    }
    levels
}

/// Otsu's threshold of values clipped to 0..=1 (128 bins); 1 when there is nothing to split.
pub(crate) fn otsu(values: impl Iterator<Item = f64>) -> f64 {
    const N: usize = 128;
    let hist: [u64; N] =
        histogram(values.map(|v| super::segment::round_px(v.clamp(0.0, 1.0) * (N - 1) as f64)));
    let total: u64 = hist.iter().sum();
    if total == 0 {
        return 1.0;
    }
    let centre = |b: usize| b as f64 / (N - 1) as f64;
    let sum_all: f64 = hist
        .iter()
        .enumerate()
        .map(|(b, &c)| centre(b) * c as f64)
        .sum();
    let (mut w0, mut sum0) = (0.0, 0.0);
    let (mut best, mut best_t) = (-1.0, 1.0);
    for (b, &c) in hist.iter().enumerate().take(N - 1) {
        w0 += c as f64;
        sum0 += centre(b) * c as f64;
        let w1 = total as f64 - w0;
        if w0 == 0.0 || w1 == 0.0 {
            continue;
        }
        let (m0, m1) = (sum0 / w0, (sum_all - sum0) / w1);
        let between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if between > best {
            best = between;
            best_t = (centre(b) + centre(b + 1)) / 2.0;
        }
    }
    best_t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_histograms_add_up_to_the_counts() {
        let mut rng = crate::synth::Rng::new(6);
        for n in [0usize, 1, 3, 4, 7, 1000] {
            // Runs of one bin and scattered ones.
            let bins: Vec<usize> = (0..n)
                .map(|i| {
                    if i % 50 < 30 {
                        5
                    } else {
                        (rng.unit() * 16.0) as usize
                    }
                })
                .collect();
            let mut want = [0u64; 16];
            for &b in &bins {
                want[b] += 1;
            }
            assert_eq!(histogram::<16>(bins.iter().copied()), want, "{n} values");
        }
    }
}
