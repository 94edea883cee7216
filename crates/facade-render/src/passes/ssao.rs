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

use super::{Pass, PassDescriptor, PassInputs, PipelineSpec, Resource, SettingKind, SettingSpec, clear_attachment, colour_target, geometry_vertex_layout, views_bind_group};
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
    /// x: the side of a [`crate::relief::Reach`] cell, relief texels; y, z, w: 0.
    pub reach: [f32; 4],
}
const _: () = assert!(size_of::<SsaoUniforms>() == 1152);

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
        reach: &crate::relief::Reach,
        ground: bool,
    ) -> Self {
        let samples = ranges::SSAO_SAMPLES.clamp_u32(settings.samples);
        let radius_m = radius_m(settings);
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
            reach: [reach.cell_texels as f32, 0.0, 0.0, 0.0],
        }
    }
}

/// The rays' length, metres: the setting within its range.
fn radius_m(settings: &SsaoSettings) -> f32 {
    ranges::SSAO_RADIUS_M.clamp(settings.radius_m) as f32
}

/// The pass: settings, run condition, pipeline.
pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::SSAO,
    summary: "ambient occlusion of the G-buffer's points, rays marched through the relief",
    shader: include_str!("../../../../shaders/ssao.wgsl"),
    includes: &[],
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
    noise: wgpu::TextureView,
    /// The uniforms, the noise and the scene's [`crate::relief::Reach`] for the radius: rebuilt
    /// when the geometry (its generation) or the radius changes.
    bind: std::sync::Mutex<Option<ReachBind>>,
}

/// The SSAO group of one geometry and radius, and what the pass draws.
struct ReachBind {
    key: (u64, u32),
    reach: crate::relief::Reach,
    group: wgpu::BindGroup,
    /// The triangles of the faces on which some point can be occluded
    /// ([`ao_triangles`]), in the scene's index space.
    indices: wgpu::Buffer,
    index_count: u32,
    /// The part of the ground within reach of the facade ([`ground_strip`]).
    strip: Option<wgpu::Buffer>,
}

/// The scene's opaque faces on which some point can be occluded within `radius_m`: all but the
/// faces that look straight out of the wall (normal +z) with nothing within the radius rising
/// above them (the reach over their rectangle is at most their z) and, when there is a ground,
/// at least the radius above it. The AO pass shades only these (and the ground near the
/// facade); every point of a face left out has AO 1 by the pass's own per-pixel test, which is
/// the same test taken point by point.
pub(crate) fn ao_triangles(
    scene: &crate::GpuScene,
    reach: &crate::relief::Reach,
    radius_m: f32,
) -> Vec<u32> {
    scene
        .ao_faces
        .iter()
        .filter(|f| {
            !face_is_open(
                &scene.relief,
                reach,
                scene.ground,
                radius_m,
                (f.min_m, f.max_m),
                f.normal,
            )
        })
        .flat_map(|f| f.triangles.iter().copied())
        .collect()
}

/// Whether no point of the face spanning `bounds` (world metres) with unit `normal` can be
/// occluded within `radius_m`, by the AO pass's own test: the face looks straight out of the
/// wall, nothing within the radius of its rectangle rises above it (`reach`, made for this
/// radius), and the ground, if there is one, lies at least the radius below it.
pub fn face_is_open(
    relief: &crate::relief::Relief,
    reach: &crate::relief::Reach,
    ground: bool,
    radius_m: f32,
    (min_m, max_m): (glam::Vec3, glam::Vec3),
    normal: glam::Vec3,
) -> bool {
    normal.z > 0.999
        && relief.reach_over(reach, min_m.truncate(), max_m.truncate()) <= min_m.z
        && (!ground || min_m.y >= radius_m)
}

/// The ground within reach of the facade: the solid's bounding box (its rectangle, from the
/// back less the radius to the front) widened by the radius in x and z, at y = 0, as two
/// triangles; the ground farther out sees nothing within the radius (it cannot occlude itself).
pub(crate) fn ground_strip(scene: &crate::GpuScene, radius_m: f32) -> Option<[crate::scene::Vertex; 6]> {
    if !scene.ground {
        return None;
    }
    let (lo, hi) = scene.bounds_m;
    let r = f64::from(radius_m) * 1.01;
    let (x0, x1) = (lo.x - r, hi.x + r);
    let (z0, z1) = (lo.z - 2.0 * r, hi.z.max(f64::from(scene.relief.top_m)) + r);
    let v = |x: f64, z: f64| crate::scene::Vertex {
        position_m: [x as f32, 0.0, z as f32],
        normal: [0.0, 1.0, 0.0],
        uv: [0.0; 2],
        params: [1.0, 0.0, 0.0, 0.0],
    };
    let (a, b, c, d) = (v(x0, z1), v(x1, z1), v(x1, z0), v(x0, z0));
    Some([a, b, c, a, c, d])
}

impl SsaoPass {
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, layouts: &Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let layout = layouts.pipeline(
            device,
            "ssao layout",
            &[&layouts.three_textures, &layouts.ssao],
        );
        // The faces that can be occluded, both sides, no depth test: each covered pixel's AO is
        // that of the surface the G-buffer holds there, whichever face drew it.
        let pipeline = PipelineSpec {
            label: "ssao",
            layout: &layout,
            module: &module,
            vertices: Some(geometry_vertex_layout()),
            primitive: wgpu::PrimitiveState::default(),
            depth: None,
            fragment: Some(("fs_main", &[colour_target(AO_FORMAT, None)])),
        }
        .build(device);
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ssao uniforms"),
            size: size_of::<SsaoUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            pipeline,
            uniforms,
            noise: noise_view(device, queue),
            bind: std::sync::Mutex::new(None),
        }
    }

    /// The SSAO group for `scene` at `radius_m`, built again when either changed.
    fn reach_bind(
        &self,
        queue: &wgpu::Queue,
        inputs: &PassInputs<'_>,
        radius_m: f32,
    ) -> std::sync::MutexGuard<'_, Option<ReachBind>> {
        use wgpu::util::DeviceExt;
        let key = (inputs.scene.generation, radius_m.to_bits());
        let mut bind = self.bind.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if bind.as_ref().is_none_or(|b| b.key != key) {
            let reach = inputs.scene.relief.reach(radius_m);
            let texture = inputs.device.create_texture_with_data(
                queue,
                &wgpu::TextureDescriptor {
                    label: Some("ssao reach"),
                    size: wgpu::Extent3d {
                        width: reach.width,
                        height: reach.height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::R32Float,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                bytemuck::cast_slice(&reach.max_m),
            );
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let group = inputs.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("ssao inputs"),
                layout: &inputs.layouts.ssao,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: self.uniforms.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&self.noise),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                ],
            });
            let triangles = ao_triangles(inputs.scene, &reach, radius_m);
            let mut index_bytes: Vec<u8> = bytemuck::cast_slice(&triangles).to_vec();
            index_bytes.resize(index_bytes.len().max(4), 0);
            let indices = inputs.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("ssao faces"),
                contents: &index_bytes,
                usage: wgpu::BufferUsages::INDEX,
            });
            let strip = ground_strip(inputs.scene, radius_m).map(|v| {
                inputs.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("ssao ground strip"),
                    contents: bytemuck::cast_slice(&v),
                    usage: wgpu::BufferUsages::VERTEX,
                })
            });
            *bind = Some(ReachBind {
                key,
                reach,
                group,
                indices,
                index_count: triangles.len() as u32,
                strip,
            });
        }
        bind
    }
}

impl Pass for SsaoPass {
    /// Uploads the kernel and the view of this frame (and the reach, when the geometry or the
    /// radius changed).
    fn prepare(&self, queue: &wgpu::Queue, inputs: &PassInputs<'_>) {
        let scene = inputs.scene;
        let settings = &inputs.settings.ssao;
        let bind = self.reach_bind(queue, inputs, radius_m(settings));
        let Some(reach) = bind.as_ref().map(|b| &b.reach) else {
            return;
        };
        let uniforms = SsaoUniforms::new(settings, inputs.view, &scene.relief, reach, scene.ground);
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
        let bind = self.bind.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let Some(drawn) = bind.as_ref() else {
            return;
        };
        let views = views_bind_group(
            inputs.device,
            "ssao depth, normals and relief",
            &inputs.layouts.three_textures,
            &[&t.depth.view, &t.normal.view, &inputs.scene.relief_view],
        );
        // Cleared to open with depth 0 (nothing drawn): the pixels of the faces left out.
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("ssao"),
            color_attachments: &[clear_attachment(
                &ao.ao.view,
                wgpu::Color {
                    r: 1.0,
                    g: 0.0,
                    b: 0.0,
                    a: 0.0,
                },
            )],
            depth_stencil_attachment: None,
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, inputs.frame_bind, &[]);
        pass.set_bind_group(1, &views, &[]);
        pass.set_bind_group(2, &drawn.group, &[]);
        if drawn.index_count > 0 {
            pass.set_vertex_buffer(0, inputs.scene.vertices.slice(..));
            pass.set_index_buffer(drawn.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..drawn.index_count, 0, 0..1);
        }
        if let Some(strip) = &drawn.strip {
            pass.set_vertex_buffer(0, strip.slice(..));
            pass.draw(0..6, 0..1);
        }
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
