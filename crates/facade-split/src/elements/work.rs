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
}

impl WorkImage {
    pub fn new(image: LumaRef<'_>, max_work_px: u32) -> Self {
        let region = Region::new(0, 0, image.width_px(), image.height_px());
        let factor = WorkGrid::factor_for(region, max_work_px);
        let grid = WorkGrid::new(region, factor);
        let mut luma = Vec::with_capacity(grid.width * grid.height);
        for_each_work_row(image, &grid, |_, row| {
            luma.extend(row.iter().map(|&v| f32::from(v) / 65535.0));
        });
        let (width, height) = (grid.width, grid.height);
        let valid = border_mask(&luma, width, height);
        Self {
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
