//! From a document's tree to its grammar.
//!
//! 1. A subtree whose leaves are all alike (same depth, material, opacity; nothing below it
//!    decided fixed or floating by hand) is one terminal: splitting a wall into plain pieces
//!    changes nothing that the rules can express.
//! 2. Shapes get symbols bottom-up: two shapes share one when they are alike (same structure,
//!    that is the same child symbols, or the same leaf attributes; width and height within
//!    [`ExtractOptions::size_tolerance`]; terminals' textures within
//!    [`ExtractOptions::texture_tolerance`]), or when they are in one group and have the same
//!    structure.
//! 3. Each split's child symbols are cut into repeats: the longest run of copies of one
//!    pattern (at most [`ExtractOptions::max_period`] symbols, at least two copies), then the
//!    same on what is left either side.
//! 4. Fixed or floating (see [`SizingReason`]): in a split with a repeat, the repeated parts
//!    float and the rest is fixed; in one without, elements (leaves with a depth or a
//!    material) are fixed and plain wall floats, and the facade's bottom and top rows (ground
//!    floor, cornice) are fixed; when nothing would float, everything does.
//!    The user's decision on a shape overrides all of this.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;
use std::sync::Arc;

use super::resize::{Child, Inst, InstNode, InstPart};
use super::{Body, Grammar, GrammarSource, Item, Part, Rule, Sizing, SizingReason, Terminal};
use crate::{Axis, Facade, LeafAttrs, Node, ShapeId};

/// A small picture of a shape's texture: its luminance (0..1) on a 4 x 4 grid, row by row.
pub type TextureSignature = [f32; 16];

/// How alike two shapes must be to share a symbol.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtractOptions {
    /// Largest difference in width or height as a share of the larger (default 0.15).
    pub size_tolerance: f64,
    /// ... or in pixels, whichever is larger (default 3).
    pub size_tolerance_px: f64,
    /// Most symbols in a repeated pattern (default 4).
    pub max_period: usize,
    /// Largest RMS difference of two terminals' [`TextureSignature`]s (default 0.2).
    pub texture_tolerance: f32,
}

impl Default for ExtractOptions {
    fn default() -> Self {
        Self {
            size_tolerance: 0.15,
            size_tolerance_px: 3.0,
            max_period: 4,
            texture_tolerance: 0.2,
        }
    }
}

/// A document's grammar and what each shape became in it.
#[derive(Clone, Debug)]
pub struct Extraction {
    pub grammar: Grammar,
    /// The symbol of every shape the grammar names (shapes inside a terminal have none).
    pub symbol_of: BTreeMap<ShapeId, String>,
    /// Fixed or floating, and why, for every shape that is a part of a split.
    pub sizing_of: BTreeMap<ShapeId, (Sizing, SizingReason)>,
    pub(crate) derivation: Arc<Inst>,
    pub(crate) source: Facade,
}

#[derive(Clone, PartialEq, Eq, Hash)]
enum Key {
    Terminal {
        depth: u64,
        material: u64,
        opacity: u64,
    },
    Split {
        axis: Axis,
        children: Vec<usize>,
    },
}

struct Symbol {
    key: Key,
    exemplar: ShapeId,
    members: Vec<ShapeId>,
}

/// Extracts the grammar of `doc`. `document` names the document in the grammar's header;
/// `photo` is the photo's path as the rules file is to record it; `textures`, when given,
/// keeps terminals with different textures apart.
pub fn extract(
    doc: &Facade,
    document: &str,
    photo: PathBuf,
    textures: Option<&BTreeMap<ShapeId, TextureSignature>>,
    options: &ExtractOptions,
) -> Extraction {
    let tree = doc.tree();
    let order = tree.subtree(tree.root());
    let flat = flat_shapes(doc, &order);
    // Shapes the grammar names: the root and every child of a split that is not flat.
    let named: Vec<ShapeId> = order
        .iter()
        .copied()
        .filter(|s| {
            // A flat shape's children are flat too: only the outermost one is named.
            tree.get(*s)
                .and_then(|sh| sh.parent)
                .is_none_or(|p| !flat.contains_key(&p))
        })
        .collect();
    let mut symbols: Vec<Symbol> = Vec::new();
    let mut by_key: HashMap<Key, Vec<usize>> = HashMap::new();
    let mut sym_of: HashMap<ShapeId, usize> = HashMap::new();
    for &s in named.iter().rev() {
        let shape = &tree.shapes[&s];
        let key = match flat.get(&s) {
            Some(a) => Key::Terminal {
                depth: a.depth_m.to_bits(),
                material: a.material.0,
                opacity: a.opacity.to_bits(),
            },
            None => Key::Split {
                axis: shape
                    .split_axis()
                    .expect("a shape that is not flat is split"),
                children: shape.children().iter().map(|c| sym_of[c]).collect(),
            },
        };
        let candidates = by_key.entry(key.clone()).or_default();
        let mate = doc.group_of(s).and_then(|g| {
            g.members
                .iter()
                .filter_map(|m| sym_of.get(m))
                .find(|i| candidates.contains(i))
                .copied()
        });
        let alike = |i: &usize| {
            let e = &tree.shapes[&symbols[*i].exemplar];
            let close = |a: f64, b: f64| {
                (a - b).abs() <= (options.size_tolerance * a.max(b)).max(options.size_tolerance_px)
            };
            let sizes = close(e.rect.width(), shape.rect.width())
                && close(e.rect.height(), shape.rect.height());
            let texture = match (key_is_terminal(&key), textures) {
                (true, Some(t)) => match (t.get(&e.id), t.get(&s)) {
                    (Some(a), Some(b)) => rms(a, b) <= options.texture_tolerance,
                    _ => true,
                },
                _ => true,
            };
            sizes && texture
        };
        let found = mate.or_else(|| candidates.iter().copied().find(alike));
        let i = match found {
            Some(i) => i,
            None => {
                symbols.push(Symbol {
                    key,
                    exemplar: s,
                    members: Vec::new(),
                });
                let i = symbols.len() - 1;
                candidates.push(i);
                i
            }
        };
        symbols[i].members.push(s);
        sym_of.insert(s, i);
    }
    for sym in &mut symbols {
        // Members in reading order (top-down, left to right), the first one the exemplar.
        sym.members.reverse();
        sym.exemplar = sym.members[0];
    }

    // Symbols in order of first appearance, the axiom first.
    let mut rank: Vec<usize> = Vec::new();
    let mut seen = vec![false; symbols.len()];
    for s in &named {
        let i = sym_of[s];
        if !seen[i] {
            seen[i] = true;
            rank.push(i);
        }
    }
    let names = symbol_names(doc, &symbols, &rank);

    // Repeats and fixed/floating per split symbol.
    let mut layouts: HashMap<usize, Vec<Segment>> = HashMap::new();
    let mut decisions: HashMap<usize, Vec<(Sizing, SizingReason)>> = HashMap::new();
    for (i, sym) in symbols.iter().enumerate() {
        let Key::Split { children, .. } = &sym.key else {
            continue;
        };
        let segments = segment(children, options.max_period);
        decisions.insert(i, decide(doc, sym, &segments, &symbols, &flat));
        layouts.insert(i, segments);
    }

    let mpp = doc.metres_per_px();
    let mut rules = Vec::with_capacity(rank.len());
    for &i in &rank {
        let sym = &symbols[i];
        let exemplar = &tree.shapes[&sym.exemplar];
        let body = match &sym.key {
            Key::Terminal { .. } => {
                let a = &flat[&sym.exemplar];
                Body::Terminal(Terminal {
                    depth_m: a.depth_m,
                    material: a.material,
                    opacity: a.opacity,
                    texture_px: exemplar.rect,
                })
            }
            Key::Split { axis, children } => {
                let mean = |pos: usize| {
                    let total: f64 = sym
                        .members
                        .iter()
                        .map(|m| {
                            let c = tree.shapes[m].children()[pos];
                            tree.shapes[&c].rect.size(*axis)
                        })
                        .sum();
                    total / sym.members.len() as f64
                };
                let decided = &decisions[&i];
                let item = |positions: &[usize]| {
                    let size =
                        positions.iter().map(|&p| mean(p)).sum::<f64>() / positions.len() as f64;
                    let (sizing, reason) = decided[positions[0]];
                    Item {
                        symbol: names[children[positions[0]]].clone(),
                        size_m: size * mpp,
                        sizing,
                        reason,
                    }
                };
                let parts = layouts[&i]
                    .iter()
                    .map(|seg| match seg {
                        Segment::One(p) => Part::One(item(&[*p])),
                        Segment::Repeat { .. } => {
                            Part::Repeat(seg.columns().iter().map(|ps| item(ps)).collect())
                        }
                    })
                    .collect();
                Body::Split { axis: *axis, parts }
            }
        };
        rules.push(Rule {
            symbol: names[i].clone(),
            body,
            instances: sym.members.len(),
        });
    }

    let photo_ref = doc.photo();
    let grammar = Grammar {
        format: super::GRAMMAR_FORMAT,
        source: GrammarSource {
            document: document.to_owned(),
            photo,
            width_px: photo_ref.width_px,
            height_px: photo_ref.height_px,
            content_hash: photo_ref.content_hash.clone(),
        },
        metres_per_px: mpp,
        size_m: {
            let (w, h) = doc.size_m();
            [w, h]
        },
        min_shape_px: doc.min_shape_px(),
        materials: doc.materials().to_vec(),
        axiom: names[sym_of[&tree.root()]].clone(),
        rules,
    };

    let mut symbol_of = BTreeMap::new();
    for s in &named {
        symbol_of.insert(*s, names[sym_of[s]].clone());
    }
    let mut sizing_of = BTreeMap::new();
    let mut index = vec![0; symbols.len()];
    for (k, &i) in rank.iter().enumerate() {
        index[i] = k;
    }
    let derivation = derive(
        doc,
        tree.root(),
        &Derive {
            sym_of: &sym_of,
            index: &index,
            flat: &flat,
            layouts: &layouts,
            decisions: &decisions,
        },
        &mut sizing_of,
    );
    Extraction {
        grammar,
        symbol_of,
        sizing_of,
        derivation,
        source: doc.clone(),
    }
}

fn key_is_terminal(key: &Key) -> bool {
    matches!(key, Key::Terminal { .. })
}

fn rms(a: &TextureSignature, b: &TextureSignature) -> f32 {
    let sum: f32 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    (sum / a.len() as f32).sqrt()
}

/// The shapes that are one terminal, with their leaves' attributes: leaves, and splits whose
/// leaves all have the same attributes with nothing below them decided fixed or floating by
/// hand.
fn flat_shapes(doc: &Facade, order: &[ShapeId]) -> BTreeMap<ShapeId, LeafAttrs> {
    let tree = doc.tree();
    // A shape the user decided fixed or floating keeps its own part in the rules. Groups do
    // not pin: a resize keeps them through the shapes' copies.
    let pinned = |s: ShapeId| doc.sizing_override(s).is_some();
    let mut flat: BTreeMap<ShapeId, LeafAttrs> = BTreeMap::new();
    for &s in order.iter().rev() {
        let shape = &tree.shapes[&s];
        match &shape.node {
            Node::Leaf(a) => {
                flat.insert(s, a.clone());
            }
            Node::Split { children, .. } => {
                let first = flat.get(&children[0]).cloned();
                let alike = first.as_ref().is_some_and(|a| {
                    children
                        .iter()
                        .all(|c| flat.get(c) == Some(a) && !pinned(*c))
                });
                if let (true, Some(a)) = (alike, first) {
                    flat.insert(s, a);
                }
            }
        }
    }
    flat
}

/// A run of a split's children: one child, or `copies` copies of `period` children.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Segment {
    One(usize),
    Repeat {
        start: usize,
        period: usize,
        copies: usize,
    },
}

impl Segment {
    /// For a repeat: the positions of pattern item `k` in every copy, in order; for one child,
    /// that child.
    fn column(&self, k: usize) -> Vec<usize> {
        match *self {
            Self::One(p) => vec![p],
            Self::Repeat {
                start,
                period,
                copies,
            } => (0..copies).map(|c| start + c * period + k).collect(),
        }
    }

    /// The positions of pattern items, one column per item (see [`Self::column`]).
    fn columns(&self) -> Vec<Vec<usize>> {
        let period = match *self {
            Self::One(_) => 1,
            Self::Repeat { period, .. } => period,
        };
        (0..period).map(|k| self.column(k)).collect()
    }
}

/// Cuts a sequence of symbols into repeats and single parts.
pub(crate) fn segment(seq: &[usize], max_period: usize) -> Vec<Segment> {
    let mut out = Vec::new();
    segment_range(seq, 0, seq.len(), max_period.max(1), &mut out);
    out
}

fn segment_range(seq: &[usize], lo: usize, hi: usize, max_period: usize, out: &mut Vec<Segment>) {
    let n = hi - lo;
    // (covered, -period, -start) is maximised: the longest run, then the shortest pattern,
    // then the earliest.
    let mut best: Option<(usize, usize, usize)> = None; // (start, period, copies)
    for period in 1..=max_period.min(n / 2) {
        for start in lo..=hi - 2 * period {
            let pattern = &seq[start..start + period];
            let mut copies = 1;
            while start + (copies + 1) * period <= hi
                && &seq[start + copies * period..start + (copies + 1) * period] == pattern
            {
                copies += 1;
            }
            if copies < 2 || (period > 1 && pattern.iter().all(|s| *s == pattern[0])) {
                continue;
            }
            let covered = period * copies;
            let better = best.is_none_or(|(bs, bp, bc)| {
                (covered, std::cmp::Reverse(period), std::cmp::Reverse(start))
                    > (bp * bc, std::cmp::Reverse(bp), std::cmp::Reverse(bs))
            });
            if better {
                best = Some((start, period, copies));
            }
        }
    }
    match best {
        Some((start, period, copies)) => {
            segment_range(seq, lo, start, max_period, out);
            out.push(Segment::Repeat {
                start,
                period,
                copies,
            });
            segment_range(seq, start + period * copies, hi, max_period, out);
        }
        None => out.extend((lo..hi).map(Segment::One)),
    }
}

/// Fixed or floating for each child position of a split symbol.
fn decide(
    doc: &Facade,
    sym: &Symbol,
    segments: &[Segment],
    symbols: &[Symbol],
    flat: &BTreeMap<ShapeId, LeafAttrs>,
) -> Vec<(Sizing, SizingReason)> {
    let Key::Split { children, .. } = &sym.key else {
        return Vec::new();
    };
    let mut repeated = vec![false; children.len()];
    for seg in segments {
        if let Segment::Repeat {
            start,
            period,
            copies,
        } = *seg
        {
            repeated[start..start + period * copies].fill(true);
        }
    }
    let any_repeat = repeated.iter().any(|r| *r);
    let element = |child_symbol: usize| {
        let e = symbols[child_symbol].exemplar;
        matches!(symbols[child_symbol].key, Key::Terminal { .. })
            && flat.get(&e).is_some_and(LeafAttrs::is_edited)
    };
    // The floors of a facade that repeats nothing: its ground floor and its top (cornice,
    // roof line) keep their height, the floors between stretch.
    let tree = doc.tree();
    let root = tree.get(tree.root());
    let floors = matches!(&sym.key, Key::Split { axis: Axis::Y, .. })
        && root.is_some_and(|r| r.id == sym.exemplar)
        && children.len() >= 3;
    let last = children.len() - 1;
    let mut out: Vec<(Sizing, SizingReason)> = children
        .iter()
        .zip(&repeated)
        .enumerate()
        .map(|(pos, (&c, &r))| match (any_repeat, r) {
            (true, true) => (Sizing::Floating, SizingReason::Repeated),
            (true, false) => (Sizing::Fixed, SizingReason::BesideRepeat),
            (false, _) if element(c) => (Sizing::Fixed, SizingReason::Element),
            (false, _) if floors && (pos == 0 || pos == last) => {
                (Sizing::Fixed, SizingReason::FacadeEdge)
            }
            (false, _) => (Sizing::Floating, SizingReason::Filler),
        })
        .collect();
    if out.iter().all(|(s, _)| *s == Sizing::Fixed) {
        out.fill((Sizing::Floating, SizingReason::Proportional));
    }
    // The user's decision on any shape at a position decides the position; within a repeat,
    // the same position of every copy.
    let mut decided = vec![None; children.len()];
    for m in &sym.members {
        for (pos, c) in tree.shapes[m].children().iter().enumerate() {
            if decided[pos].is_none() {
                decided[pos] = doc.sizing_override(*c);
            }
        }
    }
    for ps in segments.iter().flat_map(Segment::columns) {
        if let Some(d) = ps.iter().find_map(|p| decided[*p]) {
            for p in ps {
                decided[p] = Some(d);
            }
        }
    }
    for (o, d) in out.iter_mut().zip(decided) {
        if let Some(s) = d {
            *o = (s, SizingReason::Override);
        }
    }
    out
}

struct Derive<'a> {
    sym_of: &'a HashMap<ShapeId, usize>,
    index: &'a [usize],
    flat: &'a BTreeMap<ShapeId, LeafAttrs>,
    layouts: &'a HashMap<usize, Vec<Segment>>,
    decisions: &'a HashMap<usize, Vec<(Sizing, SizingReason)>>,
}

/// The derivation of shape `s`: the tree as the rules see it, every shape with its own sizes.
fn derive(
    doc: &Facade,
    s: ShapeId,
    d: &Derive<'_>,
    sizing_of: &mut BTreeMap<ShapeId, (Sizing, SizingReason)>,
) -> Arc<Inst> {
    let shape = &doc.tree().shapes[&s];
    let sym = d.sym_of[&s];
    let node = match d.flat.get(&s) {
        Some(a) => InstNode::Terminal(a.clone()),
        None => {
            let axis = shape.split_axis().expect("split");
            let children = shape.children();
            let decided = &d.decisions[&sym];
            let mut child = |pos: usize| {
                let c = children[pos];
                let (sizing, reason) = match doc.sizing_override(c) {
                    Some(o) => (o, SizingReason::Override),
                    None => decided[pos],
                };
                sizing_of.insert(c, (sizing, reason));
                Child {
                    size_px: doc.tree().shapes[&c].rect.size(axis),
                    sizing,
                    inst: derive(doc, c, d, sizing_of),
                }
            };
            let parts = d.layouts[&sym]
                .iter()
                .map(|seg| match *seg {
                    Segment::One(p) => InstPart::One(child(p)),
                    Segment::Repeat {
                        start,
                        period,
                        copies,
                    } => InstPart::Repeat(
                        (0..copies)
                            .map(|c| (0..period).map(|k| child(start + c * period + k)).collect())
                            .collect(),
                    ),
                })
                .collect();
            InstNode::Split { axis, parts }
        }
    };
    Arc::new(Inst {
        symbol: d.index[sym],
        source: Some(s),
        rect_px: shape.rect,
        node,
    })
}

/// Names from what the symbols' shapes are: `Facade` for the root; `Window` (glass), `Door`
/// (recessed, standing on the bottom edge), `Recess`, `Ledge` (protruding) and `Wall` for
/// terminals; `GroundFloor`, `Floor`, `Bay`, `Tile` and `Band` for splits by their place.
/// A name used by more than one symbol is numbered in order of appearance.
fn symbol_names(doc: &Facade, symbols: &[Symbol], rank: &[usize]) -> Vec<String> {
    let tree = doc.tree();
    let root = &tree.shapes[&tree.root()];
    let photo_h = f64::from(doc.photo().height_px);
    let role = |i: usize| -> &'static str {
        let sym = &symbols[i];
        let e = &tree.shapes[&sym.exemplar];
        if e.id == root.id {
            return "Facade";
        }
        let parent = e.parent.and_then(|p| tree.get(p));
        let parent_axis = parent.and_then(|p| p.split_axis());
        match &sym.key {
            Key::Terminal { .. } => {
                let a = e.leaf().cloned().or_else(|| {
                    tree.leaves_under(e.id)
                        .first()
                        .and_then(|l| tree.shapes[l].leaf().cloned())
                });
                let a = a.unwrap_or_default();
                let glass = doc
                    .material(a.material)
                    .is_some_and(crate::Material::is_glass);
                if glass {
                    "Window"
                } else if a.depth_m < 0.0
                    && e.rect.y1 >= photo_h
                    && e.rect.height() > e.rect.width()
                {
                    "Door"
                } else if a.depth_m < 0.0 {
                    "Recess"
                } else if a.depth_m > 0.0 {
                    "Ledge"
                } else {
                    "Wall"
                }
            }
            Key::Split { .. } => {
                let under_root = e.parent == Some(root.id);
                match (under_root, parent_axis) {
                    (true, Some(Axis::Y)) => {
                        let bottom = root.children().last() == Some(&e.id);
                        if bottom && sym.members.len() == 1 && root.children().len() > 1 {
                            "GroundFloor"
                        } else {
                            "Floor"
                        }
                    }
                    (true, _) => "Bay",
                    (false, Some(Axis::X)) => "Tile",
                    (false, _) => "Band",
                }
            }
        }
    };
    let roles: Vec<&str> = (0..symbols.len()).map(role).collect();
    let mut count: HashMap<&str, usize> = HashMap::new();
    for &i in rank {
        *count.entry(roles[i]).or_default() += 1;
    }
    let mut next: HashMap<&str, usize> = HashMap::new();
    let mut names = vec![String::new(); symbols.len()];
    for &i in rank {
        let r = roles[i];
        names[i] = if count[r] == 1 {
            r.to_owned()
        } else {
            let n = next.entry(r).or_default();
            *n += 1;
            format!("{r}{n}")
        };
    }
    names
}

impl Extraction {
    /// The document this was extracted from.
    pub fn source(&self) -> &Facade {
        &self.source
    }

    /// Evaluates the rules at `width_m` x `height_m` (the source's height when `None`) and
    /// writes a new document over a photo at `photo_path` (to be synthesized by the caller
    /// from [`super::Resized::sources`]).
    pub fn resize(
        &self,
        width_m: f64,
        height_m: Option<f64>,
        photo_path: PathBuf,
    ) -> Result<super::Resized, super::RulesError> {
        let doc = &self.source;
        let mpp = doc.metres_per_px();
        let (w, h) = super::resize::size_with_room(
            &self.derivation,
            width_m,
            height_m.unwrap_or(doc.size_m().1),
            mpp,
            doc.min_shape_px(),
        )?;
        let cx = super::resize::Context {
            symbols: self
                .grammar
                .rules
                .iter()
                .map(|r| r.symbol.as_str())
                .collect(),
            metres_per_px: mpp,
            min_shape_px: doc.min_shape_px(),
            source: Some(doc),
            template: doc,
        };
        super::resize::evaluate(&cx, &self.derivation, placeholder_photo(photo_path, w, h))
    }
}

impl Grammar {
    /// Evaluates the grammar alone at `width_m` x `height_m` (its own height when `None`), as
    /// [`Extraction::resize`] does but from the rules' mean sizes.
    pub fn resize(
        &self,
        width_m: f64,
        height_m: Option<f64>,
        photo_path: PathBuf,
    ) -> Result<super::Resized, super::RulesError> {
        let root = super::resize::derivation_of(self)?;
        let (w, h) = super::resize::size_with_room(
            &root,
            width_m,
            height_m.unwrap_or(self.size_m[1]),
            self.metres_per_px,
            self.min_shape_px,
        )?;
        // The template lends its materials, settings and framing; its size is the recorded
        // one, kept within what a document may be (2 px a side, a facade the camera frames),
        // so a grammar recorded on a sliver or a huge facade still resizes to a valid size.
        let max_px = (Facade::MAX_SPAN_M / self.metres_per_px)
            .floor()
            .clamp(2.0, 1e9);
        let px = |m: f64| (m / self.metres_per_px).round().clamp(2.0, max_px) as u32;
        let (tw, th) = (px(self.size_m[0]), px(self.size_m[1]));
        let mut template = Facade::new(
            placeholder_photo(photo_path.clone(), tw, th),
            self.metres_per_px,
        )?;
        template.materials = self.materials.clone();
        let cx = super::resize::Context {
            symbols: self.rules.iter().map(|r| r.symbol.as_str()).collect(),
            metres_per_px: self.metres_per_px,
            min_shape_px: self.min_shape_px,
            source: None,
            template: &template,
        };
        super::resize::evaluate(&cx, &root, placeholder_photo(photo_path, w, h))
    }
}

fn placeholder_photo(path: PathBuf, width_px: u32, height_px: u32) -> crate::PhotoRef {
    crate::PhotoRef {
        path,
        width_px,
        height_px,
        content_hash: format!("sha256:{}", "0".repeat(64)),
    }
}
