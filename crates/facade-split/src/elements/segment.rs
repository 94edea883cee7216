//! Boxes, rows and the photo-pixel elements they become.

use super::work::WorkImage;
use super::{Element, ElementKind, Elements};

/// A box in working pixels (fractional edges).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WorkBox {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl WorkBox {
    pub fn width(&self) -> f64 {
        self.x1 - self.x0
    }
    pub fn height(&self) -> f64 {
        self.y1 - self.y0
    }
    /// The whole pixels the box covers in a `w` x `h` image, `(x0, y0, x1, y1)` with its
    /// edges rounded and clamped to the image (empty when it lies outside).
    pub fn pixels(&self, w: usize, h: usize) -> (usize, usize, usize, usize) {
        let cx = |v: f64| round_px(v).min(w);
        let cy = |v: f64| round_px(v).min(h);
        (cx(self.x0), cy(self.y0), cx(self.x1), cy(self.y1))
    }
    /// Horizontal overlap as a share of the narrower box.
    pub fn x_overlap(&self, o: &Self) -> f64 {
        let inter = (self.x1.min(o.x1) - self.x0.max(o.x0)).max(0.0);
        inter / self.width().min(o.width()).max(1e-9)
    }
}

/// One window row: its extent and the boxes in it (sorted by left edge).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Row {
    pub y0: f64,
    pub y1: f64,
    pub boxes: Vec<WorkBox>,
}

pub(crate) struct Found {
    pub rows: Vec<Row>,
    pub threshold: f64,
}

/// The `q` quantile (0..=1) of `values`, 0 when empty.
pub(crate) fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let k = ((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    v[k]
}

/// `v.round().max(0.0) as usize` (halves away from zero, negative and NaN to 0, saturating)
/// without the library call that `f64::round` is on the baseline x86-64 target (no SSE4.1):
/// the truncation and the fraction are exact for every value under 2^52.
pub(crate) fn round_px(v: f64) -> usize {
    if v.is_nan() || v <= 0.0 {
        return 0;
    }
    if v >= 4_503_599_627_370_496.0 {
        return v as usize;
    }
    // Signed conversions: one instruction each way (unsigned 64-bit ones are sequences).
    let t = v as i64;
    t as usize + usize::from(v - t as f64 >= 0.5)
}

/// The median of `values`, 0 when empty.
pub(crate) fn median(values: &[f64]) -> f64 {
    quantile(values, 0.5)
}

impl Found {
    /// Photo-pixel elements: doors are tall boxes of the lowest row reaching the facade's
    /// bottom; each element keeps its row's index.
    pub fn into_elements(self, work: &WorkImage) -> Elements {
        let heights: Vec<f64> = self
            .rows
            .iter()
            .flat_map(|r| r.boxes.iter().map(WorkBox::height))
            .collect();
        let typical_h = median(&heights);
        let bottom = valid_bottom(work);
        let mut elements = Vec::new();
        let mut rows_px = Vec::new();
        let n_rows = self.rows.len();
        for (ri, row) in self.rows.iter().enumerate() {
            rows_px.push((work.px_y(row.y0), work.px_y(row.y1)));
            for b in &row.boxes {
                let reaches_bottom = b.y1 >= bottom - 0.04 * work.height as f64;
                let tall = b.height() >= 1.3 * typical_h && b.height() > b.width();
                let kind = if ri + 1 == n_rows && reaches_bottom && tall && n_rows > 1 {
                    ElementKind::Door
                } else {
                    ElementKind::Window
                };
                elements.push(Element {
                    kind,
                    rect_px: [
                        work.px_x(b.x0),
                        work.px_y(b.y0),
                        work.px_x(b.x1),
                        work.px_y(b.y1),
                    ],
                    row: ri,
                });
            }
        }
        let tops: Vec<f64> = rows_px.iter().map(|r| r.0).collect();
        let pitches: Vec<f64> = tops.windows(2).map(|p| p[1] - p[0]).collect();
        let floor_pitch_px = (!pitches.is_empty()).then(|| median(&pitches));
        Elements {
            elements,
            rows_px,
            floor_pitch_px,
            contrast_threshold: self.threshold,
            best_score: 0.0,
            score_threshold: 0.0,
            in_colour: work.has_colour,
            timings: super::ElementTimings::default(),
        }
    }
}

/// The lowest working row that holds photo pixels, plus one.
pub(crate) fn valid_bottom(work: &WorkImage) -> f64 {
    let w = work.width;
    (0..work.height)
        .rev()
        .find(|&y| {
            work.valid[y * w..(y + 1) * w]
                .iter()
                .filter(|v| **v)
                .count()
                * 2
                > w
        })
        .map_or(work.height as f64, |y| (y + 1) as f64)
}

/// Element width over height, smallest and largest (tall doors to wide windows).
pub(crate) const MIN_ASPECT: f64 = 0.2;
pub(crate) const MAX_ASPECT: f64 = 2.5;

/// A working resolution for a photo: `base` on its longer side, raised for elongated photos
/// (a 60-storey tower, a long terrace) so the shorter side keeps half of `base`: by the aspect
/// ratio over 2, at most 4 x `base`.
pub(crate) fn stretched_work_px(base: u32, width_px: u32, height_px: u32) -> u32 {
    let (long, short) = (width_px.max(height_px), width_px.min(height_px).max(1));
    let aspect = f64::from(long) / f64::from(short);
    (f64::from(base) * (aspect / 2.0).clamp(1.0, 4.0)).round() as u32
}

#[cfg(test)]
mod tests {
    use super::round_px;

    #[test]
    fn round_px_is_the_rounded_clamped_cast() {
        let mut values = vec![
            0.0,
            -0.0,
            0.5,
            1.5,
            2.5,
            -0.5,
            -3.7,
            0.499_999_999_999_999_94,
            4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
        ];
        let mut rng = crate::synth::Rng::new(2);
        for _ in 0..10_000 {
            let v = rng.range(-50.0, 5000.0);
            values.push(v);
            // Halves and their neighbours.
            let half = v.floor() + 0.5;
            values.extend([half, half.next_up(), half.next_down()]);
        }
        for v in values {
            assert_eq!(round_px(v), v.round().max(0.0) as usize, "{v:?}");
        }
    }
}
