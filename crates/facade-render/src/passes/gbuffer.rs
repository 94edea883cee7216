//! G-buffer pass (shaders/gbuffer.wgsl): draws the ground and the leaves, lit, into colour
//! (premultiplied, coverage alpha), view-space normals and reverse-Z depth. Opaque faces first
//! with depth writes; see-through faces after, blended over, testing depth without writing it.
//! The direct term is attenuated by the shadow map (PCF with a comparison sampler), the ground
//! included.

use super::{PREMULTIPLIED_OVER, Pass, PassDescriptor, PassInputs, PipelineSpec, Resource, clear_attachment, colour_target, depth_state, geometry_vertex_layout};
use crate::plan::PassKind;
use crate::switch_field;
use crate::targets::{COLOR_FORMAT, NORMAL_FORMAT};

pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::GBUFFER,
    summary: "the ground and the leaves, lit and shadowed, into colour, normals and depth",
    shader: include_str!("../../../../shaders/gbuffer.wgsl"),
    includes: &[],
    reads: &[Resource::Scene, Resource::ShadowMap],
    writes: &[Resource::GBuffer],
    settings: &[switch_field!("ground", "Ground", "", ground, needs: &[])],
    skip: |_| None,
    create: |s| Box::new(GBufferPass::new(s.device, s.layouts)),
};

pub struct GBufferPass {
    opaque: wgpu::RenderPipeline,
    translucent: wgpu::RenderPipeline,
}

impl GBufferPass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let layout = layouts.pipeline(
            device,
            "gbuffer layout",
            &[&layouts.photo, &layouts.shadow_sample],
        );
        let pipeline = |label: &str, blend: Option<wgpu::BlendState>, write_depth: bool| {
            PipelineSpec {
                label,
                layout: &layout,
                module: &module,
                vertices: Some(geometry_vertex_layout()),
                primitive: wgpu::PrimitiveState {
                    cull_mode: Some(wgpu::Face::Back),
                    ..Default::default()
                },
                depth: Some(depth_state(write_depth, wgpu::CompareFunction::Greater)),
                fragment: Some((
                    "fs_main",
                    &[
                        colour_target(COLOR_FORMAT, blend),
                        colour_target(NORMAL_FORMAT, blend),
                    ],
                )),
            }
            .build(device)
        };
        Self {
            opaque: pipeline("gbuffer opaque", None, true),
            translucent: pipeline("gbuffer translucent", Some(PREMULTIPLIED_OVER), false),
        }
    }
}

impl Pass for GBufferPass {
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gbuffer"),
            color_attachments: &[
                clear_attachment(&t.color.view, wgpu::Color::TRANSPARENT),
                clear_attachment(&t.normal.view, wgpu::Color::TRANSPARENT),
            ],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &t.depth.view,
                // Reverse-Z: clear to 0, the far end.
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let scene = inputs.scene;
        pass.set_bind_group(0, inputs.frame_bind, &[]);
        pass.set_bind_group(1, &scene.photo_bind, &[]);
        pass.set_bind_group(2, &inputs.shadow.sample_bind, &[]);
        pass.set_vertex_buffer(0, scene.vertices.slice(..));
        pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
        if !scene.opaque.is_empty() {
            pass.set_pipeline(&self.opaque);
            pass.draw_indexed(scene.opaque.clone(), 0, 0..1);
        }
        if !scene.translucent.is_empty() {
            pass.set_pipeline(&self.translucent);
            pass.draw_indexed(scene.translucent.clone(), 0, 0..1);
        }
    }
}
