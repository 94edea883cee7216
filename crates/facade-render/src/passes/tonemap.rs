//! Tone-map pass (shaders/tonemap.wgsl): the composed linear HDR frame times the exposure
//! (calibrated so a sunlit wall shows its photo's colour, see [`crate::uniforms::exposure`]),
//! through the tone curve of the render settings, into the sRGB output image.

use super::{FullscreenDraw, Pass, PassDescriptor, PassInputs, Resource, SettingKind, SettingSpec, fullscreen_pipeline, views_bind_group};
use crate::plan::PassKind;
use crate::field;
use facade_core::ToneMap;
use crate::targets::OUTPUT_FORMAT;

pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::TONEMAP,
    summary: "exposure and the tone curve, from the HDR frame into the image",
    shader: include_str!("../../../../shaders/tonemap.wgsl"),
    includes: &[],
    reads: &[Resource::Hdr],
    writes: &[Resource::Output],
    settings: &[
        SettingSpec {
            key: "exposure_ev",
            label: "Exposure (EV)",
            help: "On top of the calibration that shows a sunlit wall in its photo's colour",
            kind: SettingKind::Number {
                bounds: facade_core::ranges::EXPOSURE_EV,
                logarithmic: false,
            },
            storage: field!(|s| s.exposure_ev, |s, v| s.exposure_ev = v),
            needs: &[],
        },
        SettingSpec {
            key: "tone_map",
            label: "Tone curve",
            help: "",
            kind: SettingKind::Choice {
                options: &TONE_CURVES,
            },
            storage: field!(
                |s| ToneMap::ALL.iter().position(|&t| t == s.tone_map).unwrap_or(0) as f64,
                |s, v| s.tone_map = ToneMap::ALL[(v as usize).min(ToneMap::ALL.len() - 1)]
            ),
            needs: &[],
        },
    ],
    skip: |_| None,
    create: |s| Box::new(ToneMapPass::new(s.device, s.layouts)),
};

/// The tone curves by their index in [`ToneMap::ALL`].
const TONE_CURVES: [(f64, &str); 3] = [
    (0.0, ToneMap::ALL[0].label()),
    (1.0, ToneMap::ALL[1].label()),
    (2.0, ToneMap::ALL[2].label()),
];

pub struct ToneMapPass {
    pipeline: wgpu::RenderPipeline,
}

impl ToneMapPass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, PASS.kind);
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
}

impl Pass for ToneMapPass {
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let bind = views_bind_group(
            inputs.device,
            "tonemap input",
            &inputs.layouts.color,
            &[&t.hdr.view],
        );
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
