//! The faces of one leaf box and their photo UVs.
//!
//! * depth 0: one quad at z = 0 facing +z.
//! * protruding (depth > 0): a closed box from the wall to the front; normals point out.
//! * recessed (depth < 0): a cavity, open at the wall: the front face at the depth and four side
//!   faces whose normals point into the cavity (out of the surrounding wall). No face at z = 0.
//!
//! Side faces are textured with a strip of the photo along the leaf's edge, as wide as the depth,
//! folded in at the visible outer edge: the reveal of a recessed window takes the neighbouring
//! wall pixels just outside the window; the sides of a protrusion take its own border pixels.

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

    /// UV of point `p` on `side` of `leaf`.
    fn uv(&self, leaf: &LeafBox, side: Side, p: DVec3) -> [f32; 2] {
        let s = self.metres_per_px;
        let r = leaf.rect_px;
        let recessed = leaf.depth_m < 0.0;
        // Distance from the visible outer edge of the side face, in photo pixels.
        let fold_px = if recessed {
            -p.z / s
        } else {
            (leaf.depth_m - p.z) / s
        };
        let out = if recessed { 1.0 } else { -1.0 };
        let mut x_px = p.x / s;
        let mut y_px = self.height_px - p.y / s;
        match side {
            Side::Front | Side::Back => {}
            Side::Left => x_px = r.x0 - out * fold_px,
            Side::Right => x_px = r.x1 + out * fold_px,
            Side::Top => y_px = r.y0 - out * fold_px,
            Side::Bottom => y_px = r.y1 + out * fold_px,
        }
        let u = x_px.clamp(0.0, self.width_px) / self.width_px;
        let v = y_px.clamp(0.0, self.height_px) / self.height_px;
        [u as f32, v as f32]
    }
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

/// The quads of one leaf. `glass` is the glass reflectivity when the leaf's material is glass.
pub fn leaf_quads(leaf: &LeafBox, mapper: &UvMapper, glass: Option<f32>) -> Vec<Quad> {
    let (lo, hi) = (leaf.min_m, leaf.max_m);
    let opacity = leaf.opacity as f32;
    let make = |side: Side, flip: bool, is_glass: bool| {
        let (mut corners, mut normal) = box_face(side, lo, hi);
        if flip {
            corners.reverse();
            normal = -normal;
        }
        let reflectivity = if is_glass { glass.unwrap_or(0.0) } else { 0.0 };
        let n = normal.as_vec3().to_array();
        let vertex = |p: DVec3| Vertex {
            position_m: p.as_vec3().to_array(),
            normal: n,
            uv: mapper.uv(leaf, side, p),
            params: [opacity, reflectivity, 0.0, 0.0],
        };
        Quad {
            corners: corners.map(vertex),
            glass: is_glass,
        }
    };
    let is_glass = glass.is_some();
    if leaf.depth_m == 0.0 {
        vec![make(Side::Front, false, is_glass)]
    } else if leaf.depth_m > 0.0 {
        let mut quads = vec![
            make(Side::Front, false, is_glass),
            make(Side::Back, false, false),
        ];
        quads.extend(SIDES.iter().map(|&s| make(s, false, false)));
        quads
    } else {
        // The cavity: the box's back face (at the depth) and sides, turned to face inwards.
        let mut quads = vec![make(Side::Back, true, is_glass)];
        quads.extend(SIDES.iter().map(|&s| make(s, true, false)));
        quads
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
