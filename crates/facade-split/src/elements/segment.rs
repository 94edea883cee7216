//! Element boxes: the tiles of the split-line subdivision that hold an element.

use super::contrast::Contrast;
use super::work::WorkImage;
use super::{Element, ElementKind, ElementParams, Elements};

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
    /// Column cluster of each box (filled by consensus; `usize::MAX` before).
    pub columns: Vec<usize>,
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

/// The median of `values`, 0 when empty.
pub(crate) fn median(values: &[f64]) -> f64 {
    quantile(values, 0.5)
}

/// Boxes much lower than the typical element (ledge shadows, cornice undersides) are dropped,
/// and rows left empty with them.
fn drop_slivers(rows: &mut Vec<Row>) {
    let heights: Vec<f64> = rows
        .iter()
        .flat_map(|r| r.boxes.iter().map(WorkBox::height))
        .collect();
    let typical = median(&heights);
    for row in rows.iter_mut() {
        row.boxes.retain(|b| b.height() >= SLIVER_RATIO * typical);
        row.columns = vec![usize::MAX; row.boxes.len()];
    }
    rows.retain(|r| !r.boxes.is_empty());
}

/// Boxes lower than this share of the median element height are slivers.
const SLIVER_RATIO: f64 = 0.45;

impl Found {
    /// Photo-pixel elements: doors are tall boxes of the lowest row reaching the facade's
    /// bottom; rows and columns keep their indices.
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
            for (b, &col) in row.boxes.iter().zip(&row.columns) {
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
                    column: if col == usize::MAX { 0 } else { col },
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

/// Tiles of the split-line subdivision (floors from the whole photo's horizontal lines, tiles
/// from each floor's own vertical lines) that are mostly element pixels, trimmed to them.
pub(crate) fn segment_tiles(
    image: crate::LumaRef<'_>,
    work: &WorkImage,
    c: &Contrast,
    params: &ElementParams,
) -> Found {
    use crate::{Params, Region, detect_axis, detect_region};
    use facade_core::Axis;
    let base = Params::default();
    let split = Params {
        max_work_px: stretched_work_px(base.max_work_px, image.width_px(), image.height_px()),
        ..base
    };
    let full = Region::new(0, 0, image.width_px(), image.height_px());
    let mut ys = vec![0.0];
    if let Ok(top) = detect_region(image, full, &split) {
        ys.extend(top.y.positions_px());
    }
    ys.push(f64::from(image.height_px()));
    let w = work.width;
    let mut rows = Vec::new();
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
        let (wy0, wy1) = (pair[0] / work.factor, pair[1] / work.factor);
        let mut boxes = Vec::new();
        for xp in xs.windows(2) {
            let (wx0, wx1) = (xp[0] / work.factor, xp[1] / work.factor);
            let (ix0, ix1) = (wx0.round() as usize, (wx1.round() as usize).min(w));
            let (iy0, iy1) = (
                wy0.round() as usize,
                (wy1.round() as usize).min(work.height),
            );
            if ix1 <= ix0 + 1 || iy1 <= iy0 + 1 {
                continue;
            }
            let share = c.share(w, ix0, ix1, iy0, iy1);
            if share < params.tile_share {
                continue;
            }
            let aspect = (wx1 - wx0) / (wy1 - wy0);
            if (MIN_ASPECT..=MAX_ASPECT).contains(&aspect) {
                boxes.push(WorkBox {
                    x0: wx0,
                    y0: wy0,
                    x1: wx1,
                    y1: wy1,
                });
            }
        }
        if !boxes.is_empty() {
            let columns = vec![usize::MAX; boxes.len()];
            rows.push(Row {
                y0: wy0,
                y1: wy1,
                boxes,
                columns,
            });
        }
    }
    merge_stacked(&mut rows);
    for row in &mut rows {
        merge_side_by_side(&mut row.boxes);
    }
    drop_slivers(&mut rows);
    Found {
        rows,
        threshold: c.threshold,
    }
}

/// Element width over height, smallest and largest (tall doors to wide windows).
const MIN_ASPECT: f64 = 0.2;
const MAX_ASPECT: f64 = 2.5;

/// Boxes of consecutive rows that touch and share their columns (a window cut by a transom
/// line, a balcony door below its fanlight) become one box when the union is still an element.
pub(crate) fn merge_stacked(rows: &mut Vec<Row>) {
    let mut i = 0;
    while i + 1 < rows.len() {
        let (upper, lower) = rows.split_at_mut(i + 1);
        let (up, low) = (&mut upper[i], &mut lower[0]);
        if (low.y0 - up.y1).abs() < 0.5 {
            let mut k = 0;
            while k < low.boxes.len() {
                let b = low.boxes[k];
                let partner = up.boxes.iter_mut().find(|a| {
                    a.x_overlap(&b) >= 0.8
                        && (a.width() - b.width()).abs() <= 0.15 * a.width().max(b.width())
                        && (b.y1 - a.y0) <= 3.0 * a.width().max(b.width())
                        && (b.y0 - a.y1).abs() < 0.5
                });
                if let Some(a) = partner {
                    a.x0 = a.x0.min(b.x0);
                    a.x1 = a.x1.max(b.x1);
                    a.y1 = b.y1;
                    low.boxes.remove(k);
                } else {
                    k += 1;
                }
            }
            up.y1 = up
                .y1
                .max(up.boxes.iter().map(|b| b.y1).fold(up.y1, f64::max));
        }
        i += 1;
    }
    for r in rows.iter_mut() {
        r.columns = vec![usize::MAX; r.boxes.len()];
    }
    rows.retain(|r| !r.boxes.is_empty());
}

/// Touching boxes of one row with the same top and bottom (a window cut by its mullion line)
/// become one box when the union is still an element.
fn merge_side_by_side(boxes: &mut Vec<WorkBox>) {
    boxes.sort_by(|a, b| a.x0.total_cmp(&b.x0));
    let mut out: Vec<WorkBox> = Vec::with_capacity(boxes.len());
    for b in boxes.drain(..) {
        if let Some(a) = out.last_mut() {
            let touching = (b.x0 - a.x1).abs() < 0.5;
            let same_rows = (a.y0 - b.y0).abs() < 0.5 && (a.y1 - b.y1).abs() < 0.5;
            let halves = (a.width() - b.width()).abs() <= 0.3 * a.width().max(b.width());
            let union_aspect = (b.x1 - a.x0) / a.height().max(1e-9);
            if touching && same_rows && halves && union_aspect <= MAX_ASPECT {
                a.x1 = b.x1;
                continue;
            }
        }
        out.push(b);
    }
    *boxes = out;
}

/// A working resolution for a photo: `base` on its longer side, raised for elongated photos
/// (a 60-storey tower, a long terrace) so the shorter side keeps half of `base`: by the aspect
/// ratio over 2, at most 4 x `base`.
pub(crate) fn stretched_work_px(base: u32, width_px: u32, height_px: u32) -> u32 {
    let (long, short) = (width_px.max(height_px), width_px.min(height_px).max(1));
    let aspect = f64::from(long) / f64::from(short);
    (f64::from(base) * (aspect / 2.0).clamp(1.0, 4.0)).round() as u32
}
