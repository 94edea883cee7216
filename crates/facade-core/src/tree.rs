//! The shape tree: every shape is a rectangle in photo space; a split replaces a leaf by children
//! that exactly tile it along one axis.
//!
//! The mutating operations here are crate-private and may leave the tree half-edited when they
//! fail: [`crate::Facade`] runs them on a copy and keeps the copy only on success.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{EditError, EditResult, finite};
use crate::rect::remap;
use crate::{Axis, LeafAttrs, Rect, ShapeId};

/// What a shape is: a leaf with attributes, or split into children along an axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Node {
    Leaf(LeafAttrs),
    Split {
        axis: Axis,
        /// Children in order of increasing coordinate; they tile the parent along `axis`.
        children: Vec<ShapeId>,
    },
}

/// One node of the tree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shape {
    pub id: ShapeId,
    /// The rectangle in photo pixels.
    pub rect: Rect,
    /// The parent, derived from the tree when it is loaded (not stored in files).
    #[serde(skip)]
    pub parent: Option<ShapeId>,
    pub node: Node,
}

impl Shape {
    pub fn is_leaf(&self) -> bool {
        matches!(self.node, Node::Leaf(_))
    }

    pub fn leaf(&self) -> Option<&LeafAttrs> {
        match &self.node {
            Node::Leaf(a) => Some(a),
            Node::Split { .. } => None,
        }
    }

    /// Children in order; empty for a leaf.
    pub fn children(&self) -> &[ShapeId] {
        match &self.node {
            Node::Leaf(_) => &[],
            Node::Split { children, .. } => children,
        }
    }

    /// The axis of the split, if any.
    pub fn split_axis(&self) -> Option<Axis> {
        match &self.node {
            Node::Leaf(_) => None,
            Node::Split { axis, .. } => Some(*axis),
        }
    }
}

/// The file form of a tree: shapes as a list.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TreeFile {
    root: ShapeId,
    shapes: Vec<Shape>,
}

/// A tree of shapes with a single root covering the whole photo.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TreeFile", into = "TreeFile")]
pub struct ShapeTree {
    pub(crate) root: ShapeId,
    pub(crate) shapes: BTreeMap<ShapeId, Shape>,
}

impl TryFrom<TreeFile> for ShapeTree {
    type Error = String;
    fn try_from(file: TreeFile) -> Result<Self, String> {
        let mut shapes = BTreeMap::new();
        for shape in file.shapes {
            let id = shape.id;
            if shapes.insert(id, shape).is_some() {
                return Err(format!("duplicate shape id {id}"));
            }
        }
        Ok(Self {
            root: file.root,
            shapes,
        })
    }
}

impl From<ShapeTree> for TreeFile {
    fn from(tree: ShapeTree) -> Self {
        Self {
            root: tree.root,
            shapes: tree.shapes.into_values().collect(),
        }
    }
}

impl ShapeTree {
    /// A tree with one leaf, `root`, covering `rect`.
    pub fn new(root: ShapeId, rect: Rect) -> Self {
        let shape = Shape {
            id: root,
            rect,
            parent: None,
            node: Node::Leaf(LeafAttrs::default()),
        };
        Self {
            root,
            shapes: BTreeMap::from([(root, shape)]),
        }
    }

    pub fn root(&self) -> ShapeId {
        self.root
    }

    pub fn get(&self, id: ShapeId) -> Option<&Shape> {
        self.shapes.get(&id)
    }

    pub(crate) fn shape(&self, id: ShapeId) -> EditResult<&Shape> {
        self.shapes.get(&id).ok_or(EditError::UnknownShape(id))
    }

    fn shape_mut(&mut self, id: ShapeId) -> EditResult<&mut Shape> {
        self.shapes.get_mut(&id).ok_or(EditError::UnknownShape(id))
    }

    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// All shapes in id order.
    pub fn shapes(&self) -> impl Iterator<Item = &Shape> {
        self.shapes.values()
    }

    /// Leaves in id order.
    pub fn leaves(&self) -> impl Iterator<Item = &Shape> {
        self.shapes.values().filter(|s| s.is_leaf())
    }

    /// `id` and all its descendants, depth first, parents before children.
    pub fn subtree(&self, id: ShapeId) -> Vec<ShapeId> {
        let mut out = Vec::new();
        let mut stack = vec![id];
        while let Some(s) = stack.pop() {
            if let Some(shape) = self.shapes.get(&s) {
                out.push(s);
                stack.extend(shape.children().iter().rev());
            }
        }
        out
    }

    /// The leaves at or below `id`.
    pub fn leaves_under(&self, id: ShapeId) -> Vec<ShapeId> {
        self.subtree(id)
            .into_iter()
            .filter(|s| self.shapes[s].is_leaf())
            .collect()
    }

    /// Whether `ancestor` is `id` or one of its ancestors.
    pub fn is_ancestor_or_self(&self, ancestor: ShapeId, id: ShapeId) -> bool {
        let mut cur = Some(id);
        while let Some(c) = cur {
            if c == ancestor {
                return true;
            }
            cur = self.shapes.get(&c).and_then(|s| s.parent);
        }
        false
    }

    /// The split positions of a split shape: the boundaries between consecutive children.
    pub fn split_lines(&self, id: ShapeId) -> EditResult<Vec<f64>> {
        let shape = self.shape(id)?;
        let Node::Split { axis, children } = &shape.node else {
            return Err(EditError::NotSplit(id));
        };
        children[..children.len() - 1]
            .iter()
            .map(|c| Ok(self.shape(*c)?.rect.range(*axis).1))
            .collect()
    }

    /// The leaf containing the photo point `(x, y)`, if any.
    pub fn leaf_at(&self, x: f64, y: f64) -> Option<ShapeId> {
        let mut cur = self.shapes.get(&self.root)?;
        if !cur.rect.contains(x, y) {
            return None;
        }
        loop {
            let next = cur
                .children()
                .iter()
                .map(|c| &self.shapes[c])
                .find(|c| c.rect.contains(x, y));
            match next {
                Some(n) => cur = n,
                None => return cur.is_leaf().then_some(cur.id),
            }
        }
    }

    /// Splits leaf `id` at the given absolute positions along `axis`. The children inherit the
    /// leaf's attributes. Returns the new children in order.
    pub(crate) fn split(
        &mut self,
        id: ShapeId,
        axis: Axis,
        positions: &[f64],
        min_size: f64,
        next_id: &mut u64,
    ) -> EditResult<Vec<ShapeId>> {
        let shape = self.shape(id)?;
        let Node::Leaf(attrs) = &shape.node else {
            return Err(EditError::NotALeaf(id));
        };
        if positions.is_empty() {
            return Err(EditError::NoPositions);
        }
        let (start, end) = shape.rect.range(axis);
        let mut cuts = Vec::with_capacity(positions.len() + 2);
        cuts.push(start);
        for &p in positions {
            finite("split position", p)?;
            if p <= start || p >= end {
                return Err(EditError::PositionOutside {
                    shape: id,
                    axis,
                    position: p,
                    start,
                    end,
                });
            }
            cuts.push(p);
        }
        cuts.push(end);
        cuts[1..positions.len() + 1].sort_by(f64::total_cmp);
        for w in cuts.windows(2) {
            if w[1] - w[0] < min_size {
                return Err(EditError::TooThin {
                    shape: id,
                    axis,
                    size: w[1] - w[0],
                    min: min_size,
                });
            }
        }
        let (rect, attrs) = (shape.rect, attrs.clone());
        let mut children = Vec::with_capacity(cuts.len() - 1);
        for w in cuts.windows(2) {
            let cid = ShapeId(*next_id);
            *next_id += 1;
            let child = Shape {
                id: cid,
                rect: rect.with_range(axis, w[0], w[1]),
                parent: Some(id),
                node: Node::Leaf(attrs.clone()),
            };
            self.shapes.insert(cid, child);
            children.push(cid);
        }
        self.shape_mut(id)?.node = Node::Split {
            axis,
            children: children.clone(),
        };
        Ok(children)
    }

    /// Moves split line `line` of `id` (between children `line` and `line + 1`) to `position`.
    /// The two children resize; their descendants follow proportionally.
    pub(crate) fn move_split(
        &mut self,
        id: ShapeId,
        line: usize,
        position: f64,
        min_size: f64,
    ) -> EditResult<()> {
        finite("split position", position)?;
        let (axis, a, b) = self.line_neighbours(id, line)?;
        let (a0, a1) = self.shape(a)?.rect.range(axis);
        let (b0, b1) = self.shape(b)?.rect.range(axis);
        if position <= a0 || position >= b1 {
            return Err(EditError::PositionOutside {
                shape: id,
                axis,
                position,
                start: a0,
                end: b1,
            });
        }
        self.remap_subtree(a, axis, (a0, a1), (a0, position));
        self.remap_subtree(b, axis, (b0, b1), (position, b1));
        for s in self.subtree(a).into_iter().chain(self.subtree(b)) {
            let size = self.shapes[&s].rect.size(axis);
            if size < min_size {
                return Err(EditError::TooThin {
                    shape: s,
                    axis,
                    size,
                    min: min_size,
                });
            }
        }
        Ok(())
    }

    /// Removes split line `line` of `id`, merging its two neighbours into one leaf that keeps the
    /// first neighbour's id and the attributes of its first leaf. When only one child would remain,
    /// `id` itself becomes a leaf again. Returns the ids that no longer exist.
    pub(crate) fn remove_split(&mut self, id: ShapeId, line: usize) -> EditResult<Vec<ShapeId>> {
        let (axis, a, b) = self.line_neighbours(id, line)?;
        let attrs = self.first_leaf_attrs(a);
        let b_end = self.shape(b)?.rect.range(axis).1;
        let mut removed: Vec<ShapeId> = self.subtree(a).into_iter().skip(1).collect();
        removed.extend(self.subtree(b));
        for r in &removed {
            self.shapes.remove(r);
        }
        let merged = self.shape_mut(a)?;
        let a0 = merged.rect.range(axis).0;
        merged.rect = merged.rect.with_range(axis, a0, b_end);
        merged.node = Node::Leaf(attrs.clone());
        let parent = self.shape_mut(id)?;
        if let Node::Split { children, .. } = &mut parent.node {
            children.remove(line + 1);
            if children.len() == 1 {
                parent.node = Node::Leaf(attrs);
                self.shapes.remove(&a);
                removed.push(a);
            }
        }
        Ok(removed)
    }

    /// Sets the attributes of leaf `id` through `f`.
    pub(crate) fn edit_leaf(
        &mut self,
        id: ShapeId,
        f: impl FnOnce(&mut LeafAttrs),
    ) -> EditResult<()> {
        match &mut self.shape_mut(id)?.node {
            Node::Leaf(attrs) => {
                f(attrs);
                Ok(())
            }
            Node::Split { .. } => Err(EditError::NotALeaf(id)),
        }
    }

    fn first_leaf_attrs(&self, id: ShapeId) -> LeafAttrs {
        self.leaves_under(id)
            .first()
            .and_then(|l| self.shapes[l].leaf().cloned())
            .unwrap_or_default()
    }

    /// The axis and the two children on either side of split line `line` of `id`.
    fn line_neighbours(&self, id: ShapeId, line: usize) -> EditResult<(Axis, ShapeId, ShapeId)> {
        let shape = self.shape(id)?;
        let Node::Split { axis, children } = &shape.node else {
            return Err(EditError::NotSplit(id));
        };
        if line + 1 >= children.len() {
            return Err(EditError::NoSuchLine {
                shape: id,
                index: line,
                lines: children.len() - 1,
            });
        }
        Ok((*axis, children[line], children[line + 1]))
    }

    /// Remaps the range along `axis` of `id` and all its descendants from `old` to `new`.
    fn remap_subtree(&mut self, id: ShapeId, axis: Axis, old: (f64, f64), new: (f64, f64)) {
        for s in self.subtree(id) {
            let shape = self.shapes.get_mut(&s).expect("subtree ids exist");
            let (v0, v1) = shape.rect.range(axis);
            let n0 = remap(v0, old.0, old.1, new.0, new.1);
            let n1 = remap(v1, old.0, old.1, new.0, new.1);
            shape.rect = shape.rect.with_range(axis, n0, n1);
        }
    }
}
