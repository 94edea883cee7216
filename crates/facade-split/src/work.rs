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
    let scale = image.samples.unit();
    for j in 0..grid.height {
        let ys = r.y0 as usize + j * k;
        let ye = (ys + k).min(r.y1 as usize);
        let first = ys * stride + r.x0 as usize;
        match image.samples {
            SamplesRef::U8(v) => sum_band(&v[first..], stride, ye - ys, &mut col),
            SamplesRef::U16(v) => sum_band(&v[first..], stride, ye - ys, &mut col),
        }
        let rows = (ye - ys) as u32;
        match k {
            2 => mean_blocks_of::<2>(&col, rows, scale, &mut out),
            3 => mean_blocks_of::<3>(&col, rows, scale, &mut out),
            4 => mean_blocks_of::<4>(&col, rows, scale, &mut out),
            _ => {
                for (o, block) in out.iter_mut().zip(col.chunks(k)) {
                    let s: u64 = block.iter().map(|&s| u64::from(s)).sum();
                    let n = u64::from(rows) * block.len() as u64;
                    *o = rounded_mean(s * u64::from(scale), n);
                }
            }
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

/// Sets `col` to the column sums of `rows` photo rows starting at `v[0]`, `stride` samples
/// apart (a band holds at most 2^16 rows of 16-bit samples, far more than any working
/// factor). Up to four rows at a time: each column sum is read and written once per four rows.
fn sum_band<T: Copy + Into<u32>>(v: &[T], stride: usize, rows: usize, col: &mut [u32]) {
    let n = col.len();
    let row = |i: usize| &v[i * stride..i * stride + n];
    let mut done = 0;
    while done < rows {
        let set = done == 0;
        match rows - done {
            1 => add_rows(set, [row(done)], col),
            2 => add_rows(set, [row(done), row(done + 1)], col),
            3 => add_rows(set, [row(done), row(done + 1), row(done + 2)], col),
            _ => add_rows(
                set,
                [row(done), row(done + 1), row(done + 2), row(done + 3)],
                col,
            ),
        }
        done += (rows - done).min(4);
    }
}

/// Adds the column sums of `R` rows to `col`, or with `set` sets `col` to them.
fn add_rows<T: Copy + Into<u32>, const R: usize>(set: bool, rows: [&[T]; R], col: &mut [u32]) {
    let n = col.len();
    let rows = rows.map(|r| &r[..n]);
    let sum = |i: usize| -> u32 { rows.iter().map(|r| r[i].into()).sum() };
    if set {
        for (i, c) in col.iter_mut().enumerate() {
            *c = sum(i);
        }
    } else {
        for (i, c) in col.iter_mut().enumerate() {
            *c += sum(i);
        }
    }
}

/// Sets each of `out` to the rounded mean, on the 16-bit scale (`scale` per sample unit), of
/// its `K`-wide block of `col` (column sums of `rows <= K` photo rows), for a block width known
/// at compile time (unrolled; the usual factors); the last, partial block as it is.
fn mean_blocks_of<const K: usize>(col: &[u32], rows: u32, scale: u16, out: &mut [u16]) {
    // A full block sums at most K * K samples of 65535; with half the divisor added, `num` stays
    // below 2^23. Then `num * ceil(2^32 / n) >> 32` is the integer quotient: the multiplier
    // exceeds 2^32 / n by under 1, which adds under 2^23 / 2^32 = 2^-9 to a quotient whose
    // fraction is at most 1 - 1 / n, and n <= 64 (a 32 x 32 -> 64-bit multiply per block,
    // vectorised, where a division is not).
    const { assert!(2 <= K && K <= 8) };
    let n = rows * K as u32;
    // n >= 2, so the multiplier fits 32 bits.
    let multiplier = (1u64 << 32).div_ceil(u64::from(n)) as u32;
    let half = n / 2;
    let scale = u32::from(scale);
    let blocks = col.chunks_exact(K);
    let rest = blocks.remainder();
    let full = out.len().min(col.len() / K);
    for (o, block) in out[..full].iter_mut().zip(blocks) {
        let s: u32 = block.iter().sum();
        *o = ((u64::from(s * scale + half) * u64::from(multiplier)) >> 32) as u16;
    }
    if let Some(o) = out.get_mut(full)
        && !rest.is_empty()
    {
        let s: u64 = rest.iter().map(|&s| u64::from(s)).sum();
        *o = rounded_mean(s * u64::from(scale), u64::from(rows) * rest.len() as u64);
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

    /// Every block sum a `K`-wide block of `rows` rows can have, at both scales: the quotient
    /// by the reciprocal is the integer one (the widest block allowed, 8 x 8, included).
    fn check_every_block_sum<const K: usize>() {
        for rows in 1..=K as u32 {
            let n = rows * K as u32;
            for scale in [1u16, 257] {
                let most = 65_535 * n / u32::from(scale);
                let all: Vec<u32> = (0..=most).collect();
                for sums in all.chunks(1 << 14) {
                    // One block per sum, the sum in its first column; then a partial block.
                    let mut col = vec![0u32; sums.len() * K + 1];
                    for (i, &s) in sums.iter().enumerate() {
                        col[i * K] = s;
                    }
                    col[sums.len() * K] = 7;
                    let mut out = vec![0u16; sums.len() + 1];
                    mean_blocks_of::<K>(&col, rows, scale, &mut out);
                    for (&s, &o) in sums.iter().zip(&out) {
                        let num = s * u32::from(scale) + n / 2;
                        assert_eq!(u32::from(o), num / n, "K {K}, rows {rows}, sum {s}");
                    }
                    // The partial last block: one column of `rows` rows.
                    let want = (7 * u64::from(scale) + u64::from(rows) / 2) / u64::from(rows);
                    assert_eq!(u64::from(out[sums.len()]), want);
                }
            }
        }
    }

    #[test]
    fn block_means_by_the_reciprocal_are_the_integer_quotients() {
        check_every_block_sum::<2>();
        check_every_block_sum::<3>();
        check_every_block_sum::<4>();
        check_every_block_sum::<8>();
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
