//! Wireframe pass (shaders/wireframe.wgsl): the real edges of the shapes (box outlines, not
//! triangle edges) as lines over the output, hidden where the G-buffer depth is nearer.

use super::{Pass, PassDescriptor, PassInputs, PipelineSpec, Resource, begin_over, colour_target, depth_state};
use crate::plan::PassKind;
use crate::switch_field;
use crate::targets::OUTPUT_FORMAT;

pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::WIREFRAME,
    summary: "the shapes' edges as lines over the image",
    shader: include_str!("../../../../shaders/wireframe.wgsl"),
    includes: &[],
    reads: &[Resource::Scene, Resource::GBuffer],
    writes: &[Resource::Output],
    settings: &[switch_field!("wireframe", "Wireframe", "", wireframe, needs: &[])],
    skip: |i| (!i.settings.wireframe).then_some("wireframe off"),
    create: |s| Box::new(WireframePass::new(s.device, s.layouts)),
};

pub struct WireframePass {
    pipeline: wgpu::RenderPipeline,
}

const LINE_ATTRIBUTES: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];

impl WireframePass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let layout = layouts.pipeline(device, "wireframe layout", &[]);
        let pipeline = PipelineSpec {
            label: "wireframe",
            layout: &layout,
            module: &module,
            vertices: Some(wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &LINE_ATTRIBUTES,
            }),
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..Default::default()
            },
            depth: Some(depth_state(false, wgpu::CompareFunction::GreaterEqual)),
            fragment: Some(("fs_main", &[colour_target(OUTPUT_FORMAT, None)])),
        }
        .build(device);
        Self { pipeline }
    }
}

impl Pass for WireframePass {
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let mut pass = begin_over(
            encoder,
            "wireframe",
            &t.output.view,
            &t.depth.view,
            timestamps,
        );
        if inputs.scene.line_vertices > 0 {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, inputs.frame_bind, &[]);
            pass.set_vertex_buffer(0, inputs.scene.lines.slice(..));
            pass.draw(0..inputs.scene.line_vertices, 0..1);
        }
    }
}
