//! Streaming box downsampling of a region to the working resolution.
//!
//! The detector never holds a full-size image of its own: it asks for working rows one at a time,
//! each the box average of `factor x factor` source pixels on the 16-bit scale, and keeps only
//! the band being summed (one `u32` per source column, one `u64` per working column).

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
    // Each band of k photo rows is summed down its columns first (one contiguous, vectorised
    // pass per row), then across each k-wide block once per band.
    let mut col = vec![0u32; row_len];
    // 8-bit samples on the 16-bit scale.
    let scale = u64::from(image.samples.unit());
    for j in 0..grid.height {
        let ys = r.y0 as usize + j * k;
        let ye = (ys + k).min(r.y1 as usize);
        col.fill(0);
        for y in ys..ye {
            let start = y * stride + r.x0 as usize;
            match image.samples {
                SamplesRef::U8(v) => add_row(&v[start..start + row_len], &mut col),
                SamplesRef::U16(v) => add_row(&v[start..start + row_len], &mut col),
            }
        }
        sum_blocks(&col, k, &mut acc, scale);
        let rows = (ye - ys) as u64;
        for (i, (o, &a)) in out.iter_mut().zip(&acc).enumerate() {
            let cols = (row_len - i * k).min(k) as u64;
            *o = rounded_mean(a, rows * cols);
        }
        f(j, &out);
    }
}

/// `(sum + n / 2) / n` (the rounded mean of `n` samples summing to `sum`, at most 65535) by a
/// floating-point division corrected to the exact integer quotient: a 64-bit integer division
/// per working pixel cost more than summing its block.
fn rounded_mean(sum: u64, n: u64) -> u16 {
    // Both are far below 2^52, so the estimate is within one of the quotient; as signed
    // integers (a single conversion instruction each way, where unsigned 64-bit ones take a
    // sequence on x86-64).
    let (num, n) = ((sum + n / 2) as i64, n as i64);
    let mut q = (num as f64 / n as f64) as i64;
    if q * n > num {
        q -= 1;
    } else if (q + 1) * n <= num {
        q += 1;
    }
    q as u16
}

/// Adds each sample of `row` to its column's sum (a band holds at most 2^16 rows of 16-bit
/// samples, far more than any working factor).
fn add_row<T: Copy + Into<u32>>(row: &[T], col: &mut [u32]) {
    for (c, &s) in col.iter_mut().zip(row) {
        *c += s.into();
    }
}

/// Sets each of `acc` to `scale * sum(block)` of its `k`-wide block of `row`.
fn sum_blocks(row: &[u32], k: usize, acc: &mut [u64], scale: u64) {
    match k {
        2 => sum_blocks_of::<2>(row, acc, scale),
        3 => sum_blocks_of::<3>(row, acc, scale),
        4 => sum_blocks_of::<4>(row, acc, scale),
        _ => {
            for (a, block) in acc.iter_mut().zip(row.chunks(k)) {
                let s: u64 = block.iter().map(|&s| u64::from(s)).sum();
                *a = s * scale;
            }
        }
    }
}

/// [`sum_blocks`] for a block width known at compile time (unrolled; the usual factors),
/// the column sums holding at most `K` rows; the last, partial block summed as it is.
fn sum_blocks_of<const K: usize>(row: &[u32], acc: &mut [u64], scale: u64) {
    let blocks = row.chunks_exact(K);
    let rest = blocks.remainder();
    let n = acc.len().min(row.len() / K);
    // A block of K columns of at most K rows of 16-bit samples sums to under 2^32 for K
    // up to 256: 32-bit adds.
    const { assert!(K <= 256) };
    for (a, block) in acc[..n].iter_mut().zip(blocks) {
        let s: u32 = block.iter().sum();
        *a = u64::from(s) * scale;
    }
    if let Some(a) = acc.get_mut(n)
        && !rest.is_empty()
    {
        *a = rest.iter().map(|&s| u64::from(s)).sum::<u64>() * scale;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition: each working pixel the rounded mean of its block, on the 16-bit scale.
    fn naive(image: LumaRef<'_>, grid: &WorkGrid) -> Vec<Vec<u16>> {
        let r = grid.region;
        let k = grid.factor;
        (0..grid.height as u32)
            .map(|j| {
                (0..grid.width as u32)
                    .map(|i| {
                        let (mut sum, mut n) = (0u64, 0u64);
                        for y in r.y0 + j * k..(r.y0 + (j + 1) * k).min(r.y1) {
                            for x in r.x0 + i * k..(r.x0 + (i + 1) * k).min(r.x1) {
                                let at = (y * image.width_px + x) as usize;
                                sum += match image.samples {
                                    SamplesRef::U8(v) => u64::from(v[at]) * 257,
                                    SamplesRef::U16(v) => u64::from(v[at]),
                                };
                                n += 1;
                            }
                        }
                        ((sum + n / 2) / n) as u16
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn rounded_mean_is_the_integer_quotient() {
        let mut rng = crate::synth::Rng::new(8);
        for _ in 0..100_000 {
            let n = 1 + (rng.unit() * 4096.0) as u64;
            let sum = (rng.unit() * (65_535 * n + 1) as f64) as u64;
            assert_eq!(
                u64::from(rounded_mean(sum, n)),
                (sum + n / 2) / n,
                "{sum} / {n}"
            );
        }
        for n in [1u64, 2, 3, 4, 9, 16, 262_144] {
            for sum in [0, n / 2, n / 2 + 1, 65_535 * n - 1, 65_535 * n] {
                assert_eq!(u64::from(rounded_mean(sum, n)), (sum + n / 2) / n);
            }
        }
    }

    #[test]
    fn working_rows_are_the_rounded_block_means() {
        let (w, h) = (53u32, 37u32);
        let (u8s, u16s) = crate::luma::test_samples(w, h);
        let images = [
            LumaRef::from_u8(w, h, &u8s).unwrap(),
            LumaRef::from_u16(w, h, &u16s).unwrap(),
        ];
        // Whole image and an offset region, factors with and without partial last blocks.
        for image in images {
            for region in [Region::new(0, 0, w, h), Region::new(5, 3, 50, 36)] {
                for factor in [1, 2, 3, 4, 7, 64] {
                    let grid = WorkGrid::new(region, factor);
                    let mut rows = Vec::new();
                    for_each_work_row(image, &grid, |j, row| {
                        assert_eq!(j, rows.len());
                        rows.push(row.to_vec());
                    });
                    assert_eq!(rows, naive(image, &grid), "{region:?} at factor {factor}");
                }
            }
        }
    }
}
