//! SSAO pass (shaders/ssao.wgsl): bounded-radius ambient occlusion from the G-buffer depth and
//! view normals into the AO target. `samples` cosine-weighted rays (4..=64) per pixel, each
//! marched in 4 screen-space steps out to `radius_m`, rotated and jittered per pixel by a tiled
//! 4x4 texture (the blur pass is 4x4 so the pattern averages out). It estimates what the CPU
//! reference traces exactly (the share of rays that leave the radius unblocked), so its error
//! against the reference is sampling and screen-space error, not a different definition.
//! Runs only when AO is on.

use facade_core::SsaoSettings;

use super::{FullscreenDraw, PassInputs, fullscreen_pipeline};
use crate::camera::ViewProjection;
use crate::layouts::Layouts;
use crate::targets::AO_FORMAT;

/// Most kernel samples (the WGSL array length).
pub const MAX_SAMPLES: usize = facade_core::ranges::SSAO_MAX_SAMPLES;
/// Side of the tiled rotation texture, texels.
pub const NOISE_SIDE: u32 = 4;

/// Mirrors WGSL `Ssao` in shaders/ssao.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SsaoUniforms {
    /// xyz: unit tangent-space ray direction (z along the normal); w: 0 (padding).
    pub kernel: [[f32; 4]; MAX_SAMPLES],
    /// x: sample count, y: radius in metres, z: strength (exponent), w: 0 (padding).
    pub params: [f32; 4],
    /// x, y: `clip_from_view[0][0]`, `[1][1]`; z, w: 0 (padding).
    pub projection: [f32; 4],
    /// The ground plane y = 0 in view space: height above it of a view-space point `p` is
    /// `dot(xyz, p) + w` (the world-from-view matrix's y row); all zero when there is no ground.
    pub ground: [f32; 4],
}
const _: () = assert!(size_of::<SsaoUniforms>() == 1072);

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
    /// The uniforms of a frame seen through `view`; `ground` when the scene has the ground plane.
    pub fn new(settings: &SsaoSettings, view: &ViewProjection, ground: bool) -> Self {
        let m = &view.world_from_view;
        let height_row = [m.x_axis.y, m.y_axis.y, m.z_axis.y, m.w_axis.y];
        let samples = settings.samples.clamp(
            facade_core::ranges::SSAO_SAMPLES.min as u32,
            MAX_SAMPLES as u32,
        );
        Self {
            kernel: cosine_kernel(samples),
            params: [
                samples as f32,
                settings.radius_m.clamp(0.01, 10.0) as f32,
                settings.strength.clamp(0.0, 4.0) as f32,
                0.0,
            ],
            projection: [
                view.clip_from_view.x_axis.x as f32,
                view.clip_from_view.y_axis.y as f32,
                0.0,
                0.0,
            ],
            ground: if ground {
                height_row.map(|v| v as f32)
            } else {
                [0.0; 4]
            },
        }
    }
}

pub struct SsaoPass {
    pipeline: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

impl SsaoPass {
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, layouts: &Layouts) -> Self {
        let module = crate::shaders::module(device, "ssao");
        let layout = layouts.pipeline(
            device,
            "ssao layout",
            &[&layouts.depth_normal, &layouts.ssao],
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

    /// Uploads the kernel and projection of this frame.
    pub fn prepare(&self, queue: &wgpu::Queue, uniforms: &SsaoUniforms) {
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(uniforms));
    }

    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let bind = inputs.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ssao depth and normals"),
            layout: &inputs.layouts.depth_normal,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&t.depth.view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&t.normal.view),
                },
            ],
        });
        FullscreenDraw {
            label: "ssao",
            pipeline: &self.pipeline,
            target: &t.ao.view,
            clear: wgpu::Color::WHITE,
            groups: &[&bind, &self.bind],
        }
        .record(encoder, inputs.frame_bind, timestamps);
    }
}

/// The 4x4 rotation texture, stratified so the 16 texels a blur tile averages cover every
/// stratum once: rg, the rotation about the normal as a unit vector `(cos, sin) * 0.5 + 0.5`
/// (angles `(k + 0.5) / 16` of a turn, shuffled); b, 0.5; a, the ray-march step offset, 0..1
/// (`(m + 0.5) / 16`, shuffled independently).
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
            let a = (a as f32 + 0.5) / cells as f32 * std::f32::consts::TAU;
            let unorm = |v: f32| (v * 255.0).round() as u8;
            let enc = |v: f32| unorm(v * 0.5 + 0.5);
            [
                enc(a.cos()),
                enc(a.sin()),
                128,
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
