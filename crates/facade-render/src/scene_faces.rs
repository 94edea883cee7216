//! The faces of the leaf boxes and their photo UVs.
//!
//! The leaves tile the facade, so the faces are made for all leaves together: a side face is
//! written only where two neighbours differ in depth (or at the facade's edge), never between two
//! leaves at the same depth (no zero-thickness fins). How much is written is a [`Faces`] mode:
//!
//! * [`Faces::Surface`] (what the renderer draws): each leaf's front at its depth; between two
//!   neighbours of depths `a < b` one face spanning `a..b`; at the facade's edge a leaf off the
//!   wall gets a face between the wall plane and its front. A recessed leaf on its own is then a
//!   cavity open at the wall, a protruding one a box on the wall.
//! * [`Faces::Solid`] (the glTF default): the same, closed into one solid slab: at the facade's
//!   edge every leaf reaches back to the slab's back plane, and every leaf has a back face there.
//!   The whole mesh is watertight and manifold (once [`crate::t_junctions`] has joined its edges).
//! * [`Faces::Closed`] (`facade export --closed`): every leaf its own closed box from the back
//!   plane to its front, so each node is a solid of its own; neighbours touch with coincident
//!   faces, which this mode writes on purpose.
//!
//! Which leaf a step face belongs to: the part in front of the wall plane belongs to the leaf that
//! stands out (its normal points away from it), the part behind the wall to the leaf recessed
//! there (its normal points into its cavity). A face is textured with a strip of the photo taken
//! from the solid side of the step, folded at that side's front: the reveal of a recessed window
//! takes the wall pixels just outside the window; the sides of a protrusion take its own border.

use facade_core::LeafBox;
use glam::{DVec3, Vec3};

use crate::scene::{Quad, Vertex};

/// Which face of the box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Front,
    Back,
    Left,
    Right,
    Top,
    Bottom,
}

/// The corners (counter-clockwise seen from outside the box) and outward normal of one face of
/// the box `[lo, hi]`.
fn box_face(side: Side, lo: DVec3, hi: DVec3) -> ([DVec3; 4], DVec3) {
    let (x0, y0, z0, x1, y1, z1) = (lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    let v = DVec3::new;
    match side {
        Side::Front => (
            [v(x0, y0, z1), v(x1, y0, z1), v(x1, y1, z1), v(x0, y1, z1)],
            DVec3::Z,
        ),
        Side::Back => (
            [v(x0, y0, z0), v(x0, y1, z0), v(x1, y1, z0), v(x1, y0, z0)],
            DVec3::NEG_Z,
        ),
        Side::Right => (
            [v(x1, y0, z1), v(x1, y0, z0), v(x1, y1, z0), v(x1, y1, z1)],
            DVec3::X,
        ),
        Side::Left => (
            [v(x0, y0, z0), v(x0, y0, z1), v(x0, y1, z1), v(x0, y1, z0)],
            DVec3::NEG_X,
        ),
        Side::Top => (
            [v(x0, y1, z1), v(x1, y1, z1), v(x1, y1, z0), v(x0, y1, z0)],
            DVec3::Y,
        ),
        Side::Bottom => (
            [v(x0, y0, z0), v(x1, y0, z0), v(x1, y0, z1), v(x0, y0, z1)],
            DVec3::NEG_Y,
        ),
    }
}

const SIDES: [Side; 4] = [Side::Left, Side::Right, Side::Top, Side::Bottom];

/// How many faces the leaves are written with (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Faces {
    Surface,
    /// One closed slab whose back lies at z = `back_z` (metres, behind every leaf).
    Solid {
        back_z: f64,
    },
    /// One closed box per leaf, from z = `back_z` to its front.
    Closed {
        back_z: f64,
    },
}

/// How far behind the deepest recess (or the wall plane) the back of an exported slab lies.
pub const SLAB_BACK_M: f64 = 0.3;

/// The back plane of a slab holding `leaves`: [`SLAB_BACK_M`] behind the deepest of them and the
/// wall plane.
pub fn slab_back_z(leaves: &[LeafBox]) -> f64 {
    leaves.iter().map(|l| l.depth_m).fold(0.0, f64::min) - SLAB_BACK_M
}

/// Where a side face's photo strip comes from: the strip of the solid side of the step along the
/// leaf's edge, folded at z = `from_z` (that side's front), inside the leaf or outside it.
#[derive(Clone, Copy, Debug)]
struct Fold {
    from_z: f64,
    into_leaf: bool,
}

/// Maps world positions on a leaf's faces to photo UVs.
pub struct UvMapper {
    width_px: f64,
    height_px: f64,
    metres_per_px: f64,
}

impl UvMapper {
    pub fn new(photo_px: (u32, u32), metres_per_px: f64) -> Self {
        Self {
            width_px: f64::from(photo_px.0),
            height_px: f64::from(photo_px.1),
            metres_per_px,
        }
    }

    /// UV of point `p` on `side` of `leaf`; `fold` for the side faces.
    fn uv(&self, leaf: &LeafBox, side: Side, fold: Fold, p: DVec3) -> [f32; 2] {
        let s = self.metres_per_px;
        let r = leaf.rect_px;
        // Distance from the fold, in photo pixels, signed towards the leaf's inside.
        let d = (fold.from_z - p.z).abs() / s * if fold.into_leaf { 1.0 } else { -1.0 };
        let mut x_px = p.x / s;
        let mut y_px = self.height_px - p.y / s;
        match side {
            Side::Front | Side::Back => {}
            Side::Left => x_px = r.x0 + d,
            Side::Right => x_px = r.x1 - d,
            Side::Top => y_px = r.y0 + d,
            Side::Bottom => y_px = r.y1 - d,
        }
        let u = x_px.clamp(0.0, self.width_px) / self.width_px;
        let v = y_px.clamp(0.0, self.height_px) / self.height_px;
        [u as f32, v as f32]
    }
}

/// A coordinate as a map key; -0 and 0 are one key. Shared edges are bit-exact in the document
/// (both sides come from the same pixel position times the same scale).
fn key(v: f64) -> u64 {
    (v + 0.0).to_bits()
}

/// The edge of a box on `side`: its fixed coordinate and the range of the other in-plane one.
fn edge(side: Side, lo: DVec3, hi: DVec3) -> (f64, f64, f64) {
    match side {
        Side::Left => (lo.x, lo.y, hi.y),
        Side::Right => (hi.x, lo.y, hi.y),
        Side::Bottom => (lo.y, lo.x, hi.x),
        Side::Top => (hi.y, lo.x, hi.x),
        Side::Front | Side::Back => unreachable!("only the four sides have edges on the wall"),
    }
}

fn opposite(side: Side) -> Side {
    match side {
        Side::Left => Side::Right,
        Side::Right => Side::Left,
        Side::Top => Side::Bottom,
        Side::Bottom => Side::Top,
        Side::Front => Side::Back,
        Side::Back => Side::Front,
    }
}

/// The leaves' edges, by side and position, to find each edge's neighbours.
struct Neighbours<'a> {
    leaves: &'a [LeafBox],
    by_edge: std::collections::HashMap<(u8, u64), Vec<usize>>,
}

impl<'a> Neighbours<'a> {
    fn new(leaves: &'a [LeafBox]) -> Self {
        let mut by_edge: std::collections::HashMap<(u8, u64), Vec<usize>> = Default::default();
        for (i, l) in leaves.iter().enumerate() {
            for side in SIDES {
                let (at, _, _) = edge(side, l.min_m, l.max_m);
                by_edge.entry((side as u8, key(at))).or_default().push(i);
            }
        }
        Self { leaves, by_edge }
    }

    /// The pieces of leaf `i`'s edge on `side`: `(from, to, neighbour depth)` in order along the
    /// edge, with `None` where no leaf lies across it.
    fn pieces(&self, i: usize, side: Side) -> Vec<(f64, f64, Option<f64>)> {
        let l = &self.leaves[i];
        let (at, from, to) = edge(side, l.min_m, l.max_m);
        let mut across: Vec<(f64, f64, f64)> = self
            .by_edge
            .get(&(opposite(side) as u8, key(at)))
            .into_iter()
            .flatten()
            .filter(|&&j| j != i)
            .filter_map(|&j| {
                let n = &self.leaves[j];
                let (_, a, b) = edge(opposite(side), n.min_m, n.max_m);
                let (a, b) = (a.max(from), b.min(to));
                (a < b).then_some((a, b, n.depth_m))
            })
            .collect();
        across.sort_by(|p, q| p.0.total_cmp(&q.0));
        let mut out = Vec::new();
        let mut at_s = from;
        for (a, b, d) in across {
            if a > at_s {
                out.push((at_s, a, None));
            }
            let a = a.max(at_s);
            if b > a {
                out.push((a, b, Some(d)));
                at_s = b;
            }
        }
        if at_s < to {
            out.push((at_s, to, None));
        }
        out
    }
}

/// One face to make: the box it is a face of, which face, whether it is turned inwards, and
/// its texture fold.
struct FaceSpec {
    lo: DVec3,
    hi: DVec3,
    side: Side,
    flip: bool,
    fold: Fold,
    glass: bool,
    back: bool,
}

/// The quads of every leaf in `leaves`, in the same order, written as `faces` says. `glass[i]`
/// is leaf `i`'s glass index of refraction and roughness when its material is glass.
pub fn leaves_quads(
    leaves: &[LeafBox],
    glass: &[Option<[f32; 2]>],
    mapper: &UvMapper,
    faces: Faces,
) -> Vec<Vec<Quad>> {
    let neighbours = Neighbours::new(leaves);
    leaves
        .iter()
        .enumerate()
        .map(|(i, leaf)| {
            let specs = leaf_faces(leaf, i, &neighbours, faces, glass[i].is_some());
            specs
                .iter()
                .map(|f| make_quad(leaf, f, mapper, glass[i]))
                .collect()
        })
        .collect()
}

/// The faces of leaf `i`.
fn leaf_faces(
    leaf: &LeafBox,
    i: usize,
    neighbours: &Neighbours<'_>,
    faces: Faces,
    is_glass: bool,
) -> Vec<FaceSpec> {
    let a = leaf.depth_m;
    let (lo, hi) = (leaf.min_m, leaf.max_m);
    let own = Fold {
        from_z: a,
        into_leaf: true,
    };
    // The front at the leaf's depth, and a back face from `z` to the front.
    let cap = |side: Side, z: f64, glass: bool, back: bool| FaceSpec {
        lo: DVec3::new(lo.x, lo.y, z),
        hi: DVec3::new(hi.x, hi.y, a),
        side,
        flip: false,
        fold: own,
        glass,
        back,
    };
    let mut out = vec![cap(Side::Front, a, is_glass, false)];
    let back_z = match faces {
        Faces::Surface => None,
        Faces::Solid { back_z } | Faces::Closed { back_z } => Some(back_z.min(a.min(0.0))),
    };
    if let Some(z) = back_z {
        out.push(cap(Side::Back, z, false, true));
    } else if a > 0.0 {
        // A protrusion on the wall is closed at the wall plane, so it is a solid box.
        out.push(cap(Side::Back, 0.0, false, false));
    }
    for side in SIDES {
        // The side face of `lo..hi` narrowed to `from..to` along the edge and `z0..z1` in depth.
        let piece = |from: f64, to: f64, z0: f64, z1: f64, flip: bool, fold: Fold| {
            let (mut l, mut h) = (lo, hi);
            match side {
                Side::Left | Side::Right => (l.y, h.y) = (from, to),
                _ => (l.x, h.x) = (from, to),
            }
            (l.z, h.z) = (z0, z1);
            FaceSpec {
                lo: l,
                hi: h,
                side,
                flip,
                fold,
                glass: false,
                back: false,
            }
        };
        if let Faces::Closed { .. } = faces {
            let z = back_z.unwrap_or(0.0);
            let (from, to) = match side {
                Side::Left | Side::Right => (lo.y, hi.y),
                _ => (lo.x, hi.x),
            };
            out.push(piece(from, to, z, a, false, own));
            continue;
        }
        for (from, to, across) in neighbours.pieces(i, side) {
            let b = across.unwrap_or(back_z.unwrap_or(0.0));
            let (z_lo, z_hi) = (a.min(b), a.max(b));
            if a > b {
                // This leaf stands out of its neighbour: its face, turned outwards.
                let z0 = if across.is_some() {
                    z_lo.max(0.0)
                } else {
                    z_lo
                };
                if z0 < z_hi {
                    out.push(piece(from, to, z0, z_hi, false, own));
                }
            } else if a < b {
                // The neighbour stands out: behind the wall the step is this leaf's cavity.
                let z1 = z_hi.min(0.0);
                if z_lo < z1 {
                    let fold = Fold {
                        from_z: b,
                        into_leaf: false,
                    };
                    out.push(piece(from, to, z_lo, z1, true, fold));
                }
            }
        }
    }
    out
}

fn make_quad(leaf: &LeafBox, f: &FaceSpec, mapper: &UvMapper, glass: Option<[f32; 2]>) -> Quad {
    let (mut corners, mut normal) = box_face(f.side, f.lo, f.hi);
    if f.flip {
        corners.reverse();
        normal = -normal;
    }
    let [ior, roughness] = match glass {
        Some(g) if f.glass => g,
        _ => [0.0; 2],
    };
    let n = normal.as_vec3().to_array();
    let opacity = leaf.opacity as f32;
    let vertex = |p: DVec3| Vertex {
        position_m: p.as_vec3().to_array(),
        normal: n,
        uv: mapper.uv(leaf, f.side, f.fold, p),
        params: [opacity, ior, roughness, leaf.shape.0 as f32],
    };
    Quad {
        corners: corners.map(vertex),
        glass: f.glass,
        back: f.back,
    }
}

/// The real edges of a leaf: its outline at the front face, and for a leaf with depth also the
/// outline at the wall and the four edges joining them.
pub fn leaf_edges(leaf: &LeafBox) -> Vec<[Vec3; 2]> {
    let (lo, hi) = (leaf.min_m.as_vec3(), leaf.max_m.as_vec3());
    let rect = |z: f32| {
        let c = [
            Vec3::new(lo.x, lo.y, z),
            Vec3::new(hi.x, lo.y, z),
            Vec3::new(hi.x, hi.y, z),
            Vec3::new(lo.x, hi.y, z),
        ];
        (0..4).map(move |i| [c[i], c[(i + 1) % 4]])
    };
    let front = leaf.depth_m as f32;
    let mut edges: Vec<[Vec3; 2]> = rect(front).collect();
    if leaf.depth_m != 0.0 {
        edges.extend(rect(0.0));
        for (x, y) in [(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)] {
            edges.push([Vec3::new(x, y, 0.0), Vec3::new(x, y, front)]);
        }
    }
    edges
}
