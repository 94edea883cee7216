//! Blur pass (shaders/blur.wgsl): depth- and normal-aware bilateral blur of the SSAO output (AO,
//! view depth and normal in one texture, so each tap is one load) into the blurred AO target, in
//! one pass of 3x3 taps at the frame's size (the smallest kernel that averages the SSAO's 2x2
//! noise tile out). Neighbours across a depth discontinuity or a crease get (almost) no weight,
//! so the AO does not bleed from a window reveal onto the wall in front or from the facade onto
//! the ground behind it. The weights are relative to each frame pixel's own plane in the
//! G-buffer: at half resolution that brings the AO to full size without bleeding across edges.
//! Runs only when AO and its blur are on.

use super::{FullscreenDraw, Pass, PassDescriptor, PassInputs, Resource, fullscreen_pipeline_at, views_bind_group};
use crate::plan::PassKind;
use crate::switch_field;
use crate::targets::BLURRED_AO_FORMAT;

pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::BLUR,
    summary: "depth- and normal-aware bilateral blur of the AO, to full size",
    shader: include_str!("../../../../shaders/blur.wgsl"),
    reads: &[Resource::Ao, Resource::GBuffer],
    writes: &[Resource::BlurredAo],
    settings: &[switch_field!("ssao.blur", "AO blur", "", ssao.blur, needs: super::ssao::NEEDS_AO)],
    skip: |i| super::ssao::PASS_SKIP(i).or((!i.settings.ssao.blur).then_some("AO blur off")),
    create: |s| Box::new(BlurPass::new(s.device, s.layouts)),
};

pub struct BlurPass {
    pipeline: wgpu::RenderPipeline,
}

impl BlurPass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let layout = layouts.pipeline(device, "blur layout", &[&layouts.three_textures]);
        Self {
            pipeline: fullscreen_pipeline_at(
                device,
                "blur",
                &layout,
                &module,
                "fs_main",
                BLURRED_AO_FORMAT,
                None,
                None,
            ),
        }
    }
}

impl Pass for BlurPass {
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let Some(ao) = &t.ao else {
            return;
        };
        let bind = views_bind_group(
            inputs.device,
            "blur",
            &inputs.layouts.three_textures,
            &[&ao.ao.view, &t.depth.view, &t.normal.view],
        );
        FullscreenDraw {
            label: "blur",
            pipeline: &self.pipeline,
            target: &ao.ao_blurred.view,
            clear: wgpu::Color::WHITE,
            groups: &[&bind],
        }
        .record(encoder, inputs.frame_bind, timestamps);
    }
}
