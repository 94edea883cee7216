//! Compose pass (shaders/compose.wgsl): the G-buffer colour over the background colour into the
//! linear HDR frame (the tone-map pass makes the image of it). When SSAO ran, the colour is
//! multiplied by the AO: blurred as it is read when the blur is on (shaders/blur.wgsl, see
//! [`super::blur`]), the SSAO's output as it is when the blur is off; for a frame with export
//! layers the blurred AO is also written to its own target (the EXR's `ao` layer). When AO is
//! off the colour is used alone, with no AO texture bound.

use super::{FullscreenDraw, Pass, PassDescriptor, PassInputs, PipelineSpec, Resource, clear_attachment, colour_target, fullscreen_pipeline_at, views_bind_group};
use crate::plan::{ComposedAo, PassKind};
use crate::targets::{BLURRED_AO_FORMAT, HDR_FORMAT};

pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::COMPOSE,
    summary: "the G-buffer colour times the AO (blurred as it is read), into the linear HDR frame",
    shader: include_str!("../../../../shaders/compose.wgsl"),
    includes: &[PassKind::BLUR],
    reads: &[Resource::GBuffer, Resource::Ao],
    writes: &[Resource::Hdr, Resource::BlurredAo],
    settings: &[],
    skip: |_| None,
    create: |s| Box::new(ComposePass::new(s.device, s.layouts)),
};

pub struct ComposePass {
    plain: wgpu::RenderPipeline,
    raw_ao: wgpu::RenderPipeline,
    /// The blurred AO from a full- and a half-size AO, without and with its layer.
    blurred_ao: [[wgpu::RenderPipeline; 2]; 2],
}

impl ComposePass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
        let plain = layouts.pipeline(device, "compose layout", &[&layouts.color]);
        let with_ao = layouts.pipeline(device, "compose with AO layout", &[&layouts.four_textures]);
        let pipeline = |label, layout, entry| {
            fullscreen_pipeline_at(
                device, label, layout, &module, entry, HDR_FORMAT, None, None,
            )
        };
        let with_layer = |label, entry| {
            PipelineSpec {
                label,
                layout: &with_ao,
                module: &module,
                vertices: None,
                primitive: wgpu::PrimitiveState::default(),
                depth: None,
                fragment: Some((
                    entry,
                    &[colour_target(HDR_FORMAT, None), colour_target(BLURRED_AO_FORMAT, None)],
                )),
            }
            .build(device)
        };
        Self {
            plain: pipeline("compose", &plain, "fs_main"),
            raw_ao: pipeline("compose with raw AO", &with_ao, "fs_ao_raw"),
            blurred_ao: [
                [
                    pipeline("compose with blurred AO", &with_ao, "fs_ao_full"),
                    with_layer("compose with blurred AO and its layer", "fs_ao_full_layer"),
                ],
                [
                    pipeline("compose with blurred half-size AO", &with_ao, "fs_ao_half"),
                    with_layer("compose with blurred half-size AO and its layer", "fs_ao_half_layer"),
                ],
            ],
        }
    }

    /// Records the compose of `inputs`' frame; with `ao_layer`, a blurred AO is also written to
    /// its target.
    pub(crate) fn record_with(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        ao_layer: bool,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let device = inputs.device;
        let ao = t.ao.as_ref().filter(|_| inputs.ao != ComposedAo::None);
        let Some(ao) = ao else {
            let bind =
                views_bind_group(device, "compose inputs", &inputs.layouts.color, &[&t.color.view]);
            FullscreenDraw {
                label: "compose",
                pipeline: &self.plain,
                target: &t.hdr.view,
                clear: wgpu::Color::BLACK,
                groups: &[&bind],
            }
            .record(encoder, inputs.frame_bind, timestamps);
            return;
        };
        let bind = views_bind_group(
            device,
            "compose inputs with AO",
            &inputs.layouts.four_textures,
            &[&t.color.view, &ao.ao.view, &t.depth.view, &t.normal.view],
        );
        let half = usize::from(ao.scale > 1);
        let (pipeline, layer) = match inputs.ao {
            ComposedAo::Blurred if ao_layer => (&self.blurred_ao[half][1], Some(&ao.ao_blurred.view)),
            ComposedAo::Blurred => (&self.blurred_ao[half][0], None),
            _ => (&self.raw_ao, None),
        };
        let Some(layer) = layer else {
            FullscreenDraw {
                label: "compose",
                pipeline,
                target: &t.hdr.view,
                clear: wgpu::Color::BLACK,
                groups: &[&bind],
            }
            .record(encoder, inputs.frame_bind, timestamps);
            return;
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("compose with the AO layer"),
            color_attachments: &[
                clear_attachment(&t.hdr.view, wgpu::Color::BLACK),
                clear_attachment(layer, wgpu::Color::WHITE),
            ],
            depth_stencil_attachment: None,
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, inputs.frame_bind, &[]);
        pass.set_bind_group(1, &bind, &[]);
        pass.draw(0..3, 0..1);
    }
}

impl Pass for ComposePass {
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        self.record_with(encoder, inputs, inputs.layers, timestamps);
    }
}
