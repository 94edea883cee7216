//! Glass pass (shaders/glass.wgsl): the front faces of glass leaves again, at exactly the depth
//! the G-buffer wrote (greater-or-equal, read-only depth), mixing what the glass reflects into
//! the composed HDR frame by its Fresnel reflectance. It runs after the compose, so the ambient
//! occlusion darkens the light the wall and the window's photo receive, not the reflection.
//! Runs only when the scene has glass and reflections are on, so a scene without glass never
//! samples the cubemap for its surfaces.

use super::{Pass, PassDescriptor, PassInputs, PipelineSpec, Resource, begin_over, colour_target, depth_state, geometry_vertex_layout};
use crate::plan::PassKind;
use crate::plan::NO_GLASS_IN_VIEW_REASON;
use crate::switch_field;
use crate::targets::HDR_FORMAT;

pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::GLASS,
    summary: "what the glass reflects, mixed into the HDR frame by its Fresnel reflectance",
    shader: include_str!("../../../../shaders/glass.wgsl"),
    includes: &[],
    reads: &[Resource::Scene, Resource::GBuffer],
    writes: &[Resource::Hdr],
    settings: &[switch_field!("reflections", "Reflections", "", reflections, needs: &[])],
    skip: |i| {
        if !i.has_glass {
            Some("no glass")
        } else if !i.settings.reflections {
            Some("reflections off")
        } else if !i.glass_in_view {
            Some(NO_GLASS_IN_VIEW_REASON)
        } else {
            None
        }
    },
    create: |s| Box::new(GlassPass::new(s.device, s.layouts)),
};

pub struct GlassPass {
    pipeline: wgpu::RenderPipeline,
}

/// `src + dst * (1 - src.a)` on colour, destination alpha (coverage) kept.
const REFLECTION_BLEND: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
};

impl GlassPass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let layout = layouts.pipeline(device, "glass layout", &[&layouts.sky]);
        let pipeline = PipelineSpec {
            label: "glass",
            layout: &layout,
            module: &module,
            vertices: Some(geometry_vertex_layout()),
            primitive: wgpu::PrimitiveState {
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth: Some(depth_state(false, wgpu::CompareFunction::GreaterEqual)),
            fragment: Some((
                "fs_main",
                &[colour_target(HDR_FORMAT, Some(REFLECTION_BLEND))],
            )),
        }
        .build(device);
        Self { pipeline }
    }
}

impl Pass for GlassPass {
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let mut pass = begin_over(encoder, "glass", &t.hdr.view, &t.depth.view, timestamps);
        let scene = inputs.scene;
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, inputs.frame_bind, &[]);
        pass.set_bind_group(1, &scene.sky_bind, &[]);
        pass.set_vertex_buffer(0, scene.vertices.slice(..));
        pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(scene.glass.clone(), 0, 0..1);
    }
}
