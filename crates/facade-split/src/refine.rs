//! Sub-working-pixel refinement: a line found at the working resolution is moved to the
//! strongest source-resolution edge within one working pixel of it.

use facade_core::Axis;

use crate::Region;
use crate::luma::{LumaRef, SamplesRef};

impl LumaRef<'_> {
    /// Sample `(x, y)` on the 16-bit scale.
    fn at(&self, x: u32, y: u32) -> i32 {
        let i = y as usize * self.width_px as usize + x as usize;
        match self.samples {
            SamplesRef::U8(v) => i32::from(v[i]) * 257,
            SamplesRef::U16(v) => i32::from(v[i]),
        }
    }
}

/// The boundary in `position_px ± radius_px` (strictly inside the region) with the largest
/// summed absolute difference across it, smoothed by `[1, 2, 1]`, or rather the outermost
/// (against the sign of `step`, see [`crate::evidence::outermost`]) local maximum at least
/// half as strong; the input position when the neighbourhood is flat. Along the line, every
/// `stride`-th pixel is read.
pub fn refine(
    image: LumaRef<'_>,
    region: Region,
    axis: Axis,
    position_px: f64,
    radius_px: u32,
    stride: u32,
    step: f64,
) -> f64 {
    let (lo, hi, along) = match axis {
        Axis::X => (region.x0, region.x1, (region.y0, region.y1)),
        Axis::Y => (region.y0, region.y1, (region.x0, region.x1)),
    };
    let centre = position_px.round() as i64;
    let first = (centre - i64::from(radius_px) - 1).max(i64::from(lo) + 1) as u32;
    let last = (centre + i64::from(radius_px) + 1).min(i64::from(hi) - 1) as u32;
    if first > last {
        return position_px;
    }
    let energy: Vec<f64> = (first..=last)
        .map(|b| {
            let mut sum = 0i64;
            for t in (along.0..along.1).step_by(stride.max(1) as usize) {
                let d = match axis {
                    Axis::X => image.at(b, t) - image.at(b - 1, t),
                    Axis::Y => image.at(t, b) - image.at(t, b - 1),
                };
                sum += i64::from(d.abs());
            }
            sum as f64
        })
        .collect();
    let smooth: Vec<f64> = (1..energy.len().saturating_sub(1))
        .map(|i| energy[i - 1] + 2.0 * energy[i] + energy[i + 1])
        .collect();
    let strongest = smooth.iter().copied().fold(0.0, f64::max);
    if strongest <= 0.0 {
        return position_px;
    }
    // smooth[k] belongs to boundary first + 1 + k; pad so `outermost` sees every candidate.
    let mut padded = Vec::with_capacity(smooth.len() + 2);
    padded.push(0.0);
    padded.extend_from_slice(&smooth);
    padded.push(0.0);
    let k_max = (1..padded.len() - 1).max_by(|&a, &b| padded[a].total_cmp(&padded[b]));
    let Some(k) = k_max else { return position_px };
    let k = crate::evidence::outermost(&padded, k, step, padded.len());
    f64::from(first) + k as f64
}
