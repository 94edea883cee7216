//! Tone-map pass (shaders/tonemap.wgsl): the composed linear HDR frame times the exposure
//! (calibrated so a sunlit wall shows its photo's colour, see [`crate::uniforms::exposure`]),
//! through the tone curve of the render settings, into the sRGB output image.

use super::{FullscreenDraw, PassInputs, fullscreen_pipeline};
use crate::targets::OUTPUT_FORMAT;

pub struct ToneMapPass {
    pipeline: wgpu::RenderPipeline,
}

impl ToneMapPass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, "tonemap");
        let layout = layouts.pipeline(device, "tonemap layout", &[&layouts.color]);
        Self {
            pipeline: fullscreen_pipeline(
                device,
                "tonemap",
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
            label: Some("tonemap input"),
            layout: &inputs.layouts.color,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&t.hdr.view),
            }],
        });
        FullscreenDraw {
            label: "tonemap",
            pipeline: &self.pipeline,
            target: &t.output.view,
            clear: wgpu::Color::BLACK,
            groups: &[&bind],
        }
        .record(encoder, inputs.frame_bind, timestamps);
    }
}
