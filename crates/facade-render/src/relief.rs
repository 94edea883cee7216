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

    /// Whether the world point `p` lies inside the solid: behind the front face at its `(x, y)`
    /// and at most `reach_m` behind the back (the AO pass reaches one radius behind it, so a ray
    /// cannot step over the wall; `in_relief` in shaders/ssao.wgsl).
    pub fn solid(&self, p: glam::DVec3, reach_m: f32) -> bool {
        let z = p.z as f32;
        z >= self.back_m - reach_m && z < self.at(p.x, p.y)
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
