//! The facade's relief as a height field over the wall plane, for the AO pass.
//!
//! A facade is a height field by construction: every leaf is a rectangle on the wall plane
//! (z = 0) whose front face sits at its depth (recessed below 0, protruding above), and the
//! building's mass lies behind that surface. So a point is inside the solid exactly when it lies
//! within the facade's rectangle, behind the front face of the leaf it is in front of and not
//! behind the deepest recess: `back <= z < height(x, y)`. The AO pass marches its rays through this field in world space, so it
//! finds occluders the camera cannot see (the underside of a balcony slab, the near side of a
//! loggia, anything off screen) that a depth buffer does not hold.
//!
//! The field is sampled on a grid of square texels, at most [`MAX_SIDE`] on the longer side. A
//! leaf owns the texels whose centres it covers, so an edge is placed to within half a texel; the
//! AO pass starts its rays `0.75` texel off the surface along the normal so that this placement
//! never makes a surface occlude itself. Leaves that are not fully opaque (which the reference
//! and the shadow map do not count as occluders either) leave holes: open space.

use crate::Scene;

/// The longer side of the field, texels.
pub const MAX_SIDE: u32 = 2048;

/// The height of texels no opaque leaf covers: far behind any recess, so nothing is solid there.
pub const OPEN: f32 = -1.0e4;

/// A height field over the wall plane, row-major from its lower-left corner (row 0 at the
/// lowest y).
#[derive(Clone, Debug, PartialEq)]
pub struct Relief {
    /// World x and y of the field's lower-left corner, metres.
    pub origin_m: [f32; 2],
    /// The side of a texel, metres (positive).
    pub texel_m: f32,
    pub width: u32,
    pub height: u32,
    /// z of the solid's front face per texel, metres ([`OPEN`] where nothing is).
    pub heights: Vec<f32>,
    /// z of the solid's back, metres: the deepest recess's back. The renderer draws surfaces,
    /// not a building, so the solid ends there; the ground behind the wall stays open.
    pub back_m: f32,
    /// z of the highest front face, metres: with the back and the rectangle, the solid's
    /// bounding box, outside which no ray needs to read the field.
    pub top_m: f32,
}

impl Relief {
    /// The field of the opaque leaves of `scene` over its bounds.
    pub fn new(scene: &Scene) -> Self {
        let (lo, hi) = scene.bounds_m;
        let (w_m, h_m) = ((hi.x - lo.x).max(0.0), (hi.y - lo.y).max(0.0));
        let longest = w_m.max(h_m);
        let finite = lo.is_finite() && hi.is_finite() && longest.is_finite();
        if !finite || longest <= 0.0 {
            return Self {
                origin_m: [0.0; 2],
                texel_m: 1.0,
                width: 1,
                height: 1,
                heights: vec![OPEN],
                back_m: 0.0,
                top_m: OPEN,
            };
        }
        let texel = longest / f64::from(MAX_SIDE);
        let side = |extent: f64| ((extent / texel).ceil() as u32).clamp(1, MAX_SIDE);
        let (width, height) = (side(w_m), side(h_m));
        let mut heights = vec![OPEN; width as usize * height as usize];
        // The texels whose centres lie in lo..hi along one axis.
        let span = |a: f64, b: f64, origin: f64, n: u32| {
            let first = ((a - origin) / texel - 0.5).ceil().max(0.0) as u32;
            let end = (((b - origin) / texel - 0.5).ceil().max(0.0) as u32).min(n);
            first..end
        };
        for l in &scene.leaves {
            if l.leaf.opacity < 1.0 {
                continue;
            }
            let (a, b) = (l.leaf.min_m, l.leaf.max_m);
            let z = l.leaf.depth_m as f32;
            for row in span(a.y, b.y, lo.y, height) {
                let start = row as usize * width as usize;
                for col in span(a.x, b.x, lo.x, width) {
                    heights[start + col as usize] = z;
                }
            }
        }
        Self {
            origin_m: [lo.x as f32, lo.y as f32],
            texel_m: texel as f32,
            width,
            height,
            top_m: heights.iter().copied().fold(OPEN, f32::max),
            heights,
            back_m: lo.z as f32,
        }
    }

    /// Whether the world point `p` lies inside the solid: between its back and the front face
    /// at its `(x, y)`.
    pub fn solid(&self, p: glam::DVec3) -> bool {
        let z = p.z as f32;
        z >= self.back_m && z < self.at(p.x, p.y)
    }

    /// The front face's z at world `(x, y)`, or [`OPEN`] outside the field.
    pub fn at(&self, x: f64, y: f64) -> f32 {
        let u = (x - f64::from(self.origin_m[0])) / f64::from(self.texel_m);
        let v = (y - f64::from(self.origin_m[1])) / f64::from(self.texel_m);
        if !(u >= 0.0 && v >= 0.0 && u < f64::from(self.width) && v < f64::from(self.height)) {
            return OPEN;
        }
        self.heights[v as usize * self.width as usize + u as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 6.4 m x 4.8 m wall (10 cm per pixel), its middle row cut into wall and two windows
    /// recessed 0.4 m, and a ledge protruding 0.3 m along the top.
    fn sample_scene() -> Scene {
        use facade_core::{Axis, Facade, PhotoRef};
        let photo = PhotoRef {
            path: "photo.png".into(),
            width_px: 64,
            height_px: 48,
            content_hash: format!("sha256:{}", "0".repeat(64)),
        };
        let mut doc = Facade::new(photo, 0.1).unwrap();
        let root = doc.tree().root();
        let rows = doc.split(root, Axis::Y, &[4.0, 12.0, 36.0]).unwrap();
        let cols = doc
            .split(rows[2], Axis::X, &[8.0, 24.0, 40.0, 56.0])
            .unwrap();
        doc.set_depth(&[cols[1], cols[3]], -0.4).unwrap();
        doc.set_depth(&[rows[0]], 0.3).unwrap();
        Scene::from_facade(&doc)
    }

    #[test]
    fn every_opaque_leaf_holds_its_depth_at_its_centre_and_nothing_is_solid_outside() {
        let scene = sample_scene();
        let r = Relief::new(&scene);
        assert!(r.width.max(r.height) <= MAX_SIDE && r.width > 1 && r.height > 1);
        let mut checked = 0;
        for l in &scene.leaves {
            let (a, b) = (l.leaf.min_m, l.leaf.max_m);
            if l.leaf.opacity < 1.0 || b.x - a.x < 2.0 * f64::from(r.texel_m) {
                continue;
            }
            let (cx, cy) = ((a.x + b.x) / 2.0, (a.y + b.y) / 2.0);
            assert_eq!(r.at(cx, cy), l.leaf.depth_m as f32, "{:?}", l.shape);
            checked += 1;
        }
        assert!(checked >= 6, "{checked}");
        assert!(scene.leaves.iter().any(|l| l.leaf.depth_m != 0.0));
        let (lo, hi) = scene.bounds_m;
        assert_eq!(r.at(lo.x - 0.01, lo.y + 0.5), OPEN);
        assert_eq!(r.at(hi.x + 0.01, lo.y + 0.5), OPEN);
        assert_eq!(r.at(lo.x + 0.5, hi.y + 0.01), OPEN);
        assert!(r.heights.iter().all(|h| h.is_finite()));
        assert_eq!(r.top_m, 0.3);
        // Behind the wall: solid down to the deepest recess's back, open beyond it.
        let mid = glam::DVec3::new((lo.x + hi.x) / 2.0, lo.y + 0.05, -0.2);
        assert_eq!(r.back_m, -0.4);
        assert!(r.solid(mid));
        assert!(!r.solid(mid.with_z(-0.45)));
        assert!(!r.solid(mid.with_z(0.01)));
    }

    #[test]
    fn an_edge_is_placed_within_half_a_texel() {
        let scene = sample_scene();
        let r = Relief::new(&scene);
        let half = f64::from(r.texel_m) / 2.0 + 1e-6;
        for l in scene.leaves.iter().filter(|l| l.leaf.opacity >= 1.0) {
            let (a, b) = (l.leaf.min_m, l.leaf.max_m);
            if b.x - a.x < 4.0 * half || b.y - a.y < 4.0 * half {
                continue;
            }
            let cy = (a.y + b.y) / 2.0;
            let z = l.leaf.depth_m as f32;
            assert_eq!(r.at(a.x + half, cy), z);
            assert_eq!(r.at(b.x - half, cy), z);
        }
    }

    #[test]
    fn an_empty_or_degenerate_scene_gives_one_open_texel() {
        let mut scene = sample_scene();
        scene.bounds_m = (glam::DVec3::ZERO, glam::DVec3::ZERO);
        let r = Relief::new(&scene);
        assert_eq!((r.width, r.height, r.heights.clone()), (1, 1, vec![OPEN]));
        scene.bounds_m = (glam::DVec3::splat(f64::NAN), glam::DVec3::ONE);
        assert_eq!(Relief::new(&scene).heights, vec![OPEN]);
    }
}
