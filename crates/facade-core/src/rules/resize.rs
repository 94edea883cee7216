//! Evaluating the rules at another size: repeats gain or lose copies, floating parts share the
//! space the fixed parts leave, fixed parts keep their metres. The result is a new document
//! and, for every leaf, the part of the source photo it copies.
//!
//! A resize from a document works on its derivation (every shape with its own sizes), so a
//! resize to the document's own size reproduces its tree exactly; a resize from a grammar alone
//! (`facade resize RULES.json`) uses the rules' mean sizes.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::{Body, Grammar, Part, RulesError, Sizing};
use crate::{
    Axis, Facade, Group, GroupId, LeafAttrs, Node, PhotoRef, Rect, Shape, ShapeId, ShapeTree,
};

/// Most shapes a resize may make.
pub const MAX_RESIZE_LEAVES: usize = 200_000;
/// Most pixels the resized photo may have (64 Mi px, 192 MiB of RGB).
pub const MAX_RESIZE_PIXELS: u64 = 64 << 20;

/// A shape of the source, as the rules see it: its symbol and what it is made of.
#[derive(Clone, Debug)]
pub(crate) struct Inst {
    pub symbol: usize,
    /// The shape it stands for in the source document (none when made from rules alone).
    pub source: Option<ShapeId>,
    /// Its rectangle in the source photo: the texture of a terminal.
    pub rect_px: Rect,
    pub node: InstNode,
}

#[derive(Clone, Debug)]
pub(crate) enum InstNode {
    /// A leaf, or a subtree whose leaves are all alike (copied and stretched as one).
    Terminal(LeafAttrs),
    Split {
        axis: Axis,
        parts: Vec<InstPart>,
    },
}

#[derive(Clone, Debug)]
pub(crate) enum InstPart {
    One(Child),
    /// The copies of a repeated pattern, each the pattern's children in order.
    Repeat(Vec<Vec<Child>>),
}

#[derive(Clone, Debug)]
pub(crate) struct Child {
    /// Size along the split axis in the source, photo pixels.
    pub size_px: f64,
    pub sizing: Sizing,
    pub inst: Arc<Inst>,
}

/// A resized facade.
#[derive(Clone, Debug)]
pub struct Resized {
    /// The new document. Its photo reference names the photo the caller is to write (same
    /// size, a placeholder hash): replace it with [`Facade::set_photo`] once written.
    pub doc: Facade,
    /// Every leaf of `doc` with the rectangle of the source photo it copies (source pixels).
    pub sources: Vec<(ShapeId, Rect)>,
    /// Copies per repeat in the source (0 from rules alone, which do not record it) and in
    /// the result, in the order the repeats were met.
    pub repeat_counts: Vec<(String, usize, usize)>,
}

/// What a resize needs besides the derivation.
pub(crate) struct Context<'a> {
    pub symbols: Vec<&'a str>,
    pub metres_per_px: f64,
    pub min_shape_px: f64,
    /// The source document, when resizing one (for flat subtrees, groups and overrides).
    pub source: Option<&'a Facade>,
    pub template: &'a Facade,
}

/// The new photo's size in pixels for a size in metres, refused beyond the limits.
pub(crate) fn size_px(
    width_m: f64,
    height_m: f64,
    metres_per_px: f64,
    min_shape_px: f64,
) -> Result<(u32, u32), RulesError> {
    for (what, v) in [("width in metres", width_m), ("height in metres", height_m)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(RulesError::BadSize { what, value: v });
        }
    }
    let (w, h) = (
        (width_m / metres_per_px).round(),
        (height_m / metres_per_px).round(),
    );
    let side = f64::from(crate::MAX_PHOTO_SIDE_PX);
    if w > side || h > side || w * h > MAX_RESIZE_PIXELS as f64 {
        return Err(RulesError::TooManyPixels {
            width_px: w,
            height_px: h,
            metres_per_px,
        });
    }
    let min = min_shape_px.max(2.0);
    if w < min || h < min {
        return Err(RulesError::TooSmall {
            symbol: "the facade".into(),
            axis: if w < min { Axis::X } else { Axis::Y },
            need_m: min * metres_per_px,
            got_m: w.min(h) * metres_per_px,
        });
    }
    Ok((w as u32, h as u32))
}

/// [`size_px`], refusing a size the derivation `root` cannot fill: each axis needs at least
/// [`min_inner`] (its fixed parts, and room for the smallest shapes, all the way down), so the
/// error gives the facade's real minimum (it gave two smallest shapes, 150 times too little).
pub(crate) fn size_with_room(
    root: &Inst,
    width_m: f64,
    height_m: f64,
    metres_per_px: f64,
    min_shape_px: f64,
) -> Result<(u32, u32), RulesError> {
    let sized = size_px(width_m, height_m, metres_per_px, min_shape_px);
    if matches!(sized, Ok(_) | Err(RulesError::TooSmall { .. })) {
        for (axis, got_m) in [(Axis::X, width_m), (Axis::Y, height_m)] {
            let need = min_inner(root, axis, min_shape_px.max(2.0));
            if (got_m / metres_per_px).round() < need * (1.0 - 1e-9) {
                return Err(RulesError::TooSmall {
                    symbol: "the facade".into(),
                    axis,
                    need_m: need * metres_per_px,
                    got_m,
                });
            }
        }
    }
    sized
}

struct Builder<'a> {
    cx: &'a Context<'a>,
    shapes: BTreeMap<ShapeId, Shape>,
    next_id: u64,
    sources: Vec<(ShapeId, Rect)>,
    /// New shapes by the source shape they derive from.
    derived: BTreeMap<ShapeId, Vec<ShapeId>>,
    /// New terminal shapes by symbol (groups for a resize from rules alone).
    by_symbol: BTreeMap<usize, Vec<ShapeId>>,
    repeat_counts: Vec<(String, usize, usize)>,
    /// Shapes made so far.
    allocated: usize,
}

/// Evaluates `root` over a `width_px` x `height_px` photo.
pub(crate) fn evaluate(
    cx: &Context<'_>,
    root: &Inst,
    photo: PhotoRef,
) -> Result<Resized, RulesError> {
    let (w, h) = (f64::from(photo.width_px), f64::from(photo.height_px));
    let first_id = cx
        .template
        .materials
        .iter()
        .map(|m| m.id.0)
        .max()
        .unwrap_or(0)
        + 1;
    let mut b = Builder {
        cx,
        shapes: BTreeMap::new(),
        next_id: first_id,
        sources: Vec::new(),
        derived: BTreeMap::new(),
        by_symbol: BTreeMap::new(),
        repeat_counts: Vec::new(),
        allocated: 0,
    };
    let root_id = b.build(root, Rect::new(0.0, 0.0, w, h), None)?;
    let mut doc = Facade::new(photo, cx.metres_per_px)?;
    let t = cx.template;
    doc.min_shape_px = cx.min_shape_px;
    doc.materials = t.materials.clone();
    doc.render = t.render.clone();
    // The light and camera keep their direction and distance relative to the new facade.
    let (old_w, old_h) = t.size_m();
    let (new_w, new_h) = doc.size_m();
    let shift = glam::DVec3::new((new_w - old_w) / 2.0, (new_h - old_h) / 2.0, 0.0);
    let zoom = new_w.max(new_h) / old_w.max(old_h).max(1e-9);
    let mut light = t.light.clone();
    light.look_at_m += shift;
    light.position_m = light.look_at_m + (t.light.position_m - t.light.look_at_m) * zoom;
    doc.light = light;
    let mut camera = t.camera.clone();
    camera.target_m += shift;
    camera.distance_m = (camera.distance_m * zoom).clamp(
        crate::ranges::CAMERA_DISTANCE_M.min,
        crate::ranges::CAMERA_DISTANCE_M.max,
    );
    doc.camera = camera;
    doc.tree = ShapeTree {
        root: root_id,
        shapes: std::mem::take(&mut b.shapes),
    };
    b.regroup(&mut doc);
    doc.next_id = b.next_id;
    crate::validate::check(&doc).map_err(crate::EditError::from)?;
    Ok(Resized {
        doc,
        sources: b.sources,
        repeat_counts: b.repeat_counts,
    })
}

impl Builder<'_> {
    fn alloc(&mut self) -> Result<ShapeId, RulesError> {
        if self.allocated >= MAX_RESIZE_LEAVES {
            return Err(RulesError::TooManyLeaves);
        }
        self.allocated += 1;
        let id = ShapeId(self.next_id);
        self.next_id += 1;
        Ok(id)
    }

    fn insert(&mut self, id: ShapeId, rect: Rect, parent: Option<ShapeId>, node: Node) {
        self.shapes.insert(
            id,
            Shape {
                id,
                rect,
                parent,
                node,
            },
        );
    }

    fn build(
        &mut self,
        inst: &Inst,
        rect: Rect,
        parent: Option<ShapeId>,
    ) -> Result<ShapeId, RulesError> {
        let id = self.alloc()?;
        self.fill(id, inst, rect, parent)?;
        Ok(id)
    }

    /// Makes shape `id` at `rect` from `inst`.
    fn fill(
        &mut self,
        id: ShapeId,
        inst: &Inst,
        rect: Rect,
        parent: Option<ShapeId>,
    ) -> Result<(), RulesError> {
        if let Some(s) = inst.source {
            self.derived.entry(s).or_default().push(id);
        }
        match &inst.node {
            InstNode::Terminal(attrs) => {
                self.by_symbol.entry(inst.symbol).or_default().push(id);
                let subtree = self
                    .cx
                    .source
                    .zip(inst.source)
                    .filter(|(doc, s)| doc.tree.get(*s).is_some_and(|s| !s.is_leaf()));
                match subtree {
                    Some((doc, s)) if self.fits(doc, s, inst.rect_px, rect) => {
                        self.copy_subtree(doc, s, id, inst.rect_px, rect, parent)?;
                    }
                    _ => {
                        self.insert(id, rect, parent, Node::Leaf(attrs.clone()));
                        self.sources.push((id, inst.rect_px));
                    }
                }
            }
            InstNode::Split { axis, parts } => {
                let axis = *axis;
                let symbol = self.cx.symbols[inst.symbol];
                let same_place = inst.source.is_some() && inst.rect_px == rect;
                let placed = self.layout(symbol, axis, parts, rect, same_place)?;
                if let [(only, r)] = placed.as_slice() {
                    // One copy of a repeat left alone: the shape is that copy (a split needs
                    // two children).
                    return self.fill(id, &only.inst, *r, parent);
                }
                let mut children = Vec::with_capacity(placed.len());
                for (child, r) in placed {
                    children.push(self.build(&child.inst, r, Some(id))?);
                }
                self.insert(id, rect, parent, Node::Split { axis, children });
            }
        }
        Ok(())
    }

    /// Whether the source subtree `s`, stretched from `from` to `to`, keeps every shape at
    /// least the minimum size (else it is copied as one leaf).
    fn fits(&self, doc: &Facade, s: ShapeId, from: Rect, to: Rect) -> bool {
        let (kx, ky) = (to.width() / from.width(), to.height() / from.height());
        let min = self.cx.min_shape_px;
        doc.tree.subtree(s).iter().all(|c| {
            let r = doc.tree.shapes[c].rect;
            r.width() * kx >= min && r.height() * ky >= min
        })
    }

    /// Copies the source subtree under `s` to `to` as shape `id`, stretched.
    fn copy_subtree(
        &mut self,
        doc: &Facade,
        s: ShapeId,
        id: ShapeId,
        from: Rect,
        to: Rect,
        parent: Option<ShapeId>,
    ) -> Result<(), RulesError> {
        let src = &doc.tree.shapes[&s];
        let rect = if from == to {
            src.rect
        } else {
            // `remap` keeps the ends of the range exactly, so children still tile exactly.
            let map = |axis: Axis| {
                let (v0, v1) = src.rect.range(axis);
                let ((f0, f1), (t0, t1)) = (from.range(axis), to.range(axis));
                (
                    crate::rect::remap(v0, f0, f1, t0, t1),
                    crate::rect::remap(v1, f0, f1, t0, t1),
                )
            };
            let ((x0, x1), (y0, y1)) = (map(Axis::X), map(Axis::Y));
            Rect::new(x0, y0, x1, y1)
        };
        match &src.node {
            Node::Leaf(attrs) => {
                self.insert(id, rect, parent, Node::Leaf(attrs.clone()));
                self.sources.push((id, src.rect));
            }
            Node::Split { axis, children } => {
                let mut ids = Vec::with_capacity(children.len());
                for &c in children {
                    let cid = self.alloc()?;
                    self.derived.entry(c).or_default().push(cid);
                    self.copy_subtree(doc, c, cid, from, to, Some(id))?;
                    ids.push(cid);
                }
                self.insert(
                    id,
                    rect,
                    parent,
                    Node::Split {
                        axis: *axis,
                        children: ids,
                    },
                );
            }
        }
        Ok(())
    }

    /// The children of a split and their rectangles inside `rect`.
    fn layout<'p>(
        &mut self,
        symbol: &str,
        axis: Axis,
        parts: &'p [InstPart],
        rect: Rect,
        same_place: bool,
    ) -> Result<Vec<(&'p Child, Rect)>, RulesError> {
        let (start, end) = rect.range(axis);
        let size = end - start;
        let singles: f64 = parts
            .iter()
            .filter_map(|p| match p {
                InstPart::One(c) => Some(c.size_px),
                InstPart::Repeat(_) => None,
            })
            .sum();
        let repeated: f64 = parts
            .iter()
            .filter_map(|p| match p {
                InstPart::Repeat(copies) => {
                    Some(copies.iter().flatten().map(|c| c.size_px).sum::<f64>())
                }
                InstPart::One(_) => None,
            })
            .sum();
        let f = if repeated > 0.0 {
            ((size - singles) / repeated).max(0.0)
        } else {
            1.0
        };
        let mut counts: Vec<usize> = Vec::with_capacity(parts.len());
        for p in parts {
            counts.push(match p {
                InstPart::One(_) => 1,
                InstPart::Repeat(copies) => {
                    let n = (copies.len() as f64 * f).round();
                    if n > MAX_RESIZE_LEAVES as f64 {
                        return Err(RulesError::TooManyLeaves);
                    }
                    (n as usize).max(1)
                }
            });
        }
        let children: usize = parts
            .iter()
            .zip(&counts)
            .map(|(p, n)| match p {
                InstPart::One(_) => 1,
                InstPart::Repeat(copies) => n * copies.first().map_or(0, Vec::len),
            })
            .sum();
        if children > MAX_RESIZE_LEAVES {
            return Err(RulesError::TooManyLeaves);
        }
        let unchanged = parts.iter().zip(&counts).all(|(p, n)| match p {
            InstPart::One(_) => true,
            InstPart::Repeat(copies) => copies.len() == *n,
        });
        if same_place && unchanged {
            // Where its source was, at its source's size: exactly the source's children.
            return Ok(expand(parts, &counts)
                .into_iter()
                .map(|c| (c, c.inst.rect_px))
                .collect());
        }
        let attempt = |counts: &[usize]| {
            let sequence = expand(parts, counts);
            self.scale(symbol, axis, &sequence, size)
                .map(|sizes| (sequence, sizes))
        };
        let (sequence, sizes) = match attempt(&counts) {
            Ok(found) => found,
            Err(RulesError::TooSmall { .. }) if counts.iter().any(|n| *n > 1) => {
                // Fewer copies: the most that fit, by bisection on a share of the counts
                // (fewer copies leave the floating parts more room).
                let scaled = |share: f64| -> Vec<usize> {
                    parts
                        .iter()
                        .zip(&counts)
                        .map(|(p, &n)| match p {
                            InstPart::One(_) => 1,
                            InstPart::Repeat(_) => ((n as f64 * share).floor() as usize).max(1),
                        })
                        .collect()
                };
                let mut best = (scaled(0.0), attempt(&scaled(0.0))?);
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    let c = scaled(mid);
                    match attempt(&c) {
                        Ok(found) => {
                            lo = mid;
                            best = (c, found);
                        }
                        Err(RulesError::TooSmall { .. }) => hi = mid,
                        Err(e) => return Err(e),
                    }
                }
                counts = best.0;
                best.1
            }
            Err(e) => return Err(e),
        };
        for (p, n) in parts.iter().zip(&counts) {
            if let InstPart::Repeat(copies) = p {
                // From rules alone, the source's count is not known: 0.
                let from = if self.cx.source.is_some() {
                    copies.len()
                } else {
                    0
                };
                self.repeat_counts.push((symbol.to_owned(), from, *n));
            }
        }
        let mut out = Vec::with_capacity(sequence.len());
        let mut pos = start;
        let last = sequence.len() - 1;
        for (i, (c, s)) in sequence.into_iter().zip(sizes).enumerate() {
            let next = if i == last { end } else { pos + s };
            out.push((c, rect.with_range(axis, pos, next)));
            pos = next;
        }
        Ok(out)
    }

    /// Sizes along the axis: fixed children keep theirs, floating ones share the rest.
    fn scale(
        &self,
        symbol: &str,
        axis: Axis,
        sequence: &[&Child],
        size: f64,
    ) -> Result<Vec<f64>, RulesError> {
        let min = self.cx.min_shape_px;
        let mpp = self.cx.metres_per_px;
        let fixed: f64 = sequence
            .iter()
            .filter(|c| c.sizing == Sizing::Fixed)
            .map(|c| c.size_px)
            .sum();
        let floating: f64 = sequence
            .iter()
            .filter(|c| c.sizing == Sizing::Floating)
            .map(|c| c.size_px)
            .sum();
        let slack = 1e-9 * size.abs().max(1.0);
        // Within the document's own tolerance for its minimum (see `validate`).
        let min_ok = min * (1.0 - 1e-10);
        let smallest_fixed = sequence
            .iter()
            .filter(|c| c.sizing == Sizing::Fixed)
            .map(|c| c.size_px)
            .fold(f64::INFINITY, f64::min);
        if floating <= 0.0 {
            if (size - fixed).abs() <= slack && smallest_fixed >= min_ok {
                return Ok(sequence.iter().map(|c| c.size_px).collect());
            }
            return Err(RulesError::NothingFloats {
                symbol: symbol.to_owned(),
                axis,
                fixed_m: fixed * mpp,
                got_m: size * mpp,
            });
        }
        let mut k = (size - fixed) / floating;
        if (k - 1.0).abs() < 1e-12 {
            k = 1.0;
        }
        let smallest_floating = sequence
            .iter()
            .filter(|c| c.sizing == Sizing::Floating)
            .map(|c| c.size_px)
            .fold(f64::INFINITY, f64::min);
        if k * smallest_floating < min_ok || smallest_fixed < min_ok {
            // The floating parts share one scale: the smallest that leaves each of them room
            // for its own content (its fixed parts and smallest shapes, all the way down), not
            // only for one smallest shape, which understated the need 150 times over.
            return Err(RulesError::TooSmall {
                symbol: symbol.to_owned(),
                axis,
                need_m: least_size(sequence, axis, min) * mpp,
                got_m: size * mpp,
            });
        }
        Ok(sequence
            .iter()
            .map(|c| match c.sizing {
                Sizing::Fixed => c.size_px,
                Sizing::Floating => c.size_px * k,
            })
            .collect())
    }

    /// Groups of the new document: the shapes derived from one source group's members (from a
    /// document), or the terminals of one symbol (from rules alone); the user's fixed/floating
    /// decisions follow the shapes they were made on.
    fn regroup(&mut self, doc: &mut Facade) {
        let mut groups: Vec<(String, Vec<ShapeId>)> = Vec::new();
        if let Some(src) = self.cx.source {
            for g in &src.groups {
                let members: Vec<ShapeId> = g
                    .members
                    .iter()
                    .flat_map(|m| self.derived.get(m).into_iter().flatten().copied())
                    .collect();
                groups.push((g.name.clone(), members));
            }
            for o in &src.sizing {
                for &d in self.derived.get(&o.shape).into_iter().flatten() {
                    doc.sizing.push(crate::SizingOverride {
                        shape: d,
                        sizing: o.sizing,
                    });
                }
            }
            doc.sizing.sort_by_key(|o| o.shape);
            doc.sizing.dedup_by_key(|o| o.shape);
        } else {
            for (symbol, members) in &self.by_symbol {
                groups.push((self.cx.symbols[*symbol].to_owned(), members.clone()));
            }
        }
        // A shape made from two sources (a repeat left with one copy) joins the first group
        // only, and a group never holds a shape and its ancestor.
        let mut used = std::collections::BTreeSet::new();
        for (name, members) in groups {
            let mut kept: Vec<ShapeId> = Vec::new();
            for m in members {
                let nested = kept.iter().any(|k| {
                    doc.tree.is_ancestor_or_self(*k, m) || doc.tree.is_ancestor_or_self(m, *k)
                });
                if !used.contains(&m) && !nested {
                    kept.push(m);
                }
            }
            if kept.len() >= 2 {
                used.extend(kept.iter().copied());
                let id = GroupId(self.next_id);
                self.next_id += 1;
                doc.groups.push(Group {
                    id,
                    name,
                    members: kept,
                });
            }
        }
    }
}

/// The children in order with `counts[i]` copies of each repeat; copies beyond or below the
/// source's count are taken evenly from the source's copies, first and last kept.
fn expand<'p>(parts: &'p [InstPart], counts: &[usize]) -> Vec<&'p Child> {
    let mut out = Vec::new();
    for (p, &n) in parts.iter().zip(counts) {
        match p {
            InstPart::One(c) => out.push(c),
            InstPart::Repeat(copies) => {
                let n0 = copies.len();
                for j in 0..n {
                    let src = if n == n0 {
                        j
                    } else if n == 1 {
                        0
                    } else {
                        ((j * (n0 - 1)) as f64 / (n - 1) as f64).round() as usize
                    };
                    out.extend(copies[src.min(n0 - 1)].iter());
                }
            }
        }
    }
    out
}

/// The derivation of a grammar alone: every symbol at its rule's mean sizes, every repeat one
/// copy of its pattern (a resize chooses the count), terminals textured by their rule.
pub(crate) fn derivation_of(grammar: &Grammar) -> Result<Arc<Inst>, RulesError> {
    grammar.validate()?;
    let mut memo: BTreeMap<usize, Arc<Inst>> = BTreeMap::new();
    let index: BTreeMap<&str, usize> = grammar
        .rules
        .iter()
        .enumerate()
        .map(|(i, r)| (r.symbol.as_str(), i))
        .collect();
    inst_of(grammar, &index, index[grammar.axiom.as_str()], &mut memo)
}

fn inst_of(
    g: &Grammar,
    index: &BTreeMap<&str, usize>,
    symbol: usize,
    memo: &mut BTreeMap<usize, Arc<Inst>>,
) -> Result<Arc<Inst>, RulesError> {
    if let Some(i) = memo.get(&symbol) {
        return Ok(i.clone());
    }
    let rule = &g.rules[symbol];
    let px = |m: f64| m / g.metres_per_px;
    let inst = match &rule.body {
        Body::Terminal(t) => Inst {
            symbol,
            source: None,
            rect_px: t.texture_px,
            node: InstNode::Terminal(t.attrs()),
        },
        Body::Split { axis, parts } => {
            let mut child = |item: &super::Item| -> Result<Child, RulesError> {
                Ok(Child {
                    size_px: px(item.size_m),
                    sizing: item.sizing,
                    inst: inst_of(g, index, index[item.symbol.as_str()], memo)?,
                })
            };
            let mut out = Vec::with_capacity(parts.len());
            for p in parts {
                out.push(match p {
                    Part::One(item) => InstPart::One(child(item)?),
                    Part::Repeat(items) => InstPart::Repeat(vec![
                        items.iter().map(&mut child).collect::<Result<_, _>>()?,
                    ]),
                });
            }
            Inst {
                symbol,
                source: None,
                rect_px: Rect::new(0.0, 0.0, 0.0, 0.0),
                node: InstNode::Split {
                    axis: *axis,
                    parts: out,
                },
            }
        }
    };
    let inst = Arc::new(inst);
    memo.insert(symbol, inst.clone());
    Ok(inst)
}

/// The least size in photo pixels `inst` can take along `axis`, as [`Builder::scale`] lays a
/// split out: its fixed parts at their size, its floating parts at one shared scale that
/// leaves each of them its own least size (and `min_px`), each repeat at one copy; across a
/// split along the other axis, its largest child's. A bound for the error's advice.
fn min_inner(inst: &Inst, axis: Axis, min_px: f64) -> f64 {
    match &inst.node {
        InstNode::Terminal(_) => min_px,
        InstNode::Split { axis: a, parts } if *a == axis => {
            let sequence: Vec<&Child> = parts
                .iter()
                .flat_map(|p| match p {
                    InstPart::One(c) => vec![c],
                    InstPart::Repeat(copies) => {
                        copies.first().map_or(Vec::new(), |c| c.iter().collect())
                    }
                })
                .collect();
            least_size(&sequence, axis, min_px)
        }
        InstNode::Split { parts, .. } => parts
            .iter()
            .flat_map(|p| match p {
                InstPart::One(c) => vec![c],
                InstPart::Repeat(copies) => copies.iter().flatten().collect(),
            })
            .map(|c| min_inner(&c.inst, axis, min_px).max(min_px))
            .fold(min_px, f64::max),
    }
}

/// The least size along `axis` of a split's children laid out in `sequence`: the fixed ones
/// at their size, the floating ones at one shared scale that leaves each of them its own least
/// size ([`min_inner`], and `min_px`).
fn least_size(sequence: &[&Child], axis: Axis, min_px: f64) -> f64 {
    let along = |sizing: Sizing| {
        sequence
            .iter()
            .filter(move |c| c.sizing == sizing)
            .map(|c| c.size_px)
    };
    let k = sequence
        .iter()
        .filter(|c| c.sizing == Sizing::Floating && c.size_px > 0.0)
        .map(|c| min_inner(&c.inst, axis, min_px).max(min_px) / c.size_px)
        .fold(0.0, f64::max);
    along(Sizing::Fixed).sum::<f64>() + k * along(Sizing::Floating).sum::<f64>()
}
