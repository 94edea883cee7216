//! The facade document: photo, scale, shape tree, groups, materials, light, camera and render
//! settings. All edits go through methods that either succeed completely or leave the document
//! exactly as it was.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::error::{EditError, EditResult, finite, in_range};
use crate::{
    DirectionalLight, GroupId, Material, OrbitCamera, Rect, RenderSettings, ShapeId, ShapeTree,
};

/// The file format version this build writes. Files with a larger version are refused.
pub const FORMAT_VERSION: u32 = 2;

/// The source photo of a document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhotoRef {
    /// Path of the photo relative to the document's folder (or absolute).
    pub path: PathBuf,
    /// Width of the photo in pixels, > 0.
    pub width_px: u32,
    /// Height of the photo in pixels, > 0.
    pub height_px: u32,
    /// `sha256:` followed by the hex digest of the photo file's bytes; a mismatch means the photo
    /// changed since the document was made.
    pub content_hash: String,
}

/// Where a document's photo came from when it is a rectified copy of another photo: the
/// original, and the map from its pixels to the document's photo, so that the step can be
/// redone or adjusted later.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectifiedFrom {
    /// Path of the original photo relative to the document's folder (or absolute).
    pub path: PathBuf,
    pub width_px: u32,
    pub height_px: u32,
    /// `sha256:` and the hex digest of the original photo's bytes.
    pub content_hash: String,
    /// Row-major 3x3 map from original pixel coordinates to the document photo's pixel
    /// coordinates (x right, y down, pixel centres at +0.5).
    pub homography: [f64; 9],
    /// The facade corners given in the original photo (top-left, top-right, bottom-right,
    /// bottom-left), when the map was decided from corners rather than automatically.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corners: Option<[[f64; 2]; 4]>,
}

/// The user's decision that a shape keeps its size (fixed) or stretches (floating) when the
/// facade is resized by its rules.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizingOverride {
    pub shape: ShapeId,
    pub sizing: crate::rules::Sizing,
}

/// A set of shapes edited together: splitting one member splits all at the same relative
/// positions, and attribute edits apply to all.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Group {
    pub id: GroupId,
    pub name: String,
    /// Members in the order they were added; distinct, none an ancestor of another.
    pub members: Vec<ShapeId>,
}

/// A facade document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Facade {
    pub(crate) format_version: u32,
    pub(crate) photo: PhotoRef,
    /// Metres per photo pixel, > 0 (default 0.01: a 1000 px wide photo is a 10 m facade).
    pub(crate) metres_per_px: f64,
    /// Smallest width or height a shape may have, in pixels, > 0 (default 2).
    pub(crate) min_shape_px: f64,
    pub(crate) tree: ShapeTree,
    pub(crate) groups: Vec<Group>,
    pub(crate) materials: Vec<Material>,
    pub(crate) light: DirectionalLight,
    pub(crate) camera: OrbitCamera,
    #[serde(default)]
    pub(crate) render: RenderSettings,
    /// Set when the photo is a rectified copy of another photo.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) rectified_from: Option<RectifiedFrom>,
    /// Shapes whose fixed or floating size the user decided for the facade's rules (see
    /// [`crate::rules`]); the others are decided from the repetition structure. In shape order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) sizing: Vec<SizingOverride>,
    /// The next id to hand out for shapes, groups and materials; larger than every id in use.
    pub(crate) next_id: u64,
    /// Set on the working copy of a [`Facade::batch`]: its edits leave the check of the whole
    /// document to the end of the batch. Never saved, cloned or compared.
    #[serde(skip)]
    pub(crate) in_batch: InBatch,
}

/// Whether a document is the working copy of a [`Facade::batch`]. A clone is never one (a
/// document copied inside a batch is outside it, and its edits are checked), and it never makes
/// two documents differ.
#[derive(Debug, Default)]
pub(crate) struct InBatch(pub(crate) bool);

impl Clone for InBatch {
    fn clone(&self) -> Self {
        Self(false)
    }
}

impl PartialEq for InBatch {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Facade {
    /// Default scale: 1 cm per pixel.
    pub const DEFAULT_METRES_PER_PX: f64 = 0.01;
    /// Default minimum shape size in pixels.
    pub const DEFAULT_MIN_SHAPE_PX: f64 = 2.0;

    /// A new document over `photo` with a single leaf covering the whole photo, default materials,
    /// a light and a camera framing the facade.
    pub fn new(photo: PhotoRef, metres_per_px: f64) -> EditResult<Self> {
        crate::ranges::METRES_PER_PX.check(metres_per_px)?;
        if photo.width_px == 0 || photo.height_px == 0 {
            return Err(EditError::OutOfRange {
                what: "photo size in pixels",
                value: photo.width_px.min(photo.height_px) as f64,
                min: 1.0,
                max: u32::MAX as f64,
            });
        }
        let rect = Rect::new(0.0, 0.0, photo.width_px as f64, photo.height_px as f64);
        let materials = Material::defaults();
        let next_id = 2; // materials m0, m1; the root takes the next one.
        let root = ShapeId(next_id);
        let mut doc = Self {
            format_version: FORMAT_VERSION,
            photo,
            metres_per_px,
            min_shape_px: Self::DEFAULT_MIN_SHAPE_PX,
            tree: ShapeTree::new(root, rect),
            groups: Vec::new(),
            materials,
            light: DirectionalLight::default(),
            camera: OrbitCamera::default(),
            render: RenderSettings::default(),
            rectified_from: None,
            sizing: Vec::new(),
            next_id: next_id + 1,
            in_batch: InBatch(false),
        };
        Self::check_span(doc.photo.width_px, doc.photo.height_px, metres_per_px)?;
        doc.frame_defaults();
        // Whatever is made here reads back: the same check as a load.
        crate::validate::check(&doc)?;
        Ok(doc)
    }

    /// How far the default camera stands from the facade, in facade spans (its longer side).
    const FRAMING_SPANS: f64 = 1.6;

    /// The largest facade (its longer side, metres) the default camera can frame.
    pub(crate) const MAX_SPAN_M: f64 = crate::ranges::CAMERA_DISTANCE_M.max / Self::FRAMING_SPANS;

    /// The camera frames the facade from 1.6 spans away: a facade too large for the document's
    /// camera range is refused where it is made or rescaled, in words, not by a later load's
    /// check of the camera (a document `new` wrote used to fail every other command).
    fn check_span(width_px: u32, height_px: u32, metres_per_px: f64) -> EditResult<()> {
        let span = f64::from(width_px.max(height_px)) * metres_per_px;
        if span > Self::MAX_SPAN_M {
            return Err(EditError::OutOfRange {
                what: "facade size in metres (the photo's longer side times metres per pixel)",
                value: span,
                min: 0.0,
                max: Self::MAX_SPAN_M,
            });
        }
        Ok(())
    }

    /// Whether a photo of `width_px` x `height_px` at `metres_per_px` makes a document: the
    /// scale in its range, and the facade small enough for the camera to frame. For commands
    /// to check before their work.
    pub fn check_scale(width_px: u32, height_px: u32, metres_per_px: f64) -> EditResult<()> {
        crate::ranges::METRES_PER_PX.check(metres_per_px)?;
        Self::check_span(width_px, height_px, metres_per_px)
    }

    /// Places the camera target at the facade centre and the light relative to it.
    fn frame_defaults(&mut self) {
        let (w, h) = self.size_m();
        let centre = glam::DVec3::new(w / 2.0, h / 2.0, 0.0);
        let span = w.max(h);
        self.camera.target_m = centre;
        self.camera.distance_m = (span * Self::FRAMING_SPANS).max(1e-3);
        self.light.look_at_m = centre;
        self.light.position_m = centre + glam::DVec3::new(-0.4, 0.8, 1.0) * span;
    }

    pub fn format_version(&self) -> u32 {
        self.format_version
    }
    pub fn photo(&self) -> &PhotoRef {
        &self.photo
    }

    /// The original photo and the map to this document's photo, when it was rectified.
    pub fn rectified_from(&self) -> Option<&RectifiedFrom> {
        self.rectified_from.as_ref()
    }

    /// Records (or clears) where the photo came from. Refused, with the document unchanged,
    /// when the record is invalid (see [`crate::validate`]).
    pub fn set_rectified_from(&mut self, from: Option<RectifiedFrom>) -> EditResult<()> {
        if let Some(f) = &from {
            crate::validate::check_rectified_from(f)?;
        }
        self.rectified_from = from;
        Ok(())
    }
    pub fn metres_per_px(&self) -> f64 {
        self.metres_per_px
    }

    /// The user's fixed/floating decisions for the rules, in shape order.
    pub fn sizing_overrides(&self) -> &[SizingOverride] {
        &self.sizing
    }

    /// The user's fixed/floating decision for `shape`, if any.
    pub fn sizing_override(&self, shape: ShapeId) -> Option<crate::rules::Sizing> {
        self.sizing
            .iter()
            .find(|o| o.shape == shape)
            .map(|o| o.sizing)
    }

    /// Decides that `shapes` (and the members of their groups) keep their size (`Fixed`) or
    /// stretch (`Floating`) when the facade is resized by its rules; `None` returns them to the
    /// automatic decision.
    pub fn set_sizing(
        &mut self,
        shapes: &[ShapeId],
        sizing: Option<crate::rules::Sizing>,
    ) -> EditResult<()> {
        self.transact(|doc| {
            for &s in shapes {
                doc.tree.shape(s)?;
                for m in doc.sync_targets(s) {
                    doc.sizing.retain(|o| o.shape != m);
                    if let Some(sizing) = sizing {
                        doc.sizing.push(SizingOverride { shape: m, sizing });
                    }
                }
            }
            doc.sizing.sort_by_key(|o| o.shape);
            Ok(())
        })
    }
    pub fn min_shape_px(&self) -> f64 {
        self.min_shape_px
    }
    pub fn tree(&self) -> &ShapeTree {
        &self.tree
    }
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }
    pub fn material(&self, id: crate::MaterialId) -> Option<&Material> {
        self.materials.iter().find(|m| m.id == id)
    }
    /// The leaves whose material is glass, in id order.
    pub fn glass_leaves(&self) -> Vec<ShapeId> {
        self.tree
            .leaves()
            .filter(|l| {
                l.leaf()
                    .and_then(|a| self.material(a.material))
                    .is_some_and(Material::is_glass)
            })
            .map(|l| l.id)
            .collect()
    }
    pub fn light(&self) -> &DirectionalLight {
        &self.light
    }
    pub fn camera(&self) -> &OrbitCamera {
        &self.camera
    }
    pub fn render_settings(&self) -> &RenderSettings {
        &self.render
    }

    /// Facade width and height in metres.
    pub fn size_m(&self) -> (f64, f64) {
        let s = self.metres_per_px;
        (
            self.photo.width_px as f64 * s,
            self.photo.height_px as f64 * s,
        )
    }

    /// The group `shape` belongs to, if any.
    pub fn group_of(&self, shape: ShapeId) -> Option<&Group> {
        self.groups.iter().find(|g| g.members.contains(&shape))
    }

    pub fn group(&self, id: GroupId) -> Option<&Group> {
        self.groups.iter().find(|g| g.id == id)
    }

    /// Runs `f` on a copy and keeps the copy only if `f` succeeds and the result is valid
    /// (inside a [`Facade::batch`], valid is checked once, at the batch's end).
    fn transact<T>(&mut self, f: impl FnOnce(&mut Self) -> EditResult<T>) -> EditResult<T> {
        let mut copy = self.clone();
        copy.in_batch.0 = self.in_batch.0;
        let out = f(&mut copy)?;
        // In every build, not only in debug ones: a bad result must never reach the history,
        // where undo or redo would restore it.
        if !self.in_batch.0 {
            crate::validate::check(&copy).map_err(EditError::from)?;
        }
        *self = copy;
        Ok(out)
    }

    /// Runs `f`, a sequence of edits, as one edit: each edit in it still succeeds or fails as
    /// a whole, but the whole document is checked once, after `f`, instead of after each edit,
    /// and the result is kept only if `f` succeeds and the result is valid. A failed batch
    /// leaves the document as it was (a nested one too: the outer batch goes on from the
    /// document before it, and checks the result at its end). For automatic steps of many
    /// edits (the build's modeling), where checking after each edit cost more than the edits.
    pub fn batch<T, E: From<EditError>>(
        &mut self,
        f: impl FnOnce(&mut Self) -> Result<T, E>,
    ) -> Result<T, E> {
        let outer = self.in_batch.0;
        let mut copy = self.clone();
        copy.in_batch.0 = true;
        let out = f(&mut copy)?;
        copy.in_batch.0 = outer;
        if !outer {
            crate::validate::check(&copy).map_err(|p| E::from(EditError::from(p)))?;
        }
        *self = copy;
        Ok(out)
    }

    pub(crate) fn alloc_id(&mut self) -> u64 {
        let id = self.next_id;
        self.next_id += 1;
        id
    }

    /// The shapes an edit of `shape` applies to: the members of its group, or `shape` alone.
    fn sync_targets(&self, shape: ShapeId) -> Vec<ShapeId> {
        self.group_of(shape)
            .map_or_else(|| vec![shape], |g| g.members.clone())
    }

    /// Splits leaf `shape` along `axis` at absolute positions (photo pixels). If the shape is in a
    /// group, every member is split at the same relative positions and the i-th children of all
    /// members form a new group. Returns the new children of `shape`.
    pub fn split(
        &mut self,
        shape: ShapeId,
        axis: crate::Axis,
        positions: &[f64],
    ) -> EditResult<Vec<ShapeId>> {
        self.transact(|doc| {
            let (start, size) = {
                let s = doc.tree.shape(shape)?;
                (s.rect.range(axis).0, s.rect.size(axis))
            };
            let fractions: Vec<f64> = positions.iter().map(|p| (p - start) / size).collect();
            let group = doc.group_of(shape).cloned();
            let members = group
                .as_ref()
                .map_or_else(|| vec![shape], |g| g.members.clone());
            let min = doc.min_shape_px;
            let mut per_member = Vec::with_capacity(members.len());
            for &m in &members {
                let ps: Vec<f64> = if m == shape {
                    positions.to_vec()
                } else {
                    let r = doc.tree.shape(m)?.rect;
                    let (s0, sz) = (r.range(axis).0, r.size(axis));
                    fractions.iter().map(|f| s0 + f * sz).collect()
                };
                if m != shape && !doc.tree.shape(m)?.is_leaf() {
                    let group = group.as_ref().map_or(GroupId(0), |g| g.id);
                    return Err(EditError::GroupMismatch {
                        group,
                        shape,
                        member: m,
                        why: "it is already split",
                    });
                }
                let mut next = doc.next_id;
                let children = doc.tree.split(m, axis, &ps, min, &mut next)?;
                doc.next_id = next;
                per_member.push(children);
            }
            if let Some(g) = group {
                for i in 0..per_member[0].len() {
                    let id = GroupId(doc.alloc_id());
                    let members = per_member.iter().map(|c| c[i]).collect();
                    doc.groups.push(Group {
                        id,
                        name: format!("{}/{}", g.name, i + 1),
                        members,
                    });
                }
            }
            let own = members
                .iter()
                .position(|m| *m == shape)
                .expect("shape is a member");
            Ok(per_member.swap_remove(own))
        })
    }

    /// Splits leaf `shape` at relative positions in `0..1` along `axis`.
    pub fn split_relative(
        &mut self,
        shape: ShapeId,
        axis: crate::Axis,
        fractions: &[f64],
    ) -> EditResult<Vec<ShapeId>> {
        let r = self.tree.shape(shape)?.rect;
        let (s0, sz) = (r.range(axis).0, r.size(axis));
        for &f in fractions {
            in_range("relative split position", f, 0.0, 1.0)?;
        }
        let positions: Vec<f64> = fractions.iter().map(|f| s0 + f * sz).collect();
        self.split(shape, axis, &positions)
    }

    /// Moves split line `line` of `shape` to the absolute `position`. Group members with the same
    /// structure (same axis and number of children) move the same line to the same relative place.
    pub fn move_split(&mut self, shape: ShapeId, line: usize, position: f64) -> EditResult<()> {
        finite("split position", position)?;
        self.transact(|doc| {
            let r = doc.tree.shape(shape)?.rect;
            let axis = doc
                .tree
                .shape(shape)?
                .split_axis()
                .ok_or(EditError::NotSplit(shape))?;
            let fraction = (position - r.range(axis).0) / r.size(axis);
            for m in doc.matching_members(shape)? {
                let p = if m == shape {
                    position
                } else {
                    let mr = doc.tree.shape(m)?.rect;
                    mr.range(axis).0 + fraction * mr.size(axis)
                };
                doc.tree.move_split(m, line, p, doc.min_shape_px)?;
            }
            Ok(())
        })
    }

    /// Removes split line `line` of `shape`, merging its neighbours (see
    /// [`ShapeTree`]'s rules); group members with the same structure do the same. Returns the ids
    /// that no longer exist.
    pub fn remove_split(&mut self, shape: ShapeId, line: usize) -> EditResult<Vec<ShapeId>> {
        self.transact(|doc| {
            let mut removed = Vec::new();
            for m in doc.matching_members(shape)? {
                removed.extend(doc.tree.remove_split(m, line)?);
            }
            doc.forget_shapes(&removed);
            Ok(removed)
        })
    }

    /// The members of `shape`'s group (or `shape` alone), checking they are split like `shape`.
    fn matching_members(&self, shape: ShapeId) -> EditResult<Vec<ShapeId>> {
        let s = self.tree.shape(shape)?;
        let (axis, n) = (
            s.split_axis().ok_or(EditError::NotSplit(shape))?,
            s.children().len(),
        );
        let targets = self.sync_targets(shape);
        for &m in &targets {
            let ms = self.tree.shape(m)?;
            if ms.split_axis() != Some(axis) || ms.children().len() != n {
                let group = self.group_of(shape).map_or(GroupId(0), |g| g.id);
                return Err(EditError::GroupMismatch {
                    group,
                    shape,
                    member: m,
                    why: "it is split differently",
                });
            }
        }
        Ok(targets)
    }

    /// Drops removed shapes from groups, and groups left with fewer than two members.
    fn forget_shapes(&mut self, removed: &[ShapeId]) {
        for g in &mut self.groups {
            g.members.retain(|m| !removed.contains(m));
        }
        self.groups.retain(|g| g.members.len() >= 2);
        self.sizing.retain(|o| !removed.contains(&o.shape));
    }

    /// Applies `f` to every leaf that an attribute edit of `shapes` reaches: the leaves under
    /// each shape and under each member of its group.
    fn edit_leaves(
        &mut self,
        shapes: &[ShapeId],
        f: impl Fn(&mut crate::LeafAttrs),
    ) -> EditResult<()> {
        self.transact(|doc| {
            let mut leaves = Vec::new();
            for &s in shapes {
                doc.tree.shape(s)?;
                for m in doc.sync_targets(s) {
                    leaves.extend(doc.tree.leaves_under(m));
                }
            }
            for l in leaves {
                doc.tree.edit_leaf(l, &f)?;
            }
            Ok(())
        })
    }

    /// Sets the depth in metres (negative recessed, positive protruding, |d| <= 100).
    pub fn set_depth(&mut self, shapes: &[ShapeId], depth_m: f64) -> EditResult<()> {
        let max = crate::LeafAttrs::MAX_ABS_DEPTH_M;
        in_range("depth in metres", depth_m, -max, max)?;
        self.edit_leaves(shapes, |a| a.depth_m = depth_m)
    }

    /// Sets the material, which must exist.
    pub fn set_material(
        &mut self,
        shapes: &[ShapeId],
        material: crate::MaterialId,
    ) -> EditResult<()> {
        self.material(material)
            .ok_or(EditError::UnknownMaterial(material))?;
        self.edit_leaves(shapes, |a| a.material = material)
    }

    /// Sets the opacity, 0..=1.
    pub fn set_opacity(&mut self, shapes: &[ShapeId], opacity: f64) -> EditResult<()> {
        crate::ranges::OPACITY.check(opacity)?;
        self.edit_leaves(shapes, |a| a.opacity = opacity)
    }

    /// Makes a group of at least two distinct shapes, none already grouped, none nested in another.
    pub fn create_group(&mut self, members: &[ShapeId], name: &str) -> EditResult<GroupId> {
        self.transact(|doc| {
            let mut uniq: Vec<ShapeId> = Vec::new();
            for &m in members {
                doc.tree.shape(m)?;
                if let Some(g) = doc.group_of(m) {
                    return Err(EditError::AlreadyGrouped(m, g.id));
                }
                if !uniq.contains(&m) {
                    uniq.push(m);
                }
            }
            if uniq.len() < 2 {
                return Err(EditError::GroupTooSmall(uniq.len()));
            }
            for &a in &uniq {
                for &b in &uniq {
                    if a != b && doc.tree.is_ancestor_or_self(a, b) {
                        return Err(EditError::NestedGroupMembers(a, b));
                    }
                }
            }
            let id = GroupId(doc.alloc_id());
            let name = if name.trim().is_empty() {
                format!("group {}", id.0)
            } else {
                name.to_owned()
            };
            doc.groups.push(Group {
                id,
                name,
                members: uniq,
            });
            Ok(id)
        })
    }

    /// Dissolves a group; its shapes stay as they are.
    pub fn dissolve_group(&mut self, group: GroupId) -> EditResult<()> {
        let i = self
            .groups
            .iter()
            .position(|g| g.id == group)
            .ok_or(EditError::UnknownGroup(group))?;
        self.groups.remove(i);
        Ok(())
    }

    /// Replaces the light after validating it.
    pub fn set_light(&mut self, light: DirectionalLight) -> EditResult<()> {
        crate::validate::light(&light)?;
        self.light = light;
        Ok(())
    }

    /// Replaces the camera after validating it.
    pub fn set_camera(&mut self, camera: OrbitCamera) -> EditResult<()> {
        crate::validate::camera(&camera)?;
        self.camera = camera;
        Ok(())
    }

    /// This document with the structure of `built` (a document over the same photo made by an
    /// automatic step, such as a subdivision): its tree and groups, with every other field of
    /// this one kept (scale, materials, light, camera, render settings, rectification record,
    /// and the minimum shape size unless `built` made smaller shapes: then `built`'s minimum,
    /// which they respect). Sizing overrides name shapes of the old tree and are dropped.
    /// A material `built`'s leaves use is kept from this document when it has one of that id,
    /// else added from `built`. Refused, changing nothing, when the photos differ or the
    /// result is invalid.
    pub fn with_structure_of(&self, built: &Facade) -> EditResult<Facade> {
        if (built.photo.width_px, built.photo.height_px)
            != (self.photo.width_px, self.photo.height_px)
        {
            return Err(EditError::Invalid {
                place: "photo".into(),
                message: format!(
                    "the structure was built on a {} x {} photo, the document's is {} x {}",
                    built.photo.width_px,
                    built.photo.height_px,
                    self.photo.width_px,
                    self.photo.height_px
                ),
            });
        }
        let mut out = self.clone();
        // Fresh ids for the new shapes and groups (the root keeps this document's), so an id
        // held from before (a selection, a focus, a suggestion) never names an unrelated shape.
        let mut next = self.next_id.max(built.next_id);
        let mut renamed = std::collections::BTreeMap::new();
        for &id in built.tree.shapes.keys() {
            let new = if id == built.tree.root {
                self.tree.root
            } else {
                next += 1;
                ShapeId(next - 1)
            };
            renamed.insert(id, new);
        }
        let rename = |id: &ShapeId| renamed.get(id).copied().unwrap_or(*id);
        let shapes = built
            .tree
            .shapes
            .values()
            .map(|shape| {
                let mut shape = shape.clone();
                shape.id = rename(&shape.id);
                shape.parent = shape.parent.as_ref().map(rename);
                if let crate::tree::Node::Split { children, .. } = &mut shape.node {
                    for c in children.iter_mut() {
                        *c = rename(c);
                    }
                }
                (shape.id, shape)
            })
            .collect();
        out.tree = ShapeTree {
            root: self.tree.root,
            shapes,
        };
        out.groups = built
            .groups
            .iter()
            .map(|g| {
                next += 1;
                Group {
                    id: GroupId(next - 1),
                    name: g.name.clone(),
                    members: g.members.iter().map(rename).collect(),
                }
            })
            .collect();
        out.sizing.clear();
        out.min_shape_px = self.min_shape_px.min(built.min_shape_px);
        let used: std::collections::BTreeSet<crate::MaterialId> = built
            .tree
            .leaves()
            .filter_map(|l| l.leaf())
            .map(|a| a.material)
            .collect();
        for m in &built.materials {
            if used.contains(&m.id) && out.material(m.id).is_none() {
                out.materials.push(m.clone());
            }
        }
        out.next_id = next;
        crate::validate::check(&out)?;
        Ok(out)
    }

    /// Replaces the render settings after validating them.
    pub fn set_render_settings(&mut self, render: RenderSettings) -> EditResult<()> {
        crate::validate::render(&render)?;
        self.render = render;
        Ok(())
    }

    /// Sets the scale in metres per pixel, > 0.
    /// The camera and the light scale with the facade (their positions are metres of the
    /// document's frame), so the view keeps its framing: a scale set by Auto model used to
    /// leave the camera on a corner of the larger facade. Refused, with the document unchanged,
    /// when the facade would be too large for the camera ([`Facade::new`]'s limit).
    pub fn set_metres_per_px(&mut self, metres_per_px: f64) -> EditResult<()> {
        Self::check_scale(self.photo.width_px, self.photo.height_px, metres_per_px)?;
        let k = metres_per_px / self.metres_per_px;
        if k.is_finite() && k > 0.0 {
            let mut camera = self.camera.clone();
            camera.scale_with_facade(k);
            let mut light = self.light.clone();
            light.position_m *= k;
            light.look_at_m *= k;
            // The scaled camera and light must still be valid; else the scale alone changes.
            if crate::validate::camera(&camera).is_ok() && crate::validate::light(&light).is_ok() {
                self.camera = camera;
                self.light = light;
            }
        }
        self.metres_per_px = metres_per_px;
        Ok(())
    }

    /// Replaces the photo reference (for example after the photo was re-exported), keeping the
    /// tree. The pixel size must stay the same.
    pub fn set_photo(&mut self, photo: PhotoRef) -> EditResult<()> {
        if (photo.width_px, photo.height_px) != (self.photo.width_px, self.photo.height_px) {
            return Err(EditError::OutOfRange {
                what: "new photo width in pixels (it must match the old photo)",
                value: photo.width_px as f64,
                min: self.photo.width_px as f64,
                max: self.photo.width_px as f64,
            });
        }
        self.photo = photo;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Axis, EditSession};

    fn doc() -> Facade {
        let photo = PhotoRef {
            path: "p.png".into(),
            width_px: 100,
            height_px: 80,
            content_hash: format!("sha256:{}", "0".repeat(64)),
        };
        let mut d = Facade::new(photo, 0.01).expect("a valid document");
        d.split(d.tree().root(), Axis::Y, &[40.0]).expect("a split");
        d
    }

    #[test]
    fn an_edit_whose_result_is_invalid_is_refused_in_every_build() {
        // Validation used to be a debug assertion: a release build kept the broken copy.
        let mut d = doc();
        let before = d.clone();
        let r = d.transact(|c| {
            c.next_id = 0; // no longer larger than the ids in use
            Ok(())
        });
        assert!(
            matches!(&r, Err(EditError::Invalid { place, .. }) if place == "next_id"),
            "{r:?}"
        );
        assert_eq!(d, before, "the document is as it was");
    }

    /// The edits of a build's modeling, on `d`: splits, a depth, a material, a group.
    fn some_edits(d: &mut Facade) -> EditResult<()> {
        // The top floor, 100 x 40 px.
        let floor = d.tree().leaves().next().map(|l| l.id).expect("a leaf");
        let cols = d.split(floor, Axis::X, &[30.0, 60.0])?;
        let rows = d.split(cols[1], Axis::Y, &[10.0, 25.0])?;
        d.set_depth(&rows[1..2], -0.25)?;
        d.set_material(&rows[1..2], Material::GLASS)?;
        d.create_group(&[cols[0], cols[2]], "piers")?;
        Ok(())
    }

    #[test]
    fn a_batch_is_its_edits_one_by_one_checked_once() {
        let mut one_by_one = doc();
        some_edits(&mut one_by_one).expect("edits");
        let mut batched = doc();
        batched.batch(some_edits).expect("batch");
        assert_eq!(batched, one_by_one);
        assert!(!batched.in_batch.0, "the flag does not outlive the batch");
        // Nested batches are the outer one.
        let mut nested = doc();
        nested.batch(|d| d.batch(some_edits)).expect("nested batch");
        assert_eq!(nested, one_by_one);
    }

    #[test]
    fn a_failed_or_invalid_batch_leaves_the_document_as_it_was() {
        let mut d = doc();
        let before = d.clone();
        // An edit fails halfway through: the splits before it are undone too.
        let r = d.batch(|d| {
            some_edits(d)?;
            let leaf = d.tree().leaves().next().map(|l| l.id).expect("a leaf");
            d.split(leaf, Axis::X, &[-5.0])
        });
        assert!(r.is_err(), "{r:?}");
        assert_eq!(d, before);
        // Each edit passes, but the result is not a valid document: refused at the end.
        let r = d.batch(|d| {
            some_edits(d)?;
            d.next_id = 0;
            Ok::<_, EditError>(())
        });
        assert!(
            matches!(&r, Err(EditError::Invalid { place, .. }) if place == "next_id"),
            "{r:?}"
        );
        assert_eq!(d, before);
        // A nested batch that fails is undone, and the outer one goes on without it.
        let mut outer = doc();
        outer
            .batch(|d| {
                let inner = d.batch(|d| {
                    some_edits(d)?;
                    let leaf = d.tree().leaves().next().map(|l| l.id).expect("a leaf");
                    d.split(leaf, Axis::X, &[-5.0])
                });
                assert!(inner.is_err());
                assert_eq!(*d, before, "the inner batch's edits are undone");
                // A clone made inside a batch is a document outside it: its edits are checked.
                let mut c = d.clone();
                assert!(d.in_batch.0 && !c.in_batch.0);
                let r = c.transact(|c| {
                    c.next_id = 0;
                    Ok(())
                });
                assert!(matches!(r, Err(EditError::Invalid { .. })), "{r:?}");
                Ok::<_, EditError>(())
            })
            .expect("the outer batch");
        assert_eq!(outer, before);
        // And an edit inside a batch is not checked on its own (the batch's end is).
        let r = d.batch(|d| {
            d.transact(|c| {
                c.next_id = 0;
                Ok(())
            })?;
            d.next_id = before.next_id + 100;
            Ok::<_, EditError>(())
        });
        assert!(r.is_ok(), "{r:?}");
        assert_eq!(d.next_id, before.next_id + 100);
    }

    #[test]
    fn an_invalid_replacement_document_is_refused_and_nothing_changes() {
        let d = doc();
        let mut s = EditSession::new(d.clone());
        let mut bad = d.clone();
        bad.next_id = 1;
        let r = s.replace_document(bad, "auto-subdivide");
        assert!(matches!(r, Err(EditError::Invalid { .. })), "{r:?}");
        assert_eq!(*s.doc(), d);
        assert!(!s.history().can_undo(), "nothing was recorded");
        assert!(!s.is_dirty());
        // A valid one is one undo step.
        let mut other = doc();
        let leaf = other.tree().leaves().next().map(|l| l.id).expect("a leaf");
        other.split(leaf, Axis::X, &[50.0]).expect("a split");
        s.replace_document(other.clone(), "auto-subdivide")
            .expect("a valid document replaces");
        assert_eq!(*s.doc(), other);
        assert!(s.undo());
        assert_eq!(*s.doc(), d);
    }

    #[test]
    fn a_new_structure_keeps_every_other_field_of_the_document() {
        let mut d = doc();
        d.min_shape_px = 3.0;
        let custom = crate::MaterialId(d.next_id);
        d.next_id += 1;
        let mut brick = d.materials[0].clone();
        brick.id = custom;
        brick.name = "brick".into();
        d.materials.push(brick);
        let mut light = d.light().clone();
        light.intensity = 0.7;
        d.set_light(light).expect("light");
        let mut r = d.render_settings().clone();
        r.ssao.radius_m = 0.9;
        d.set_render_settings(r).expect("settings");
        // A structure built elsewhere on the same photo, with ids of its own.
        let mut built = Facade::new(d.photo().clone(), 0.5).expect("built");
        let root = built.tree().root();
        let cols = built.split(root, Axis::X, &[30.0, 60.0]).expect("split");
        built.create_group(&cols[..2], "pair").expect("group");
        let out = d.with_structure_of(&built).expect("same photo");
        let rects = |f: &Facade| f.tree().leaves().map(|l| l.rect).collect::<Vec<_>>();
        assert_eq!(rects(&out), rects(&built), "the built structure");
        assert_eq!(out.tree().root(), d.tree().root(), "the root keeps its id");
        // Every other shape and group has an id the old document never used.
        assert!(
            out.tree()
                .shapes
                .keys()
                .filter(|&&id| id != out.tree().root())
                .all(|id| id.0 >= d.next_id && d.tree().get(*id).is_none())
        );
        let members = |f: &Facade| {
            f.groups()
                .iter()
                .map(|g| {
                    g.members
                        .iter()
                        .map(|m| f.tree().get(*m).unwrap().rect)
                        .collect::<Vec<_>>()
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(members(&out), members(&built), "groups follow their shapes");
        assert!(out.groups().iter().all(|g| g.id.0 >= d.next_id));
        assert_eq!(
            (out.metres_per_px(), out.light(), out.render_settings()),
            (d.metres_per_px(), d.light(), d.render_settings())
        );
        // The minimum is the document's, lowered to the structure's when that made smaller
        // shapes (a minimum of 3 px against the built one's 2).
        assert_eq!(out.min_shape_px(), 2.0);
        let mut coarse = built.clone();
        coarse.min_shape_px = 5.0;
        assert_eq!(
            d.with_structure_of(&coarse)
                .expect("same photo")
                .min_shape_px(),
            3.0
        );
        assert!(
            out.materials().iter().any(|m| m.name == "brick"),
            "custom material kept"
        );
        assert_eq!(out.camera(), d.camera());
        assert!(crate::validate::check(&out).is_ok());
        let mut other_photo = d.photo().clone();
        other_photo.width_px = 50;
        let mut small = built.clone();
        small.photo = other_photo;
        assert!(
            d.with_structure_of(&small).is_err(),
            "another photo's structure is refused"
        );
    }
}
