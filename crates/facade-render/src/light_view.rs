//! The directional light's orthographic projection for the shadow map, fitted to the facade.
//!
//! The light looks along its direction `d`. The basis (right, up, d) uses the world axis least
//! aligned with `d` as a helper, so it never degenerates: a light exactly along +-y (straight down
//! or up), exactly along the wall or from below the ground all give an orthonormal basis. The
//! eight corners of the facade's bounding box, expressed in that basis, give the x/y extents
//! (their projections on right and up) and near/far (their minimum and maximum distance along
//! `d`). Every extent is widened to at least a small fraction of the box size, so a flat facade
//! (zero depth) or a light grazing a flat box still gives an invertible, finite matrix.

use glam::{DMat4, DVec3, DVec4};

/// Smallest extent of the light volume relative to the box diagonal (flat boxes).
const MIN_EXTENT_REL: f64 = 1e-3;
/// Absolute floor of the extents, metres (a degenerate point-sized box).
const MIN_EXTENT_M: f64 = 1e-6;
/// Margin added around the fitted depth range, relative to the box diagonal: casters exactly on
/// the near or far corner are not clipped by rounding.
const DEPTH_MARGIN_REL: f64 = 1e-2;

/// The light's projection, in f64; the GPU gets it as f32.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightProjection {
    /// World to light clip space: x, y in -1..1 over the fitted extents, z in 0..1 from near to
    /// far (wgpu's depth range).
    pub clip_from_world: DMat4,
    /// Unit direction the light travels in, world frame.
    pub direction: DVec3,
    /// Width and height of the light volume, metres.
    pub extent_m: [f64; 2],
    /// Distance from near to far plane, metres.
    pub depth_range_m: f64,
}

/// An orthonormal (right, up) pair perpendicular to `d` (a unit vector), continuous except where
/// the helper axis switches, never degenerate. (right, up, d) is left-handed like wgpu's clip
/// space (x right, y up, z into the screen), so triangles keep their winding in the shadow map.
pub fn light_basis(d: DVec3) -> (DVec3, DVec3) {
    let helper = if d.y.abs() < 0.9 { DVec3::Y } else { DVec3::Z };
    let right = d.cross(helper).normalize();
    let up = right.cross(d);
    (right, up)
}

impl LightProjection {
    /// Fits the projection of light `direction` (need not be unit; a zero or non-finite one falls
    /// back to straight down) around `bounds_m`, with `margin_texels` spare texels on each side of
    /// a `map_size_px` map so the PCF kernel never reads outside.
    pub fn fit(
        direction: DVec3,
        bounds_m: (DVec3, DVec3),
        map_size_px: u32,
        margin_texels: u32,
    ) -> Self {
        let d = direction
            .try_normalize()
            .filter(|d| d.is_finite())
            .unwrap_or(DVec3::NEG_Y);
        let (right, up) = light_basis(d);
        let (lo, hi) = bounds_m;
        let (lo, hi) = if lo.is_finite() && hi.is_finite() {
            (lo.min(hi), lo.max(hi))
        } else {
            (DVec3::ZERO, DVec3::ZERO)
        };
        let centre = (lo + hi) / 2.0;
        let span = (hi - lo).length();
        let floor = (span * MIN_EXTENT_REL).max(MIN_EXTENT_M * centre.abs().max_element().max(1.0));
        let (mut min, mut max) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for i in 0..8 {
            let corner = DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let rel = corner - centre;
            let p = DVec3::new(rel.dot(right), rel.dot(up), rel.dot(d));
            min = min.min(p);
            max = max.max(p);
        }
        let size = map_size_px.max(1) as f64;
        let spare = (size / (size - 2.0 * f64::from(margin_texels)).max(size / 2.0)).max(1.0);
        let half = |a: f64, b: f64| ((b - a) / 2.0).max(floor / 2.0) * spare;
        let (hx, hy) = (half(min.x, max.x), half(min.y, max.y));
        let (cx, cy) = ((min.x + max.x) / 2.0, (min.y + max.y) / 2.0);
        let margin = span * DEPTH_MARGIN_REL + floor;
        let (near, far) = (min.z - margin, max.z + margin);
        let range = far - near;
        // Light view: rows right, up, d; origin at the box centre.
        let light_from_world = DMat4::from_cols(
            DVec4::new(right.x, up.x, d.x, 0.0),
            DVec4::new(right.y, up.y, d.y, 0.0),
            DVec4::new(right.z, up.z, d.z, 0.0),
            DVec4::new(-right.dot(centre), -up.dot(centre), -d.dot(centre), 1.0),
        );
        let clip_from_light = DMat4::from_cols(
            DVec4::new(1.0 / hx, 0.0, 0.0, 0.0),
            DVec4::new(0.0, 1.0 / hy, 0.0, 0.0),
            DVec4::new(0.0, 0.0, 1.0 / range, 0.0),
            DVec4::new(-cx / hx, -cy / hy, -near / range, 1.0),
        );
        Self {
            clip_from_world: clip_from_light * light_from_world,
            direction: d,
            extent_m: [2.0 * hx, 2.0 * hy],
            depth_range_m: range,
        }
    }

    /// Size of one shadow-map texel in metres (the larger side) for a `map_size_px` map.
    pub fn texel_m(&self, map_size_px: u32) -> f64 {
        self.extent_m[0].max(self.extent_m[1]) / f64::from(map_size_px.max(1))
    }

    /// Whether every entry of the matrix is finite.
    pub fn is_finite(&self) -> bool {
        self.clip_from_world.is_finite() && self.depth_range_m.is_finite()
    }
}
