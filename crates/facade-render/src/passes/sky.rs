//! Sky pass (shaders/sky.wgsl): the cubemap along each pixel's view ray, blended *under* the
//! G-buffer colour (`dst + src * (1 - dst.a)`), so it fills the background and shows through
//! see-through leaves. Runs only when the sky is on. The triangle lies at depth 0 (infinitely
//! far in reverse-Z) and is depth-tested for equality against the read-only G-buffer depth, so
//! only pixels where no opaque face was drawn run the fragment shader (see-through faces do not
//! write depth and so still get the sky behind them).

use super::{Pass, PassDescriptor, PassInputs, Resource, begin_over, depth_state, fullscreen_pipeline};
use crate::plan::PassKind;
use crate::plan::NO_SKY_IN_VIEW_REASON;
use crate::switch_field;
use crate::targets::COLOR_FORMAT;

pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::SKY,
    summary: "the sky cubemap behind the facade",
    shader: include_str!("../../../../shaders/sky.wgsl"),
    includes: &[],
    reads: &[Resource::Scene, Resource::GBuffer],
    writes: &[Resource::GBuffer],
    settings: &[switch_field!("sky", "Sky", "", sky, needs: &[])],
    skip: |i| {
        if !i.settings.sky {
            Some("sky off")
        } else if !i.sky_in_view {
            Some(NO_SKY_IN_VIEW_REASON)
        } else {
            None
        }
    },
    create: |s| Box::new(SkyPass::new(s.device, s.layouts)),
};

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
        let module = crate::shaders::module(device, PASS.kind);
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
}

impl Pass for SkyPass {
    fn record(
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
