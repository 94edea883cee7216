//! The facade's rules: a split grammar extracted from a document's shape tree, evaluated at
//! another size (resize) and written as CityEngine CGA.
//!
//! Every split shape becomes a rule whose children are symbols; shapes that are alike (one
//! group, or the same structure, size, depth, material and a close texture) share a symbol;
//! runs of one symbol pattern become a repeat `{ ... }*`. Each part of a split is *fixed* (keeps
//! its metres) or *floating* (stretches, or repeats); see [`SizingReason`] for how that is
//! decided and [`crate::Facade::set_sizing`] for the user's override. Pure data: no pixels are
//! read here; texture likeness comes in as [`TextureSignature`]s computed by the caller.

mod cga;
mod extract;
mod resize;

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::{Axis, EditError, LeafAttrs, Material, MaterialId, Rect};

pub use cga::{CgaError, parse_cga, write_cga};
pub use extract::{ExtractOptions, Extraction, TextureSignature, extract};
pub use resize::{MAX_RESIZE_LEAVES, MAX_RESIZE_PIXELS, Resized};

/// The version of the JSON form of [`Grammar`] this build writes and reads.
pub const GRAMMAR_FORMAT: u32 = 1;

/// Deepest nesting of rules accepted (a document's tree is far shallower).
pub const MAX_RULE_DEPTH: usize = 64;

/// Whether a part keeps its size or stretches when the facade is resized.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sizing {
    /// Keeps its metres (an end bay, a ground floor, a cornice, a door). CGA: `1.2 : A`.
    Fixed,
    /// Shares the space left by the fixed parts with the other floating parts, in proportion
    /// to their sizes; inside a repeat, copies are added or dropped first. CGA: `~1.2 : A`.
    Floating,
}

impl Sizing {
    pub fn label(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Floating => "floating",
        }
    }
}

/// Why a part is fixed or floating.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SizingReason {
    /// Floating: a copy of a repeated pattern; a resize adds or drops copies.
    Repeated,
    /// Fixed: outside the repeat of its split (end bays, ground floor, cornice).
    BesideRepeat,
    /// Fixed: a window, door or ledge (a leaf with a depth or a material) in a split that does
    /// not repeat; the wall around it stretches.
    Element,
    /// Fixed: the bottom or top row of a facade whose floors do not repeat (the ground floor,
    /// the cornice or roof line).
    FacadeEdge,
    /// Floating: plain wall in a split that does not repeat.
    Filler,
    /// Floating: every part of its split would have been fixed, so all stretch together.
    Proportional,
    /// Decided by the user on the shape.
    Override,
}

impl SizingReason {
    /// A short phrase for logs, comments and the editor.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Repeated => "repeated",
            Self::BesideRepeat => "beside a repeat",
            Self::Element => "an element",
            Self::FacadeEdge => "the facade's bottom or top row",
            Self::Filler => "wall beside elements",
            Self::Proportional => "nothing else could stretch",
            Self::Override => "set by hand",
        }
    }
}

/// One part of a split: a symbol and its size along the split axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Item {
    pub symbol: String,
    /// Mean size along the split axis over the shapes it stands for, metres, > 0.
    pub size_m: f64,
    pub sizing: Sizing,
    pub reason: SizingReason,
}

/// A part of a split: one item, or a pattern of items repeated as often as fits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Part {
    One(Item),
    Repeat(Vec<Item>),
}

impl Part {
    pub fn items(&self) -> &[Item] {
        match self {
            Self::One(item) => std::slice::from_ref(item),
            Self::Repeat(items) => items,
        }
    }
}

/// A shape that is not split further: a box with a depth, a material and a part of the photo.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Terminal {
    /// Metres, negative recessed (see [`LeafAttrs::depth_m`]).
    pub depth_m: f64,
    pub material: MaterialId,
    pub opacity: f64,
    /// The part of the source photo that textures it, photo pixels `[x0, y0, x1, y1]`.
    pub texture_px: Rect,
}

impl Terminal {
    pub fn attrs(&self) -> LeafAttrs {
        LeafAttrs {
            depth_m: self.depth_m,
            material: self.material,
            opacity: self.opacity,
        }
    }
}

/// What a symbol becomes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Body {
    Terminal(Terminal),
    Split { axis: Axis, parts: Vec<Part> },
}

/// One rule: `symbol --> body`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rule {
    pub symbol: String,
    pub body: Body,
    /// How many shapes of the source document this rule stands for.
    pub instances: usize,
}

/// The document and photo a grammar was extracted from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrammarSource {
    /// The document's file name (for the header; not read back).
    pub document: String,
    /// The photo, relative to the rules file's folder or absolute.
    pub photo: PathBuf,
    pub width_px: u32,
    pub height_px: u32,
    /// `sha256:` and the hex digest of the photo's bytes.
    pub content_hash: String,
}

/// A facade's split grammar. Its JSON form (`facade rules --json`) is this struct as serde
/// writes it; `facade resize RULES.json` reads it back.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grammar {
    /// [`GRAMMAR_FORMAT`].
    pub format: u32,
    pub source: GrammarSource,
    /// Scale of the photo, metres per pixel.
    pub metres_per_px: f64,
    /// The facade's width and height, metres.
    pub size_m: [f64; 2],
    /// The smallest shape a resize may make, photo pixels.
    pub min_shape_px: f64,
    pub materials: Vec<Material>,
    /// The first rule's symbol: the whole facade.
    pub axiom: String,
    pub rules: Vec<Rule>,
}

impl Grammar {
    pub fn rule(&self, symbol: &str) -> Option<&Rule> {
        self.rules.iter().find(|r| r.symbol == symbol)
    }

    /// Number of repeats over all rules.
    pub fn repeats(&self) -> usize {
        self.rules
            .iter()
            .map(|r| match &r.body {
                Body::Split { parts, .. } => parts
                    .iter()
                    .filter(|p| matches!(p, Part::Repeat(_)))
                    .count(),
                Body::Terminal(_) => 0,
            })
            .sum()
    }

    /// Checks what a resize relies on: a known format, finite positive sizes, existing symbols
    /// and materials, no rule that reaches itself, at most [`MAX_RULE_DEPTH`] levels.
    pub fn validate(&self) -> Result<(), RulesError> {
        let bad = |m: String| Err(RulesError::Invalid(m));
        if self.format != GRAMMAR_FORMAT {
            return bad(format!(
                "format {} is not supported; this build reads format {GRAMMAR_FORMAT}",
                self.format
            ));
        }
        crate::ranges::METRES_PER_PX
            .check(self.metres_per_px)
            .map_err(|e| RulesError::Invalid(e.to_string()))?;
        let positive = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(RulesError::Invalid(format!(
                    "{what} must be a finite number above 0, got {}",
                    crate::Num(v)
                )))
            }
        };
        positive("size_m[0]", self.size_m[0])?;
        positive("size_m[1]", self.size_m[1])?;
        positive("min_shape_px", self.min_shape_px)?;
        let mut ids = std::collections::BTreeSet::new();
        for m in &self.materials {
            if m.id.0 > crate::validate::MAX_ID || !ids.insert(m.id) {
                return bad(format!(
                    "material {} is repeated or its id is over 2^53",
                    m.id
                ));
            }
            if let crate::MaterialKind::Glass { ior, roughness } = m.kind {
                crate::ranges::IOR
                    .check(ior)
                    .and_then(|_| crate::ranges::ROUGHNESS.check(roughness))
                    .map_err(|e| RulesError::Invalid(format!("material {}: {e}", m.id)))?;
            }
        }
        let (pw, ph) = (
            f64::from(self.source.width_px),
            f64::from(self.source.height_px),
        );
        let side = f64::from(crate::MAX_PHOTO_SIDE_PX);
        if !(1.0..=side).contains(&pw) || !(1.0..=side).contains(&ph) {
            return bad(format!(
                "the photo's size {pw} x {ph} px must be 1..={side} px per side"
            ));
        }
        let mut names = std::collections::BTreeSet::new();
        for r in &self.rules {
            if r.symbol.is_empty() || !r.symbol.chars().all(|c| c.is_ascii_alphanumeric()) {
                return bad(format!("symbol {:?} must be letters and digits", r.symbol));
            }
            if !names.insert(r.symbol.as_str()) {
                return bad(format!("symbol {} has two rules", r.symbol));
            }
        }
        if self.rule(&self.axiom).is_none() {
            return bad(format!("the axiom {} has no rule", self.axiom));
        }
        for r in &self.rules {
            match &r.body {
                Body::Terminal(t) => {
                    if self.materials.iter().all(|m| m.id != t.material) {
                        return bad(format!(
                            "{}: material {} does not exist",
                            r.symbol, t.material
                        ));
                    }
                    crate::ranges::OPACITY
                        .check(t.opacity)
                        .map_err(|e| RulesError::Invalid(format!("{}: {e}", r.symbol)))?;
                    let max = LeafAttrs::MAX_ABS_DEPTH_M;
                    if !(t.depth_m.is_finite() && t.depth_m.abs() <= max) {
                        return bad(format!("{}: depth must lie in -{max}..={max}", r.symbol));
                    }
                    let p = t.texture_px;
                    let inside = p.x0 >= 0.0 && p.y0 >= 0.0 && p.x1 <= pw && p.y1 <= ph;
                    if !p.is_finite() || p.x1 <= p.x0 || p.y1 <= p.y0 || !inside {
                        return bad(format!(
                            "{}: texture_px must be a non-empty rectangle inside the \
                             {pw} x {ph} px photo",
                            r.symbol
                        ));
                    }
                }
                Body::Split { parts, .. } => {
                    if parts.is_empty() || parts.iter().any(|p| p.items().is_empty()) {
                        return bad(format!(
                            "{}: a split needs parts, and a repeat items",
                            r.symbol
                        ));
                    }
                    for item in parts.iter().flat_map(Part::items) {
                        positive(
                            &format!("{}: size of {}", r.symbol, item.symbol),
                            item.size_m,
                        )?;
                        if self.rule(&item.symbol).is_none() {
                            return bad(format!(
                                "{}: symbol {} has no rule",
                                r.symbol, item.symbol
                            ));
                        }
                    }
                }
            }
        }
        let mut depth = std::collections::BTreeMap::new();
        self.check_depth(&self.axiom, &mut Vec::new(), &mut depth)
            .map(drop)
    }

    /// The number of levels below `symbol`, memoized in `depth` so that a rule shared by many
    /// others is walked once; an error when a rule reaches itself or the rules nest too deep.
    fn check_depth<'a>(
        &'a self,
        symbol: &'a str,
        path: &mut Vec<&'a str>,
        depth: &mut std::collections::BTreeMap<&'a str, usize>,
    ) -> Result<usize, RulesError> {
        if let Some(d) = depth.get(symbol) {
            return Ok(*d);
        }
        if path.contains(&symbol) {
            return Err(RulesError::Invalid(format!(
                "rule {symbol} reaches itself ({} -> {symbol})",
                path.join(" -> ")
            )));
        }
        if path.len() >= MAX_RULE_DEPTH {
            return Err(RulesError::Invalid(format!(
                "rules nest deeper than {MAX_RULE_DEPTH} levels"
            )));
        }
        let Some(Rule {
            body: Body::Split { parts, .. },
            ..
        }) = self.rule(symbol)
        else {
            depth.insert(symbol, 0);
            return Ok(0);
        };
        path.push(symbol);
        let mut below = 0;
        for item in parts.iter().flat_map(Part::items) {
            below = below.max(self.check_depth(&item.symbol, path, depth)? + 1);
        }
        path.pop();
        if below + path.len() >= MAX_RULE_DEPTH {
            return Err(RulesError::Invalid(format!(
                "rules nest deeper than {MAX_RULE_DEPTH} levels"
            )));
        }
        depth.insert(symbol, below);
        Ok(below)
    }

    /// The first difference from `other` beyond `tol` (sizes in metres, texture in pixels),
    /// ignoring the reasons (CGA keeps only the decisions) and the document name.
    pub fn difference(&self, other: &Self, tol: f64) -> Option<String> {
        let near = |a: f64, b: f64| (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0);
        if self.axiom != other.axiom {
            return Some(format!("axiom {} vs {}", self.axiom, other.axiom));
        }
        if (
            self.source.photo.as_path(),
            self.source.width_px,
            self.source.height_px,
            &self.source.content_hash,
        ) != (
            other.source.photo.as_path(),
            other.source.width_px,
            other.source.height_px,
            &other.source.content_hash,
        ) {
            return Some("source photo differs".into());
        }
        if !near(self.metres_per_px, other.metres_per_px)
            || !near(self.size_m[0], other.size_m[0])
            || !near(self.size_m[1], other.size_m[1])
            || !near(self.min_shape_px, other.min_shape_px)
        {
            return Some("scale or size differs".into());
        }
        if self.materials != other.materials {
            return Some("materials differ".into());
        }
        if self.rules.len() != other.rules.len() {
            return Some(format!(
                "{} rules vs {}",
                self.rules.len(),
                other.rules.len()
            ));
        }
        for (a, b) in self.rules.iter().zip(&other.rules) {
            let what = format!("rule {}", a.symbol);
            if a.symbol != b.symbol || a.instances != b.instances {
                return Some(format!("{what}: symbol or count differs from {}", b.symbol));
            }
            match (&a.body, &b.body) {
                (Body::Terminal(x), Body::Terminal(y)) => {
                    let (p, q) = (x.texture_px, y.texture_px);
                    let px = |u: f64, v: f64| (u - v).abs() <= tol * 1e3;
                    let same = near(x.depth_m, y.depth_m)
                        && x.material == y.material
                        && near(x.opacity, y.opacity)
                        && px(p.x0, q.x0)
                        && px(p.y0, q.y0)
                        && px(p.x1, q.x1)
                        && px(p.y1, q.y1);
                    if !same {
                        return Some(format!("{what}: terminal differs ({x:?} vs {y:?})"));
                    }
                }
                (
                    Body::Split {
                        axis: ax,
                        parts: pa,
                    },
                    Body::Split {
                        axis: bx,
                        parts: pb,
                    },
                ) => {
                    if ax != bx || pa.len() != pb.len() {
                        return Some(format!("{what}: axis or part count differs"));
                    }
                    for (p, q) in pa.iter().zip(pb) {
                        if matches!(p, Part::Repeat(_)) != matches!(q, Part::Repeat(_))
                            || p.items().len() != q.items().len()
                        {
                            return Some(format!("{what}: repeat structure differs"));
                        }
                        for (i, j) in p.items().iter().zip(q.items()) {
                            if i.symbol != j.symbol
                                || i.sizing != j.sizing
                                || !near(i.size_m, j.size_m)
                            {
                                return Some(format!("{what}: item {i:?} vs {j:?}"));
                            }
                        }
                    }
                }
                _ => return Some(format!("{what}: terminal vs split")),
            }
        }
        None
    }
}

/// Why rules could not be made, read or evaluated.
#[derive(Debug, thiserror::Error)]
pub enum RulesError {
    #[error("{what} must be a finite number above 0, got {}", crate::Num(*value))]
    BadSize { what: &'static str, value: f64 },
    #[error(
        "{symbol} needs at least {need_m:.3} m along {axis} for its fixed parts and smallest \
         shapes, but would get {got_m:.3} m; ask for a larger size or mark some of its parts \
         floating"
    )]
    TooSmall {
        symbol: String,
        axis: Axis,
        need_m: f64,
        got_m: f64,
    },
    #[error(
        "{symbol} has only fixed parts along {axis} ({fixed_m:.3} m) and cannot become \
         {got_m:.3} m; mark one of its parts floating"
    )]
    NothingFloats {
        symbol: String,
        axis: Axis,
        fixed_m: f64,
        got_m: f64,
    },
    #[error(
        "the resized photo would be {width_px} x {height_px} px; at most {} px per side and \
         {MAX_RESIZE_PIXELS} px in all are supported, at {metres_per_px} m per pixel at most \
         {:.1} m per side",
        crate::MAX_PHOTO_SIDE_PX,
        f64::from(crate::MAX_PHOTO_SIDE_PX) * metres_per_px
    )]
    TooManyPixels {
        width_px: f64,
        height_px: f64,
        metres_per_px: f64,
    },
    #[error(
        "the resized facade would have more than {MAX_RESIZE_LEAVES} shapes; ask for a smaller size"
    )]
    TooManyLeaves,
    #[error("invalid rules: {0}")]
    Invalid(String),
    #[error(transparent)]
    Edit(#[from] EditError),
}
