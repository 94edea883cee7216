//! Split detection in one region: profiles -> line evidence -> peaks -> split lines.

use facade_core::Axis;

use crate::evidence::{evidence, outermost};
use crate::peaks::{self, Peak};
use crate::profile::{BandProfiles, ProfileAccumulator};
use crate::refine::{Line, refine};
use crate::work::{WorkGrid, for_each_work_row};
use crate::{LumaRef, Params, Region, SplitError};

/// One detected split line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Split {
    /// Position in photo pixels: an x for [`Axis::X`] (a vertical line), a y for [`Axis::Y`].
    pub position_px: f64,
    /// Prominence of the line evidence in units of the evidence profile's mean (>= the
    /// threshold); larger is stronger.
    pub strength: f64,
}

/// The line-evidence profile of one axis, for drawing: `values[i]` belongs to photo position
/// `start_px + i * step_px`. Values are in units of the profile's mean (dimensionless, >= 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    pub start_px: f64,
    pub step_px: f64,
    pub values: Vec<f32>,
}

/// Splits of one axis of one region.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisSplits {
    pub axis: Axis,
    /// Interior split lines sorted by position, strictly inside the region.
    pub splits: Vec<Split>,
    pub profile: Profile,
}

impl AxisSplits {
    /// The positions alone, in photo pixels.
    pub fn positions_px(&self) -> Vec<f64> {
        self.splits.iter().map(|s| s.position_px).collect()
    }
}

/// Splits of both axes of one region.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionSplits {
    pub x: AxisSplits,
    pub y: AxisSplits,
}

/// Band profiles of both axes of `region` at the working resolution chosen by `params`.
pub(crate) fn region_profiles(
    image: LumaRef<'_>,
    region: Region,
    params: &Params,
) -> Result<(WorkGrid, BandProfiles, BandProfiles), SplitError> {
    region.check(image.width_px, image.height_px)?;
    let factor = params
        .factor
        .unwrap_or_else(|| WorkGrid::factor_for(region, params.max_work_px));
    let grid = WorkGrid::new(region, factor);
    let mut acc = ProfileAccumulator::new(grid.width, grid.height);
    for_each_work_row(image, &grid, |_, row| acc.push_row(row));
    Ok((grid, acc.x, acc.y))
}

/// Detects the split lines of both axes of `region` (one pass over the pixels).
pub fn detect_region(
    image: LumaRef<'_>,
    region: Region,
    params: &Params,
) -> Result<RegionSplits, SplitError> {
    let (grid, px, py) = region_profiles(image, region, params)?;
    Ok(RegionSplits {
        x: axis_splits(image, &grid, Axis::X, &px, params),
        y: axis_splits(image, &grid, Axis::Y, &py, params),
    })
}

/// Detects the split lines of one axis of `region`: what the editor's split-x / split-y runs.
pub fn detect_axis(
    image: LumaRef<'_>,
    region: Region,
    axis: Axis,
    params: &Params,
) -> Result<AxisSplits, SplitError> {
    let (grid, px, py) = region_profiles(image, region, params)?;
    let bands = match axis {
        Axis::X => &px,
        Axis::Y => &py,
    };
    Ok(axis_splits(image, &grid, axis, bands, params))
}

/// Evidence -> peaks -> photo-pixel split lines of one axis.
fn axis_splits(
    image: LumaRef<'_>,
    grid: &WorkGrid,
    axis: Axis,
    bands: &BandProfiles,
    params: &Params,
) -> AxisSplits {
    let ev = evidence(bands, params);
    let e = &ev.value;
    let n_work = e.len().saturating_sub(1) as f64;
    let spacing = (params.spacing_frac * n_work).max(2.0);
    let significant =
        |p: &Peak| params.step_frac <= 0.0 || ev.step[p.index].abs() >= params.min_step;
    let found: Vec<Peak> = select(e, spacing, params.threshold)
        .into_iter()
        .filter(significant)
        .collect();
    let outer_radius = (spacing / 2.0).round() as usize;
    let region = grid.region;
    let (lo, hi) = match axis {
        Axis::X => (region.x0, region.x1),
        Axis::Y => (region.y0, region.y1),
    };
    let factor = f64::from(grid.factor);
    let (lo_px, hi_px) = (f64::from(lo), f64::from(hi));
    let lines: Vec<Line> = found
        .iter()
        .map(|p| {
            let step = ev.step[p.index];
            let mut position = p.position;
            if params.outer_edges {
                let q = outermost(&ev.edge, p.index, step, outer_radius);
                if q != p.index {
                    position = q as f64;
                }
            }
            Line {
                position_px: lo_px + position * factor,
                step,
            }
        })
        .collect();
    let positions = if params.refine && grid.factor > 1 {
        let stride = (grid.factor / 4).max(1);
        let radius = grid.factor.div_ceil(2);
        refine(image, region, axis, &lines, radius, stride)
    } else {
        lines.iter().map(|l| l.position_px).collect()
    };
    let mut splits: Vec<Split> = found
        .iter()
        .zip(positions)
        .map(|(p, position_px)| Split {
            position_px,
            strength: p.prominence / mean(e),
        })
        .filter(|s| s.position_px > lo_px && s.position_px < hi_px)
        .collect();
    splits.dedup_by(|a, b| (a.position_px - b.position_px).abs() < 1.0);
    let profile = Profile {
        start_px: lo_px,
        step_px: factor,
        values: e.iter().map(|&v| v as f32).collect(),
    };
    AxisSplits {
        axis,
        splits,
        profile,
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Peaks whose prominence is at least `threshold` times the profile mean, thinned to
/// `spacing` samples apart (strongest first).
fn select(e: &[f64], spacing: f64, threshold: f64) -> Vec<Peak> {
    let m = mean(e);
    if !(m > 0.0 && m.is_finite()) {
        return Vec::new();
    }
    let window = (spacing.ceil() as usize).max(2);
    let cands: Vec<Peak> = peaks::peaks(e, window)
        .into_iter()
        .filter(|p| p.prominence >= threshold * m)
        .collect();
    peaks::suppress(cands, spacing, |p| p.prominence)
}
