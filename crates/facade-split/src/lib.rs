//! facade-split: gradient-projection split detection on luminance images.
//!
//! # Method
//!
//! 1. **Working scale** ([`Params::max_work_px`], default 256): the region is box-downsampled,
//!    streaming, by an integer factor so its longer side is at most 256 px. This is the gradient
//!    scale: brick courses, tiles and JPEG noise average away, window frames stay. It is also
//!    what makes a 20,000 x 20,000 photo cheap: only one row of `u64` sums is held.
//! 2. **Oriented projection** (`profile.rs`): per working pixel, forward differences `dx`, `dy`;
//!    the horizontal-line profile at `y` sums `max(0, |dy| - |dx|)` along the row, so vertical
//!    edges and isotropic texture count against a horizontal line (Müller et al. 2007; Lee &
//!    Nevatia 2004). Vertical lines likewise. Profiles are kept per band (8 bands across), each
//!    normalised by its own mean, so a shadowed part of the facade counts as much as a sunlit one
//!    and brightness scale/offset changes nothing.
//! 3. **Window structure** (`evidence.rs`): windows have a top and a bottom edge with frames,
//!    mullions and reveals (vertical edges) only *between* them. The edge evidence is multiplied
//!    by the step of that cross energy across the line ([`Params::step_frac`], windows of 3 % of
//!    the extent). Ledges, cornices and brick courses have an edge but no step and fade.
//! 4. **Peaks**: Gaussian smoothing (sigma 0.6 % of the extent), local maxima with prominence
//!    measured within the minimum spacing (2.5 % of the extent), a threshold of 0.6 x the
//!    profile mean (contrast-adaptive) plus an absolute floor on the step (0.2 mean cross
//!    energies, which rejects pure noise), then greedy non-maximum suppression.
//! 5. **Refinement** (`refine.rs`): each line moves to the strongest source-resolution edge
//!    within half a working pixel.
//!
//! All constants are fractions of the region size; the five in [`Params`] come from one coarse
//! sweep on the CMP development set (see `examples/split_bench`). Mean F1 there (120 photos,
//! `shared/eval/split_eval.py`): 0.665 (x 0.70, y 0.63); a plain Sobel projection scores 0.505.
//!
//! # Entry points
//!
//! [`load_luma`] / [`decode_luma`] (typed errors, size limits before allocation),
//! [`detect_axis`] (one axis of one region: the editor's split-x / split-y),
//! [`detect_region`], [`top_level_splits`], [`subdivide`] (floors, then tiles, optionally
//! [`groups`]), [`synth`], a procedural facade generator with exact ground truth, and [`tiles`],
//! the pixels behind the rules (texture signatures, the photo of a resized facade).

pub mod build;
mod detect;
pub mod elements;
mod error;
mod evidence;
pub mod groups;
mod load;
mod luma;
mod model;
pub use model::{LeafModel, model_leaves};
mod params;
mod peaks;
mod profile;
pub mod rectify;
mod refine;
mod simd;
pub mod subdivide;
pub mod synth;
mod synth_paint;
pub mod tiles;
mod work;

pub use build::{
    BuildOptions, BuildTimings, Built, Scale, ScaleSource, build, build_rgb, choose_scale,
};
pub use detect::{AxisSplits, Profile, RegionSplits, Split, detect_axis, detect_region};
pub use elements::{
    Element, ElementKind, ElementParams, ElementTimings, Elements, detect_elements,
    detect_elements_rgb,
};
pub use error::SplitError;
pub use load::{LoadLimits, decode_luma, decode_photo, load_luma, luma_of, luma_of_rgb8};
pub use luma::{Luma, LumaRef, Region, Samples, SamplesRef};
pub use params::Params;
pub use subdivide::{SubdivideOptions, subdivide};

/// The top-level split lines of a whole image (what `facade split --json` prints).
pub fn top_level_splits(image: LumaRef<'_>, params: &Params) -> Result<RegionSplits, SplitError> {
    let region = Region::new(0, 0, image.width_px(), image.height_px());
    detect_region(image, region, params)
}
