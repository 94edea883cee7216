//! The render passes, one file each, each with its WGSL file of the same name in `shaders/`.
//! A pass declares itself in a [`PassDescriptor`] (a `static PASS` in its file: name, shader,
//! what it reads and writes, when it runs, its settings) and is listed once in [`REGISTRY`]
//! by the `passes!` line below; the plan, the renderer, the shader list, the editor's panel and
//! the settings check all go through the registry. A pass object is long-lived and owns its
//! pipelines; what a frame gives it is [`PassInputs`].

pub mod descriptor;

pub use descriptor::{PassDescriptor, Resource, SettingError, SettingKind, SettingSpec, Storage};

/// Declares the pass modules and lists their descriptors in frame order.
macro_rules! passes {
    ($($name:ident),+ $(,)?) => {
        $(pub mod $name;)+
        /// Every pass, in the order a frame runs them.
        pub static REGISTRY: &[&PassDescriptor] = &[$(&$name::PASS),+];
    };
}

// One name per line, in frame order.
passes! {
    shadow,
    gbuffer,
    ssao,
    blur,
    sky,
    compose,
    glass,
    tonemap,
    wireframe,
    fxaa,
    layers,
}

use facade_core::RenderSettings;

use crate::camera::ViewProjection;
use crate::gpu_scene::GpuScene;
use crate::layouts::Layouts;
use crate::plan::PassKind;
use crate::targets::Targets;

/// The descriptor of `pass`, if it is registered.
pub fn descriptor_of(pass: PassKind) -> Option<&'static PassDescriptor> {
    REGISTRY.iter().copied().find(|d| d.kind == pass)
}

/// What a pass is created from.
pub struct PassSetup<'a> {
    pub device: &'a wgpu::Device,
    pub queue: &'a wgpu::Queue,
    pub layouts: &'a Layouts,
    /// The format of the export layers' normal and depth target (see
    /// [`crate::targets::layers_format`]).
    pub layers_format: wgpu::TextureFormat,
}

/// A pass: prepares its own uniforms and records its commands.
pub trait Pass {
    /// Writes what the pass's shaders read from this frame's settings and view (uniform
    /// buffers), before any pass is recorded. Runs only in frames that run the pass.
    fn prepare(&self, _queue: &wgpu::Queue, _inputs: &PassInputs<'_>) {}

    /// Records the pass; `timestamps` brackets it when the device has GPU timestamps.
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    );
}

/// What every pass reads in a frame.
pub struct PassInputs<'a> {
    pub device: &'a wgpu::Device,
    pub layouts: &'a Layouts,
    pub frame_bind: &'a wgpu::BindGroup,
    pub targets: &'a Targets,
    pub scene: &'a GpuScene,
    pub settings: &'a RenderSettings,
    pub view: &'a ViewProjection,
    /// The shadow map the shadow pass renders and the G-buffer pass samples.
    pub shadow: &'a shadow::ShadowMap,
    /// The AO compose multiplies in: blurred when the blur ran, raw when only SSAO ran, none
    /// when AO is off ([`crate::plan::FramePlan::composed_ao`]).
    pub ao: crate::plan::ComposedAo,
    /// The frame keeps its export layers (the compose then also writes the blurred AO's).
    pub layers: bool,
}

const GEOMETRY_ATTRIBUTES: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4];

/// The layout of [`crate::scene::Vertex`].
pub fn geometry_vertex_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: size_of::<crate::scene::Vertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &GEOMETRY_ATTRIBUTES,
    }
}

/// A bind group of `layout` with `views` at bindings 0, 1, ... (the texture inputs of a pass).
pub fn views_bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    views: &[&wgpu::TextureView],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry<'_>> = views
        .iter()
        .enumerate()
        .map(|(i, v)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: wgpu::BindingResource::TextureView(v),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// Premultiplied "over": `src + dst * (1 - src.a)` on colour and alpha.
pub const PREMULTIPLIED_OVER: wgpu::BlendState = wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING;

/// Depth state for reverse-Z: nearer is greater.
pub fn depth_state(write: bool, compare: wgpu::CompareFunction) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: crate::targets::DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    }
}

/// One full-screen triangle drawn into a single cleared target, with no depth: the SSAO, blur,
/// compose and layers passes.
pub struct FullscreenDraw<'a> {
    pub label: &'a str,
    pub pipeline: &'a wgpu::RenderPipeline,
    pub target: &'a wgpu::TextureView,
    pub clear: wgpu::Color,
    /// Bind groups 1, 2, ...; group 0 is always the frame's uniforms.
    pub groups: &'a [&'a wgpu::BindGroup],
}

impl FullscreenDraw<'_> {
    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        frame_bind: &wgpu::BindGroup,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(self.label),
            color_attachments: &[clear_attachment(self.target, self.clear)],
            depth_stencil_attachment: None,
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(self.pipeline);
        pass.set_bind_group(0, frame_bind, &[]);
        for (i, group) in self.groups.iter().enumerate() {
            pass.set_bind_group(i as u32 + 1, *group, &[]);
        }
        pass.draw(0..3, 0..1);
    }
}

/// What varies between the passes' pipelines; [`PipelineSpec::build`] fills in the rest (no
/// multisampling, no cache, `vs_main` as the vertex entry point).
pub struct PipelineSpec<'a> {
    pub label: &'a str,
    pub layout: &'a wgpu::PipelineLayout,
    pub module: &'a wgpu::ShaderModule,
    /// The vertex buffer; none for a full-screen triangle made in the vertex shader.
    pub vertices: Option<wgpu::VertexBufferLayout<'a>>,
    pub primitive: wgpu::PrimitiveState,
    pub depth: Option<wgpu::DepthStencilState>,
    /// The fragment entry point and the colour targets; none for a depth-only pipeline.
    pub fragment: Option<(&'a str, &'a [Option<wgpu::ColorTargetState>])>,
}

impl PipelineSpec<'_> {
    pub fn build(&self, device: &wgpu::Device) -> wgpu::RenderPipeline {
        let vertices = [self.vertices.clone()];
        let buffers: &[Option<wgpu::VertexBufferLayout<'_>>] = if self.vertices.is_some() {
            &vertices
        } else {
            &[]
        };
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(self.label),
            layout: Some(self.layout),
            vertex: wgpu::VertexState {
                module: self.module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers,
            },
            primitive: self.primitive,
            depth_stencil: self.depth.clone(),
            multisample: wgpu::MultisampleState::default(),
            fragment: self.fragment.map(|(entry, targets)| wgpu::FragmentState {
                module: self.module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}

/// A colour target of `format` written whole, with `blend`.
pub fn colour_target(
    format: wgpu::TextureFormat,
    blend: Option<wgpu::BlendState>,
) -> Option<wgpu::ColorTargetState> {
    Some(wgpu::ColorTargetState {
        format,
        blend,
        write_mask: wgpu::ColorWrites::ALL,
    })
}

/// A pipeline drawing one full-screen triangle into a single target, optionally depth-tested.
pub fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    format: wgpu::TextureFormat,
    blend: Option<wgpu::BlendState>,
    depth: Option<wgpu::DepthStencilState>,
) -> wgpu::RenderPipeline {
    fullscreen_pipeline_at(
        device, label, layout, module, "fs_main", format, blend, depth,
    )
}

/// [`fullscreen_pipeline`] with the fragment entry point `fragment_entry`.
#[expect(
    clippy::too_many_arguments,
    reason = "a pipeline descriptor's few varying parts, named at the call site"
)]
pub fn fullscreen_pipeline_at(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    fragment_entry: &str,
    format: wgpu::TextureFormat,
    blend: Option<wgpu::BlendState>,
    depth: Option<wgpu::DepthStencilState>,
) -> wgpu::RenderPipeline {
    PipelineSpec {
        label,
        layout,
        module,
        vertices: None,
        primitive: wgpu::PrimitiveState::default(),
        depth,
        fragment: Some((fragment_entry, &[colour_target(format, blend)])),
    }
    .build(device)
}

/// A pass drawing over what `colour` holds, depth-tested against the read-only `depth` (the
/// glass, sky and wireframe passes).
pub fn begin_over<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    colour: &wgpu::TextureView,
    depth: &wgpu::TextureView,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: colour,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: None,
            stencil_ops: None,
        }),
        timestamp_writes: timestamps,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// A colour attachment cleared to `color` first.
pub fn clear_attachment(
    view: &wgpu::TextureView,
    color: wgpu::Color,
) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(color),
            store: wgpu::StoreOp::Store,
        },
    })
}
