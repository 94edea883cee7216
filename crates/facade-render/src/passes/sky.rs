//! Sky pass (shaders/sky.wgsl): the cubemap along each pixel's view ray, blended *under* the
//! G-buffer colour (`dst + src * (1 - dst.a)`), so it fills the background and shows through
//! see-through leaves. Runs only when the sky is on. The triangle lies at depth 0 (infinitely
//! far in reverse-Z) and is depth-tested for equality against the read-only G-buffer depth, so
//! only pixels where no opaque face was drawn run the fragment shader (see-through faces do not
//! write depth and so still get the sky behind them).

use super::{PassInputs, begin_over, depth_state, fullscreen_pipeline};
use crate::targets::COLOR_FORMAT;

pub struct SkyPass {
    pipeline: wgpu::RenderPipeline,
}

const UNDER: wgpu::BlendComponent = wgpu::BlendComponent {
    src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
    dst_factor: wgpu::BlendFactor::One,
    operation: wgpu::BlendOperation::Add,
};

impl SkyPass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, "sky");
        let layout = layouts.pipeline(device, "sky layout", &[&layouts.sky]);
        let blend = wgpu::BlendState {
            color: UNDER,
            alpha: UNDER,
        };
        Self {
            pipeline: fullscreen_pipeline(
                device,
                "sky",
                &layout,
                &module,
                COLOR_FORMAT,
                Some(blend),
                Some(depth_state(false, wgpu::CompareFunction::Equal)),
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
        let mut pass = begin_over(encoder, "sky", &t.color.view, &t.depth.view, timestamps);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, inputs.frame_bind, &[]);
        pass.set_bind_group(1, &inputs.scene.sky_bind, &[]);
        pass.draw(0..3, 0..1);
    }
}
