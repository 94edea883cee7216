//! Blur pass (shaders/blur.wgsl): depth- and normal-aware bilateral blur of the SSAO output (AO,
//! view depth and normal in one texture, so each tap is one load) into the blurred AO target,
//! as two passes of five taps (along x into an intermediate target, then along y) instead of
//! one of 25. Neighbours across a depth discontinuity or a crease get (almost) no weight, so the
//! AO does not bleed from a window reveal onto the wall in front or from the facade onto the
//! ground behind it. The first pass runs at the AO's size, the second at the frame's, weighing
//! the AO texels by their distance from each frame pixel's own plane in the G-buffer: at half
//! resolution that brings the AO to full size without bleeding across edges. Runs only when AO
//! and its blur are on; its time covers both passes.

use super::{FullscreenDraw, Pass, PassDescriptor, PassInputs, Resource, fullscreen_pipeline_at, views_bind_group};
use crate::plan::PassKind;
use crate::switch_field;
use crate::targets::{AO_FORMAT, BLURRED_AO_FORMAT};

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
    along_x: wgpu::RenderPipeline,
    along_y: wgpu::RenderPipeline,
}

impl BlurPass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let layout = layouts.pipeline(device, "blur layout", &[&layouts.three_textures]);
        let pipeline = |label, entry, format| {
            fullscreen_pipeline_at(device, label, &layout, &module, entry, format, None, None)
        };
        Self {
            along_x: pipeline("blur along x", "fs_along_x", AO_FORMAT),
            along_y: pipeline("blur along y", "fs_along_y", BLURRED_AO_FORMAT),
        }
    }
}

impl Pass for BlurPass {
    /// Records both passes; `timestamps` brackets the pair (the first pass writes the beginning,
    /// the second the end).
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
        let (first, second) = match timestamps {
            Some(ts) => (
                Some(wgpu::RenderPassTimestampWrites {
                    end_of_pass_write_index: None,
                    ..ts.clone()
                }),
                Some(wgpu::RenderPassTimestampWrites {
                    beginning_of_pass_write_index: None,
                    ..ts
                }),
            ),
            None => (None, None),
        };
        let steps = [
            (
                &self.along_x,
                &ao.ao.view,
                &ao.ao_half.view,
                first,
                "blur along x",
            ),
            (
                &self.along_y,
                &ao.ao_half.view,
                &ao.ao_blurred.view,
                second,
                "blur along y",
            ),
        ];
        for (pipeline, source, target, timestamps, label) in steps {
            let bind = views_bind_group(
                inputs.device,
                label,
                &inputs.layouts.three_textures,
                &[source, &t.depth.view, &t.normal.view],
            );
            FullscreenDraw {
                label,
                pipeline,
                target,
                clear: wgpu::Color::WHITE,
                groups: &[&bind],
            }
            .record(encoder, inputs.frame_bind, timestamps);
        }
    }
}
