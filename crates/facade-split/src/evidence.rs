//! Line evidence of one axis, from its band profiles.
//!
//! 1. Edge evidence: each band's oriented energy divided by that band's mean (contrast and
//!    lighting differences across the region cancel), averaged over bands, Gaussian-smoothed.
//! 2. Window structure: multiplied by the *step* of the cross energy (see [`step`]). A window
//!    row has a horizontal edge at its top and bottom **and** vertical edges only between them;
//!    a ledge, a cornice or a course of bricks has the first but not the second, so the product
//!    keeps window boundaries and drops most wall lines (and likewise for window columns).
//!
//! The result is in units of its own mean, which makes thresholds contrast-independent.

use crate::Params;
use crate::peaks;
use crate::profile::BandProfiles;

/// Evidence of one axis, one value per split position.
pub struct Evidence {
    /// The smoothed, structure-weighted line evidence peaks are taken from.
    pub value: Vec<f64>,
    /// The edge evidence alone, smoothed only by the minimum sigma: it separates a window's
    /// frame edge from its glass edge where `value` merges them.
    pub edge: Vec<f64>,
    /// Signed cross-energy step: > 0 where a window starts (more cross energy after the
    /// position), < 0 where one ends.
    pub step: Vec<f64>,
}

/// The evidence of one axis.
pub fn evidence(bands: &BandProfiles, params: &Params) -> Evidence {
    let n = bands.positions();
    let mut e = vec![0.0; n];
    for band in &bands.energy {
        let total: f64 = band.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            continue;
        }
        let scale = n as f64 / total / bands.bands() as f64;
        for (o, v) in e.iter_mut().zip(band) {
            *o += v * scale;
        }
    }
    let n_work = n.saturating_sub(1) as f64;
    let sigma = (params.sigma_frac * n_work).max(params.min_sigma_work_px);
    let mut value = peaks::gaussian(&e, sigma);
    let half = ((params.step_frac * n_work).round() as usize).max(2);
    let step = step(&bands.cross, half);
    if params.step_frac > 0.0 {
        for (s, d) in value.iter_mut().zip(&step) {
            *s *= d.abs();
        }
    }
    Evidence {
        value,
        edge: peaks::gaussian(&e, params.min_sigma_work_px),
        step,
    }
}

/// The outermost strong edge near peak `index`: a window's boundary is the first edge met
/// coming from the wall (its frame), not the often stronger glass edge just inside. Looks up
/// to `radius` samples outwards (against the direction of `step`) for local maxima of `edge`
/// of at least [`OUTER_EDGE_FRACTION`] of the strongest in reach, and returns the farthest.
pub fn outermost(edge: &[f64], index: usize, step: f64, radius: usize) -> usize {
    let n = edge.len();
    let range: Vec<usize> = if step > 0.0 {
        (index.saturating_sub(radius).max(1)..=index).collect()
    } else {
        (index..=(index + radius).min(n.saturating_sub(2)))
            .rev()
            .collect()
    };
    let strongest = range.iter().map(|&i| edge[i]).fold(0.0, f64::max);
    range
        .into_iter()
        .find(|&i| {
            let local_max = i > 0 && i + 1 < n && edge[i] >= edge[i - 1] && edge[i] >= edge[i + 1];
            local_max && edge[i] >= OUTER_EDGE_FRACTION * strongest
        })
        .unwrap_or(index)
}

/// A frame edge counts when at least half as strong as the strongest edge near the line.
pub const OUTER_EDGE_FRACTION: f64 = 0.5;

/// How the cross energy changes at each position: `mean(cross[i..i + half]) -
/// mean(cross[i - half..i])` in units of the mean cross energy (windows shortened at the
/// borders; 0 at the borders themselves).
pub fn step(cross: &[f64], half: usize) -> Vec<f64> {
    let n = cross.len();
    let mean = cross.iter().sum::<f64>() / n.max(1) as f64;
    if !(mean > 0.0 && mean.is_finite()) {
        return vec![0.0; n];
    }
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for &c in cross {
        prefix.push(prefix.last().copied().unwrap_or(0.0) + c);
    }
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half).min(n));
            if a == i || b == i {
                return 0.0;
            }
            let before = (prefix[i] - prefix[a]) / (i - a) as f64;
            let after = (prefix[b] - prefix[i]) / (b - i) as f64;
            (after - before) / mean
        })
        .collect()
}
