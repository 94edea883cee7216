//! Compose pass (shaders/compose.wgsl): the G-buffer colour over the background colour into the
//! linear HDR frame (the tone-map pass makes the image of it). When SSAO ran, a second pipeline (`fs_ao`) multiplies the colour by the
//! AO (blurred when the blur ran); when AO is off the colour is used alone, with no AO texture
//! bound.

use super::{FullscreenDraw, Pass, PassDescriptor, PassInputs, Resource, fullscreen_pipeline_at, views_bind_group};
use crate::plan::PassKind;
use crate::targets::HDR_FORMAT;

pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::COMPOSE,
    summary: "the G-buffer colour times the AO, into the linear HDR frame",
    shader: include_str!("../../../../shaders/compose.wgsl"),
    reads: &[Resource::GBuffer, Resource::Ao, Resource::BlurredAo],
    writes: &[Resource::Hdr],
    settings: &[],
    skip: |_| None,
    create: |s| Box::new(ComposePass::new(s.device, s.layouts)),
};

pub struct ComposePass {
    plain: wgpu::RenderPipeline,
    with_ao: wgpu::RenderPipeline,
}

impl ComposePass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let plain = layouts.pipeline(device, "compose layout", &[&layouts.color]);
        let with_ao = layouts.pipeline(device, "compose with AO layout", &[&layouts.pair]);
        let pipeline = |label, layout, entry| {
            fullscreen_pipeline_at(
                device, label, layout, &module, entry, HDR_FORMAT, None, None,
            )
        };
        Self {
            plain: pipeline("compose", &plain, "fs_main"),
            with_ao: pipeline("compose with AO", &with_ao, "fs_ao"),
        }
    }
}

impl Pass for ComposePass {
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let device = inputs.device;
        let (pipeline, bind) = match inputs.ao {
            None => (
                &self.plain,
                views_bind_group(device, "compose inputs", &inputs.layouts.color, &[&t.color.view]),
            ),
            Some(ao) => (
                &self.with_ao,
                views_bind_group(
                    device,
                    "compose inputs with AO",
                    &inputs.layouts.pair,
                    &[&t.color.view, ao],
                ),
            ),
        };
        FullscreenDraw {
            label: "compose",
            pipeline,
            target: &t.hdr.view,
            clear: wgpu::Color::BLACK,
            groups: &[&bind],
        }
        .record(encoder, inputs.frame_bind, timestamps);
    }
}
