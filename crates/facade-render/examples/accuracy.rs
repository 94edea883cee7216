//! Accuracy against cost of the lighting passes on the demo-like scene (see `demo/mod.rs`),
//! against the ray-traced CPU reference of `facade_render::reference`, at `SIZE=WxH` (default
//! 160x90) with `RAYS` AO rays per pixel (default 128). Prints a Markdown table:
//!
//! * AO rows (SSAO samples, radius, blur): AO RMSE and 95th percentile of the absolute error on
//!   receiving pixels; time of the SSAO and blur passes.
//! * Shadow rows (map size, PCF kernel): share of receiving pixels whose shadow disagrees with
//!   the reference outside a band of two shadow-map texels around the reference's shadow
//!   edges; time of the shadow and G-buffer passes. The GPU's shadow factor is the ratio of a
//!   frame with shadows to one without, both with no ambient light, AO or reflections.
//!
//! `DUMP=1` writes the GPU's and the reference's shadow factors of each shadow row to
//! `shadow_gpu.png` and `shadow_reference.png` (grey where not compared). `YAW` sets the camera's yaw in degrees (default -30; 60 shows the facade's shadow on the
//! ground).
//!
//! `WGPU_BACKEND=vulkan cargo run -p facade-render --example accuracy`

use facade_core::{OrbitCamera, RenderSettings};
use facade_render::reference::{ReferenceScene, TraceOptions, ao_error, shadow_mismatch, trace};
use facade_render::{
    Backend, ContextOptions, FrameInput, FrameStats, GpuScene, PassKind, PhotoImage, RenderContext,
    Renderer, Scene, SkyCube,
};

use std::io::Write;

mod demo;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

struct Run<'a> {
    ctx: &'a RenderContext,
    renderer: Renderer,
    gpu: GpuScene,
    camera: OrbitCamera,
    light: facade_core::DirectionalLight,
    size: (u32, u32),
}

impl Run<'_> {
    fn frame(&mut self, settings: &RenderSettings) -> Res<FrameStats> {
        let input = FrameInput {
            camera: &self.camera,
            light: &self.light,
            settings,
            width_px: self.size.0,
            height_px: self.size.1,
            layers: true,
        };
        Ok(self.renderer.render(self.ctx, &self.gpu, &input)?)
    }

    /// Linear luminance-ish value (mean of linear RGB) per pixel.
    fn linear(&self) -> Res<Vec<f32>> {
        let lin = |c: u8| ((f32::from(c) / 255.0 + 0.055) / 1.055).powf(2.4);
        let image = self.renderer.read_output(self.ctx)?;
        Ok(image
            .pixels()
            .map(|p| (lin(p.0[0]) + lin(p.0[1]) + lin(p.0[2])) / 3.0)
            .collect())
    }
}

fn ms(stats: &FrameStats, passes: &[PassKind]) -> f64 {
    stats
        .passes
        .iter()
        .filter(|p| passes.contains(&p.pass))
        .map(|p| p.ms)
        .sum()
}

fn main() -> Res<()> {
    let size = std::env::var("SIZE")
        .ok()
        .and_then(|s| {
            let (a, b) = s.split_once('x')?;
            Some((a.parse().ok()?, b.parse().ok()?))
        })
        .unwrap_or((160, 90));
    let rays: u32 = std::env::var("RAYS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(128);
    let ctx = RenderContext::new(&ContextOptions {
        backend: Backend::Auto,
        prefer_software: false,
    })?;
    let doc = demo::document();
    let scene = Scene::from_facade(&doc);
    let sky = SkyCube::procedural(glam::Vec3::Y);
    let renderer = Renderer::new(&ctx)?;
    let gpu = renderer.upload(&ctx, &scene, &PhotoImage::from_rgba(demo::photo()), &sky)?;
    let mut camera = doc.camera().clone();
    camera.yaw_deg = std::env::var("YAW")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(-30.0);
    camera.pitch_deg = 15.0;
    let mut run = Run {
        ctx: &ctx,
        renderer,
        gpu,
        camera,
        light: doc.light().clone(),
        size,
    };
    let base = RenderSettings::default();
    run.frame(&base)?;
    let layers = run.renderer.read_layers(&ctx)?.ok_or("no layers")?;
    let view = *run.renderer.last_view().ok_or("no view")?;
    let reference_scene = ReferenceScene::new(&scene);
    let light_dir = run.light.direction().unwrap_or(glam::DVec3::NEG_Y);
    let mut out = std::io::stdout();
    writeln!(
        out,
        "adapter: {}; {}x{}, {rays} AO rays per pixel",
        ctx.describe(),
        size.0,
        size.1
    )?;
    writeln!(
        out,
        "\n| knob | value | AO RMSE | AO p95 | shadow mismatch | ms |\n|---|---|---|---|---|---|"
    )?;
    for radius_m in [0.25, 0.5, 1.0] {
        let t0 = std::time::Instant::now();
        let options = TraceOptions {
            light_dir,
            radius_m,
            strength: 1.0,
            ao_rays: rays,
        };
        let reference = trace(&reference_scene, &view, &layers, &options);
        writeln!(
            std::io::stderr(),
            "reference, radius {radius_m} m: {:.1} s",
            t0.elapsed().as_secs_f64()
        )?;
        for (samples, blur) in [
            (4, true),
            (8, true),
            (16, true),
            (32, true),
            (64, true),
            (16, false),
            (64, false),
        ] {
            let mut s = base.clone();
            (s.ssao.samples, s.ssao.radius_m, s.ssao.blur) = (samples, radius_m, blur);
            let stats = run.frame(&s)?;
            let ao = run.renderer.read_ao(&ctx)?.ok_or("no AO")?;
            let (rmse, p95) = ao_error(&ao, &reference.ao);
            let knob = format!(
                "SSAO {samples} samples, radius {radius_m} m, blur {}",
                if blur { "on" } else { "off" }
            );
            let t = ms(&stats, &[PassKind::Ssao, PassKind::Blur]);
            writeln!(out, "| ao | {knob} | {rmse:.3} | {p95:.3} | | {t:.2} |")?;
        }
    }
    shadow_rows(&mut run, &base, &view, &layers, &reference_scene, light_dir)
}

fn shadow_rows(
    run: &mut Run<'_>,
    base: &RenderSettings,
    view: &facade_render::camera::ViewProjection,
    layers: &facade_render::Layers,
    reference_scene: &ReferenceScene,
    light_dir: glam::DVec3,
) -> Res<()> {
    let options = TraceOptions {
        light_dir,
        radius_m: 0.5,
        strength: 1.0,
        ao_rays: 1,
    };
    let reference = trace(reference_scene, view, layers, &options);
    let mut out = std::io::stdout();
    let mut flat = base.clone();
    (flat.ssao.enabled, flat.reflections, flat.shadows.enabled) = (false, false, false);
    run.light.ambient = 0.0;
    run.frame(&flat)?;
    let unshadowed = run.linear()?;
    let h = f64::from(run.size.1);
    for map_size_px in [512, 1024, 2048, 4096] {
        for pcf_kernel in [1, 3, 5, 9] {
            let mut s = flat.clone();
            s.shadows.enabled = true;
            (s.shadows.map_size_px, s.shadows.pcf_kernel) = (map_size_px, pcf_kernel);
            let stats = run.frame(&s)?;
            let shadowed = run.linear()?;
            let gpu: Vec<f32> = shadowed
                .iter()
                .zip(&unshadowed)
                .zip(&reference.shadow)
                .map(|((a, b), r)| {
                    if *b > 0.02 && r.is_finite() {
                        a / b
                    } else {
                        f32::NAN
                    }
                })
                .collect();
            let texel_m = run
                .renderer
                .last_light_projection()
                .ok_or("no light")?
                .texel_m(map_size_px);
            let band: Vec<u32> = layers
                .normal_depth
                .iter()
                .map(|v| {
                    let footprint_m = f64::from(v[3]) * 2.0 * (view.fov_y_rad / 2.0).tan() / h;
                    let facing = f64::from(v[2]).abs().max(0.25);
                    ((2.0 * texel_m / (footprint_m * facing).max(1e-9)).ceil() as u32).clamp(1, 16)
                })
                .collect();
            if std::env::var_os("DUMP").is_some() {
                let gray = |v: &[f32]| {
                    let px = v
                        .iter()
                        .map(|x| {
                            if x.is_finite() {
                                (x.clamp(0.0, 1.0) * 255.0) as u8
                            } else {
                                128
                            }
                        })
                        .collect();
                    image::GrayImage::from_raw(run.size.0, run.size.1, px).ok_or("size")
                };
                gray(&gpu)?.save("shadow_gpu.png")?;
                gray(&reference.shadow)?.save("shadow_reference.png")?;
            }
            let (mismatch, compared, dark) =
                shadow_mismatch(&gpu, &reference.shadow, run.size.0, &band);
            let t = ms(&stats, &[PassKind::Shadow, PassKind::GBuffer]);
            let knob = format!("shadow map {map_size_px} px, PCF {pcf_kernel}");
            writeln!(
                out,
                "| shadow | {knob} | | | {:.2} % of {compared} px ({dark} in shadow) | {t:.2} |",
                mismatch * 100.0
            )?;
        }
    }
    Ok(())
}
