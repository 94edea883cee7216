//! Compose pass (shaders/compose.wgsl): the G-buffer colour over the background colour into the
//! sRGB output image. The ambient occlusion of the next step multiplies in here.

use super::{PassInputs, clear_attachment, fullscreen_pipeline};
use crate::targets::OUTPUT_FORMAT;

pub struct ComposePass {
    pipeline: wgpu::RenderPipeline,
}

impl ComposePass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, "compose");
        let layout = layouts.pipeline(device, "compose layout", &[&layouts.color]);
        Self {
            pipeline: fullscreen_pipeline(
                device,
                "compose",
                &layout,
                &module,
                OUTPUT_FORMAT,
                None,
                None,
            ),
        }
    }

    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let bind = inputs.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("compose inputs"),
            layout: &inputs.layouts.color,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&t.color.view),
            }],
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("compose"),
            color_attachments: &[clear_attachment(&t.output.view, wgpu::Color::BLACK)],
            depth_stencil_attachment: None,
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, inputs.frame_bind, &[]);
        pass.set_bind_group(1, &bind, &[]);
        pass.draw(0..3, 0..1);
    }
}
