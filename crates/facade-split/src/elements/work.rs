//! The working image of element detection: box-downsampled luminance in 0..=1 and a mask of
//! the pixels that belong to the photo (not a black border left by rectification).

use crate::work::{WorkGrid, for_each_work_row};
use crate::{LumaRef, Region};

/// Luminance below this (0..=1) touching the image edge is a border, not the facade.
const BORDER_LUMA: f32 = 0.035;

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
                colour_features(
                    rgb,
                    image.width_px() as usize,
                    factor as usize,
                    width,
                    height,
                )
            }
            _ => (vec![0.0; width * height], vec![0.0; width * height]),
        };
        Self {
            blue_red,
            saturation,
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

/// Box-averaged blue minus red and saturation of an RGB8 photo on the working grid.
fn colour_features(rgb: &[u8], src_w: usize, k: usize, w: usize, h: usize) -> (Vec<f32>, Vec<f32>) {
    let src_h = rgb.len() / (3 * src_w);
    let mut br = vec![0.0f32; w * h];
    let mut sat = vec![0.0f32; w * h];
    let mut count = vec![0u32; w * h];
    for y in 0..src_h {
        let row = &rgb[y * src_w * 3..(y + 1) * src_w * 3];
        let wy = (y / k).min(h - 1);
        for (x, px) in row.chunks_exact(3).enumerate() {
            let i = wy * w + (x / k).min(w - 1);
            let (r, g, b) = (f32::from(px[0]), f32::from(px[1]), f32::from(px[2]));
            br[i] += b - r;
            sat[i] += r.max(g).max(b) - r.min(g).min(b);
            count[i] += 1;
        }
    }
    for i in 0..w * h {
        let n = count[i].max(1) as f32 * 255.0;
        br[i] /= n;
        sat[i] /= n;
    }
    (br, sat)
}
