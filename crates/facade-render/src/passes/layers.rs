//! Layers pass (shaders/layers.wgsl), run only when a caller asks for data layers (EXR export):
//! one full-screen draw resolves the G-buffer depth (reverse-Z) to metres and the normals to unit
//! vectors, and copies the composed HDR frame times the exposure (before the tone curve) with
//! the sky matte in alpha; then the opaque geometry is drawn again, depth-tested for
//! equality against the G-buffer depth (the vertex position is `@invariant`), writing each
//! face's shape id. See-through leaves do not write depth, so the id is the nearest opaque one.

use super::{Pass, PassDescriptor, PassInputs, PipelineSpec, Resource, clear_attachment, colour_target, depth_state, views_bind_group};
use crate::plan::PassKind;
use crate::targets::{LAYERS_COLOR_FORMAT, LAYERS_ID_FORMAT};

pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::LAYERS,
    summary: "depth, normals, HDR colour and shape ids for export",
    shader: include_str!("../../../../shaders/layers.wgsl"),
    includes: &[],
    reads: &[Resource::GBuffer, Resource::Hdr, Resource::Scene],
    writes: &[Resource::Layers],
    settings: &[],
    skip: |i| (!i.layers).then_some("no data layers asked for"),
    create: |s| Box::new(LayersPass::new(s.device, s.layouts, s.layers_format)),
};

pub struct LayersPass {
    resolve: wgpu::RenderPipeline,
    ids: wgpu::RenderPipeline,
}

impl LayersPass {
    pub fn new(
        device: &wgpu::Device,
        layouts: &crate::layouts::Layouts,
        format: wgpu::TextureFormat,
    ) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let layout = layouts.pipeline(
            device,
            "layers layout",
            &[&layouts.depth_normal, &layouts.color],
        );
        let resolve = PipelineSpec {
            label: "layers",
            layout: &layout,
            module: &module,
            vertices: None,
            primitive: wgpu::PrimitiveState::default(),
            depth: None,
            fragment: Some((
                "fs_main",
                &[
                    colour_target(format, None),
                    colour_target(LAYERS_COLOR_FORMAT, None),
                ],
            )),
        }
        .build(device);
        let ids_layout = layouts.pipeline(device, "layers shape id layout", &[]);
        let ids = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("layers shape id"),
            layout: Some(&ids_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_ids"),
                compilation_options: Default::default(),
                buffers: &[Some(super::geometry_vertex_layout())],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: Some(depth_state(false, wgpu::CompareFunction::Equal)),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_ids"),
                compilation_options: Default::default(),
                targets: &[colour_target(LAYERS_ID_FORMAT, None)],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            resolve,
            ids,
        }
    }

}

impl Pass for LayersPass {
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let Some(out) = &t.layers else {
            return;
        };
        let depth_view = t.depth.texture.create_view(&wgpu::TextureViewDescriptor {
            aspect: wgpu::TextureAspect::DepthOnly,
            ..Default::default()
        });
        let depth_normal = views_bind_group(
            inputs.device,
            "layers depth and normals",
            &inputs.layouts.depth_normal,
            &[&depth_view, &t.normal.view],
        );
        let colour = views_bind_group(
            inputs.device,
            "layers HDR frame",
            &inputs.layouts.color,
            &[&t.hdr.view],
        );
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("layers"),
                color_attachments: &[
                    clear_attachment(&out.data.view, wgpu::Color::TRANSPARENT),
                    clear_attachment(&out.color.view, wgpu::Color::TRANSPARENT),
                ],
                depth_stencil_attachment: None,
                timestamp_writes: timestamps,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.resolve);
            pass.set_bind_group(0, inputs.frame_bind, &[]);
            pass.set_bind_group(1, &depth_normal, &[]);
            pass.set_bind_group(2, &colour, &[]);
            pass.draw(0..3, 0..1);
        }
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("layers shape id"),
            color_attachments: &[clear_attachment(&out.id.view, wgpu::Color::TRANSPARENT)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &t.depth.view,
                depth_ops: None,
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.ids);
        pass.set_bind_group(0, inputs.frame_bind, &[]);
        let scene = inputs.scene;
        if !scene.opaque.is_empty() {
            pass.set_vertex_buffer(0, scene.vertices.slice(..));
            pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(scene.opaque.clone(), 0, 0..1);
        }
    }
}
