//! Layers pass (shaders/layers.wgsl): resolves the G-buffer depth (reverse-Z) to metres and the
//! normals to unit vectors in one RGBA32F texture for export. Runs only when a caller asks.

use super::{FullscreenDraw, PassInputs, fullscreen_pipeline};
use crate::targets::Target;

pub struct LayersPass {
    pipeline: wgpu::RenderPipeline,
    /// The format of the layers target (see [`crate::targets::layers_format`]).
    pub format: wgpu::TextureFormat,
}

impl LayersPass {
    pub fn new(
        device: &wgpu::Device,
        layouts: &crate::layouts::Layouts,
        format: wgpu::TextureFormat,
    ) -> Self {
        let module = crate::shaders::module(device, "layers");
        let layout = layouts.pipeline(device, "layers layout", &[&layouts.depth_normal]);
        Self {
            pipeline: fullscreen_pipeline(device, "layers", &layout, &module, format, None, None),
            format,
        }
    }

    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        out: &Target,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let depth_view = t.depth.texture.create_view(&wgpu::TextureViewDescriptor {
            aspect: wgpu::TextureAspect::DepthOnly,
            ..Default::default()
        });
        let bind = inputs.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("layers inputs"),
            layout: &inputs.layouts.depth_normal,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&depth_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&t.normal.view),
                },
            ],
        });
        FullscreenDraw {
            label: "layers",
            pipeline: &self.pipeline,
            target: &out.view,
            clear: wgpu::Color::TRANSPARENT,
            groups: &[&bind],
        }
        .record(encoder, inputs.frame_bind, timestamps);
    }
}
