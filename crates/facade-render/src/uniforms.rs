//! The per-frame uniform block shared by all passes.

use facade_core::DirectionalLight;
use glam::Vec3;

use crate::camera::ViewProjection;

/// Mirrors WGSL `Frame` in shaders/common.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FrameUniforms {
    pub clip_from_world: [[f32; 4]; 4],
    pub view_from_world: [[f32; 4]; 4],
    pub world_from_clip: [[f32; 4]; 4],
    /// xyz: eye, world metres; w: 0 (padding).
    pub eye_m: [f32; 4],
    /// xyz: unit direction the light travels in; w: 0 (padding).
    pub light_dir_world: [f32; 4],
    /// x: direct intensity, y: ambient, z: near plane in metres, w: wireframe depth bias.
    pub light: [f32; 4],
    /// rgb: linear background colour; a: 0 (padding).
    pub background: [f32; 4],
    /// rgb: linear ground albedo; a: 1 when the scene has a ground.
    pub ground_albedo: [f32; 4],
    /// Width, height in pixels and their reciprocals.
    pub viewport_px: [f32; 4],
    /// rgb: the sun's light (intensity times the sky's sun tint), linear.
    pub sun_rgb: [f32; 4],
    /// rgb: the sky's light (ambient times the sky's ambient tint), linear.
    pub ambient_rgb: [f32; 4],
    /// rgb: the exposure per channel (see [`exposure`]); w: the tone curve (see
    /// [`tone_map_id`]).
    pub exposure: [f32; 4],
    /// x, y: the view-to-clip scale of x and y (`clip_from_view[0][0]`, `[1][1]`), to rebuild
    /// view positions from depth; z: the AO radius, metres; w: how many frame pixels one SSAO
    /// texel spans along each axis (1 or 2).
    pub projection: [f32; 4],
}
const _: () = assert!(size_of::<FrameUniforms>() == 352);

/// The tone curve's number in the shaders (`tone_map` and `inverse_tone_map` in common.wgsl).
pub fn tone_map_id(t: facade_core::ToneMap) -> f32 {
    match t {
        facade_core::ToneMap::Shoulder => 0.0,
        facade_core::ToneMap::Aces => 1.0,
        facade_core::ToneMap::Clamp => 2.0,
    }
}

/// The smallest light on a sunlit wall the exposure calibrates to (linear): below it (no sun on
/// the wall and almost no sky light) the frame is left dark rather than amplified without
/// bound.
pub const MIN_WALL_LIGHT: f32 = 0.05;

/// The exposure that makes a wall facing the viewer (+z) in full light show its photo's own
/// colour: per channel the inverse of the light it receives, `ambient + sun * cos`, times
/// 2^`exposure_ev`. The camera that took the photo white-balanced and exposed it for that wall;
/// so shadows come out darker and, under a blue sky, bluer than the photo, and a sunset's warm
/// sun does not tint a sunlit wall.
pub fn exposure(sun_rgb: Vec3, ambient_rgb: Vec3, light_dir: Vec3, exposure_ev: f64) -> Vec3 {
    let cos = (-light_dir).normalize_or_zero().z.max(0.0);
    let wall = (ambient_rgb + sun_rgb * cos).max(Vec3::splat(MIN_WALL_LIGHT));
    Vec3::splat(2f32.powf(exposure_ev as f32)) / wall
}

/// What a frame's uniforms need beyond the view and the light.
#[derive(Clone, Copy, Debug)]
pub struct FrameLook<'a> {
    pub settings: &'a facade_core::RenderSettings,
    /// The sky's sun and ambient tints (luminance 1).
    pub sun_tint: [f32; 3],
    pub ambient_tint: [f32; 3],
    /// The scene draws a ground plane (glass then reflects it below the horizon).
    pub ground: bool,
}

/// Linear background colour when the sky is off.
pub const BACKGROUND_LINEAR: [f32; 3] = [0.18, 0.19, 0.21];
/// Linear albedo of the ground plane.
pub const GROUND_ALBEDO_LINEAR: [f32; 3] = [0.22, 0.24, 0.2];
/// Relative depth bias of wireframe lines towards the eye.
pub const WIRE_DEPTH_BIAS: f32 = 2e-3;

impl FrameUniforms {
    pub fn new(
        view: &ViewProjection,
        light: &DirectionalLight,
        look: &FrameLook<'_>,
        width_px: u32,
        height_px: u32,
        ao_scale: u32,
    ) -> Self {
        let dir = light.direction().unwrap_or(glam::DVec3::NEG_Y).as_vec3();
        let sun = Vec3::from(look.sun_tint) * light.intensity as f32;
        let ambient = Vec3::from(look.ambient_tint) * light.ambient as f32;
        let exposure = exposure(sun, ambient, dir, look.settings.exposure_ev);
        let (w, h) = (width_px as f32, height_px as f32);
        let rgb = |c: [f32; 3]| [c[0], c[1], c[2], 0.0];
        Self {
            clip_from_world: view.clip_from_world.as_mat4().to_cols_array_2d(),
            view_from_world: view.view_from_world.as_mat4().to_cols_array_2d(),
            world_from_clip: view.world_from_clip.as_mat4().to_cols_array_2d(),
            eye_m: view.eye_m.as_vec3().extend(0.0).to_array(),
            light_dir_world: dir.extend(0.0).to_array(),
            light: [
                light.intensity as f32,
                light.ambient as f32,
                view.near_m as f32,
                WIRE_DEPTH_BIAS,
            ],
            background: rgb(BACKGROUND_LINEAR),
            ground_albedo: [
                GROUND_ALBEDO_LINEAR[0],
                GROUND_ALBEDO_LINEAR[1],
                GROUND_ALBEDO_LINEAR[2],
                if look.ground { 1.0 } else { 0.0 },
            ],
            viewport_px: [w, h, 1.0 / w, 1.0 / h],
            sun_rgb: sun.extend(0.0).to_array(),
            ambient_rgb: ambient.extend(0.0).to_array(),
            exposure: exposure
                .extend(tone_map_id(look.settings.tone_map))
                .to_array(),
            projection: [
                view.clip_from_view.x_axis.x as f32,
                view.clip_from_view.y_axis.y as f32,
                facade_core::ranges::SSAO_RADIUS_M.clamp(look.settings.ssao.radius_m) as f32,
                ao_scale as f32,
            ],
        }
    }
}
