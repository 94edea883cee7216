//! The accuracy/cost sweep of the lighting passes (`facade bench accuracy`): each quality knob is
//! varied on its own around the [`RenderSettings::MEDIUM`] preset, and every frame is compared
//! with the ray-traced CPU reference of [`crate::reference`] at the same camera and resolution.
//!
//! * AO knobs (SSAO samples, radius, blur): RMSE and 95th percentile of the absolute AO error on
//!   receiving pixels (`ao_rmse`); time of the SSAO and blur passes.
//! * Shadow knobs (map size, PCF kernel): share of receiving pixels whose shadow disagrees with
//!   the reference outside a band of two shadow-map texels around the reference's shadow edges
//!   (`shadow_mismatch`); time of the shadow and G-buffer passes. The GPU's shadow factor is the
//!   ratio of a frame with shadows to one without, both with no ambient light, AO or reflections.
//!
//! [`to_markdown`], [`to_csv`] and [`plot_png`] turn the rows into a table, a CSV file and a plot
//! of error against time per frame.

mod plot;
mod report;

use facade_core::{DirectionalLight, Facade, OrbitCamera, RenderSettings};
use glam::DVec3;

use crate::camera::ViewProjection;
use crate::reference::{ReferenceImages, ReferenceScene, TraceOptions, shadow_mismatch, trace};
use crate::{
    Backend, ContextOptions, FrameInput, FrameStats, GpuScene, Layers, PassKind, PhotoImage,
    RenderContext, RenderError, RenderResult, Renderer, Scene, SkyCube,
};

pub use plot::{PLOT_COLOURS, plot_legend, plot_png};
pub use report::{to_csv, to_markdown};

/// What [`sweep`] renders.
#[derive(Clone, Debug)]
pub struct AccuracyOptions {
    /// Frame size in pixels, width and height, each 1..= the device's texture limit. Default
    /// 160x90 (the reference costs `rays` rays per pixel per SSAO radius).
    pub size: (u32, u32),
    /// Reference AO rays per pixel, 1..=4096. Default 128.
    pub rays: u32,
    /// Camera yaw in degrees instead of the document's; `None` (the default) keeps the document's
    /// camera.
    pub yaw_deg: Option<f64>,
    /// Graphics backend. Default [`Backend::Auto`].
    pub backend: Backend,
}

impl Default for AccuracyOptions {
    fn default() -> Self {
        Self {
            size: (160, 90),
            rays: 128,
            yaw_deg: None,
            backend: Backend::Auto,
        }
    }
}

/// One setting of one knob and how far its frame is from the reference.
#[derive(Clone, Debug, PartialEq)]
pub struct AccuracyRow {
    /// The knob varied: `ssao_samples`, `ssao_radius_m`, `ssao_blur`, `shadow_map_px` or
    /// `pcf_kernel`.
    pub knob: String,
    /// Its value in this row (the other knobs keep their `MEDIUM` values).
    pub setting: String,
    /// `"ao_rmse"` or `"shadow_mismatch"`.
    pub metric: &'static str,
    /// The metric, 0..=1 (0 is the reference).
    pub error: f64,
    /// 95th percentile of the absolute AO error (AO rows only), 0..=1.
    pub p95: Option<f64>,
    /// Time of the passes the knob affects in this frame, milliseconds.
    pub ms: f64,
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
    samples.into_iter().chain(radii).chain(blur).collect()
}

fn shadow_cases() -> Vec<Case> {
    let sizes = [512, 1024, 2048, 4096].map(|n| {
        case("shadow_map_px", n.to_string(), MEDIUM_RADIUS, |s| {
            s.shadows.map_size_px = n;
        })
    });
    let kernels = [1, 3, 5, 9].map(|k| {
        case("pcf_kernel", k.to_string(), MEDIUM_RADIUS, |s| {
            s.shadows.pcf_kernel = k
        })
    });
    sizes.into_iter().chain(kernels).collect()
}

/// Counts finished steps (reference traces and frames) for the caller's progress display.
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
    fn trace(&self, radius_m: f64) -> ReferenceImages {
        let options = TraceOptions {
            light_dir: self.light_dir,
            radius_m,
            strength: 1.0,
            ao_rays: self.rays,
        };
        trace(&self.scene, &self.view, &self.layers, &options)
    }
}

/// Runs the sweep on `doc` with `photo`; `progress(done, total)` is called after each reference
/// trace and each frame. Rows come in knob order: AO knobs, then shadow knobs.
pub fn sweep(
    doc: &Facade,
    photo: &PhotoImage,
    opts: &AccuracyOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> RenderResult<Vec<AccuracyRow>> {
    let ctx = RenderContext::new(&ContextOptions {
        backend: opts.backend,
        prefer_software: false,
    })?;
    let (ao, shadow) = (ao_cases(), shadow_cases());
    let mut steps = Steps {
        done: 0,
        total: RADII_M.len() + ao.len() + shadow.len(),
        progress,
    };
    (steps.progress)(0, steps.total);
    let (mut gpu, truth) = prepare(&ctx, doc, photo, opts)?;
    let references: Vec<ReferenceImages> = RADII_M
        .iter()
        .map(|&r| {
            let reference = truth.trace(r);
            steps.step();
            reference
        })
        .collect();
    let mut rows = ao_rows(&mut gpu, &ao, &references, &mut steps)?;
    let shadow_reference = &references[MEDIUM_RADIUS].shadow;
    rows.extend(shadow_rows(
        &mut gpu,
        &truth,
        &shadow,
        shadow_reference,
        &mut steps,
    )?);
    Ok(rows)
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

fn ao_rows(
    gpu: &mut Gpu<'_>,
    cases: &[Case],
    references: &[ReferenceImages],
    steps: &mut Steps<'_>,
) -> RenderResult<Vec<AccuracyRow>> {
    let mut rows = Vec::with_capacity(cases.len());
    for case in cases {
        let stats = gpu.frame(&case.settings)?;
        let ao = gpu
            .renderer
            .read_ao(gpu.ctx)?
            .ok_or(RenderError::Missing("ambient occlusion"))?;
        let (rmse, p95) = crate::reference::ao_error(&ao, &references[case.radius].ao);
        rows.push(AccuracyRow {
            knob: case.knob.to_owned(),
            setting: case.setting.clone(),
            metric: "ao_rmse",
            error: rmse,
            p95: Some(p95),
            ms: ms(&stats, &[PassKind::Ssao, PassKind::Blur]),
        });
        steps.step();
    }
    Ok(rows)
}

fn shadow_rows(
    gpu: &mut Gpu<'_>,
    truth: &Truth,
    cases: &[Case],
    reference: &[f32],
    steps: &mut Steps<'_>,
) -> RenderResult<Vec<AccuracyRow>> {
    let unlit = |s: &RenderSettings| {
        let mut s = s.clone();
        (s.ssao.enabled, s.reflections) = (false, false);
        s
    };
    gpu.light.ambient = 0.0;
    let mut flat = unlit(&RenderSettings::MEDIUM);
    flat.shadows.enabled = false;
    gpu.frame(&flat)?;
    let unshadowed = gpu.linear()?;
    let mut rows = Vec::with_capacity(cases.len());
    for case in cases {
        let stats = gpu.frame(&unlit(&case.settings))?;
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
            .texel_m(case.settings.shadows.map_size_px);
        let band = edge_band_px(truth, texel_m);
        let (mismatch, _, _) = shadow_mismatch(&factor, reference, gpu.size.0, &band);
        rows.push(AccuracyRow {
            knob: case.knob.to_owned(),
            setting: case.setting.clone(),
            metric: "shadow_mismatch",
            error: mismatch,
            p95: None,
            ms: ms(&stats, &[PassKind::Shadow, PassKind::GBuffer]),
        });
        steps.step();
    }
    Ok(rows)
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
