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

/// The most cells of a [`Reach`] on either side.
pub const REACH_MAX_SIDE: u32 = 512;

/// The highest front face within a radius of each cell of the wall plane: the AO pass reads it
/// once per pixel and casts no ray when nothing within the radius rises above where the
/// pixel's rays can go (the wall between windows, far from any sill or cornice). Cells are
/// squares of whole relief texels, about an eighth of the radius; a cell holds the maximum of
/// [`Relief::heights`] over its own texels and `reach_cells` cells on every side, which covers
/// every texel a ray of length `radius` from any point of the cell reads (and, clamped to the
/// edge, from any point beside the field).
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    /// The side of a cell, relief texels (at least 1).
    pub cell_texels: u32,
    pub width: u32,
    pub height: u32,
    /// Row-major from the lower-left cell, like the relief's heights; [`OPEN`] where nothing is.
    pub max_m: Vec<f32>,
}

impl Relief {
    /// The [`Reach`] of rays of length `radius_m`.
    pub fn reach(&self, radius_m: f32) -> Reach {
        let radius_texels = f64::from(radius_m.max(0.0)) / f64::from(self.texel_m);
        let longer = self.width.max(self.height);
        let cell = ((radius_texels / 8.0).round().max(1.0) as u32)
            .max(longer.div_ceil(REACH_MAX_SIDE))
            .min(longer.max(1));
        let (w, h) = (self.width.div_ceil(cell), self.height.div_ceil(cell));
        let mut cells = vec![OPEN; w as usize * h as usize];
        for (row, line) in self.heights.chunks_exact(self.width as usize).enumerate() {
            let out = &mut cells[(row / cell as usize) * w as usize..][..w as usize];
            for (c, texels) in out.iter_mut().zip(line.chunks(cell as usize)) {
                *c = texels.iter().copied().fold(*c, f32::max);
            }
        }
        // Whole cells a ray can cross from anywhere in its own: floor, plus one so that a ray
        // ending on a cell boundary (or a rounding away from it) stays inside.
        let d = (radius_texels / f64::from(cell)).floor() as usize + 1;
        let (wu, hu) = (w as usize, h as usize);
        let rows = dilate(&cells, wu, hu, d, true);
        Reach {
            cell_texels: cell,
            width: w,
            height: h,
            max_m: dilate(&rows, wu, hu, d, false),
        }
    }
}

impl Relief {
    /// The highest front face within reach of the rectangle `lo..hi` (world x and y): the
    /// maximum of `reach` over the cells the rectangle touches, the nearest cells for a part of
    /// it beside the field.
    pub fn reach_over(&self, reach: &Reach, lo: glam::Vec2, hi: glam::Vec2) -> f32 {
        let cell_m = self.texel_m * reach.cell_texels as f32;
        let cell = |v: f32, origin: f32, n: u32| {
            (((v - origin) / cell_m).floor().max(0.0) as u32).min(n.saturating_sub(1))
        };
        let (c0, c1) = (
            cell(lo.x, self.origin_m[0], reach.width),
            cell(hi.x, self.origin_m[0], reach.width),
        );
        let (r0, r1) = (
            cell(lo.y, self.origin_m[1], reach.height),
            cell(hi.y, self.origin_m[1], reach.height),
        );
        (r0..=r1)
            .flat_map(|r| (c0..=c1).map(move |c| (r, c)))
            .map(|(r, c)| reach.max_m[r as usize * reach.width as usize + c as usize])
            .fold(OPEN, f32::max)
    }
}

/// The maximum of `src` (`w` by `h`, row-major) over the `d` cells on either side along rows
/// (`horizontal`) or columns.
fn dilate(src: &[f32], w: usize, h: usize, d: usize, horizontal: bool) -> Vec<f32> {
    let mut out = vec![OPEN; src.len()];
    for row in 0..h {
        for col in 0..w {
            let (i, n) = if horizontal { (col, w) } else { (row, h) };
            let at = |j: usize| {
                if horizontal {
                    src[row * w + j]
                } else {
                    src[j * w + col]
                }
            };
            out[row * w + col] = (i.saturating_sub(d)..=(i + d).min(n - 1))
                .map(at)
                .fold(OPEN, f32::max);
        }
    }
    out
}
