//! The per-frame uniform block shared by all passes.

use facade_core::DirectionalLight;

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
    /// rgb: linear ground albedo; a: 0 (padding).
    pub ground_albedo: [f32; 4],
    /// Width, height in pixels and their reciprocals.
    pub viewport_px: [f32; 4],
}
const _: () = assert!(size_of::<FrameUniforms>() == 288);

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
        width_px: u32,
        height_px: u32,
    ) -> Self {
        let dir = light.direction().unwrap_or(glam::DVec3::NEG_Y).as_vec3();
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
            ground_albedo: rgb(GROUND_ALBEDO_LINEAR),
            viewport_px: [w, h, 1.0 / w, 1.0 / h],
        }
    }
}
