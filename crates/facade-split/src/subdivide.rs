//! Automatic subdivision of a whole photo into a facade-core shape tree.
//!
//! Order: floors first, then tiles. The whole photo is split along Y at its top-level lines
//! (window tops and bottoms, so window rows and the wall bands between them become separate
//! strips); each strip is then split along X by detecting in that strip alone. Floors first works
//! better than columns first because facades are built floor by floor: the ground floor's doors
//! and shop windows rarely line up with the windows above, while within one floor they do.

use facade_core::{Axis, Facade, PhotoRef, ShapeId};

use crate::{LumaRef, Params, Region, SplitError, detect_axis, groups};

/// What [`subdivide`] builds.
#[derive(Clone, Debug, PartialEq)]
pub struct SubdivideOptions {
    pub params: Params,
    /// Also propose groups of similar tiles (see [`groups::propose_groups`]).
    pub groups: bool,
}

impl Default for SubdivideOptions {
    fn default() -> Self {
        Self {
            params: Params::default(),
            groups: true,
        }
    }
}

/// A document over `photo` (whose pixels `image` holds) with the photo split into floors and
/// tiles, and optionally groups of similar tiles.
pub fn subdivide(
    image: LumaRef<'_>,
    photo: PhotoRef,
    metres_per_px: f64,
    options: &SubdivideOptions,
) -> Result<Facade, SplitError> {
    let mut doc = Facade::new(photo, metres_per_px)?;
    let root = doc.tree().root();
    // The floors' and tiles' splits and the groups, checked as one edit.
    doc.batch(|doc| {
        subdivide_leaf(doc, root, image, &options.params)?;
        if options.groups {
            for (i, members) in groups::propose_groups(image, doc).iter().enumerate() {
                doc.create_group(members, &format!("similar tiles {}", i + 1))?;
            }
        }
        Ok::<_, SplitError>(())
    })?;
    Ok(doc)
}

/// Splits leaf `id` into floors (the horizontal lines detected in its region) and each floor
/// into tiles (the vertical lines detected in that floor alone); the rest of `doc` is kept.
/// Returns the floors (`[id]` when no line was found).
pub fn subdivide_leaf(
    doc: &mut Facade,
    id: ShapeId,
    image: LumaRef<'_>,
    params: &Params,
) -> Result<Vec<ShapeId>, SplitError> {
    let region = shape_region(doc, id, image);
    let ys = detect_axis(image, region, Axis::Y, params)?;
    let floors = split_leaf(doc, id, Axis::Y, &ys.positions_px())?;
    for &floor in &floors {
        let region = shape_region(doc, floor, image);
        if region.width_px() < 2 || region.height_px() < 2 {
            continue;
        }
        let xs = detect_axis(image, region, Axis::X, params)?;
        split_leaf(doc, floor, Axis::X, &xs.positions_px())?;
    }
    Ok(floors)
}

/// The pixel region of shape `id`.
pub fn shape_region(doc: &Facade, id: ShapeId, image: LumaRef<'_>) -> Region {
    let rect = doc.tree().get(id).map(|s| s.rect);
    rect.map_or(Region::new(0, 0, 0, 0), |r| {
        Region::from_rect(r, image.width_px(), image.height_px())
    })
}

/// Splits leaf `id` at `positions_px` (after dropping those that would leave a part under the
/// document's minimum size); returns the children, or `[id]` when nothing is left to split at.
pub fn split_leaf(
    doc: &mut Facade,
    id: ShapeId,
    axis: Axis,
    positions_px: &[f64],
) -> Result<Vec<ShapeId>, SplitError> {
    let Some(rect) = doc.tree().get(id).map(|s| s.rect) else {
        return Ok(vec![id]);
    };
    let (start, end) = rect.range(axis);
    let kept = spaced(positions_px, start, end, doc.min_shape_px());
    if kept.is_empty() {
        return Ok(vec![id]);
    }
    Ok(doc.split(id, axis, &kept)?)
}

/// Sorted positions, each at least `min` from the previous one kept and from both ends.
pub fn spaced(positions: &[f64], start: f64, end: f64, min: f64) -> Vec<f64> {
    let mut sorted: Vec<f64> = positions
        .iter()
        .copied()
        .filter(|p| p.is_finite())
        .collect();
    sorted.sort_by(f64::total_cmp);
    let mut kept: Vec<f64> = Vec::new();
    for p in sorted {
        let prev = kept.last().copied().unwrap_or(start);
        if p - prev >= min && end - p >= min {
            kept.push(p);
        }
    }
    kept
}
