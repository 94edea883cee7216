//! Whole-document validation, run on every load and (in debug builds) after every edit.

use std::collections::{BTreeMap, BTreeSet};

use crate::error::{EditError, EditResult, in_range};
use crate::{
    DirectionalLight, FORMAT_VERSION, Facade, MaterialKind, Node, OrbitCamera, RenderSettings,
    ShapeId, ShapeTree,
};

/// One thing wrong with a document: where (a path into the document) and what.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("at {place}: {message}")]
pub struct Problem {
    pub place: String,
    pub message: String,
}

impl From<Problem> for EditError {
    fn from(p: Problem) -> Self {
        Self::Invalid {
            place: p.place,
            message: p.message,
        }
    }
}

fn problem(place: impl Into<String>, message: impl Into<String>) -> Problem {
    Problem {
        place: place.into(),
        message: message.into(),
    }
}

fn from_edit(place: &str, e: EditError) -> Problem {
    problem(place, e.to_string())
}

/// Rebuilds parent links and checks the tree's structure: every shape reachable from the root
/// exactly once, at least two children per split, finite rectangles of at least `min_size` px,
/// children tiling their parent exactly.
pub(crate) fn link_tree(tree: &mut ShapeTree, min_size: f64) -> Result<(), Problem> {
    let root = tree.root;
    if !tree.shapes.contains_key(&root) {
        return Err(problem(
            "tree.root",
            format!("root shape {root} is not in tree.shapes"),
        ));
    }
    let mut parent_of: BTreeMap<ShapeId, ShapeId> = BTreeMap::new();
    let mut seen = BTreeSet::from([root]);
    let mut stack = vec![root];
    while let Some(id) = stack.pop() {
        let shape = &tree.shapes[&id];
        // Where a problem is, spelled out only when there is one (this runs after every edit).
        let place = || format!("tree.shapes[{id}]");
        let r = shape.rect;
        if !r.is_finite() {
            return Err(problem(
                format!("{}.rect", place()),
                "coordinates must be finite numbers",
            ));
        }
        // A billionth of slack: sizes computed by sums (a resize, moved lines) may land a
        // rounding error below a minimum they meet exactly.
        let floor = min_size * (1.0 - 1e-9);
        if r.width() < floor || r.height() < floor {
            return Err(problem(
                format!("{}.rect", place()),
                format!(
                    "size {}x{} px is below the minimum of {min_size} px",
                    r.width(),
                    r.height()
                ),
            ));
        }
        let Node::Split { axis, children } = &shape.node else {
            continue;
        };
        if children.len() < 2 {
            return Err(problem(
                format!("{}.node.split.children", place()),
                "a split needs at least two children",
            ));
        }
        let (start, end) = r.range(*axis);
        let mut cursor = start;
        for (i, c) in children.iter().enumerate() {
            let cplace = || format!("{}.node.split.children[{i}]", place());
            let Some(child) = tree.shapes.get(c) else {
                return Err(problem(cplace(), format!("shape {c} does not exist")));
            };
            if !seen.insert(*c) {
                return Err(problem(
                    cplace(),
                    format!("shape {c} appears twice in the tree (or is the root)"),
                ));
            }
            let (c0, c1) = child.rect.range(*axis);
            let (o0, o1) = child.rect.range(axis.other());
            if c0 != cursor || (o0, o1) != r.range(axis.other()) {
                return Err(problem(
                    format!("tree.shapes[{c}].rect"),
                    format!(
                        "does not tile its parent {id}: expected to start at {cursor} along {axis} and span the parent across"
                    ),
                ));
            }
            cursor = c1;
            parent_of.insert(*c, id);
            stack.push(*c);
        }
        if cursor != end {
            return Err(problem(
                format!("{}.node.split.children", place()),
                format!("children end at {cursor} along {axis}, but the shape ends at {end}"),
            ));
        }
    }
    if let Some(orphan) = tree.shapes.keys().find(|k| !seen.contains(k)) {
        return Err(problem(
            format!("tree.shapes[{orphan}]"),
            "shape is not reachable from the root",
        ));
    }
    for (id, shape) in &mut tree.shapes {
        shape.parent = parent_of.get(id).copied();
    }
    Ok(())
}

/// Checks a photo's size, path and content hash (the document's photo, or the one a rectified
/// photo came from), reporting problems at `place`.
fn check_photo_fields(
    place: &str,
    (width_px, height_px): (u32, u32),
    path: &std::path::Path,
    content_hash: &str,
) -> Result<(), Problem> {
    if width_px == 0 || height_px == 0 {
        return Err(problem(
            place,
            format!("size {width_px}x{height_px} px must be positive"),
        ));
    }
    if path.as_os_str().is_empty() {
        return Err(problem(format!("{place}.path"), "must not be empty"));
    }
    let hex = content_hash.strip_prefix("sha256:").unwrap_or("");
    if hex.len() != 64 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(problem(
            format!("{place}.content_hash"),
            "must be \"sha256:\" followed by 64 hex digits",
        ));
    }
    Ok(())
}

/// Checks the record of a rectified photo's origin.
pub(crate) fn check_rectified_from(f: &crate::RectifiedFrom) -> Result<(), Problem> {
    check_photo_fields(
        "rectified_from",
        (f.width_px, f.height_px),
        &f.path,
        &f.content_hash,
    )?;
    let h = &f.homography;
    if !h.iter().all(|v| v.is_finite()) || h.iter().all(|v| *v == 0.0) {
        return Err(problem(
            "rectified_from.homography",
            "must be 9 finite numbers, not all zero",
        ));
    }
    let det = h[0] * (h[4] * h[8] - h[5] * h[7]) - h[1] * (h[3] * h[8] - h[5] * h[6])
        + h[2] * (h[3] * h[7] - h[4] * h[6]);
    let scale = h.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if det.abs() <= 1e-12 * scale.powi(3) || det.is_nan() {
        return Err(problem("rectified_from.homography", "is singular"));
    }
    if let Some(c) = &f.corners
        && !c.iter().flatten().all(|v| v.is_finite())
    {
        return Err(problem("rectified_from.corners", "must be finite"));
    }
    Ok(())
}

/// Largest id (and `next_id`) a document may hold: 2^53, the largest integer every JSON reader
/// keeps exact.
pub const MAX_ID: u64 = 1 << 53;

/// Checks everything a loaded document must satisfy. Returns the first problem found.
pub fn check(doc: &Facade) -> Result<(), Problem> {
    if doc.format_version != FORMAT_VERSION {
        return Err(problem(
            "format_version",
            format!("expected {FORMAT_VERSION}, found {}", doc.format_version),
        ));
    }
    let p = &doc.photo;
    check_photo_fields("photo", (p.width_px, p.height_px), &p.path, &p.content_hash)?;
    if let Some(from) = &doc.rectified_from {
        check_rectified_from(from)?;
    }
    crate::ranges::METRES_PER_PX
        .check(doc.metres_per_px)
        .map_err(|e| from_edit("metres_per_px", e))?;
    let max_min = f64::from(p.width_px.min(p.height_px));
    in_range(
        "minimum shape size in pixels",
        doc.min_shape_px,
        1e-6,
        max_min,
    )
    .map_err(|e| from_edit("min_shape_px", e))?;

    let mut mat_ids = BTreeSet::new();
    for (i, m) in doc.materials.iter().enumerate() {
        if !mat_ids.insert(m.id) {
            return Err(problem(
                format!("materials[{i}].id"),
                format!("duplicate material id {}", m.id),
            ));
        }
        if let MaterialKind::Glass { ior, roughness } = m.kind {
            crate::ranges::IOR
                .check(ior)
                .map_err(|e| from_edit(&format!("materials[{i}].kind.glass.ior"), e))?;
            crate::ranges::ROUGHNESS
                .check(roughness)
                .map_err(|e| from_edit(&format!("materials[{i}].kind.glass.roughness"), e))?;
        }
    }

    let mut tree = doc.tree.clone();
    link_tree(&mut tree, doc.min_shape_px)?;
    let root = &tree.shapes[&tree.root];
    let full = crate::Rect::new(0.0, 0.0, f64::from(p.width_px), f64::from(p.height_px));
    if root.rect != full {
        return Err(problem(
            format!("tree.shapes[{}].rect", root.id),
            format!(
                "the root must cover the photo, {:?}",
                <[f64; 4]>::from(full)
            ),
        ));
    }
    for s in tree.leaves() {
        let a = s.leaf().expect("leaf");
        let place = format!("tree.shapes[{}].node.leaf", s.id);
        let max = crate::LeafAttrs::MAX_ABS_DEPTH_M;
        in_range("depth in metres", a.depth_m, -max, max)
            .map_err(|e| from_edit(&format!("{place}.depth_m"), e))?;
        crate::ranges::OPACITY
            .check(a.opacity)
            .map_err(|e| from_edit(&format!("{place}.opacity"), e))?;
        if !mat_ids.contains(&a.material) {
            return Err(problem(
                format!("{place}.material"),
                format!("material {} does not exist", a.material),
            ));
        }
    }

    let mut grouped: BTreeMap<ShapeId, crate::GroupId> = BTreeMap::new();
    let mut group_ids = BTreeSet::new();
    for (i, g) in doc.groups.iter().enumerate() {
        let place = format!("groups[{i}]");
        if !group_ids.insert(g.id) {
            return Err(problem(
                format!("{place}.id"),
                format!("duplicate group id {}", g.id),
            ));
        }
        if g.members.len() < 2 {
            return Err(problem(
                format!("{place}.members"),
                "a group needs at least two members",
            ));
        }
        for (j, m) in g.members.iter().enumerate() {
            if !tree.shapes.contains_key(m) {
                return Err(problem(
                    format!("{place}.members[{j}]"),
                    format!("shape {m} does not exist"),
                ));
            }
            if let Some(other) = grouped.insert(*m, g.id) {
                return Err(problem(
                    format!("{place}.members[{j}]"),
                    format!("shape {m} is already in group {other}"),
                ));
            }
            for n in &g.members[..j] {
                if tree.is_ancestor_or_self(*n, *m) || tree.is_ancestor_or_self(*m, *n) {
                    return Err(problem(
                        format!("{place}.members[{j}]"),
                        format!("shapes {n} and {m} are nested"),
                    ));
                }
            }
        }
    }

    let mut last = None;
    for (i, o) in doc.sizing.iter().enumerate() {
        if !tree.shapes.contains_key(&o.shape) {
            return Err(problem(
                format!("sizing[{i}].shape"),
                format!("shape {} does not exist", o.shape),
            ));
        }
        if last.is_some_and(|l| l >= o.shape) {
            return Err(problem(
                format!("sizing[{i}].shape"),
                "entries must be in increasing shape order, one per shape",
            ));
        }
        last = Some(o.shape);
    }

    light(&doc.light).map_err(|e| from_edit("light", e))?;
    camera(&doc.camera).map_err(|e| from_edit("camera", e))?;
    render(&doc.render).map_err(|e| from_edit("render", e))?;

    let max_id = tree
        .shapes
        .keys()
        .map(|s| s.0)
        .chain(group_ids.iter().map(|g| g.0))
        .chain(mat_ids.iter().map(|m| m.0))
        .max();
    if doc.next_id > MAX_ID {
        return Err(problem(
            "next_id",
            format!(
                "{} is over the largest id, 2^53 = {MAX_ID} (ids must stay exact for JSON readers)",
                doc.next_id
            ),
        ));
    }
    if max_id.is_some_and(|m| m >= doc.next_id) {
        return Err(problem(
            "next_id",
            format!(
                "must be larger than every id in use ({})",
                max_id.unwrap_or(0)
            ),
        ));
    }
    Ok(())
}

fn vec_finite(what: &'static str, v: glam::DVec3) -> EditResult<()> {
    for c in v.to_array() {
        in_range(what, c, -1e9, 1e9)?;
    }
    Ok(())
}

/// Checks a light: finite positions within 1e9 m, distinct, intensities in range.
pub fn light(l: &DirectionalLight) -> EditResult<()> {
    vec_finite("light position in metres", l.position_m)?;
    vec_finite("light look-at point in metres", l.look_at_m)?;
    let d = (l.look_at_m - l.position_m).length();
    if d <= 1e-9 {
        return Err(EditError::OutOfRange {
            what: "distance between light position and look-at point",
            value: d,
            min: 1e-9,
            max: f64::INFINITY,
        });
    }
    crate::ranges::LIGHT_INTENSITY.check(l.intensity)?;
    crate::ranges::AMBIENT.check(l.ambient)?;
    Ok(())
}

/// Checks a camera's ranges.
pub fn camera(c: &OrbitCamera) -> EditResult<()> {
    vec_finite("camera target in metres", c.target_m)?;
    for v in c.target_m.to_array() {
        crate::ranges::CAMERA_TARGET_M.check(v)?;
    }
    crate::ranges::CAMERA_YAW_DEG.check(c.yaw_deg)?;
    crate::ranges::CAMERA_PITCH_DEG.check(c.pitch_deg)?;
    crate::ranges::CAMERA_DISTANCE_M.check(c.distance_m)?;
    crate::ranges::CAMERA_FOV_DEG.check(c.fov_y_deg)?;
    Ok(())
}

/// Checks render settings against the ranges documented on each field.
pub fn render(r: &RenderSettings) -> EditResult<()> {
    let s = &r.shadows;
    let size = f64::from(s.map_size_px);
    crate::ranges::SHADOW_MAP_PX.check(size)?;
    if !s.map_size_px.is_power_of_two() {
        return Err(EditError::OutOfRange {
            what: "shadow map size (a power of two)",
            value: size,
            min: crate::ranges::SHADOW_MAP_PX.min,
            max: crate::ranges::SHADOW_MAP_PX.max,
        });
    }
    let k = f64::from(s.pcf_kernel);
    crate::ranges::PCF_KERNEL.check(k)?;
    if s.pcf_kernel.is_multiple_of(2) {
        return Err(EditError::OutOfRange {
            what: "PCF kernel width (odd)",
            value: k,
            min: crate::ranges::PCF_KERNEL.min,
            max: crate::ranges::PCF_KERNEL.max,
        });
    }
    crate::ranges::SHADOW_SLOPE_BIAS.check(s.slope_bias_texels)?;
    let a = &r.ssao;
    crate::ranges::SSAO_SAMPLES.check(f64::from(a.samples))?;
    crate::ranges::SSAO_RADIUS_M.check(a.radius_m)?;
    crate::ranges::SSAO_STRENGTH.check(a.strength)?;
    crate::ranges::EXPOSURE_EV.check(r.exposure_ev)?;
    effects(&r.effects)
}

/// The pass settings the document format does not name (see
/// [`RenderSettings::effects`]): names are lowercase identifiers and numbers finite. Their
/// ranges belong to the passes that declare them and are checked by the renderer.
fn effects(effects: &BTreeMap<String, BTreeMap<String, crate::EffectValue>>) -> EditResult<()> {
    let identifier = |name: &str| {
        name.len() <= 64
            && name.starts_with(|c: char| c.is_ascii_lowercase())
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
    };
    for (pass, settings) in effects {
        for (key, value) in settings {
            if !(identifier(pass) && identifier(key)) {
                return Err(EditError::BadSettingName {
                    pass: pass.clone(),
                    key: key.clone(),
                });
            }
            if let crate::EffectValue::Number(v) = value
                && !v.is_finite()
            {
                return Err(EditError::NotFinite {
                    what: "render setting",
                    value: *v,
                });
            }
        }
    }
    Ok(())
}
