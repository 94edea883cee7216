//! World geometry: a box per leaf, the scene bounds, and ray picking.
//!
//! World frame: metres, x to the right along the wall, y up, z out of the wall towards the
//! viewer; the wall plane is z = 0 and the photo's bottom edge lies on the ground (y = 0).

use glam::{DVec2, DVec3};

use crate::{Facade, MaterialId, Rect, ShapeId};

/// The box of one leaf: front face at `depth_m`, back at the wall.
#[derive(Clone, Debug, PartialEq)]
pub struct LeafBox {
    pub shape: ShapeId,
    /// The leaf's rectangle in photo pixels (for texture coordinates).
    pub rect_px: Rect,
    /// Minimum corner, world metres.
    pub min_m: DVec3,
    /// Maximum corner, world metres. `min_m.z == max_m.z` for a leaf of depth 0.
    pub max_m: DVec3,
    /// z of the front face (the leaf's depth).
    pub depth_m: f64,
    pub material: MaterialId,
    pub opacity: f64,
}

/// A ray in world metres. `dir` need not be normalized; `t` values are in units of `dir`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin_m: DVec3,
    pub dir: DVec3,
}

/// The nearest leaf a ray hits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PickHit {
    pub shape: ShapeId,
    /// Ray parameter of the hit, >= 0.
    pub t: f64,
    pub point_m: DVec3,
}

impl Facade {
    /// World position (x, y) of a photo pixel position.
    pub fn world_from_photo(&self, x_px: f64, y_px: f64) -> DVec2 {
        let s = self.metres_per_px;
        DVec2::new(x_px * s, (f64::from(self.photo.height_px) - y_px) * s)
    }

    /// One box per leaf, in id order.
    pub fn leaf_boxes(&self) -> Vec<LeafBox> {
        self.tree
            .leaves()
            .map(|s| {
                let a = s.leaf().expect("leaf");
                let p0 = self.world_from_photo(s.rect.x0, s.rect.y1);
                let p1 = self.world_from_photo(s.rect.x1, s.rect.y0);
                LeafBox {
                    shape: s.id,
                    rect_px: s.rect,
                    min_m: DVec3::new(p0.x, p0.y, a.depth_m.min(0.0)),
                    max_m: DVec3::new(p1.x, p1.y, a.depth_m.max(0.0)),
                    depth_m: a.depth_m,
                    material: a.material,
                    opacity: a.opacity,
                }
            })
            .collect()
    }

    /// The bounding box of all leaf boxes (and the wall plane), world metres.
    pub fn bounds_m(&self) -> (DVec3, DVec3) {
        let (w, h) = self.size_m();
        let (mut zmin, mut zmax) = (0.0f64, 0.0f64);
        for s in self.tree.leaves() {
            let d = s.leaf().expect("leaf").depth_m;
            zmin = zmin.min(d);
            zmax = zmax.max(d);
        }
        (DVec3::new(0.0, 0.0, zmin), DVec3::new(w, h, zmax))
    }

    /// The nearest leaf hit by `ray` (leaves with opacity 0 are skipped). Rays with a zero or
    /// non-finite direction hit nothing.
    pub fn pick(&self, ray: &Ray) -> Option<PickHit> {
        if !ray.origin_m.is_finite() || !ray.dir.is_finite() || ray.dir == DVec3::ZERO {
            return None;
        }
        let mut best: Option<PickHit> = None;
        for b in self.leaf_boxes() {
            if b.opacity <= 0.0 {
                continue;
            }
            if let Some(t) = ray_box(ray, b.min_m, b.max_m)
                && best.is_none_or(|h| t < h.t)
            {
                best = Some(PickHit {
                    shape: b.shape,
                    t,
                    point_m: ray.origin_m + ray.dir * t,
                });
            }
        }
        best
    }
}

/// Slab test: the smallest `t >= 0` at which `ray` is inside the closed box `[min, max]`, if any.
/// Robust to direction components that are exactly zero (the ray then hits only if its origin
/// lies within that slab) and to boxes of zero thickness.
pub fn ray_box(ray: &Ray, min: DVec3, max: DVec3) -> Option<f64> {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for a in 0..3 {
        let (o, d, lo, hi) = (ray.origin_m[a], ray.dir[a], min[a], max[a]);
        if d == 0.0 {
            if o < lo || o > hi {
                return None;
            }
            continue;
        }
        let (mut ta, mut tb) = ((lo - o) / d, (hi - o) / d);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
        if t0 > t1 {
            return None;
        }
    }
    Some(t0)
}
