//! `build`: a photo becomes a modeled facade document. Split lines give floors and tiles,
//! element detection finds the windows and doors, and each element becomes its own leaf:
//! windows recessed with the glass material, doors recessed and plain, optional sills
//! protruding under the windows. Same-size windows are grouped so one edit applies to all.

use std::time::Instant;

use facade_core::{Axis, Facade, PhotoRef, ShapeId};

use crate::elements::{ElementParams, Elements, detect_elements_rgb};
use crate::model::{Modeled, model};
use crate::{LumaRef, SplitError};

/// How the document's metres per pixel are chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// From the median storey pitch of the detected window rows, taken as this many metres
    /// (the default, 3.2 m); [`Facade::DEFAULT_METRES_PER_PX`] when fewer than two rows.
    StoreyM(f64),
    /// The photo's width is this many metres.
    WidthM(f64),
    /// A given metres per photo pixel.
    MetresPerPx(f64),
}

/// Where the scale came from, for the log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ScaleSource {
    /// The median storey pitch (in photo pixels) taken as the given metres.
    StoreyPitch { pitch_px: f64, storey_m: f64 },
    /// Fewer than two window rows: the default scale.
    Default,
    /// The user's width or metres per pixel.
    Given,
}

/// Settings of [`build`]. Every default is a named constant.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildOptions {
    pub elements: ElementParams,
    /// How far windows sit back from the wall, metres (default 0.25, range 0..=5).
    pub window_recess_m: f64,
    /// How far doors sit back from the wall, metres (default 0.15, range 0..=5).
    pub door_recess_m: f64,
    /// Add a sill ledge under each window (default false).
    pub sills: bool,
    /// How far sills protrude, metres (default 0.08, range 0..=2).
    pub sill_depth_m: f64,
    /// Sill height as a share of its window's height (default 0.08, range 0..=0.5).
    pub sill_height_frac: f64,
    pub scale: Scale,
}

impl BuildOptions {
    pub const DEFAULT_WINDOW_RECESS_M: f64 = 0.25;
    pub const DEFAULT_DOOR_RECESS_M: f64 = 0.15;
    pub const DEFAULT_SILL_DEPTH_M: f64 = 0.08;
    pub const DEFAULT_SILL_HEIGHT_FRAC: f64 = 0.08;
    pub const DEFAULT_STOREY_M: f64 = 3.2;
}

impl Default for BuildOptions {
    fn default() -> Self {
        Self {
            elements: ElementParams::default(),
            window_recess_m: Self::DEFAULT_WINDOW_RECESS_M,
            door_recess_m: Self::DEFAULT_DOOR_RECESS_M,
            sills: false,
            sill_depth_m: Self::DEFAULT_SILL_DEPTH_M,
            sill_height_frac: Self::DEFAULT_SILL_HEIGHT_FRAC,
            scale: Scale::StoreyM(Self::DEFAULT_STOREY_M),
        }
    }
}

/// Milliseconds spent in each stage of [`build`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BuildTimings {
    /// Element detection: working image, contrast, split lines and tiles, consensus.
    pub detect_ms: f64,
    /// Building the shape tree, depths, materials and groups.
    pub model_ms: f64,
}

/// What [`build`] made.
#[derive(Clone, Debug)]
pub struct Built {
    pub doc: Facade,
    /// The elements as modeled (boxes in photo pixels, as the leaves hold them).
    pub windows: Vec<[f64; 4]>,
    pub doors: Vec<[f64; 4]>,
    pub elements: Elements,
    pub scale: ScaleSource,
    pub timings: BuildTimings,
}

impl Built {
    /// The root's horizontal split lines (photo y).
    pub fn splits_y(&self) -> Vec<f64> {
        let root = self.doc.tree().root();
        self.doc.tree().split_lines(root).unwrap_or_default()
    }

    /// The vertical lines of the window grid (photo x): the x split lines of the floors,
    /// clustered, that at least two floors share (single-floor facades: all of them).
    pub fn splits_x(&self) -> Vec<f64> {
        let tree = self.doc.tree();
        let root = tree.root();
        let floors: Vec<ShapeId> = tree
            .get(root)
            .map(|s| s.children().to_vec())
            .unwrap_or_default();
        let mut lines: Vec<f64> = Vec::new();
        let mut with_lines = 0;
        for f in floors {
            if tree.get(f).and_then(|s| s.split_axis()) == Some(Axis::X) {
                let l = tree.split_lines(f).unwrap_or_default();
                with_lines += usize::from(!l.is_empty());
                lines.extend(l);
            }
        }
        let support = if with_lines >= 2 { 2 } else { 1 };
        let tolerance = (0.01 * f64::from(self.doc.photo().width_px)).max(3.0);
        cluster(&mut lines, tolerance, support)
    }
}

/// Greedy 1-D clustering: centres of runs of sorted values closer than `tolerance` with at
/// least `support` members.
fn cluster(values: &mut [f64], tolerance: f64, support: usize) -> Vec<f64> {
    values.sort_by(f64::total_cmp);
    let mut out = Vec::new();
    let mut group: Vec<f64> = Vec::new();
    for &v in values.iter() {
        if group.last().is_some_and(|&l| v - l > tolerance) {
            if group.len() >= support {
                out.push(group.iter().sum::<f64>() / group.len() as f64);
            }
            group.clear();
        }
        group.push(v);
    }
    if group.len() >= support {
        out.push(group.iter().sum::<f64>() / group.len() as f64);
    }
    out
}

/// Builds a modeled document over `photo`, whose pixels `image` holds.
pub fn build(
    image: LumaRef<'_>,
    photo: PhotoRef,
    options: &BuildOptions,
) -> Result<Built, SplitError> {
    build_rgb(image, None, photo, options)
}

/// [`build`] with the photo's 8-bit RGB samples for the colour features (see
/// [`crate::detect_elements_rgb`]).
pub fn build_rgb(
    image: LumaRef<'_>,
    rgb: Option<&[u8]>,
    photo: PhotoRef,
    options: &BuildOptions,
) -> Result<Built, SplitError> {
    if image.width_px() < 2 || image.height_px() < 2 {
        return Err(SplitError::TooSmall {
            width_px: image.width_px(),
            height_px: image.height_px(),
        });
    }
    let start = Instant::now();
    let elements = detect_elements_rgb(image, rgb, &options.elements)?;
    let detect_ms = start.elapsed().as_secs_f64() * 1e3;
    let start = Instant::now();
    let (metres_per_px, scale) = choose_scale(&elements, f64::from(photo.width_px), options.scale);
    let mut doc = Facade::new(photo, metres_per_px)?;
    let Modeled { windows, doors } = model(&mut doc, &elements, options)?;
    let model_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(Built {
        doc,
        windows,
        doors,
        elements,
        scale,
        timings: BuildTimings {
            detect_ms,
            model_ms,
        },
    })
}

/// The scale a build gives a photo `width_px` wide whose elements are `elements`: the one
/// asked for, or the storey pitch of the window rows taken as the given storey height (the
/// default when there are fewer than two rows). The editor's Auto model uses it too.
pub fn choose_scale(elements: &Elements, width_px: f64, scale: Scale) -> (f64, ScaleSource) {
    let bounded = |m: f64| m.clamp(1e-6, 1e3);
    match scale {
        Scale::WidthM(w) => (bounded(w / width_px.max(1.0)), ScaleSource::Given),
        Scale::MetresPerPx(m) => (bounded(m), ScaleSource::Given),
        Scale::StoreyM(storey_m) => match elements.floor_pitch_px {
            Some(pitch_px) if pitch_px >= 1.0 => (
                bounded(storey_m / pitch_px),
                ScaleSource::StoreyPitch { pitch_px, storey_m },
            ),
            _ => (Facade::DEFAULT_METRES_PER_PX, ScaleSource::Default),
        },
    }
}
