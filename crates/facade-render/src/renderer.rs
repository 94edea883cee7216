//! The renderer: long-lived pass objects and targets; each frame is a plain [`FrameInput`].

use std::time::Instant;

use facade_core::{DirectionalLight, OrbitCamera, RenderSettings};

use crate::camera::ViewProjection;
use crate::gpu_scene::GpuScene;
use crate::layouts::Layouts;
use crate::passes::{Pass, PassInputs, PassSetup, REGISTRY, shadow};
use crate::plan::{ComposedAo, FramePlan, PassKind, PlanInputs};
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
    /// The shadow map the shadow pass renders, kept across frames.
    shadow: shadow::ShadowMap,
    /// One pass object per registered pass, in [`REGISTRY`]'s order.
    passes: Vec<Box<dyn Pass>>,
    /// The format of the export layers' normal and depth target.
    layers_format: wgpu::TextureFormat,
    pub(crate) targets: Option<Targets>,
    timer: Option<GpuTimer>,
    last_view: Option<ViewProjection>,
    last_light: Option<crate::light_view::LightProjection>,
    /// Which AO the last frame composed.
    pub(crate) last_ao: ComposedAo,
    /// The last frame kept its layers, the blurred AO's among them.
    pub(crate) last_ao_layer: bool,
    /// See [`Self::set_blocking`].
    blocking: bool,
    /// The GPU time of the last frame rendered without waiting that has finished.
    finished: std::sync::Arc<std::sync::Mutex<Option<f64>>>,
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
        let layers_format = crate::targets::layers_format(&ctx.adapter);
        let setup = PassSetup {
            device,
            queue: &ctx.queue,
            layouts: &layouts,
            layers_format,
        };
        let passes = REGISTRY.iter().map(|d| (d.create)(&setup)).collect();
        let renderer = Self {
            shadow: shadow::ShadowMap::new(device, &layouts),
            passes,
            layers_format,
            layouts,
            frame_buffer,
            frame_bind,
            targets: None,
            timer: GpuTimer::new(ctx, REGISTRY.len() as u32),
            last_view: None,
            last_light: None,
            last_ao: ComposedAo::None,
            last_ao_layer: false,
            blocking: true,
            finished: Default::default(),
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
        validated(ctx, "uploading the scene", || {
            GpuScene::new(ctx, &self.layouts, scene, photo, sky)
        })
    }

    /// Replaces `gpu`'s geometry with `scene`'s, keeping its photo and sky.
    pub fn upload_geometry(
        &self,
        ctx: &RenderContext,
        gpu: &mut GpuScene,
        scene: &crate::Scene,
    ) -> RenderResult<()> {
        validated(ctx, "uploading the geometry", || {
            gpu.set_geometry(ctx, scene)
        })
    }

    /// Replaces `gpu`'s photo texture and its mips.
    pub fn upload_photo(
        &self,
        ctx: &RenderContext,
        gpu: &mut GpuScene,
        photo: &crate::PhotoImage,
    ) -> RenderResult<()> {
        validated(ctx, "uploading the photo", || {
            gpu.set_photo(ctx, &self.layouts, photo)
        })
    }

    /// Replaces `gpu`'s sky cubemap.
    pub fn upload_sky(
        &self,
        ctx: &RenderContext,
        gpu: &mut GpuScene,
        sky: &crate::SkyCube,
    ) -> RenderResult<()> {
        validated(ctx, "uploading the sky", || {
            gpu.set_sky(ctx, &self.layouts, sky)
        })
    }

    /// Whether [`Self::render`] waits for the GPU to finish the frame (the default). Off, a
    /// device without GPU timestamps records the whole frame into one submission and returns
    /// at once ([`TimingSource::NotWaited`]: no pass times; the frame's GPU time is known
    /// later, from [`Self::last_gpu_ms`]), so a UI thread never blocks on the GPU.
    pub fn set_blocking(&mut self, blocking: bool) {
        self.blocking = blocking;
    }

    /// The GPU time of the last frame that has finished, from its submission to the device
    /// reporting it done (frames rendered without waiting); none before the first finishes.
    /// The report comes at the device's next poll (the UI's next frame), so this is an upper
    /// bound.
    pub fn last_gpu_ms(&self) -> Option<f64> {
        *self.finished.lock().unwrap_or_else(|e| e.into_inner())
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
        let ao_scale = if input.settings.ssao.half_resolution {
            2
        } else {
            1
        };
        if self
            .targets
            .as_ref()
            .is_none_or(|t| (t.width, t.height) != (w, h))
        {
            self.targets = Some(Targets::new(device, w, h));
        }
        let targets = self.targets.as_mut().expect("targets were just made");
        if input.layers {
            targets.layers(device, self.layers_format);
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        // A flat facade shows a shadow only on the ground, and only where the wall does not hide
        // it: otherwise there is no shadow map to render or sample (see the plan).
        let view = ViewProjection::new(input.camera, w, h, scene.bounds_m, scene.ground);
        let ground_shadow = scene.ground
            && crate::plan::wall_shadow_visible(
                scene.bounds_m,
                input.light.look_at_m - input.light.position_m,
                view.eye_m,
            );
        let mut shadow_settings = input.settings.shadows.clone();
        shadow_settings.enabled &= scene.has_relief || ground_shadow;
        if shadow::SIZE_FROM_SCREEN.is_on(PassKind::SHADOW, input.settings) {
            shadow_settings.map_size_px = shadow::screen_map_size(
                &view,
                h,
                input.light.look_at_m - input.light.position_m,
                scene.bounds_m,
                ground_shadow,
                input.settings.shadows.map_size_px,
            );
        }
        let shadow_frame = shadow::ShadowFrame::new(input.light, scene, &shadow_settings);
        let shadow_stale = self
            .shadow
            .prepare(device, &ctx.queue, &self.layouts, &shadow_frame);
        let plan = FramePlan::new(
            PlanInputs::new(input.settings, scene.has_glass(), input.layers)
                .with_scene(scene.has_relief, scene.ground, ground_shadow)
                .with_view(
                    crate::plan::any_box_in_view(&view, &scene.glass_boxes_m),
                    crate::plan::sky_visible(&view, scene.ground_xz),
                )
                .with_shadow_map_stale(shadow_stale),
        );
        self.last_view = Some(view);
        let look = crate::uniforms::FrameLook {
            settings: input.settings,
            sun_tint: scene.sun_tint,
            ambient_tint: scene.ambient_tint,
            ground: scene.ground,
        };
        let uniforms = FrameUniforms::new(&view, input.light, &look, w, h, ao_scale);
        ctx.queue
            .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&uniforms));
        scene.sort_translucent(&ctx.queue, view.eye_m.as_vec3());
        let targets = self.targets.as_mut().expect("targets were just made");
        if plan.contains(PassKind::SSAO) {
            targets.ao(device, ao_scale);
        }
        if plan
            .passes
            .iter()
            .any(|&p| crate::passes::descriptor_of(p).is_some_and(|d| d.filters_output()))
        {
            targets.output_source(device);
        }
        let start = Instant::now();
        let targets = self.targets.as_ref().expect("targets were just made");
        let composed_ao = plan.composed_ao();
        let inputs = PassInputs {
            device,
            layouts: &self.layouts,
            frame_bind: &self.frame_bind,
            targets,
            scene,
            settings: input.settings,
            view: &view,
            shadow: &self.shadow,
            ao: composed_ao,
            layers: input.layers,
        };
        for &pass in &plan.passes {
            self.pass(pass).prepare(&ctx.queue, &inputs);
        }
        let (timing, times) = self.run_passes(ctx, &plan, &inputs)?;
        self.last_light = Some(shadow_frame.projection);
        self.last_ao = composed_ao;
        self.last_ao_layer = input.layers;
        if plan.contains(PassKind::SHADOW) {
            self.shadow.mark_rendered(shadow_frame.key);
        }
        if timing != TimingSource::NotWaited {
            crate::readback::wait(ctx, "rendering a frame")?;
        }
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
            skipped: plan.skipped.clone(),
            wall_ms,
        })
    }

    /// Records and submits the planned passes, timing each one: with GPU timestamps in one
    /// submission where the device has them, else one submission per pass, waited for (or,
    /// not blocking, all in one submission, not timed).
    fn run_passes(
        &self,
        ctx: &RenderContext,
        plan: &FramePlan,
        inputs: &PassInputs<'_>,
    ) -> RenderResult<(TimingSource, Vec<f64>)> {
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
                Ok((
                    TimingSource::GpuTimestamps,
                    timer.read_ms(ctx, plan.passes.len() as u32)?,
                ))
            }
            None if !self.blocking => {
                let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("frame"),
                });
                for &pass in &plan.passes {
                    self.record(pass, &mut encoder, inputs, None);
                }
                let submitted = Instant::now();
                ctx.queue.submit([encoder.finish()]);
                let finished = self.finished.clone();
                ctx.queue.on_submitted_work_done(move || {
                    *finished.lock().unwrap_or_else(|e| e.into_inner()) =
                        Some(submitted.elapsed().as_secs_f64() * 1e3);
                });
                Ok((TimingSource::NotWaited, vec![f64::NAN; plan.passes.len()]))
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
                    crate::readback::wait(ctx, "timing a pass")?;
                    times.push(t0.elapsed().as_secs_f64() * 1e3);
                }
                Ok((TimingSource::CpuWait, times))
            }
        }
    }

    /// The pass object of a registered pass.
    fn pass(&self, pass: PassKind) -> &dyn Pass {
        let index = REGISTRY
            .iter()
            .position(|d| d.kind == pass)
            .expect("the plan lists registered passes only");
        self.passes[index].as_ref()
    }

    /// Records one pass; a pass that filters the image first gets a copy of it to read.
    fn record(
        &self,
        pass: PassKind,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        ts: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let filters = crate::passes::descriptor_of(pass).is_some_and(|d| d.filters_output());
        if filters && let Some(source) = &inputs.targets.output_source {
            let t = inputs.targets;
            encoder.copy_texture_to_texture(
                t.output.texture.as_image_copy(),
                source.texture.as_image_copy(),
                t.output.texture.size(),
            );
        }
        self.pass(pass).record(encoder, inputs, ts);
    }

    /// Makes the next frame render the shadow map again even if nothing it depends on changed
    /// (for timing the shadow pass; frames otherwise reuse the map).
    pub fn invalidate_shadow_map(&mut self) {
        self.shadow.invalidate();
    }

    /// Turns GPU timestamps off (each pass is then timed on the CPU, see
    /// [`TimingSource::CpuWait`]) or back on where the device supports them.
    pub fn set_gpu_timestamps(&mut self, ctx: &RenderContext, on: bool) {
        self.timer = if on {
            GpuTimer::new(ctx, REGISTRY.len() as u32)
        } else {
            None
        };
    }

    /// The output texture of the last frame (sRGB-encoded values in a plain `Rgba8Unorm`
    /// texture, as egui expects), for display in the editor.
    pub fn output(&self) -> Option<&wgpu::Texture> {
        self.targets.as_ref().map(|t| &t.output.texture)
    }

    /// The matrices of the last frame.
    pub fn last_view(&self) -> Option<&ViewProjection> {
        self.last_view.as_ref()
    }

    /// The light's shadow projection of the last frame.
    pub fn last_light_projection(&self) -> Option<&crate::light_view::LightProjection> {
        self.last_light.as_ref()
    }

    /// The shadow map's size in texels: that of the last frame with shadows, picked from the
    /// screen (see [`crate::screen_map_size`]) or `shadows.map_size_px`; 1
    /// before any.
    pub fn last_shadow_map_px(&self) -> u32 {
        self.shadow.map_size_px()
    }
}

/// Runs `f` inside a validation error scope: its value, or [`RenderError::Gpu`] naming
/// `during` when the device rejected something it did.
fn validated<T>(
    ctx: &RenderContext,
    during: &'static str,
    f: impl FnOnce() -> T,
) -> RenderResult<T> {
    let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = f();
    gpu_check(scope, during)?;
    Ok(value)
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
