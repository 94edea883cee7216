//! SSAO pass (shaders/ssao.wgsl): bounded-radius ambient occlusion of the G-buffer's surface
//! points into the AO target. `samples` cosine-weighted rays (4..=64) per pixel, rotated and
//! jittered per pixel by a tiled 2x2 texture (the blur's 3x3 kernel weighs the four residues
//! alike, so the pattern averages out), each marched in world space through the facade's
//! height field ([`crate::relief::Relief`]) in 8 steps spread over the part of the ray, out to
//! `radius_m`, that crosses the solid's bounding box, and tested against the ground plane
//! analytically. A pixel with nothing in reach reads no texel at all. It estimates what the CPU
//! reference traces exactly (the share of rays that leave the radius unblocked);
//! since the occluders are the scene's own geometry, not the depth buffer, what the camera does
//! not see (a slab's underside, a loggia's near wall, anything off screen) still occludes.
//! Runs only when AO is on and something can occlude.

use facade_core::{SsaoSettings, ranges};

use super::{FullscreenDraw, Pass, PassDescriptor, PassInputs, Resource, SettingKind, SettingSpec, fullscreen_pipeline, views_bind_group};
use crate::plan::{FLAT_REASON, PassKind, PlanInputs};
use crate::{field, switch_field};
use crate::camera::ViewProjection;
use crate::layouts::Layouts;
use crate::targets::AO_FORMAT;

/// Most kernel samples (the WGSL array length).
pub const MAX_SAMPLES: usize = ranges::SSAO_MAX_SAMPLES;
/// How far rays start off the surface, in relief texels: more than the half texel by which the
/// relief may place an edge, so no surface occludes itself.
pub const START_TEXELS: f32 = 0.75;
/// Side of the tiled rotation texture, texels. 2 rather than 4: the blur that averages the tile
/// out then spans 3x3 texels instead of 5x5, and a narrower blur lightens the AO next to a
/// crease less (on the grazing test scene at 640x360, occluded-pixel bias +0.034 -> +0.022, 80
/// -> 87 % of the occlusion recovered; the four rotations of 8 rays are still 32 directions).
pub const NOISE_SIDE: u32 = 2;
const _: () = assert!(NOISE_SIDE == 2, "the blur's 3x3 kernel averages a 2x2 tile out");

/// Mirrors WGSL `Ssao` in shaders/ssao.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SsaoUniforms {
    /// xyz: unit tangent-space ray direction (z along the normal); w: 0 (padding).
    pub kernel: [[f32; 4]; MAX_SAMPLES],
    /// x: sample count, y: radius in metres, z: strength (exponent), w: z of the relief's
    /// highest front face ([`crate::relief::Relief::top_m`]), metres.
    pub params: [f32; 4],
    /// View space to world space (rays march in world space, through the relief).
    pub world_from_view: [[f32; 4]; 4],
    /// The relief ([`crate::relief::Relief`]): x, y, its lower-left corner in world metres;
    /// z, texels per metre; w, how far rays start off the surface along the normal, metres.
    pub relief: [f32; 4],
    /// x, y: the relief's size in texels; z: 1 when the scene has the ground plane y = 0;
    /// w: z of the solid's back, metres: the relief's back less the radius, so a ray cannot step
    /// over the wall (the reference's wall is a surface, which blocks from either side).
    pub relief_size: [f32; 4],
}
const _: () = assert!(size_of::<SsaoUniforms>() == 1136);

/// A small deterministic generator (xorshift), so kernels and noise are the same every run.
struct Rng(u32);

impl Rng {
    /// Uniform in 0..1.
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 17;
        self.0 ^= self.0 << 5;
        (self.0 >> 8) as f32 / (1u32 << 24) as f32
    }
}

/// `samples` unit directions in the hemisphere around +z, cosine-weighted and stratified: a
/// Fibonacci spiral on the unit disk (equal-area rings, golden-angle turns) lifted onto the
/// hemisphere (Malley's method), so each direction stands for an equal share of the cosine-
/// weighted solid angle. The rest of the array is zero.
pub fn cosine_kernel(samples: u32) -> [[f32; 4]; MAX_SAMPLES] {
    let n = (samples as usize).clamp(1, MAX_SAMPLES);
    let golden = std::f32::consts::PI * (3.0 - 5.0_f32.sqrt());
    let mut kernel = [[0.0; 4]; MAX_SAMPLES];
    for (i, k) in kernel.iter_mut().take(n).enumerate() {
        let r2 = (i as f32 + 0.5) / n as f32;
        let (r, phi) = (r2.sqrt(), golden * i as f32);
        *k = [r * phi.cos(), r * phi.sin(), (1.0 - r2).sqrt(), 0.0];
    }
    kernel
}

impl SsaoUniforms {
    /// The uniforms of a frame seen through `view`, over the scene's `relief`; `ground` when
    /// the scene has the ground plane.
    pub fn new(
        settings: &SsaoSettings,
        view: &ViewProjection,
        relief: &crate::relief::Relief,
        ground: bool,
    ) -> Self {
        let samples = ranges::SSAO_SAMPLES.clamp_u32(settings.samples);
        let radius_m = ranges::SSAO_RADIUS_M.clamp(settings.radius_m) as f32;
        Self {
            kernel: cosine_kernel(samples),
            params: [
                samples as f32,
                radius_m,
                ranges::SSAO_STRENGTH.clamp(settings.strength) as f32,
                relief.top_m,
            ],
            world_from_view: view.world_from_view.as_mat4().to_cols_array_2d(),
            relief: [
                relief.origin_m[0],
                relief.origin_m[1],
                1.0 / relief.texel_m,
                START_TEXELS * relief.texel_m,
            ],
            relief_size: [
                relief.width as f32,
                relief.height as f32,
                if ground { 1.0 } else { 0.0 },
                relief.back_m - radius_m,
            ],
        }
    }
}

/// The pass: settings, run condition, pipeline.
pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::SSAO,
    summary: "ambient occlusion of the G-buffer's points, rays marched through the relief",
    shader: include_str!("../../../../shaders/ssao.wgsl"),
    reads: &[Resource::GBuffer, Resource::Scene],
    writes: &[Resource::Ao],
    settings: &[
        switch_field!("ssao.enabled", "Ambient occlusion", "", ssao.enabled, needs: &[]),
        SettingSpec {
            key: "ssao.samples",
            label: "AO samples",
            help: "Rays per pixel",
            kind: SettingKind::Whole {
                bounds: ranges::SSAO_SAMPLES,
            },
            storage: field!(|s| f64::from(s.ssao.samples), |s, v| s.ssao.samples = v as u32),
            needs: NEEDS_AO,
        },
        SettingSpec {
            key: "ssao.radius_m",
            label: "AO radius (m)",
            help: "How far an occluder darkens a point",
            kind: SettingKind::Number {
                bounds: ranges::SSAO_RADIUS_M,
                logarithmic: true,
            },
            storage: field!(|s| s.ssao.radius_m, |s, v| s.ssao.radius_m = v),
            needs: NEEDS_AO,
        },
        SettingSpec {
            key: "ssao.strength",
            label: "AO strength",
            help: "",
            kind: SettingKind::Number {
                bounds: ranges::SSAO_STRENGTH,
                logarithmic: false,
            },
            storage: field!(|s| s.ssao.strength, |s, v| s.ssao.strength = v),
            needs: NEEDS_AO,
        },
        switch_field!(
            "ssao.half_resolution",
            "AO at half resolution",
            "A quarter of the AO's cost; the blur brings it to full size (without the blur each AO value covers 2x2 pixels)",
            ssao.half_resolution,
            needs: NEEDS_AO
        ),
    ],
    skip: PASS_SKIP,
    create: |s| Box::new(SsaoPass::new(s.device, s.queue, s.layouts)),
};

/// Why SSAO (and so its blur) does not run.
pub const PASS_SKIP: fn(&PlanInputs<'_>) -> Option<&'static str> = |i| {
    if !i.settings.ssao.enabled {
        Some("ambient occlusion off")
    } else if !i.relief_or_ground {
        Some(FLAT_REASON)
    } else {
        None
    }
};

/// The AO switch, which the AO settings (and the blur's) need on.
pub const NEEDS_AO: &[(PassKind, &str)] = &[(PassKind::SSAO, "ssao.enabled")];

pub struct SsaoPass {
    pipeline: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

impl SsaoPass {
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, layouts: &Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let layout = layouts.pipeline(
            device,
            "ssao layout",
            &[&layouts.three_textures, &layouts.ssao],
        );
        let pipeline = fullscreen_pipeline(device, "ssao", &layout, &module, AO_FORMAT, None, None);
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ssao uniforms"),
            size: size_of::<SsaoUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let noise = noise_view(device, queue);
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ssao inputs"),
            layout: &layouts.ssao,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&noise),
                },
            ],
        });
        Self {
            pipeline,
            uniforms,
            bind,
        }
    }
}

impl Pass for SsaoPass {
    /// Uploads the kernel and the view of this frame.
    fn prepare(&self, queue: &wgpu::Queue, inputs: &PassInputs<'_>) {
        let scene = inputs.scene;
        let uniforms =
            SsaoUniforms::new(&inputs.settings.ssao, inputs.view, &scene.relief, scene.ground);
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
    }

    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let Some(ao) = &t.ao else {
            return;
        };
        let bind = views_bind_group(
            inputs.device,
            "ssao depth, normals and relief",
            &inputs.layouts.three_textures,
            &[&t.depth.view, &t.normal.view, &inputs.scene.relief_view],
        );
        FullscreenDraw {
            label: "ssao",
            pipeline: &self.pipeline,
            target: &ao.ao.view,
            clear: wgpu::Color::WHITE,
            groups: &[&bind, &self.bind],
        }
        .record(encoder, inputs.frame_bind, timestamps);
    }
}

/// The rotation texture, [`NOISE_SIDE`] texels square, stratified so the texels a blur tile
/// averages cover every stratum once: r, the rotation about the normal as a share of a turn
/// (`(k + 0.5) / cells`, shuffled); g, b, 0; a, the ray-march step offset, 0..1
/// (`(m + 0.5) / cells`, shuffled independently).
fn noise_view(device: &wgpu::Device, queue: &wgpu::Queue) -> wgpu::TextureView {
    use wgpu::util::DeviceExt;
    let cells = (NOISE_SIDE * NOISE_SIDE) as usize;
    let mut rng = Rng(0x2545_F491);
    let mut shuffled = || {
        let mut order: Vec<usize> = (0..cells).collect();
        for i in (1..cells).rev() {
            order.swap(i, ((rng.next() * (i + 1) as f32) as usize).min(i));
        }
        order
    };
    let (angles, offsets) = (shuffled(), shuffled());
    let texels: Vec<u8> = angles
        .iter()
        .zip(&offsets)
        .flat_map(|(&a, &m)| {
            let unorm = |v: f32| (v * 255.0).round() as u8;
            [
                unorm((a as f32 + 0.5) / cells as f32),
                0,
                0,
                unorm((m as f32 + 0.5) / cells as f32),
            ]
        })
        .collect();
    device
        .create_texture_with_data(
            queue,
            &wgpu::TextureDescriptor {
                label: Some("ssao noise"),
                size: wgpu::Extent3d {
                    width: NOISE_SIDE,
                    height: NOISE_SIDE,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &texels,
        )
        .create_view(&wgpu::TextureViewDescriptor::default())
}
