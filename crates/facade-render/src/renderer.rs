//! The renderer: long-lived pass objects and targets; each frame is a plain [`FrameInput`].

use std::time::Instant;

use facade_core::{DirectionalLight, OrbitCamera, RenderSettings};

use crate::camera::ViewProjection;
use crate::gpu_scene::GpuScene;
use crate::layouts::Layouts;
use crate::passes::{PassInputs, compose, gbuffer, glass, layers, sky, wireframe};
use crate::plan::{FramePlan, PassKind, PlanInputs};
use crate::stats::{FrameStats, PassTime, TimingSource};
use crate::targets::Targets;
use crate::timing::GpuTimer;
use crate::uniforms::FrameUniforms;
use crate::{RenderContext, RenderError, RenderResult};

/// What one frame shows.
#[derive(Clone, Copy, Debug)]
pub struct FrameInput<'a> {
    pub camera: &'a OrbitCamera,
    pub light: &'a DirectionalLight,
    pub settings: &'a RenderSettings,
    pub width_px: u32,
    pub height_px: u32,
    /// Also resolve the depth (metres) and normals for export.
    pub layers: bool,
}

/// Pipelines, layouts, targets and timers, kept across frames.
pub struct Renderer {
    layouts: Layouts,
    frame_buffer: wgpu::Buffer,
    frame_bind: wgpu::BindGroup,
    gbuffer: gbuffer::GBufferPass,
    glass: glass::GlassPass,
    sky: sky::SkyPass,
    compose: compose::ComposePass,
    wireframe: wireframe::WireframePass,
    layers: layers::LayersPass,
    targets: Option<Targets>,
    timer: Option<GpuTimer>,
    last_view: Option<ViewProjection>,
}

impl Renderer {
    /// Creates the passes. Fails with [`RenderError::Gpu`] if the device rejects a shader or a
    /// pipeline (for example a driver missing a feature the passes need).
    pub fn new(ctx: &RenderContext) -> RenderResult<Self> {
        let device = &ctx.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let layouts = Layouts::new(device);
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame uniforms"),
            size: size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame bind group"),
            layout: &layouts.frame,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });
        let renderer = Self {
            gbuffer: gbuffer::GBufferPass::new(device, &layouts),
            glass: glass::GlassPass::new(device, &layouts),
            sky: sky::SkyPass::new(device, &layouts),
            compose: compose::ComposePass::new(device, &layouts),
            wireframe: wireframe::WireframePass::new(device, &layouts),
            layers: layers::LayersPass::new(
                device,
                &layouts,
                crate::targets::layers_format(&ctx.adapter),
            ),
            layouts,
            frame_buffer,
            frame_bind,
            targets: None,
            timer: GpuTimer::new(ctx, PassKind::ALL.len() as u32),
            last_view: None,
        };
        gpu_check(scope, "creating the render passes")?;
        Ok(renderer)
    }

    /// Uploads a scene for this renderer's passes.
    pub fn upload(
        &self,
        ctx: &RenderContext,
        scene: &crate::Scene,
        photo: &crate::PhotoImage,
        sky: &crate::SkyCube,
    ) -> RenderResult<GpuScene> {
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let gpu = GpuScene::new(ctx, &self.layouts, scene, photo, sky);
        gpu_check(scope, "uploading the scene")?;
        Ok(gpu)
    }

    /// Renders one frame into the output texture and reports what ran.
    pub fn render(
        &mut self,
        ctx: &RenderContext,
        scene: &GpuScene,
        input: &FrameInput<'_>,
    ) -> RenderResult<FrameStats> {
        let (w, h) = (input.width_px, input.height_px);
        ctx.check_size(w, h)?;
        let device = &ctx.device;
        if self
            .targets
            .as_ref()
            .is_none_or(|t| (t.width, t.height) != (w, h))
        {
            self.targets = Some(Targets::new(device, w, h));
        }
        let targets = self.targets.as_mut().expect("targets were just made");
        if input.layers {
            targets.layers(device, self.layers.format);
        }
        let plan = FramePlan::new(PlanInputs::new(
            input.settings,
            scene.has_glass(),
            input.layers,
        ));
        let view = ViewProjection::new(input.camera, w, h, scene.bounds_m, scene.ground);
        self.last_view = Some(view);
        let uniforms = FrameUniforms::new(&view, input.light, w, h);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        ctx.queue
            .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&uniforms));
        scene.sort_translucent(&ctx.queue, view.eye_m.as_vec3());
        let start = Instant::now();
        let targets = self.targets.as_ref().expect("targets were just made");
        let inputs = PassInputs {
            device,
            layouts: &self.layouts,
            frame_bind: &self.frame_bind,
            targets,
            scene,
        };
        let (timing, times) = self.run_passes(ctx, &plan, &inputs);
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        let wall_ms = start.elapsed().as_secs_f64() * 1e3;
        gpu_check(scope, "rendering a frame")?;
        let passes = plan
            .passes
            .iter()
            .zip(times)
            .map(|(&pass, ms)| PassTime { pass, ms })
            .collect();
        Ok(FrameStats {
            width_px: w,
            height_px: h,
            timing,
            passes,
            wall_ms,
        })
    }

    /// Records and submits the planned passes, timing each one: with GPU timestamps in one
    /// submission where the device has them, else one submission per pass, waited for.
    fn run_passes(
        &self,
        ctx: &RenderContext,
        plan: &FramePlan,
        inputs: &PassInputs<'_>,
    ) -> (TimingSource, Vec<f64>) {
        let device = &ctx.device;
        match &self.timer {
            Some(timer) => {
                let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("frame"),
                });
                for (i, &pass) in plan.passes.iter().enumerate() {
                    self.record(pass, &mut encoder, inputs, timer.writes(i as u32));
                }
                timer.resolve(&mut encoder, plan.passes.len() as u32);
                ctx.queue.submit([encoder.finish()]);
                (
                    TimingSource::GpuTimestamps,
                    timer.read_ms(ctx, plan.passes.len() as u32),
                )
            }
            None => {
                let mut times = Vec::new();
                for &pass in &plan.passes {
                    let t0 = Instant::now();
                    let mut encoder =
                        device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                            label: Some(pass.label()),
                        });
                    self.record(pass, &mut encoder, inputs, None);
                    ctx.queue.submit([encoder.finish()]);
                    let _ = device.poll(wgpu::PollType::wait_indefinitely());
                    times.push(t0.elapsed().as_secs_f64() * 1e3);
                }
                (TimingSource::CpuWait, times)
            }
        }
    }

    fn record(
        &self,
        pass: PassKind,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        ts: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        match pass {
            PassKind::GBuffer => self.gbuffer.record(encoder, inputs, ts),
            PassKind::Glass => self.glass.record(encoder, inputs, ts),
            PassKind::Sky => self.sky.record(encoder, inputs, ts),
            PassKind::Compose => self.compose.record(encoder, inputs, ts),
            PassKind::Wireframe => self.wireframe.record(encoder, inputs, ts),
            PassKind::Layers => {
                if let Some(out) = &inputs.targets.layers {
                    self.layers.record(encoder, inputs, out, ts);
                }
            }
        }
    }

    /// Turns GPU timestamps off (each pass is then timed on the CPU, see
    /// [`TimingSource::CpuWait`]) or back on where the device supports them.
    pub fn set_gpu_timestamps(&mut self, ctx: &RenderContext, on: bool) {
        self.timer = if on {
            GpuTimer::new(ctx, PassKind::ALL.len() as u32)
        } else {
            None
        };
    }

    /// The output texture of the last frame (RGBA8 sRGB), for display in the editor.
    pub fn output(&self) -> Option<&wgpu::Texture> {
        self.targets.as_ref().map(|t| &t.output.texture)
    }

    /// The matrices of the last frame.
    pub fn last_view(&self) -> Option<&ViewProjection> {
        self.last_view.as_ref()
    }

    /// Reads the last frame's image back (sRGB-encoded RGBA8).
    pub fn read_output(&self, ctx: &RenderContext) -> RenderResult<image::RgbaImage> {
        let t = self.targets.as_ref().ok_or(RenderError::Gpu {
            during: "reading the image",
            detail: "no frame was rendered".into(),
        })?;
        let bytes = crate::readback::read_texture(ctx, &t.output.texture, 4)?;
        image::RgbaImage::from_raw(t.width, t.height, bytes).ok_or(RenderError::Gpu {
            during: "reading the image",
            detail: "short read".into(),
        })
    }

    /// Reads the last frame's data layers, if it made them: per pixel the view-space normal and
    /// the view depth in metres (0 where nothing was drawn).
    pub fn read_layers(&self, ctx: &RenderContext) -> RenderResult<Option<crate::Layers>> {
        let Some(t) = self.targets.as_ref() else {
            return Ok(None);
        };
        let Some(layers) = &t.layers else {
            return Ok(None);
        };
        let full_precision = layers.texture.format() == wgpu::TextureFormat::Rgba32Float;
        let texels: Vec<[f32; 4]> = if full_precision {
            bytemuck::pod_collect_to_vec(&crate::readback::read_texture(ctx, &layers.texture, 16)?)
        } else {
            let halves: Vec<u16> = bytemuck::pod_collect_to_vec(&crate::readback::read_texture(
                ctx,
                &layers.texture,
                8,
            )?);
            halves
                .chunks_exact(4)
                .map(|c| std::array::from_fn(|i| half::f16::from_bits(c[i]).to_f32()))
                .collect()
        };
        Ok(Some(crate::Layers {
            width_px: t.width,
            height_px: t.height,
            normal_depth: texels,
            full_precision,
        }))
    }
}

/// Pops a validation error scope, turning an error into [`RenderError::Gpu`].
fn gpu_check(scope: wgpu::ErrorScopeGuard, during: &'static str) -> RenderResult<()> {
    match pollster::block_on(scope.pop()) {
        Some(error) => Err(RenderError::Gpu {
            during,
            detail: error.to_string(),
        }),
        None => Ok(()),
    }
}
