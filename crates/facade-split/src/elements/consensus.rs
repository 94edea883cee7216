//! Consensus over the facade's repetition: columns across rows, sizes within rows.

use super::contrast::Contrast;
use super::segment::{Found, WorkBox, median};
use super::work::WorkImage;

/// Boxes of one column overlap horizontally by at least this share of the narrower one.
const SAME_COLUMN_OVERLAP: f64 = 0.5;
/// A box agrees with its column or row when its size is within this share of the median.
const SIZE_AGREEMENT: f64 = 0.25;
/// A column needs this many boxes before it corrects or restores others.
const MIN_COLUMN_SUPPORT: usize = 3;

#[derive(Clone, Copy, Debug)]
struct Column {
    x0: f64,
    x1: f64,
    count: usize,
}

/// Consensus over the selected boxes: sizes aligned to columns and rows, doors extended.
pub(crate) fn apply(found: &mut Found, c: &Contrast, work: &WorkImage) {
    let columns = cluster_columns(found);
    align(found, &columns);
    extend_doors(found, c, work);
}

/// Columns of boxes (union of horizontally overlapping boxes of different rows), left to right.
fn cluster_columns(found: &Found) -> Vec<Column> {
    let boxes: Vec<WorkBox> = found.rows.iter().flat_map(|r| r.boxes.clone()).collect();
    let n = boxes.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            if boxes[i].x_overlap(&boxes[j]) >= SAME_COLUMN_OVERLAP
                && agree(boxes[i].width(), boxes[j].width(), 0.5)
            {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        let r = find(&mut parent, i);
        members[r].push(i);
    }
    let mut columns: Vec<Column> = members
        .iter()
        .filter(|m| !m.is_empty())
        .map(|m| Column {
            x0: median(&m.iter().map(|&i| boxes[i].x0).collect::<Vec<_>>()),
            x1: median(&m.iter().map(|&i| boxes[i].x1).collect::<Vec<_>>()),
            count: m.len(),
        })
        .collect();
    columns.sort_by(|a, b| a.x0.total_cmp(&b.x0));
    columns
}

fn agree(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance * a.max(b)
}

/// Boxes that agree in width with their column take its median left and right; boxes that
/// agree in height with their row take its median top and bottom.
fn align(found: &mut Found, columns: &[Column]) {
    for row in &mut found.rows {
        for b in &mut row.boxes {
            let col = columns
                .iter()
                .filter(|c| c.count >= MIN_COLUMN_SUPPORT)
                .find(|c| {
                    let cb = WorkBox {
                        x0: c.x0,
                        x1: c.x1,
                        ..*b
                    };
                    cb.x_overlap(b) >= SAME_COLUMN_OVERLAP
                        && agree(cb.width(), b.width(), SIZE_AGREEMENT)
                });
            if let Some(col) = col {
                b.x0 = col.x0;
                b.x1 = col.x1;
            }
        }
        let agreeing: Vec<WorkBox> = {
            let h = median(&row.boxes.iter().map(WorkBox::height).collect::<Vec<_>>());
            row.boxes
                .iter()
                .copied()
                .filter(|b| agree(b.height(), h, SIZE_AGREEMENT))
                .collect()
        };
        if agreeing.len() >= 2 {
            let y0 = median(&agreeing.iter().map(|b| b.y0).collect::<Vec<_>>());
            let y1 = median(&agreeing.iter().map(|b| b.y1).collect::<Vec<_>>());
            for b in &mut row.boxes {
                if agree(b.height(), y1 - y0, SIZE_AGREEMENT) {
                    b.y0 = y0;
                    b.y1 = y1;
                }
            }
        }
    }
}

/// A box of the lowest row whose column stays element-like down to the facade's bottom is a
/// door (or a shop front): it is extended to the bottom, unless most of the row would be (a
/// plinth darker than the wall, not doors). When the lowest row holds nothing but the feet of
/// doors whose tops were found as boxes of the row above (the band right under such a box
/// continues it), those boxes are extended instead and the feet dropped.
fn extend_doors(found: &mut Found, c: &Contrast, work: &WorkImage) {
    let bottom = super::segment::valid_bottom(work);
    let share = |x0: f64, x1: f64, y0: f64, y1: f64| {
        c.share(
            work.width,
            x0 as usize,
            (x1 as usize).min(work.width),
            y0 as usize,
            (y1 as usize).min(work.height),
        )
    };
    let n = found.rows.len();
    for ri in (n.saturating_sub(2)..n).rev() {
        let lowest = ri + 1 == n;
        let row = &found.rows[ri];
        let doors: Vec<usize> = (0..row.boxes.len())
            .filter(|&i| {
                let b = &row.boxes[i];
                let band = (b.y1 + (DOOR_BAND * b.height()).max(1.0)).min(bottom);
                b.y1 < bottom - 0.5
                    && share(b.x0, b.x1, b.y1, bottom) >= DOOR_MIN_SHARE
                    && (lowest || share(b.x0, b.x1, b.y1, band) >= DOOR_MIN_SHARE)
            })
            .collect();
        if doors.is_empty() || doors.len() * 2 > row.boxes.len() {
            continue;
        }
        let extended: Vec<WorkBox> = doors
            .iter()
            .map(|&i| WorkBox {
                y1: bottom,
                ..row.boxes[i]
            })
            .collect();
        let covered = |b: &WorkBox| {
            extended.iter().any(|d| {
                let ix = (b.x1.min(d.x1) - b.x0.max(d.x0)).max(0.0);
                let iy = (b.y1.min(d.y1) - b.y0.max(d.y0)).max(0.0);
                ix * iy >= 0.5 * b.width() * b.height()
            })
        };
        // From the row above, only when the lowest row is nothing but the doors' feet.
        if !lowest
            && !found.rows[ri + 1..]
                .iter()
                .all(|r| r.boxes.iter().all(covered))
        {
            return;
        }
        for (&i, d) in doors.iter().zip(&extended) {
            found.rows[ri].boxes[i] = *d;
        }
        found.rows.truncate(ri + 1);
        return;
    }
}

/// The band right under a box of the row above the lowest that must be element-like for the
/// box to continue down as a door, as a share of the box's height.
const DOOR_BAND: f64 = 0.25;

/// The part of a column under a lowest-row box must hold this share of element pixels for the
/// box to become a door.
const DOOR_MIN_SHARE: f64 = 0.5;
