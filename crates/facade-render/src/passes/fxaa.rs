//! FXAA pass (shaders/fxaa.wgsl): edge anti-aliasing of the final image, after the wireframe.
//! Off by default; `effects.fxaa.enabled` turns it on and `effects.fxaa.edge_threshold` sets
//! how much contrast (a share of the brighter side's luma) makes an edge. It filters the image
//! (reads and writes [`Resource::Output`]), so the renderer hands it a copy of the image to
//! read.

use facade_core::ranges::Bounds;

use super::{FullscreenDraw, Pass, PassDescriptor, PassInputs, Resource, SettingKind, SettingSpec, Storage, fullscreen_pipeline, views_bind_group};
use crate::plan::PassKind;
use crate::targets::OUTPUT_FORMAT;

pub const KIND: PassKind = PassKind::named("fxaa");

/// The contrast that makes an edge, as a share of the brighter side's luma.
pub const EDGE_THRESHOLD: Bounds = Bounds {
    what: "FXAA edge threshold",
    min: 0.03,
    max: 0.5,
};
/// Contrast below this (of luma 0..1) is never an edge, however dark the pixels.
pub const MIN_CONTRAST: f32 = 1.0 / 32.0;
/// How strongly a lone pixel is blended with its neighbours (FXAA's "subpix" default).
pub const SUBPIXEL: f32 = 0.75;
/// The pass's uniforms: WGSL `Fxaa`, one vec4.
const UNIFORM_BYTES: usize = 16;
/// Pixels searched each way along an edge for its end.
pub const SEARCH_STEPS: u32 = 12;

pub static PASS: PassDescriptor = PassDescriptor {
    kind: KIND,
    summary: "edge anti-aliasing of the image",
    shader: include_str!("../../../../shaders/fxaa.wgsl"),
    includes: &[],
    reads: &[Resource::Output],
    writes: &[Resource::Output],
    settings: &[ENABLED, THRESHOLD],
    skip: |i| (!ENABLED.is_on(KIND, i.settings)).then_some("FXAA off"),
    create: |s| Box::new(FxaaPass::new(s.device, s.layouts)),
};

/// The pass's switch.
const ENABLED: SettingSpec = SettingSpec {
    key: "enabled",
    label: "FXAA",
    help: "Smooths the stair steps of edges in the image",
    kind: SettingKind::Switch,
    storage: Storage::Effect { default: 0.0 },
    needs: &[],
};

/// How much contrast makes an edge.
const THRESHOLD: SettingSpec = SettingSpec {
    key: "edge_threshold",
    label: "FXAA threshold",
    help: "Lower finds fainter edges (and softens more of the photo)",
    kind: SettingKind::Number {
        bounds: EDGE_THRESHOLD,
        logarithmic: false,
    },
    storage: Storage::Effect { default: 0.125 },
    needs: &[(KIND, ENABLED.key)],
};

pub struct FxaaPass {
    pipeline: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    uniform_bind: wgpu::BindGroup,
}

impl FxaaPass {
    pub fn new(device: &wgpu::Device, layouts: &crate::layouts::Layouts) -> Self {
        let module = crate::shaders::module(device, KIND);
        let uniform_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("fxaa uniforms layout"),
            entries: &[crate::layouts::uniform_entry(0, UNIFORM_BYTES)],
        });
        let layout = layouts.pipeline(device, "fxaa layout", &[&layouts.color, &uniform_layout]);
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fxaa uniforms"),
            size: UNIFORM_BYTES as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let uniform_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fxaa uniforms"),
            layout: &uniform_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            }],
        });
        Self {
            pipeline: fullscreen_pipeline(
                device,
                "fxaa",
                &layout,
                &module,
                OUTPUT_FORMAT,
                None,
                None,
            ),
            uniforms,
            uniform_bind,
        }
    }
}

impl Pass for FxaaPass {
    fn prepare(&self, queue: &wgpu::Queue, inputs: &PassInputs<'_>) {
        let threshold = THRESHOLD.get(KIND, inputs.settings) as f32;
        let params = [threshold, MIN_CONTRAST, SUBPIXEL, SEARCH_STEPS as f32];
        queue.write_buffer(&self.uniforms, 0, bytemuck::cast_slice(&params));
    }

    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let t = inputs.targets;
        let Some(source) = &t.output_source else {
            return;
        };
        let bind = views_bind_group(
            inputs.device,
            "fxaa input",
            &inputs.layouts.color,
            &[&source.view],
        );
        FullscreenDraw {
            label: "fxaa",
            pipeline: &self.pipeline,
            target: &t.output.view,
            clear: wgpu::Color::BLACK,
            groups: &[&bind, &self.uniform_bind],
        }
        .record(encoder, inputs.frame_bind, timestamps);
    }
}
