//! Frame times of a demo-like scene: a 1024x768 synthetic facade, five floors of six recessed
//! glass windows, rendered at 1280x720 (or `FRAME_SIZE=WxH`) for `FRAMES` frames (default 15)
//! while the camera orbits, then `FRAMES` more while the light moves (so the shadow map, reused
//! during the orbit, is re-rendered each frame). Prints the median time per pass and writes the
//! last orbit frame to `frame_times.png` in the current folder.
//!
//! `PRESET=low|medium|high|reference` picks the settings (default: the document's), `SHADOWS=0`
//! and `AO=0` turn shadows and ambient occlusion off, `BLUR=0` the AO's blur, `AO_HALF=1` (or
//! `0`) computes the AO at half (or full) resolution. Each frame is also rendered with shadows and AO off, interleaved,
//! and the ratio of the two medians is printed (the target: at most 2).
//!
//! `frame_times --json` measures instead what an editor's frame costs after each kind of edit,
//! through the live scene (facade_render::live, which uploads only the parts whose revision
//! moved): one JSON line per case, `{"case", "ms", "passes", "uploads"}`, the median over
//! `FRAMES` frames of the whole update (uploads, frame, waiting for the GPU), for the cases
//! nothing_changed, camera_move, depth_step (the windows' depth), ao_radius_step and
//! light_move (the sun's azimuth).
//!
//! `WGPU_BACKEND=vulkan cargo run -p facade-render --example frame_times` (the dev profile optimises
//! dependencies; the time is spent in the driver)

use std::collections::BTreeMap;
use std::io::Write;

use facade_render::{
    Backend, ContextOptions, FrameInput, PassKind, PhotoImage, RenderContext, Renderer, Scene,
    SkyCube,
};

mod demo;

use demo::{document, photo};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let frames: usize = std::env::var("FRAMES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(15);
    let (width, height) = std::env::var("FRAME_SIZE")
        .ok()
        .and_then(|s| {
            s.split_once('x')
                .map(|(a, b)| (a.parse().ok(), b.parse().ok()))
        })
        .and_then(|(a, b)| Some((a?, b?)))
        .unwrap_or((1280, 720));
    let ctx = RenderContext::new(&ContextOptions {
        backend: Backend::Auto,
        prefer_software: false,
    })?;
    if std::env::args().any(|a| a == "--json") {
        return edit_cases(&ctx, frames.max(3), (width, height));
    }
    let doc = document();
    let scene = Scene::from_facade(&doc);
    let sky = SkyCube::procedural(-doc.light().direction().unwrap_or_default().as_vec3());
    let mut renderer = Renderer::new(&ctx)?;
    let gpu = renderer.upload(&ctx, &scene, &PhotoImage::from_rgba(photo()), &sky)?;
    let mut camera = doc.camera().clone();
    let mut settings = match std::env::var("PRESET").ok() {
        Some(name) => facade_core::RenderSettings::PRESETS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, s)| s.clone())
            .ok_or(format!(
                "PRESET={name}: expected low, medium, high or reference"
            ))?,
        None => doc.render_settings().clone(),
    };
    let off = |var: &str| std::env::var(var).is_ok_and(|v| v == "0");
    settings.shadows.enabled &= !off("SHADOWS");
    settings.ssao.enabled &= !off("AO");
    settings.ssao.blur &= !off("BLUR");
    if let Ok(v) = std::env::var("AO_HALF") {
        settings.ssao.half_resolution = v == "1";
    }
    // The baseline of the same run: the same frames with shadows and AO off, interleaved.
    let mut baseline = settings.clone();
    (baseline.shadows.enabled, baseline.ssao.enabled) = (false, false);
    // Per pass: its times in the measured frames (column 0) and in the baseline's (column 1).
    let mut per_pass: BTreeMap<PassKind, [Vec<f64>; 2]> = BTreeMap::new();
    let (mut walls, mut base_walls, mut timing) = (Vec::new(), Vec::new(), None);
    for i in 0..frames {
        camera.yaw_deg = -30.0 + 4.0 * i as f64;
        for (s, walls, column) in [(&baseline, &mut base_walls, 1), (&settings, &mut walls, 0)] {
            let input = FrameInput {
                camera: &camera,
                light: doc.light(),
                settings: s,
                width_px: width,
                height_px: height,
                layers: false,
            };
            let stats = renderer.render(&ctx, &gpu, &input)?;
            if i > 0 {
                // The first frame includes pipeline and driver warm-up.
                for p in &stats.passes {
                    per_pass.entry(p.pass).or_default()[column].push(p.ms);
                }
                walls.push(stats.wall_ms);
            }
            timing = Some(stats.timing);
        }
    }
    renderer.read_output(&ctx)?.save("frame_times.png")?;
    let mut light = doc.light().clone();
    let mut shadow_times = Vec::new();
    for i in 0..frames {
        light.position_m.x += 0.01 * (i + 1) as f64;
        let input = FrameInput {
            camera: &camera,
            light: &light,
            settings: &settings,
            width_px: width,
            height_px: height,
            layers: false,
        };
        let stats = renderer.render(&ctx, &gpu, &input)?;
        shadow_times.extend(
            stats
                .passes
                .iter()
                .filter(|p| p.pass == PassKind::SHADOW)
                .map(|p| p.ms),
        );
    }
    let mut out = std::io::stdout().lock();
    writeln!(out, "adapter: {}", ctx.describe())?;
    writeln!(
        out,
        "{width}x{height}, {} leaves, {} frames measured, timing {timing:?}",
        scene.leaves.len(),
        walls.len()
    )?;
    writeln!(out, "  pass       median ms    shadows and AO off")?;
    for (pass, [times, base_times]) in per_pass {
        let base = match base_times.is_empty() {
            true => "-".to_string(),
            false => format!("{:.2}", median(base_times)),
        };
        writeln!(
            out,
            "  {:<10} {:9.2}    {base:>9}",
            pass.label(),
            median(times)
        )?;
    }
    writeln!(
        out,
        "  shadow map {} px (the last frame's)",
        renderer.last_shadow_map_px()
    )?;
    let (wall, base) = (median(walls), median(base_walls));
    writeln!(out, "  {:<10} median {wall:8.2} ms", "frame wall")?;
    writeln!(
        out,
        "  the same frames with shadows and AO off: median {base:8.2} ms; ratio {:.2}",
        wall / base.max(1e-9)
    )?;
    if !shadow_times.is_empty() {
        writeln!(
            out,
            "  shadow map re-rendered while the light moves: median {:8.2} ms ({} frames)",
            median(shadow_times.clone()),
            shadow_times.len()
        )?;
    }
    Ok(())
}

/// A case's frame times, and the passes and uploads of its last frame.
type CaseResult = (Vec<f64>, Vec<PassKind>, Vec<facade_render::Upload>);

/// The `--json` cases: the frame after each kind of edit, through the live scene.
fn edit_cases(
    ctx: &RenderContext,
    frames: usize,
    (width, height): (u32, u32),
) -> Result<(), Box<dyn std::error::Error>> {
    use facade_core::{Edit, EditSession};
    use facade_render::{LiveRequest, LiveScene};
    let mut session = EditSession::new(document());
    let photo = photo();
    let windows = session.doc().glass_leaves();
    let mut renderer = Renderer::new(ctx)?;
    let mut live = LiveScene::default();
    let mut camera = session.doc().camera().clone();
    let mut frame = |s: &EditSession, camera: &facade_core::OrbitCamera| {
        let doc = s.doc();
        let t0 = std::time::Instant::now();
        let out = live.frame(
            ctx,
            &mut renderer,
            &LiveRequest {
                revisions: s.revisions(),
                shown: 0,
                light: doc.light(),
                settings: doc.render_settings(),
                camera,
                width_px: width,
                height_px: height,
                scene: &|| Scene::from_facade_with(doc, doc.render_settings()),
                photo: &|| Ok(PhotoImage::from_rgba(photo.clone())),
            },
        );
        out.map(|f| (t0.elapsed().as_secs_f64() * 1e3, f))
    };
    // Warm-up: the first upload and frame, and one frame of each kind of work.
    frame(&session, &camera)?;
    let mut out = std::io::stdout().lock();
    let cases = [
        "nothing_changed",
        "camera_move",
        "depth_step",
        "ao_radius_step",
        "light_move",
    ];
    // The cases interleave, one frame of each per round, so drift in the machine's speed
    // touches them alike; the first round may still warm pipelines up and is left out.
    let mut results: BTreeMap<&str, CaseResult> = BTreeMap::new();
    for i in 0..=frames {
        let step = if i % 2 == 0 { 1.0 } else { -1.0 };
        for case in cases {
            match case {
                "camera_move" => camera.yaw_deg += step,
                "depth_step" => session.apply(&Edit::SetDepth {
                    shapes: windows.clone(),
                    depth_m: if i % 2 == 0 { -0.26 } else { -0.25 },
                })?,
                "ao_radius_step" => {
                    let mut r = session.doc().render_settings().clone();
                    r.ssao.radius_m += 0.01 * step;
                    session.apply(&Edit::SetRenderSettings(r))?;
                }
                "light_move" => {
                    let light = session.doc().light();
                    let (az, el) = light.sun_angles_deg();
                    let moved = light.with_sun_angles_deg((az + step, el));
                    session.apply(&Edit::SetLight(moved))?;
                }
                _ => {}
            }
            let (ms, f) = frame(&session, &camera)?;
            if i > 0 {
                let r = results.entry(case).or_default();
                r.0.push(ms);
                r.1 = f.stats.map(|s| s.ran()).unwrap_or_default();
                r.2 = f.uploaded;
            }
        }
    }
    let mut medians = BTreeMap::new();
    for case in cases {
        let (times, passes, uploads) = results.remove(case).unwrap_or_default();
        let ms = median(times);
        medians.insert(case, ms);
        let line = serde_json::json!({
            "case": case,
            "ms": (ms * 1e3).round() / 1e3,
            "passes": passes.iter().map(|p| p.label()).collect::<Vec<_>>(),
            "uploads": uploads.iter().map(|u| u.label()).collect::<Vec<_>>(),
        });
        writeln!(out, "{line}")?;
    }
    eprintln!(
        "{width}x{height} on {}: depth step / camera move = {:.2} (target at most 1.3)",
        ctx.describe(),
        medians["depth_step"] / medians["camera_move"].max(1e-9)
    );
    Ok(())
}
