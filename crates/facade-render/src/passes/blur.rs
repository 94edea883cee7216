//! Blur pass (shaders/blur.wgsl): depth-aware bilateral 4x4 blur of the SSAO output (AO and view
//! depth in one texture, so each tap is one load) into the blurred AO target; neighbours across a depth discontinuity get (almost) no weight, so the AO
//! does not bleed from a window reveal onto the wall in front or from the facade onto the
//! ground behind it. Runs only when AO and its blur are on.

use super::{PassInputs, clear_attachment, fullscreen_pipeline};
use crate::targets::BLURRED_AO_FORMAT;

pub struct BlurPass {
    pipeline: wgpu::RenderPipeline,
}

impl BlurPass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, "blur");
        let layout = layouts.pipeline(device, "blur layout", &[&layouts.color]);
        Self {
            pipeline: fullscreen_pipeline(
                device,
                "blur",
                &layout,
                &module,
                BLURRED_AO_FORMAT,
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
            label: Some("blur inputs"),
            layout: &inputs.layouts.color,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&t.ao.view),
            }],
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("blur"),
            color_attachments: &[clear_attachment(&t.ao_blurred.view, wgpu::Color::WHITE)],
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
