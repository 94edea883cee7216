//! The accuracy/cost sweep of the lighting passes (`facade bench accuracy`): each quality knob is
//! varied on its own around the [`RenderSettings::MEDIUM`] preset, and every frame is compared
//! with the ray-traced CPU reference of [`facade_render::reference`] at the same camera and resolution.
//!
//! * AO knobs (SSAO samples, radius, blur): RMSE and 95th percentile of the absolute AO error on
//!   receiving pixels (`ao_rmse`); time of the SSAO and blur passes. The reference is traced
//!   twice at the default radius with independent noise; [`AccuracyReport::reference_noise`] is
//!   the RMSE between the two over the square root of two, the part of every AO error that is
//!   the reference's own.
//! * Shadow knobs (map size, PCF kernel): share of receiving pixels whose shadow disagrees with
//!   the reference outside a band of two shadow-map texels around the reference's shadow edges
//!   (`shadow_mismatch`); time of the shadow and G-buffer passes. The GPU's shadow factor is the
//!   ratio of a frame with shadows to one without, both with no ambient light, AO or reflections.
//!
//! Times are the median over [`AccuracyOptions::frames`] frames after one warm-up frame (the
//! first frame of a setting pays for pipeline and texture set-up); each timed shadow frame
//! renders its shadow map afresh, since normal frames reuse it.
//!
//! [`to_markdown`], [`to_csv`] and [`plot_svg`] turn the rows into a table, a CSV file and a plot
//! of error against time per frame (SVG, drawn with the plotters crate); [`ao_comparison_png`] shows the default preset's AO next to
//! the reference's.

mod images;
mod plot;
mod report;

use facade_core::{DirectionalLight, Facade, OrbitCamera, RenderSettings};
use facade_render::glam::DVec3;

use facade_render::camera::ViewProjection;
use facade_render::reference::{
    ReferenceImages, ReferenceScene, TraceOptions, ao_error, shadow_mismatch, trace_with_progress,
};
use facade_render::{
    Backend, ContextOptions, FrameInput, FrameStats, GpuScene, Layers, PassKind, PhotoImage,
    RenderContext, RenderError, RenderResult, Renderer, Scene, SkyCube,
};

pub use images::{AO_COMPARISON_CAPTION, ERROR_GAIN, ao_comparison_png};
pub use plot::{PLOT_COLOURS, plot_legend, plot_svg};
pub use report::{to_csv, to_json, to_markdown};

/// What [`sweep`] renders.
#[derive(Clone, Debug)]
pub struct AccuracyOptions {
    /// Frame size in pixels, width and height, each 1..= the device's texture limit. Default
    /// 320x180 (the reference costs `rays` rays per pixel per SSAO radius).
    pub size: (u32, u32),
    /// Reference AO rays per pixel, 1..=4096. Default 256.
    pub rays: u32,
    /// Timed frames per setting, after one warm-up frame, 1..=100; the times are their median.
    /// Default 5.
    pub frames: u32,
    /// Camera yaw in degrees instead of the document's; `None` (the default) keeps the document's
    /// camera.
    pub yaw_deg: Option<f64>,
    /// Graphics backend. Default [`Backend::Auto`].
    pub backend: Backend,
}

impl Default for AccuracyOptions {
    fn default() -> Self {
        Self {
            size: (320, 180),
            rays: 256,
            frames: 5,
            yaw_deg: None,
            backend: Backend::Auto,
        }
    }
}

/// One setting of one knob and how far its frame is from the reference.
#[derive(Clone, Debug, PartialEq)]
pub struct AccuracyRow {
    /// The knob varied: `ssao_samples`, `ssao_radius_m`, `ssao_blur`, `ssao_samples_unblurred`
    /// (sample counts with the blur off), `ssao_resolution` (`half` or `full`), `shadow_map_px`
    /// or `pcf_kernel`.
    pub knob: String,
    /// Its value in this row (the other knobs keep their `MEDIUM` values).
    pub setting: String,
    /// `"ao_rmse"` or `"shadow_mismatch"`.
    pub metric: &'static str,
    /// The metric, 0..=1 (0 is the reference).
    pub error: f64,
    /// 95th percentile of the absolute AO error (AO rows only), 0..=1.
    pub p95: Option<f64>,
    /// Mean absolute difference from the reference over every receiving pixel, shadow edges
    /// included (for shadow rows, the soft PCF edge against the reference's hard one), 0..=1.
    pub mean_abs: f64,
    /// Median time of the passes the knob affects, milliseconds.
    pub ms: f64,
    /// AO rows: the error over the pixels the reference has occluded.
    pub occluded: Option<facade_render::reference::OccludedAo>,
    /// Shadow rows: the shadowed pixels against the reference's, no band left out.
    pub overlap: Option<facade_render::reference::ShadowOverlap>,
}

/// What [`sweep`] measured.
#[derive(Clone, Debug)]
pub struct AccuracyReport {
    /// One row per knob setting: AO knobs, then shadow knobs.
    pub rows: Vec<AccuracyRow>,
    /// The reference's own AO noise: RMSE between two traces with independent random numbers,
    /// divided by the square root of two, 0..=1.
    pub reference_noise: f64,
    /// Receiving pixels the shadow rows compare (outside the edge band, at the `MEDIUM` map
    /// size), and how many of them the reference has in shadow.
    pub shadow_pixels: (usize, usize),
    /// Frame width and height in pixels.
    pub size: (u32, u32),
    /// The adapter the frames ran on, as [`RenderContext::describe`] gives it.
    pub adapter: String,
    /// The `MEDIUM` preset's AO on the GPU, row-major, 0..=1 (NaN where nothing was drawn).
    pub ao_gpu: Vec<f32>,
    /// The reference's AO at the `MEDIUM` radius, row-major, 0..=1 (NaN where nothing was drawn).
    pub ao_reference: Vec<f32>,
}

/// AO radii the reference is traced at; the `MEDIUM` radius (0.5 m) is index 1.
const RADII_M: [f64; 3] = [0.25, 0.5, 1.0];
const MEDIUM_RADIUS: usize = 1;

/// One frame of the sweep: which knob, its value, the settings, the reference radius index.
struct Case {
    knob: &'static str,
    setting: String,
    settings: RenderSettings,
    radius: usize,
}

fn case(
    knob: &'static str,
    setting: String,
    radius: usize,
    f: impl Fn(&mut RenderSettings),
) -> Case {
    let mut settings = RenderSettings::MEDIUM;
    f(&mut settings);
    Case {
        knob,
        setting,
        settings,
        radius,
    }
}

fn ao_cases() -> Vec<Case> {
    let on_off = |b: bool| if b { "on" } else { "off" }.to_owned();
    let samples = [4, 8, 16, 32, 64].map(|n| {
        case("ssao_samples", n.to_string(), MEDIUM_RADIUS, |s| {
            s.ssao.samples = n
        })
    });
    let radii = RADII_M
        .iter()
        .enumerate()
        .map(|(i, &r)| case("ssao_radius_m", r.to_string(), i, |s| s.ssao.radius_m = r));
    let blur =
        [true, false].map(|b| case("ssao_blur", on_off(b), MEDIUM_RADIUS, |s| s.ssao.blur = b));
    // The blur stands in for samples: the same sample counts without it show what it buys.
    let unblurred = [4, 16, 64].map(|n| {
        case(
            "ssao_samples_unblurred",
            n.to_string(),
            MEDIUM_RADIUS,
            |s| {
                (s.ssao.samples, s.ssao.blur) = (n, false);
            },
        )
    });
    let resolution = [true, false].map(|half| {
        let name = if half { "half" } else { "full" };
        case("ssao_resolution", name.to_owned(), MEDIUM_RADIUS, |s| {
            s.ssao.half_resolution = half
        })
    });
    samples
        .into_iter()
        .chain(radii)
        .chain(blur)
        .chain(unblurred)
        .chain(resolution)
        .collect()
}

fn shadow_cases() -> Vec<Case> {
    // The default first: the size picked from the screen; then fixed sizes.
    let screen = case("shadow_map_px", "screen".to_owned(), MEDIUM_RADIUS, |_| {});
    let sizes = [512, 1024, 2048, 4096].map(|n| {
        case("shadow_map_px", n.to_string(), MEDIUM_RADIUS, |s| {
            s.shadows.map_size_px = n;
            s.set_effect(
                PassKind::SHADOW.label(),
                facade_render::SHADOW_SIZE_FROM_SCREEN.key,
                facade_core::EffectValue::Switch(false),
            );
        })
    });
    let sizes = std::iter::once(screen).chain(sizes);
    let kernels = [1, 3, 5, 9].map(|k| {
        case("pcf_kernel", k.to_string(), MEDIUM_RADIUS, |s| {
            s.shadows.pcf_kernel = k
        })
    });
    sizes.into_iter().chain(kernels).collect()
}

/// Counts finished work (reference rows and frames) for the caller's progress display.
struct Steps<'p> {
    done: usize,
    total: usize,
    progress: &'p mut dyn FnMut(usize, usize),
}

impl Steps<'_> {
    fn step(&mut self) {
        self.done += 1;
        (self.progress)(self.done, self.total);
    }

    /// Reports `part` of a `whole` piece of work that starts at `self.done`.
    fn partial(&mut self, part: usize) {
        (self.progress)(self.done + part, self.total);
    }
}

/// The GPU side: a renderer with the scene uploaded, and the camera and light of the frames.
struct Gpu<'a> {
    ctx: &'a RenderContext,
    renderer: Renderer,
    scene: GpuScene,
    camera: OrbitCamera,
    light: DirectionalLight,
    size: (u32, u32),
}

impl Gpu<'_> {
    fn frame(&mut self, settings: &RenderSettings) -> RenderResult<FrameStats> {
        self.frame_with(settings, false)
    }

    /// A frame; `fresh_shadow` renders the shadow map even if the last frame's would do.
    fn frame_with(
        &mut self,
        settings: &RenderSettings,
        fresh_shadow: bool,
    ) -> RenderResult<FrameStats> {
        if fresh_shadow {
            self.renderer.invalidate_shadow_map();
        }
        let input = FrameInput {
            camera: &self.camera,
            light: &self.light,
            settings,
            width_px: self.size.0,
            height_px: self.size.1,
            layers: true,
        };
        self.renderer.render(self.ctx, &self.scene, &input)
    }

    /// Mean of linear RGB per pixel of the last frame.
    fn linear(&self) -> RenderResult<Vec<f32>> {
        let lin = |c: u8| ((f32::from(c) / 255.0 + 0.055) / 1.055).powf(2.4);
        let image = self.renderer.read_output(self.ctx)?;
        Ok(image
            .pixels()
            .map(|p| (lin(p.0[0]) + lin(p.0[1]) + lin(p.0[2])) / 3.0)
            .collect())
    }
}

/// The reference side: the occluders and the first frame's view and data layers.
struct Truth {
    scene: ReferenceScene,
    view: ViewProjection,
    layers: Layers,
    light_dir: DVec3,
    rays: u32,
}

impl Truth {
    /// Rows of one trace, the unit of its progress.
    fn rows(&self) -> usize {
        self.layers.height_px as usize
    }

    fn trace(&self, radius_m: f64, seed: u64, steps: &mut Steps<'_>) -> ReferenceImages {
        let options = TraceOptions {
            light_dir: self.light_dir,
            radius_m,
            strength: 1.0,
            ao_rays: self.rays,
            seed,
        };
        let images = trace_with_progress(
            &self.scene,
            &self.view,
            &self.layers,
            &options,
            &mut |done, _| steps.partial(done),
        );
        steps.done += self.rows();
        images
    }
}

/// Runs the sweep on `doc` with `photo`; `progress(done, total)` is called as the work goes on
/// (one unit per reference row traced and per frame rendered).
pub fn sweep(
    doc: &Facade,
    photo: &PhotoImage,
    opts: &AccuracyOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> RenderResult<AccuracyReport> {
    let ctx = RenderContext::new(&ContextOptions {
        backend: opts.backend,
        prefer_software: false,
    })?;
    let (ao, shadow) = (ao_cases(), shadow_cases());
    let (mut gpu, truth) = prepare(&ctx, doc, photo, opts)?;
    let frames_per_case = opts.frames.clamp(1, 100) as usize + 1;
    let mut steps = Steps {
        done: 0,
        total: (RADII_M.len() + 1) * truth.rows() + (ao.len() + shadow.len()) * frames_per_case + 1,
        progress,
    };
    (steps.progress)(0, steps.total);
    let references: Vec<ReferenceImages> = RADII_M
        .iter()
        .map(|&r| truth.trace(r, 1, &mut steps))
        .collect();
    let second = truth.trace(RADII_M[MEDIUM_RADIUS], 2, &mut steps);
    let reference_noise = ao_error(&second.ao, &references[MEDIUM_RADIUS].ao).0 / 2f64.sqrt();
    let (mut rows, ao_gpu) = ao_rows(&mut gpu, &ao, &references, opts.frames, &mut steps)?;
    let ao_gpu = ao_gpu.ok_or(RenderError::Missing(
        "ambient occlusion of the medium preset",
    ))?;
    let shadow_reference = &references[MEDIUM_RADIUS].shadow;
    let (shadow_rows, shadow_pixels) = shadow_rows(
        &mut gpu,
        &truth,
        &shadow,
        shadow_reference,
        opts.frames,
        &mut steps,
    )?;
    rows.extend(shadow_rows);
    let ao_reference = references
        .into_iter()
        .nth(MEDIUM_RADIUS)
        .map(|r| r.ao)
        .unwrap_or_default();
    Ok(AccuracyReport {
        rows,
        reference_noise,
        shadow_pixels,
        size: opts.size,
        adapter: ctx.describe(),
        ao_gpu,
        ao_reference,
    })
}

impl Gpu<'_> {
    /// Renders `settings` once to warm up and then `frames` times; returns the median time of
    /// `passes` over the timed frames. `fresh_shadow` renders the shadow map in every frame.
    fn timed(
        &mut self,
        settings: &RenderSettings,
        frames: u32,
        fresh_shadow: bool,
        passes: &[PassKind],
        steps: &mut Steps<'_>,
    ) -> RenderResult<f64> {
        self.frame_with(settings, fresh_shadow)?;
        steps.step();
        let mut times = Vec::new();
        for _ in 0..frames.clamp(1, 100) {
            times.push(ms(&self.frame_with(settings, fresh_shadow)?, passes));
            steps.step();
        }
        times.sort_by(f64::total_cmp);
        let mid = times.len() / 2;
        Ok(if times.len() % 2 == 1 {
            times[mid]
        } else {
            (times[mid - 1] + times[mid]) / 2.0
        })
    }
}

/// Uploads the scene and renders a `MEDIUM` frame for the reference's view and data layers.
fn prepare<'a>(
    ctx: &'a RenderContext,
    doc: &Facade,
    photo: &PhotoImage,
    opts: &AccuracyOptions,
) -> RenderResult<(Gpu<'a>, Truth)> {
    let scene = Scene::from_facade(doc);
    let light_dir = doc.light().direction().unwrap_or(DVec3::NEG_Y);
    let sky = SkyCube::procedural(-light_dir.as_vec3());
    let renderer = Renderer::new(ctx)?;
    let gpu_scene = renderer.upload(ctx, &scene, photo, &sky)?;
    let mut camera = doc.camera().clone();
    if let Some(yaw) = opts.yaw_deg {
        camera.yaw_deg = yaw;
    }
    let mut gpu = Gpu {
        ctx,
        renderer,
        scene: gpu_scene,
        camera,
        light: doc.light().clone(),
        size: opts.size,
    };
    gpu.frame(&RenderSettings::MEDIUM)?;
    let layers = gpu
        .renderer
        .read_layers(ctx)?
        .ok_or(RenderError::Missing("data layers"))?;
    let view = *gpu
        .renderer
        .last_view()
        .ok_or(RenderError::Missing("view"))?;
    let truth = Truth {
        scene: ReferenceScene::new(&scene),
        view,
        layers,
        light_dir,
        rays: opts.rays,
    };
    Ok((gpu, truth))
}

/// Sum of the times of `passes` in a frame.
fn ms(stats: &FrameStats, passes: &[PassKind]) -> f64 {
    stats
        .passes
        .iter()
        .filter(|p| passes.contains(&p.pass))
        .map(|p| p.ms)
        .sum()
}

/// The AO rows, and the AO of the frame at the `MEDIUM` preset (one of the cases).
fn ao_rows(
    gpu: &mut Gpu<'_>,
    cases: &[Case],
    references: &[ReferenceImages],
    frames: u32,
    steps: &mut Steps<'_>,
) -> RenderResult<(Vec<AccuracyRow>, Option<Vec<f32>>)> {
    let mut rows = Vec::with_capacity(cases.len());
    let mut medium_ao = None;
    for case in cases {
        let ms = gpu.timed(
            &case.settings,
            frames,
            false,
            // The blur runs inside the compose pass.
            &[PassKind::SSAO, PassKind::BLUR, PassKind::COMPOSE],
            steps,
        )?;
        let ao = gpu
            .renderer
            .read_ao(gpu.ctx)?
            .ok_or(RenderError::Missing("ambient occlusion"))?;
        let (rmse, p95) = ao_error(&ao, &references[case.radius].ao);
        rows.push(AccuracyRow {
            knob: case.knob.to_owned(),
            setting: case.setting.clone(),
            metric: "ao_rmse",
            error: rmse,
            p95: Some(p95),
            mean_abs: mean_abs_error(&ao, &references[case.radius].ao),
            ms,
            occluded: Some(facade_render::reference::occluded_ao(
                &ao,
                &references[case.radius].ao,
            )),
            overlap: None,
        });
        if medium_ao.is_none() && case.settings == RenderSettings::MEDIUM {
            medium_ao = Some(ao);
        }
    }
    Ok((rows, medium_ao))
}

fn shadow_rows(
    gpu: &mut Gpu<'_>,
    truth: &Truth,
    cases: &[Case],
    reference: &[f32],
    frames: u32,
    steps: &mut Steps<'_>,
) -> RenderResult<(Vec<AccuracyRow>, (usize, usize))> {
    let unlit = |s: &RenderSettings| {
        let mut s = s.clone();
        (s.ssao.enabled, s.reflections) = (false, false);
        s
    };
    gpu.light.ambient = 0.0;
    let mut flat = unlit(&RenderSettings::MEDIUM);
    flat.shadows.enabled = false;
    gpu.frame(&flat)?;
    steps.step();
    let unshadowed = gpu.linear()?;
    let mut rows = Vec::with_capacity(cases.len());
    let mut medium_pixels = (0, 0);
    for case in cases {
        let ms = gpu.timed(
            &unlit(&case.settings),
            frames,
            true,
            &[PassKind::SHADOW, PassKind::GBUFFER],
            steps,
        )?;
        let shadowed = gpu.linear()?;
        let factor: Vec<f32> = shadowed
            .iter()
            .zip(&unshadowed)
            .zip(reference)
            .map(|((a, b), r)| {
                if *b > 0.02 && r.is_finite() {
                    a / b
                } else {
                    f32::NAN
                }
            })
            .collect();
        let texel_m = gpu
            .renderer
            .last_light_projection()
            .ok_or(RenderError::Missing("light projection"))?
            .texel_m(gpu.renderer.last_shadow_map_px());
        let band = edge_band_px(truth, texel_m);
        let (mismatch, compared, dark) = shadow_mismatch(&factor, reference, gpu.size.0, &band);
        if case.settings == RenderSettings::MEDIUM {
            medium_pixels = (compared, dark);
        }
        rows.push(AccuracyRow {
            knob: case.knob.to_owned(),
            setting: case.setting.clone(),
            metric: "shadow_mismatch",
            error: mismatch,
            p95: None,
            mean_abs: mean_abs_error(&factor, reference),
            ms,
            occluded: None,
            overlap: Some(facade_render::reference::shadow_overlap(&factor, reference)),
        });
    }
    Ok((rows, medium_pixels))
}

/// Mean of |a - b| over the pixels where both are finite (0 when there are none); `a` is
/// clamped to 0..=1 first (a shadow factor can exceed 1 by rounding).
fn mean_abs_error(a: &[f32], b: &[f32]) -> f64 {
    let (sum, n) = a
        .iter()
        .zip(b)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .fold((0.0, 0usize), |(s, n), (a, b)| {
            (s + f64::from((a.clamp(0.0, 1.0) - b).abs()), n + 1)
        });
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// Per pixel, the width in pixels of two shadow-map texels on that pixel's surface, 1..=16:
/// the band around the reference's shadow edges that is not compared.
fn edge_band_px(truth: &Truth, texel_m: f64) -> Vec<u32> {
    let h = f64::from(truth.layers.height_px);
    let tan = (truth.view.fov_y_rad / 2.0).tan();
    truth
        .layers
        .normal_depth
        .iter()
        .map(|v| {
            let footprint_m = f64::from(v[3]) * 2.0 * tan / h;
            let facing = f64::from(v[2]).abs().max(0.25);
            ((2.0 * texel_m / (footprint_m * facing).max(1e-9)).ceil() as u32).clamp(1, 16)
        })
        .collect()
}

#[cfg(test)]
mod tests;
