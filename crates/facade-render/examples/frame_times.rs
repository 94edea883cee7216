//! Frame times of a demo-like scene: a 1024x768 synthetic facade, five floors of six recessed
//! glass windows, rendered at 1280x720 (or `FRAME_SIZE=WxH`) for `FRAMES` frames (default 15)
//! while the camera orbits. Prints the median time per pass and writes the last frame to
//! `frame_times.png` in the current folder.
//!
//! `WGPU_BACKEND=vulkan cargo run -p facade-render --example frame_times` (the dev profile optimises
//! dependencies; the time is spent in the driver)

use std::collections::BTreeMap;
use std::io::Write;

use facade_core::{Axis, Facade, Material, PhotoRef};
use facade_render::{
    Backend, ContextOptions, FrameInput, PassKind, PhotoImage, RenderContext, Renderer, Scene,
    SkyCube,
};
use image::{Rgba, RgbaImage};

const W: u32 = 1024;
const H: u32 = 768;
const FLOORS: u32 = 5;
const COLUMNS: u32 = 6;

fn photo() -> RgbaImage {
    let (fh, cw) = (H / FLOORS, W / COLUMNS);
    RgbaImage::from_fn(W, H, |x, y| {
        let (fx, fy) = (x % cw, y % fh);
        let window = (cw / 4..cw * 3 / 4).contains(&fx) && (fh / 4..fh * 3 / 4).contains(&fy);
        if window {
            Rgba([50, 60, 80, 255])
        } else if y % 12 == 0 || (x + 12 * ((y / 12) % 2)) % 24 == 0 {
            Rgba([120, 105, 95, 255])
        } else {
            Rgba([180, 100, 75, 255])
        }
    })
}

fn document() -> Facade {
    let hash = format!("sha256:{}", "0".repeat(64));
    let photo = PhotoRef {
        path: "demo.png".into(),
        width_px: W,
        height_px: H,
        content_hash: hash,
    };
    let mut doc = Facade::new(photo, 0.015).expect("document");
    let (fh, cw) = (f64::from(H / FLOORS), f64::from(W / COLUMNS));
    let root = doc.tree().root();
    let floors = doc.split(
        root,
        Axis::Y,
        &(1..FLOORS).map(|i| f64::from(i) * fh).collect::<Vec<_>>(),
    );
    let mut windows = Vec::new();
    for floor in floors.expect("floors") {
        let top = doc.tree().get(floor).expect("floor").rect.y0;
        let bands = doc
            .split(floor, Axis::Y, &[top + fh / 4.0, top + fh * 3.0 / 4.0])
            .expect("bands");
        let xs: Vec<f64> = (0..COLUMNS)
            .flat_map(|c| {
                [
                    f64::from(c) * cw + cw / 4.0,
                    f64::from(c) * cw + cw * 3.0 / 4.0,
                ]
            })
            .collect();
        let cells = doc.split(bands[1], Axis::X, &xs).expect("cells");
        windows.extend(cells.iter().skip(1).step_by(2).copied());
    }
    doc.set_depth(&windows, -0.25).expect("depth");
    doc.set_material(&windows, Material::GLASS).expect("glass");
    doc
}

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
    let doc = document();
    let scene = Scene::from_facade(&doc);
    let sky = SkyCube::procedural(-doc.light().direction().unwrap_or_default().as_vec3());
    let mut renderer = Renderer::new(&ctx)?;
    let gpu = renderer.upload(&ctx, &scene, &PhotoImage::from_rgba(photo()), &sky)?;
    let mut camera = doc.camera().clone();
    let settings = doc.render_settings().clone();
    let mut per_pass: BTreeMap<PassKind, Vec<f64>> = BTreeMap::new();
    let (mut walls, mut timing) = (Vec::new(), None);
    for i in 0..frames {
        camera.yaw_deg = -30.0 + 4.0 * i as f64;
        let input = FrameInput {
            camera: &camera,
            light: doc.light(),
            settings: &settings,
            width_px: width,
            height_px: height,
            layers: false,
        };
        let stats = renderer.render(&ctx, &gpu, &input)?;
        if i > 0 {
            // The first frame includes pipeline and driver warm-up.
            for p in &stats.passes {
                per_pass.entry(p.pass).or_default().push(p.ms);
            }
            walls.push(stats.wall_ms);
        }
        timing = Some(stats.timing);
    }
    renderer.read_output(&ctx)?.save("frame_times.png")?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "adapter: {}", ctx.describe())?;
    writeln!(
        out,
        "{width}x{height}, {} leaves, {} frames measured, timing {timing:?}",
        scene.leaves.len(),
        walls.len()
    )?;
    for (pass, times) in per_pass {
        writeln!(
            out,
            "  {:<10} median {:8.2} ms",
            pass.label(),
            median(times)
        )?;
    }
    writeln!(
        out,
        "  {:<10} median {:8.2} ms",
        "frame wall",
        median(walls)
    )?;
    Ok(())
}
