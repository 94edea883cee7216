//! Shadow pass (shaders/shadow.wgsl): depth of the leaves from the directional light into a
//! square shadow map kept across frames, with the orthographic projection of
//! [`LightProjection::fit`]. The G-buffer pass samples it with PCF of bilinear comparisons.
//!
//! The map is re-rendered only when its [`ShadowKey`] changes: the light's position or target,
//! the uploaded geometry (each [`GpuScene`] upload has its own generation) or the shadow
//! settings. A camera move reuses it. The ground is not drawn (it casts on nothing), but it
//! receives shadows in the G-buffer pass.

use facade_core::{DirectionalLight, ShadowSettings};
use glam::DVec3;

use super::{
    Pass, PassDescriptor, PassInputs, PipelineSpec, Resource, SettingKind, SettingSpec,
    geometry_vertex_layout,
};
use crate::plan::{FLAT_REASON, HIDDEN_SHADOW_REASON, PassKind};
use crate::{field, switch_field};
use crate::gpu_scene::GpuScene;
use crate::layouts::Layouts;
use crate::light_view::LightProjection;

/// Depth format of the shadow map.
pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Mirrors WGSL `Shadow` in shaders/common.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShadowUniforms {
    pub clip_from_world: [[f32; 4]; 4],
    /// x: 1 when shadows are on, y: PCF radius in texels, z: one texel in uv, w: 0 (padding).
    pub params: [f32; 4],
    /// x: one texel in metres, y: slope bias in texels, z: depth range in metres, w: 0 (padding).
    pub bias: [f32; 4],
}
const _: () = assert!(size_of::<ShadowUniforms>() == 96);

/// Whether the map's size follows the screen (on by default; off, `shadows.map_size_px` holds).
pub const SIZE_FROM_SCREEN: SettingSpec = SettingSpec {
    key: "size_from_screen",
    label: "Shadow map from the screen",
    help: "Sizes the shadow map so two of its texels span about one pixel of the lit wall or \
           ground at a size of 2048 px below (more for larger sizes; 512 to 4096 px); off, the \
           size below is used as it is",
    kind: SettingKind::Switch,
    storage: super::Storage::Effect { default: 1.0 },
    needs: NEEDS_SHADOWS,
};

/// The sizes the screen may pick, smallest and largest (a power of two between them).
pub const SCREEN_MAP_PX: (u32, u32) = (512, 4096);
/// Texels per pixel across a receiver at the default `shadows.map_size_px` of
/// [`REFERENCE_MAP_PX`] (the presets scale it: 1024 px, one a pixel; 4096 px, four). One texel
/// per pixel places a shadow edge only to within a pixel, and thin shadows (a pixel wide in a
/// shallow recess) come and go with it: on the grazing test scene at 640x360 one per pixel
/// picks a 1024 px map, shadow IoU 0.933 against 0.952 at two per pixel (2048 px).
const TEXELS_PER_PIXEL: f64 = 2.0;
/// The `shadows.map_size_px` at which [`TEXELS_PER_PIXEL`] holds.
const REFERENCE_MAP_PX: f64 = 2048.0;
/// The least cosine between the light and a receiver counted: a receiver lit at a grazing angle
/// would otherwise ask for an unbounded map (its shadow there is faint anyway).
const MIN_FACING: f64 = 0.2;

/// The map size for `view` (`height_px` pixels high) when the size follows the screen: the
/// power of two (within [`SCREEN_MAP_PX`], widened to hold `map_size_px`) at which a texel,
/// stretched over a receiver by the light's angle to it, covers no more than 1 /
/// [`TEXELS_PER_PIXEL`] of a pixel there, times `map_size_px` / 2048 (so the quality presets,
/// whose sizes differ, keep their order). The receivers are the wall (normal +z) and, when its
/// shadow is in view, the ground (normal +y); a pixel's size is taken at the facade's centre, so
/// orbiting the facade keeps the size (and the map).
pub fn screen_map_size(
    view: &crate::camera::ViewProjection,
    height_px: u32,
    light_direction: DVec3,
    bounds_m: (DVec3, DVec3),
    ground_shadow: bool,
    map_size_px: u32,
) -> u32 {
    let projection = LightProjection::fit(light_direction, bounds_m, SCREEN_MAP_PX.1, 0);
    let extent_m = projection.extent_m[0].max(projection.extent_m[1]);
    let centre = (bounds_m.0 + bounds_m.1) / 2.0;
    let pixel_m = (view.eye_m - centre).length() * 2.0 * (view.fov_y_rad / 2.0).tan()
        / f64::from(height_px.max(1));
    let d = projection.direction;
    let facing = if ground_shadow { d.z.abs().min(d.y.abs()) } else { d.z.abs() };
    let per_pixel = TEXELS_PER_PIXEL * f64::from(map_size_px.max(1)) / REFERENCE_MAP_PX;
    let texels = per_pixel * extent_m / (pixel_m * facing.max(MIN_FACING));
    let (lo, hi) = (
        SCREEN_MAP_PX.0.min(map_size_px.max(1).next_power_of_two()),
        SCREEN_MAP_PX.1.max(map_size_px.min(facade_core::ranges::SHADOW_MAP_MAX_PX)),
    );
    if !texels.is_finite() {
        return hi;
    }
    (texels.max(1.0).min(f64::from(hi)).ceil() as u32)
        .next_power_of_two()
        .clamp(lo, hi)
}

/// What the shadow map was rendered from; a different key means the map is stale.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowKey {
    pub light_position_m: DVec3,
    pub light_look_at_m: DVec3,
    pub scene_generation: u64,
    pub settings: ShadowSettings,
}

/// The shadow inputs of one frame.
#[derive(Clone, Debug)]
pub struct ShadowFrame {
    pub key: ShadowKey,
    pub projection: LightProjection,
    pub uniforms: ShadowUniforms,
}

impl ShadowFrame {
    pub fn new(light: &DirectionalLight, scene: &GpuScene, settings: &ShadowSettings) -> Self {
        let size = settings
            .map_size_px
            .clamp(1, facade_core::ranges::SHADOW_MAP_MAX_PX);
        let radius = facade_core::ranges::PCF_KERNEL.clamp_u32(settings.pcf_kernel) / 2;
        let direction = light.look_at_m - light.position_m;
        let projection = LightProjection::fit(direction, scene.bounds_m, size, radius + 2);
        let texel_m = projection.texel_m(size);
        let uniforms = ShadowUniforms {
            clip_from_world: projection.clip_from_world.as_mat4().to_cols_array_2d(),
            params: [
                if settings.enabled { 1.0 } else { 0.0 },
                radius as f32,
                1.0 / size as f32,
                0.0,
            ],
            bias: [
                texel_m as f32,
                facade_core::ranges::SHADOW_SLOPE_BIAS.clamp(settings.slope_bias_texels) as f32,
                projection.depth_range_m as f32,
                0.0,
            ],
        };
        Self {
            key: ShadowKey {
                light_position_m: light.position_m,
                light_look_at_m: light.look_at_m,
                scene_generation: scene.generation,
                settings: settings.clone(),
            },
            projection,
            uniforms,
        }
    }
}

/// The pass: settings, run condition, pipeline (see [`ShadowMap`] for the map it renders).
pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::SHADOW,
    summary: "depth of the leaves from the sun into the shadow map",
    shader: include_str!("../../../../shaders/shadow.wgsl"),
    includes: &[],
    reads: &[Resource::Scene],
    writes: &[Resource::ShadowMap],
    settings: &[
        switch_field!("shadows.enabled", "Shadows", "", shadows.enabled, needs: &[]),
        SIZE_FROM_SCREEN,
        SettingSpec {
            key: "shadows.map_size_px",
            label: "Shadow map size",
            help: "The map's size when it is not picked from the screen; when it is, its texels \
                   a pixel scale with this (2048 px: two)",
            kind: SettingKind::Choice {
                options: &[
                    (256.0, "256 px"),
                    (512.0, "512 px"),
                    (1024.0, "1024 px"),
                    (2048.0, "2048 px"),
                    (4096.0, "4096 px"),
                    (8192.0, "8192 px"),
                ],
            },
            storage: field!(|s| f64::from(s.shadows.map_size_px), |s, v| s.shadows.map_size_px = v as u32),
            needs: NEEDS_SHADOWS,
        },
        SettingSpec {
            key: "shadows.pcf_kernel",
            label: "PCF kernel",
            help: "",
            kind: SettingKind::Choice {
                options: &[(1.0, "1x1"), (3.0, "3x3"), (5.0, "5x5"), (7.0, "7x7"), (9.0, "9x9")],
            },
            storage: field!(|s| f64::from(s.shadows.pcf_kernel), |s, v| s.shadows.pcf_kernel = v as u32),
            needs: NEEDS_SHADOWS,
        },
        SettingSpec {
            key: "shadows.slope_bias_texels",
            label: "Slope bias (texels)",
            help: "How far a sloped receiver is pushed out of its own shadow",
            kind: SettingKind::Number {
                bounds: facade_core::ranges::SHADOW_SLOPE_BIAS,
                logarithmic: false,
            },
            storage: field!(|s| s.shadows.slope_bias_texels, |s, v| s.shadows.slope_bias_texels = v),
            needs: NEEDS_SHADOWS,
        },
    ],
    skip: |i| {
        if !i.settings.shadows.enabled {
            Some("shadows off")
        } else if !i.relief_or_ground {
            Some(FLAT_REASON)
        } else if !i.shadow_in_view {
            Some(HIDDEN_SHADOW_REASON)
        } else if !i.shadow_map_stale {
            Some("shadow map reused: light, geometry and settings unchanged")
        } else {
            None
        }
    },
    create: |s| Box::new(ShadowPass::new(s.device, s.layouts)),
};

const NEEDS_SHADOWS: &[(PassKind, &str)] = &[(PassKind::SHADOW, "shadows.enabled")];

/// The pipeline.
pub struct ShadowPass {
    pipeline: wgpu::RenderPipeline,
}

/// The map, its uniforms and what it holds, kept by the renderer across frames.
pub struct ShadowMap {
    uniforms: wgpu::Buffer,
    uniform_bind: wgpu::BindGroup,
    sampler: wgpu::Sampler,
    map_size_px: u32,
    map_view: wgpu::TextureView,
    /// Group 2 of the G-buffer pass: uniforms, map, comparison sampler.
    pub sample_bind: wgpu::BindGroup,
    /// What the map holds; none before the first render.
    rendered: Option<ShadowKey>,
}

impl ShadowPass {
    pub fn new(device: &wgpu::Device, layouts: &Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let layout = layouts.pipeline(device, "shadow layout", &[&layouts.shadow_uniform]);
        let pipeline = PipelineSpec {
            label: "shadow",
            layout: &layout,
            module: &module,
            vertices: Some(geometry_vertex_layout()),
            // No culling: a leaf of depth 0 is a single front quad, which must cast whichever
            // side the light comes from. The receivers' slope-scaled bias removes acne.
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth: Some(wgpu::DepthStencilState {
                format: SHADOW_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
            // Depth only: no fragment stage.
            fragment: None,
        }
        .build(device);
        Self { pipeline }
    }
}

impl ShadowMap {
    /// The map's size in texels (1 until a frame with shadows).
    pub fn map_size_px(&self) -> u32 {
        self.map_size_px
    }

    pub fn new(device: &wgpu::Device, layouts: &Layouts) -> Self {
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shadow uniforms"),
            size: size_of::<ShadowUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let uniform_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow uniforms"),
            layout: &layouts.shadow_uniform,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            }],
        });
        // Bilinear comparisons: each PCF tap weighs the four texels around it.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow comparison"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let map_view = map_view(device, 1);
        let sample_bind = sample_bind(device, layouts, &uniforms, &map_view, &sampler);
        Self {
            uniforms,
            uniform_bind,
            sampler,
            map_size_px: 1,
            map_view,
            sample_bind,
            rendered: None,
        }
    }

    /// Uploads the frame's uniforms and sizes the map; returns whether the map must be rendered
    /// this frame (shadows on and the map stale).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layouts: &Layouts,
        frame: &ShadowFrame,
    ) -> bool {
        let settings = &frame.key.settings;
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&frame.uniforms));
        if !settings.enabled {
            return false;
        }
        let size = settings
            .map_size_px
            .clamp(1, facade_core::ranges::SHADOW_MAP_MAX_PX);
        if size != self.map_size_px {
            self.map_view = map_view(device, size);
            self.map_size_px = size;
            self.sample_bind = sample_bind(
                device,
                layouts,
                &self.uniforms,
                &self.map_view,
                &self.sampler,
            );
            self.rendered = None;
        }
        self.rendered.as_ref() != Some(&frame.key)
    }

    /// Forgets what the map holds, so the next frame renders it again.
    pub fn invalidate(&mut self) {
        self.rendered = None;
    }

    /// Records that the map now holds `key`.
    pub fn mark_rendered(&mut self, key: ShadowKey) {
        self.rendered = Some(key);
    }
}

impl Pass for ShadowPass {
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &inputs.shadow.map_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let scene = inputs.scene;
        // The ground quad comes first in the opaque range; it casts on nothing.
        let start = scene.opaque.start + if scene.ground { 6 } else { 0 };
        // See-through leaves cast no shadow: a depth map has no partial occlusion.
        let casters = start..scene.opaque.end.max(start);
        if casters.is_empty() {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, inputs.frame_bind, &[]);
        pass.set_bind_group(1, &inputs.shadow.uniform_bind, &[]);
        pass.set_vertex_buffer(0, scene.vertices.slice(..));
        pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(casters, 0, 0..1);
    }
}

fn map_view(device: &wgpu::Device, size_px: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d {
                width: size_px,
                height: size_px,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default())
}

fn sample_bind(
    device: &wgpu::Device,
    layouts: &Layouts,
    uniforms: &wgpu::Buffer,
    map: &wgpu::TextureView,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("shadow sampling"),
        layout: &layouts.shadow_sample,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(map),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
        ],
    })
}
