//! The working image of element detection: box-downsampled luminance in 0..=1 and a mask of
//! the pixels that belong to the photo (not a black border left by rectification).

use crate::simd::{Kernel, wide};
use crate::work::{WorkGrid, for_each_work_row};
use crate::{LumaRef, Region};

/// Luminance below this (0..=1) touching the image edge is a border, not the facade.
const BORDER_LUMA: f32 = 0.035;

/// A photo whose mean saturation (max - min channel, 0..=1) is below this is grey: a
/// greyscale file, or grey pixels stored as RGB (with JPEG's chroma noise). The least
/// colourful photo of cmp-dev has 0.023, the median one 0.080.
pub(crate) const GREY_SATURATION: f32 = 0.01;

pub(crate) struct WorkImage {
    pub width: usize,
    pub height: usize,
    /// Photo pixels per working pixel.
    pub factor: f64,
    pub src_width: f64,
    pub src_height: f64,
    /// Row-major luminance, 0..=1.
    pub luma: Vec<f32>,
    /// Row-major: the pixel is part of the photo.
    pub valid: Vec<bool>,
    /// Row-major blue minus red and saturation (max - min channel), 0..=1 scale; zeros for a
    /// grey photo.
    pub blue_red: Vec<f32>,
    pub saturation: Vec<f32>,
    /// The photo has colour (mean saturation at least [`GREY_SATURATION`]): its colour
    /// features mean something. The forests were fitted on colour photos and lean on them.
    pub has_colour: bool,
}

impl WorkImage {
    /// `rgb`: the photo's 8-bit RGB samples (row-major, `3 * width * height`), when in colour.
    pub fn new(image: LumaRef<'_>, rgb: Option<&[u8]>, max_work_px: u32) -> Self {
        let region = Region::new(0, 0, image.width_px(), image.height_px());
        let factor = WorkGrid::factor_for(region, max_work_px);
        let grid = WorkGrid::new(region, factor);
        let mut luma = Vec::with_capacity(grid.width * grid.height);
        for_each_work_row(image, &grid, |_, row| {
            luma.extend(row.iter().map(|&v| f32::from(v) / 65535.0));
        });
        let (width, height) = (grid.width, grid.height);
        let valid = border_mask(&luma, width, height);
        let (blue_red, saturation) = match rgb {
            Some(rgb)
                if rgb.len() == 3 * image.width_px() as usize * image.height_px() as usize =>
            {
                let src_w = image.width_px() as usize;
                wide(Colour {
                    rgb,
                    src_w,
                    k: factor as usize,
                    w: width,
                    h: height,
                })
            }
            _ => (vec![0.0; width * height], vec![0.0; width * height]),
        };
        let mean_saturation =
            saturation.iter().map(|&v| f64::from(v)).sum::<f64>() / saturation.len().max(1) as f64;
        let has_colour = mean_saturation >= f64::from(GREY_SATURATION);
        Self {
            blue_red,
            saturation,
            has_colour,
            width,
            height,
            factor: f64::from(factor),
            src_width: f64::from(image.width_px()),
            src_height: f64::from(image.height_px()),
            luma,
            valid,
        }
    }

    /// Photo x of working column boundary `x` (clamped to the photo).
    pub fn px_x(&self, x: f64) -> f64 {
        (x * self.factor).clamp(0.0, self.src_width)
    }

    /// Photo y of working row boundary `y` (clamped to the photo).
    pub fn px_y(&self, y: f64) -> f64 {
        (y * self.factor).clamp(0.0, self.src_height)
    }
}

/// False for dark runs that start at the image edge, along rows and along columns.
fn border_mask(luma: &[f32], w: usize, h: usize) -> Vec<bool> {
    let mut valid = vec![true; w * h];
    let dark = |i: usize| luma[i] < BORDER_LUMA;
    for y in 0..h {
        let row = y * w;
        for x in 0..w {
            if !dark(row + x) {
                break;
            }
            valid[row + x] = false;
        }
        for x in (0..w).rev() {
            if !dark(row + x) {
                break;
            }
            valid[row + x] = false;
        }
    }
    for x in 0..w {
        for y in 0..h {
            if !dark(y * w + x) {
                break;
            }
            valid[y * w + x] = false;
        }
        for y in (0..h).rev() {
            if !dark(y * w + x) {
                break;
            }
            valid[y * w + x] = false;
        }
    }
    valid
}

/// Adds each pixel's blue minus red and saturation (max - min channel) of the RGB8 `row` to
/// its column's sums: sixteen pixels at a time, first split into one array per channel, so
/// the arithmetic runs on whole vectors of bytes.
#[inline(always)]
fn add_colour_row(row: &[u8], col_br: &mut [i32], col_sat: &mut [u32]) {
    const L: usize = 16;
    let pixels = row.chunks_exact(3 * L);
    let rest = pixels.remainder();
    let (mut br, mut sat) = (col_br.chunks_exact_mut(L), col_sat.chunks_exact_mut(L));
    for ((px, cb), cs) in pixels.zip(&mut br).zip(&mut sat) {
        let (mut r, mut g, mut b) = ([0u8; L], [0u8; L], [0u8; L]);
        for i in 0..L {
            r[i] = px[3 * i];
            g[i] = px[3 * i + 1];
            b[i] = px[3 * i + 2];
        }
        for i in 0..L {
            cb[i] += i32::from(b[i]) - i32::from(r[i]);
            cs[i] += u32::from(r[i].max(g[i]).max(b[i]) - r[i].min(g[i]).min(b[i]));
        }
    }
    let done = row.len() / (3 * L) * L;
    for ((px, cb), cs) in rest
        .chunks_exact(3)
        .zip(&mut col_br[done..])
        .zip(&mut col_sat[done..])
    {
        let (r, g, b) = (px[0], px[1], px[2]);
        *cb += i32::from(b) - i32::from(r);
        *cs += u32::from(r.max(g).max(b) - r.min(g).min(b));
    }
}

/// Box-averaged blue minus red and saturation of an RGB8 photo on the working grid: integer
/// sums per working column over each band of `k` photo rows (the last column and row also
/// take the photo's remainder, as the luminance grid does), an RGB8 photo `src_w` pixels
/// wide on a `w` x `h` working grid of factor `k`. Run with [`wide`].
struct Colour<'a> {
    rgb: &'a [u8],
    src_w: usize,
    k: usize,
    w: usize,
    h: usize,
}

impl Kernel for Colour<'_> {
    type Output = (Vec<f32>, Vec<f32>);

    #[inline(always)]
    fn run(self) -> Self::Output {
        let Self {
            rgb,
            src_w,
            k,
            w,
            h,
        } = self;
        colour_features(rgb, src_w, k, w, h)
    }
}

#[inline(always)]
fn colour_features(rgb: &[u8], src_w: usize, k: usize, w: usize, h: usize) -> (Vec<f32>, Vec<f32>) {
    let src_h = rgb.len() / (3 * src_w);
    let k = k.max(1);
    let mut br = vec![0.0f32; w * h];
    let mut sat = vec![0.0f32; w * h];
    // Photo columns of working column c: c k .. (c + 1) k, the last one to the photo's edge.
    let span = |c: usize| {
        let x1 = if c + 1 == w { src_w } else { (c + 1) * k };
        ((c * k).min(src_w), x1.min(src_w))
    };
    // Each band of photo rows is first summed down its columns per photo pixel (one pass over
    // the row, no per-cell inner loops), then across each working column's span once.
    let (mut col_br, mut col_sat) = (vec![0i32; src_w], vec![0u32; src_w]);
    let mut band_rows = 0u32;
    for y in 0..src_h {
        let row = &rgb[y * src_w * 3..(y + 1) * src_w * 3];
        add_colour_row(row, &mut col_br, &mut col_sat);
        band_rows += 1;
        let wy = (y / k).min(h - 1);
        let band_ends = y + 1 == src_h || ((y + 1) / k).min(h - 1) != wy;
        if band_ends {
            let (br, sat) = (
                &mut br[wy * w..(wy + 1) * w],
                &mut sat[wy * w..(wy + 1) * w],
            );
            // The columns before the last span k photo columns each: one divisor, and for the
            // usual factors unrolled 32-bit sums.
            let full = w.saturating_sub(1).min(src_w / k);
            let n = (k as u32 * band_rows).max(1) as f32 * 255.0;
            let (col_b, col_s) = (&col_br[..full * k], &col_sat[..full * k]);
            let (br_full, sat_full) = (&mut br[..full], &mut sat[..full]);
            match k {
                2 => block_means::<2>(col_b, col_s, n, br_full, sat_full),
                3 => block_means::<3>(col_b, col_s, n, br_full, sat_full),
                4 => block_means::<4>(col_b, col_s, n, br_full, sat_full),
                _ => (0..full).for_each(|c| {
                    (br_full[c], sat_full[c]) = span_mean(col_b, col_s, (c * k, (c + 1) * k), n);
                }),
            }
            for c in full..w {
                let (x0, x1) = span(c);
                let n = (x1.saturating_sub(x0) as u32 * band_rows).max(1) as f32 * 255.0;
                (br[c], sat[c]) = span_mean(&col_br, &col_sat, (x0, x1), n);
            }
            col_br.fill(0);
            col_sat.fill(0);
            band_rows = 0;
        }
    }
    (br, sat)
}

/// The means of the column sums `x0..x1`: their sums over the divisor `n`.
#[inline(always)]
fn span_mean(col_br: &[i32], col_sat: &[u32], (x0, x1): (usize, usize), n: f32) -> (f32, f32) {
    let sb: i64 = col_br[x0..x1].iter().map(|&v| i64::from(v)).sum();
    let ss: u64 = col_sat[x0..x1].iter().map(|&v| u64::from(v)).sum();
    (sb as f32 / n, ss as f32 / n)
}

/// [`span_mean`] of each `K`-wide block of the column sums, for a block width known at compile
/// time. A block of `K` columns of a band's rows of 8-bit values sums far below 2^31, so the
/// 32-bit sum is the 64-bit one and converts to the same `f32`.
#[inline(always)]
fn block_means<const K: usize>(
    col_br: &[i32],
    col_sat: &[u32],
    n: f32,
    br: &mut [f32],
    sat: &mut [f32],
) {
    const { assert!(K <= 8) };
    let blocks = col_br.chunks_exact(K).zip(col_sat.chunks_exact(K));
    for ((b, s), (ob, os)) in blocks.zip(br.iter_mut().zip(sat.iter_mut())) {
        let sb: i32 = b.iter().sum();
        let ss: u32 = s.iter().sum();
        (*ob, *os) = (sb as f32 / n, ss as f32 / n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Per-pixel float sums into each pixel's cell: the definition.
    fn naive(rgb: &[u8], src_w: usize, k: usize, w: usize, h: usize) -> (Vec<f32>, Vec<f32>) {
        let src_h = rgb.len() / (3 * src_w);
        let (mut br, mut sat, mut n) = (vec![0.0f64; w * h], vec![0.0f64; w * h], vec![0.0; w * h]);
        for y in 0..src_h {
            for x in 0..src_w {
                let p = &rgb[(y * src_w + x) * 3..][..3];
                let i = (y / k).min(h - 1) * w + (x / k).min(w - 1);
                let (r, g, b) = (f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
                br[i] += b - r;
                sat[i] += r.max(g).max(b) - r.min(g).min(b);
                n[i] += 255.0;
            }
        }
        let avg = |v: Vec<f64>| v.iter().zip(&n).map(|(a, c)| (a / c) as f32).collect();
        (avg(br), avg(sat))
    }

    #[test]
    fn colour_features_match_the_definition() {
        // 53 x 17 photo pixels on grids of k-pixel cells (the unrolled widths and others):
        // the last column and row take the remainder.
        let (src_w, src_h) = (53usize, 17usize);
        let rgb: Vec<u8> = (0..src_w * src_h * 3)
            .map(|i| (i * 7919 % 251) as u8)
            .collect();
        for k in [1, 2, 3, 4, 5, 9] {
            let (w, h) = (src_w.div_ceil(k), src_h.div_ceil(k));
            let (br, sat) = colour_features(&rgb, src_w, k, w, h);
            let (nbr, nsat) = naive(&rgb, src_w, k, w, h);
            // The widest vectors' build gives the same values.
            let at_width = wide(Colour {
                rgb: &rgb,
                src_w,
                k,
                w,
                h,
            });
            assert_eq!(at_width, (br.clone(), sat.clone()), "k {k}");
            for i in 0..w * h {
                assert!(
                    (br[i] - nbr[i]).abs() < 1e-5,
                    "k {k}, blue-red {i}: {} {}",
                    br[i],
                    nbr[i]
                );
                assert!(
                    (sat[i] - nsat[i]).abs() < 1e-5,
                    "k {k}, saturation {i}: {} {}",
                    sat[i],
                    nsat[i]
                );
            }
        }
    }
}
