//! The orbit camera's matrices, with near plane fitting, and the orbit/pan/zoom/focus helpers.
//!
//! # Depth design: reverse-Z with an infinite far plane
//!
//! The projection maps view depth `d` (metres in front of the eye) to `z_ndc = near_m / d`: the
//! near plane goes to 1, infinity to 0, and the depth test is `Greater`. A float depth buffer
//! has about the same *relative* precision at every distance this way (the float exponent
//! cancels the 1/d), so no far plane is needed: the ground plane, which reaches far beyond the
//! facade, is never clipped, and one projection serves facade and ground (the seed needed a
//! second one). Only the near plane is fitted: it is put just in front of the nearest visible
//! thing, which is the nearest corner of the facade's bounding box or the ground (see
//! [`fit_near_m`]), so nothing in front of the camera is clipped and precision stays high.

use facade_core::OrbitCamera;
use glam::{DMat4, DVec3, DVec4};

/// Smallest near plane, relative to the scene size: keeps `near_m / d` finite when the eye is
/// inside the facade's bounding box or on the ground.
const NEAR_FLOOR_REL: f64 = 1e-5;

/// The matrices of one view, computed in f64 and handed to the GPU as f32.
#[derive(Clone, Copy, Debug)]
pub struct ViewProjection {
    pub eye_m: DVec3,
    pub view_from_world: DMat4,
    pub world_from_view: DMat4,
    pub clip_from_view: DMat4,
    pub clip_from_world: DMat4,
    pub world_from_clip: DMat4,
    pub near_m: f64,
    pub fov_y_rad: f64,
    pub aspect: f64,
}

/// Camera frame from yaw and pitch: (right, up, back) unit vectors; well defined for every
/// pitch, including straight down (90) and straight up (-90).
pub fn camera_basis(camera: &OrbitCamera) -> (DVec3, DVec3, DVec3) {
    let (yaw, pitch) = (camera.yaw_deg.to_radians(), camera.pitch_deg.to_radians());
    let back = DVec3::new(
        yaw.sin() * pitch.cos(),
        pitch.sin(),
        yaw.cos() * pitch.cos(),
    );
    let right = DVec3::new(yaw.cos(), 0.0, -yaw.sin());
    (right, back.cross(right), back)
}

impl ViewProjection {
    /// The view of `camera` on a `width_px` x `height_px` image of a scene whose solid geometry
    /// lies in `bounds_m` and which has a ground plane at y = 0 when `ground` is set.
    pub fn new(
        camera: &OrbitCamera,
        width_px: u32,
        height_px: u32,
        bounds_m: (DVec3, DVec3),
        ground: bool,
    ) -> Self {
        let (right, up, back) = camera_basis(camera);
        let eye_m = camera.target_m + back * camera.distance_m;
        let world_from_view = DMat4::from_cols(
            right.extend(0.0),
            up.extend(0.0),
            back.extend(0.0),
            eye_m.extend(1.0),
        );
        let view_from_world = world_from_view.inverse();
        let aspect = f64::from(width_px.max(1)) / f64::from(height_px.max(1));
        let fov_y_rad = facade_core::ranges::CAMERA_FOV_DEG
            .clamp(camera.fov_y_deg)
            .to_radians();
        let near_m = fit_near_m(&view_from_world, fov_y_rad, aspect, bounds_m, ground);
        let clip_from_view = infinite_reverse_z(fov_y_rad, aspect, near_m);
        let clip_from_world = clip_from_view * view_from_world;
        let world_from_clip = world_from_view * clip_from_view.inverse();
        Self {
            eye_m,
            view_from_world,
            world_from_view,
            clip_from_view,
            clip_from_world,
            world_from_clip,
            near_m,
            fov_y_rad,
            aspect,
        }
    }

    /// Normalized device coordinates of a world point (x, y in -1..1 on screen, z = near/depth).
    pub fn ndc(&self, p_m: DVec3) -> DVec3 {
        let c = self.clip_from_world * DVec4::from((p_m, 1.0));
        c.truncate() / c.w
    }

    /// Depth of a world point along the view direction, metres (positive in front of the eye).
    pub fn view_depth_m(&self, p_m: DVec3) -> f64 {
        -self.view_from_world.transform_point3(p_m).z
    }
}

/// Right-handed perspective (view looks along -z) with `z_ndc = near_m / depth` and w = depth.
pub fn infinite_reverse_z(fov_y_rad: f64, aspect: f64, near_m: f64) -> DMat4 {
    let f = 1.0 / (fov_y_rad / 2.0).tan();
    DMat4::from_cols(
        DVec4::new(f / aspect, 0.0, 0.0, 0.0),
        DVec4::new(0.0, f, 0.0, 0.0),
        DVec4::new(0.0, 0.0, 0.0, -1.0),
        DVec4::new(0.0, 0.0, near_m, 0.0),
    )
}

/// The near plane distance: the smallest view depth of anything visible, never below a floor.
///
/// * Facade: the depth is linear over the bounding box, so its minimum is at a corner.
/// * Ground (y = 0): a visible point lies inside the frustum, so its distance from the eye is at
///   most `depth * sqrt(1 + tan²(fov_x/2) + tan²(fov_y/2))`; its distance is at least the eye's
///   height `|eye.y|`; hence its depth is at least `|eye.y| / sqrt(...)`.
pub fn fit_near_m(
    view_from_world: &DMat4,
    fov_y_rad: f64,
    aspect: f64,
    bounds_m: (DVec3, DVec3),
    ground: bool,
) -> f64 {
    let (lo, hi) = bounds_m;
    let span = (hi - lo).length().max(1e-3);
    let mut nearest = f64::INFINITY;
    for i in 0..8 {
        let corner = DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        nearest = nearest.min(-view_from_world.transform_point3(corner).z);
    }
    if ground {
        let eye_y = view_from_world.inverse().w_axis.y;
        let ty = (fov_y_rad / 2.0).tan();
        let tx = ty * aspect;
        nearest = nearest.min(eye_y.abs() / (1.0 + tx * tx + ty * ty).sqrt());
    }
    // 1% safety against rounding; the floor when the eye is inside the box or on the ground.
    let near = nearest * 0.99;
    let floor = span * NEAR_FLOOR_REL;
    if near.is_finite() && near > floor {
        near
    } else {
        floor
    }
}

/// Rotates the orbit by degrees; pitch is clamped to -89.9..=89.9 so the view never flips.
pub fn orbit(camera: &mut OrbitCamera, yaw_deg: f64, pitch_deg: f64) {
    camera.yaw_deg = (camera.yaw_deg + yaw_deg).rem_euclid(360.0);
    camera.pitch_deg = (camera.pitch_deg + pitch_deg).clamp(-89.9, 89.9);
}

/// Moves the orbit centre by a drag of (`dx_px`, `dy_px`) on a viewport `height_px` tall, so the
/// point under the cursor at the target's depth follows the cursor.
pub fn pan(camera: &mut OrbitCamera, dx_px: f64, dy_px: f64, height_px: f64) {
    let (right, up, _) = camera_basis(camera);
    let metres_per_px =
        2.0 * camera.distance_m * (camera.fov_y_deg.to_radians() / 2.0).tan() / height_px.max(1.0);
    camera.target_m += (-right * dx_px + up * dy_px) * metres_per_px;
}

/// Multiplies the orbit distance by `factor` (< 1 zooms in), within the document's range.
pub fn zoom(camera: &mut OrbitCamera, factor: f64) {
    if factor.is_finite() && factor > 0.0 {
        camera.distance_m =
            facade_core::ranges::CAMERA_DISTANCE_M.clamp(camera.distance_m * factor);
    }
}

/// Moves the orbit centre to the centre of `boxes_m` and sets the distance so that all of them
/// are on screen with a margin, keeping the direction: the bounding sphere is fitted so that its
/// angular radius is the smaller half field of view divided by `1 + margin` (0.1 leaves about 10 %
/// spare), so the fit holds for every yaw and pitch. Nothing changes when
/// `boxes_m` is empty.
pub fn focus(camera: &mut OrbitCamera, boxes_m: &[(DVec3, DVec3)], aspect: f64, margin: f64) {
    let Some(first) = boxes_m.first() else { return };
    let (lo, hi) = boxes_m
        .iter()
        .fold(*first, |(lo, hi), (a, b)| (lo.min(*a), hi.max(*b)));
    let radius = ((hi - lo).length() / 2.0).max(1e-4);
    let half_y = (camera.fov_y_deg.to_radians() / 2.0).clamp(1e-3, 1.5);
    let half_x = (half_y.tan() * aspect.max(1e-3)).atan();
    let half = half_y.min(half_x) / (1.0 + margin.max(0.0));
    camera.target_m = (lo + hi) / 2.0;
    camera.distance_m = facade_core::ranges::CAMERA_DISTANCE_M.clamp(radius / half.sin());
}
