//! Streaming box downsampling of a region to the working resolution.
//!
//! The detector never holds a full-size image of its own: it asks for working rows one at a time,
//! each the box average of `factor x factor` source pixels on the 16-bit scale, and keeps only
//! the row being summed (one `u64` per working column).

use crate::Region;
use crate::luma::{LumaRef, SamplesRef};

/// How a region maps to working pixels: working pixel `(i, j)` averages source pixels
/// `x0 + i * factor ..` and `y0 + j * factor ..` (the last block along each axis may be partial).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WorkGrid {
    pub region: Region,
    /// Source pixels per working pixel along each axis, >= 1.
    pub factor: u32,
    pub width: usize,
    pub height: usize,
}

impl WorkGrid {
    /// The grid for `region` at `factor` source pixels per working pixel.
    pub fn new(region: Region, factor: u32) -> Self {
        let factor = factor.max(1);
        let width = region.width_px().div_ceil(factor) as usize;
        let height = region.height_px().div_ceil(factor) as usize;
        Self {
            region,
            factor,
            width,
            height,
        }
    }

    /// The factor that brings the region's longer side to at most `max_work_px` working pixels.
    pub fn factor_for(region: Region, max_work_px: u32) -> u32 {
        let long = region.width_px().max(region.height_px());
        long.div_ceil(max_work_px.max(1)).max(1)
    }
}

/// Calls `f(j, row)` for every working row `j` of `grid` in order, `row` holding `grid.width`
/// samples on the 16-bit scale.
pub fn for_each_work_row(image: LumaRef<'_>, grid: &WorkGrid, mut f: impl FnMut(usize, &[u16])) {
    let r = grid.region;
    let k = grid.factor as usize;
    let mut acc = vec![0u64; grid.width];
    let mut out = vec![0u16; grid.width];
    let row_len = r.width_px() as usize;
    let stride = image.width_px as usize;
    if k == 1 {
        for j in 0..grid.height {
            image.row_u16(r.y0 + j as u32, r.x0, &mut out);
            f(j, &out);
        }
        return;
    }
    for j in 0..grid.height {
        let ys = r.y0 as usize + j * k;
        let ye = (ys + k).min(r.y1 as usize);
        acc.fill(0);
        for y in ys..ye {
            let start = y * stride + r.x0 as usize;
            match image.samples {
                SamplesRef::U8(v) => add_blocks(&v[start..start + row_len], k, &mut acc, 257),
                SamplesRef::U16(v) => add_blocks(&v[start..start + row_len], k, &mut acc, 1),
            }
        }
        let rows = (ye - ys) as u64;
        for (i, (o, &a)) in out.iter_mut().zip(&acc).enumerate() {
            let cols = (row_len - i * k).min(k) as u64;
            let n = rows * cols;
            *o = ((a + n / 2) / n) as u16;
        }
        f(j, &out);
    }
}

/// Adds `scale * sum(block)` of each `k`-wide block of `row` to `acc`.
fn add_blocks<T: Copy + Into<u64>>(row: &[T], k: usize, acc: &mut [u64], scale: u64) {
    for (a, block) in acc.iter_mut().zip(row.chunks(k)) {
        let s: u64 = block.iter().map(|&s| s.into()).sum();
        *a += s * scale;
    }
}
