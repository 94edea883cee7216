//! Modeling: detected elements become leaves of the shape tree. The photo is cut recursively,
//! guillotine style: a region whose elements fall into groups separated by horizontal gaps is
//! split along y at each group's top and bottom (floors and the wall bands between them), one
//! whose groups are separated by vertical gaps along x (the elements of a floor and the piers
//! between them), until a region holds one element, which is cut out of its wall. Windows are
//! recessed with the glass material, doors recessed and plain, sills protrude under windows,
//! and same-size windows are grouped.

use facade_core::{Axis, Facade, Material, ShapeId};

use crate::elements::{ElementKind, Elements};
use crate::subdivide::split_leaf;
use crate::{BuildOptions, SplitError};

type BoxPx = [f64; 4];

/// The window and door boxes as modeled, in photo pixels.
pub(crate) struct Modeled {
    pub windows: Vec<BoxPx>,
    pub doors: Vec<BoxPx>,
}

/// Leaves made for elements: (leaf, kind, modeled box).
type Made = Vec<(ShapeId, ElementKind, BoxPx)>;

/// Splits the document around the elements and sets their attributes.
pub(crate) fn model(
    doc: &mut Facade,
    elements: &Elements,
    options: &BuildOptions,
) -> Result<Modeled, SplitError> {
    let root = doc.tree().root();
    // Hundreds of edits, checked as one (each check reads the whole document).
    doc.batch(|doc| {
        let mut made: Made = Vec::new();
        partition(doc, root, non_overlapping(elements, None), &mut made)?;
        finish(doc, &made, options)
    })
}

/// What [`model_leaves`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct LeafModel {
    pub doc: Facade,
    pub windows: usize,
    pub doors: usize,
    /// Leaves that were left alone because they were already edited (a depth, a material
    /// other than plain, or a group).
    pub skipped_edited: usize,
}

/// Models the given leaves of `doc` with `elements` detected on the whole photo (so the
/// facade's repetition informs every leaf): each untouched leaf (depth 0, plain, in no group)
/// is cut around the elements whose centre it holds; every other shape, group, material and
/// setting is kept. Returns the new document; `doc` is unchanged.
pub fn model_leaves(
    doc: &Facade,
    elements: &Elements,
    leaves: &[ShapeId],
    options: &BuildOptions,
) -> Result<LeafModel, SplitError> {
    let mut new = doc.clone();
    let mut skipped_edited = 0;
    let modeled = new.batch(|new| {
        let mut made: Made = Vec::new();
        for &leaf in leaves {
            let Some(shape) = new.tree().get(leaf) else {
                continue;
            };
            let Some(attrs) = shape.leaf() else {
                continue;
            };
            let untouched = !attrs.is_edited() && new.group_of(leaf).is_none();
            if !untouched {
                skipped_edited += 1;
                continue;
            }
            let r = shape.rect;
            let boxes = non_overlapping(elements, Some([r.x0, r.y0, r.x1, r.y1]));
            partition(new, leaf, boxes, &mut made)?;
        }
        finish(new, &made, options)
    })?;
    Ok(LeafModel {
        doc: new,
        windows: modeled.windows.len(),
        doors: modeled.doors.len(),
        skipped_edited,
    })
}

/// The elements (those whose centre lies in `within`, clipped to it) with any that
/// intersects an earlier one dropped.
fn non_overlapping(elements: &Elements, within: Option<BoxPx>) -> Vec<(BoxPx, ElementKind)> {
    let mut boxes: Vec<(BoxPx, ElementKind)> = Vec::new();
    for e in &elements.elements {
        let mut b = e.rect_px;
        if let Some(w) = within {
            let (cx, cy) = ((b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0);
            if !(w[0] <= cx && cx < w[2] && w[1] <= cy && cy < w[3]) {
                continue;
            }
            b = [
                b[0].max(w[0]),
                b[1].max(w[1]),
                b[2].min(w[2]),
                b[3].min(w[3]),
            ];
        }
        if boxes.iter().all(|(o, _)| !intersects(o, &b)) {
            boxes.push((b, e.kind));
        }
    }
    boxes
}

/// Depths, materials, sills and same-size groups of the element leaves made.
fn finish(doc: &mut Facade, made: &Made, options: &BuildOptions) -> Result<Modeled, SplitError> {
    let (windows, doors): (Made, Made) = made.iter().partition(|m| m.1 == ElementKind::Window);
    let ids = |v: &Made| -> Vec<ShapeId> { v.iter().map(|m| m.0).collect() };
    let boxes = |v: &Made| -> Vec<BoxPx> { v.iter().map(|m| m.2).collect() };
    if !windows.is_empty() {
        doc.set_depth(&ids(&windows), -options.window_recess_m)?;
        doc.set_material(&ids(&windows), Material::GLASS)?;
    }
    if !doors.is_empty() {
        doc.set_depth(&ids(&doors), -options.door_recess_m)?;
    }
    if options.sills {
        let sills = add_sills(doc, &boxes(&windows), options.sill_height_frac)?;
        if !sills.is_empty() {
            doc.set_depth(&sills, options.sill_depth_m)?;
        }
    }
    let sizes: Vec<(ShapeId, f64, f64)> = windows
        .iter()
        .map(|m| (m.0, m.2[2] - m.2[0], m.2[3] - m.2[1]))
        .collect();
    let first_group = doc.groups().len();
    for (i, members) in same_size_groups(&sizes).iter().enumerate() {
        doc.create_group(members, &format!("windows {}", first_group + i + 1))?;
    }
    Ok(Modeled {
        windows: boxes(&windows),
        doors: boxes(&doors),
    })
}

fn intersects(a: &BoxPx, b: &BoxPx) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// The extent of a box along an axis.
fn range(b: &BoxPx, axis: Axis) -> (f64, f64) {
    match axis {
        Axis::X => (b[0], b[2]),
        Axis::Y => (b[1], b[3]),
    }
}

/// Groups of boxes separated along `axis` by gaps (no box spans a gap), in order.
fn separated(boxes: &[(BoxPx, ElementKind)], axis: Axis) -> Vec<Vec<(BoxPx, ElementKind)>> {
    let mut sorted = boxes.to_vec();
    sorted.sort_by(|a, b| range(&a.0, axis).0.total_cmp(&range(&b.0, axis).0));
    let mut groups: Vec<Vec<(BoxPx, ElementKind)>> = Vec::new();
    let mut end = f64::NEG_INFINITY;
    for b in sorted {
        let (lo, hi) = range(&b.0, axis);
        match groups.last_mut() {
            Some(g) if lo < end => g.push(b),
            _ => groups.push(vec![b]),
        }
        end = end.max(hi);
    }
    groups
}

/// Cuts leaf `id` so each box in it becomes a leaf of its own (see the module docs).
fn partition(
    doc: &mut Facade,
    id: ShapeId,
    boxes: Vec<(BoxPx, ElementKind)>,
    made: &mut Made,
) -> Result<(), SplitError> {
    if boxes.is_empty() || !doc.tree().get(id).is_some_and(|s| s.is_leaf()) {
        return Ok(());
    }
    if boxes.len() == 1 {
        return cut_out(doc, id, boxes[0], made);
    }
    for axis in [Axis::Y, Axis::X] {
        let groups = separated(&boxes, axis);
        if groups.len() < 2 {
            continue;
        }
        let extent = |g: &[(BoxPx, ElementKind)]| {
            g.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), b| {
                    let (a, z) = range(&b.0, axis);
                    (lo.min(a), hi.max(z))
                })
        };
        let cuts: Vec<f64> = groups
            .iter()
            .flat_map(|g| {
                let (lo, hi) = extent(g);
                [lo, hi]
            })
            .collect();
        let children = split_leaf(doc, id, axis, &cuts)?;
        if children.len() < 2 {
            continue;
        }
        // Each child takes the boxes whose centre it holds.
        for child in children {
            let inside: Vec<(BoxPx, ElementKind)> = boxes
                .iter()
                .copied()
                .filter(|b| {
                    let (lo, hi) = range(&b.0, axis);
                    holds(doc, child, axis, (lo + hi) / 2.0)
                })
                .collect();
            partition(doc, child, inside, made)?;
        }
        return Ok(());
    }
    // No guillotine cut separates these boxes (a pinwheel): keep the largest.
    match boxes
        .iter()
        .copied()
        .max_by(|a, b| area(&a.0).total_cmp(&area(&b.0)))
    {
        Some(largest) => cut_out(doc, id, largest, made),
        None => Ok(()),
    }
}

fn area(b: &BoxPx) -> f64 {
    (b[2] - b[0]) * (b[3] - b[1])
}

/// Shape `id`'s extent along `axis` holds `v` (start inclusive, end exclusive).
fn holds(doc: &Facade, id: ShapeId, axis: Axis, v: f64) -> bool {
    doc.tree().get(id).is_some_and(|s| {
        let (a, z) = s.rect.range(axis);
        a <= v && v < z
    })
}

/// The one of `children` whose extent along `axis` holds `v`.
fn child_holding(doc: &Facade, children: &[ShapeId], axis: Axis, v: f64) -> Option<ShapeId> {
    children.iter().copied().find(|&c| holds(doc, c, axis, v))
}

/// Cuts box `b` out of leaf `id` (along y, then x) and records its leaf.
fn cut_out(
    doc: &mut Facade,
    id: ShapeId,
    (b, kind): (BoxPx, ElementKind),
    made: &mut Made,
) -> Result<(), SplitError> {
    if !doc.tree().get(id).is_some_and(|s| s.is_leaf()) {
        return Ok(());
    }
    let rows = split_leaf(doc, id, Axis::Y, &[b[1], b[3]])?;
    let Some(row) = child_holding(doc, &rows, Axis::Y, (b[1] + b[3]) / 2.0) else {
        return Ok(());
    };
    let cells = split_leaf(doc, row, Axis::X, &[b[0], b[2]])?;
    let Some(leaf) = child_holding(doc, &cells, Axis::X, (b[0] + b[2]) / 2.0) else {
        return Ok(());
    };
    if let Some(s) = doc.tree().get(leaf) {
        let r = s.rect;
        made.push((leaf, kind, [r.x0, r.y0, r.x1, r.y1]));
    }
    Ok(())
}

/// A sill leaf under each window, cut from the wall leaf just below it: as wide as the window
/// plus a quarter of the sill height each side, `height_frac` of the window high.
fn add_sills(
    doc: &mut Facade,
    windows: &[[f64; 4]],
    height_frac: f64,
) -> Result<Vec<ShapeId>, SplitError> {
    let mut sills = Vec::new();
    for &[l, t, r, b] in windows {
        let h = height_frac * (b - t);
        let Some(below) = doc.tree().leaf_at((l + r) / 2.0, b + 0.5) else {
            continue;
        };
        let min = doc.min_shape_px();
        let Some(rect) = doc.tree().get(below).map(|s| s.rect) else {
            continue;
        };
        // Only a leaf that starts at the window's bottom; a sill that leaves too little of it
        // is dropped by the split itself (`parts.len() == 2` below).
        if h < min || rect.y0 < b - 0.5 {
            continue;
        }
        let ext = h / 4.0;
        let parts = split_leaf(
            doc,
            below,
            Axis::X,
            &[(l - ext).max(rect.x0), (r + ext).min(rect.x1)],
        )?;
        let Some(middle) = child_holding(doc, &parts, Axis::X, (l + r) / 2.0) else {
            continue;
        };
        let y0 = doc.tree().get(middle).map_or(b, |s| s.rect.y0);
        let parts = split_leaf(doc, middle, Axis::Y, &[y0 + h])?;
        if let Some(&sill) = parts.first()
            && parts.len() == 2
        {
            sills.push(sill);
        }
    }
    Ok(sills)
}

/// Groups (two or more members) of windows whose widths and heights agree within 5 %.
fn same_size_groups(sizes: &[(ShapeId, f64, f64)]) -> Vec<Vec<ShapeId>> {
    let close = |a: f64, b: f64| (a - b).abs() <= 0.05 * a.max(b);
    let mut used = vec![false; sizes.len()];
    let mut groups = Vec::new();
    for i in 0..sizes.len() {
        if used[i] {
            continue;
        }
        let mut members = vec![sizes[i].0];
        used[i] = true;
        for j in i + 1..sizes.len() {
            if !used[j] && close(sizes[i].1, sizes[j].1) && close(sizes[i].2, sizes[j].2) {
                used[j] = true;
                members.push(sizes[j].0);
            }
        }
        if members.len() >= 2 {
            members.sort();
            groups.push(members);
        }
    }
    groups
}
