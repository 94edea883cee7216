//! Tuning constants of the detector, all dimensionless or in named units.
//!
//! The defaults come from one coarse grid sweep on the 120-photo CMP development set (see the
//! crate docs); every value is a fraction of the region size, so nothing depends on the photo's
//! pixel count.

/// Detector settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Working resolution, the gradient scale: the region's longer side is box-downsampled by an
    /// integer factor to at most this many pixels (default 256, range >= 8). Differences are
    /// taken at this scale, so brick courses, tiles and JPEG noise finer than about 1/250 of the
    /// facade average away while window frames remain. Ignored when `factor` is set.
    pub max_work_px: u32,
    /// Fixed downsampling factor (source pixels per working pixel, >= 1), overriding
    /// `max_work_px`. `Some(1)` works at full resolution.
    pub factor: Option<u32>,
    /// Profile smoothing: Gaussian sigma as a fraction of the region's extent along the axis
    /// (default 0.006: 6 px on a 1000 px photo).
    pub sigma_frac: f64,
    /// Smallest smoothing sigma in working pixels (default 0.7).
    pub min_sigma_work_px: f64,
    /// Minimum distance between two split lines as a fraction of the region's extent
    /// (default 0.025), never under 2 working pixels. Also the window in which a peak's
    /// prominence is measured.
    pub spacing_frac: f64,
    /// Window structure: the edge evidence is weighted by the step of the cross energy between
    /// windows of this fraction of the extent on either side (default 0.03, a little under the
    /// height of a typical window). 0 turns the weighting off (plain oriented projection).
    pub step_frac: f64,
    /// A line needs a prominence of at least this many times the evidence profile's mean
    /// (default 0.6). The mean adapts the threshold to the photo's contrast and clutter.
    pub threshold: f64,
    /// Significance floor of the window-structure step, in units of the mean cross energy
    /// (default 0.2): pure noise stays within a few percent, a window row steps by about 1. It
    /// makes the threshold absolute where the relative one alone would pick noise peaks.
    pub min_step: f64,
    /// Move each line to the outermost strong edge nearby (a window's frame rather than its
    /// glass edge; see `evidence::outermost`), within half the minimum spacing (default false:
    /// on the CMP set it lowers F1 from 0.666 to 0.595, sills and lintels being outermost).
    pub outer_edges: bool,
    /// Refine each line at source resolution when working below it (default true).
    pub refine: bool,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            max_work_px: 256,
            factor: None,
            sigma_frac: 0.006,
            min_sigma_work_px: 0.7,
            spacing_frac: 0.025,
            step_frac: 0.03,
            threshold: 0.6,
            min_step: 0.2,
            outer_edges: false,
            refine: true,
        }
    }
}
