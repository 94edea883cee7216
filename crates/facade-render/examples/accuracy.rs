//! Accuracy against cost of the lighting passes on the demo-like scene (see `demo/mod.rs`),
//! through [`facade_render::accuracy::sweep`] (the same sweep as `facade bench accuracy`), at
//! `SIZE=WxH` (default 320x180) with `RAYS` AO rays per pixel (default 256), the camera at a
//! pitch of 15 degrees and a yaw of `YAW` degrees (default -30; 60 shows the facade's shadow on
//! the ground). Prints the Markdown table; `PLOT=path.png` also writes the plot.
//!
//! `WGPU_BACKEND=vulkan cargo run -p facade-render --example accuracy`

use std::io::Write;

use facade_render::PhotoImage;
use facade_render::accuracy::{AccuracyOptions, plot_legend, plot_png, sweep, to_markdown};

mod demo;

fn env<T: std::str::FromStr>(name: &str) -> Option<T> {
    std::env::var(name).ok().and_then(|s| s.parse().ok())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let size = std::env::var("SIZE")
        .ok()
        .and_then(|s| {
            let (a, b) = s.split_once('x')?;
            Some((a.parse().ok()?, b.parse().ok()?))
        })
        .unwrap_or((320, 180));
    let mut doc = demo::document();
    let mut camera = doc.camera().clone();
    camera.pitch_deg = 15.0;
    doc.set_camera(camera)?;
    let opts = AccuracyOptions {
        size,
        rays: env("RAYS").unwrap_or(256),
        yaw_deg: Some(env("YAW").unwrap_or(-30.0)),
        ..AccuracyOptions::default()
    };
    let photo = PhotoImage::from_rgba(demo::photo());
    let report = sweep(&doc, &photo, &opts, &mut |done, total| {
        eprint!("\r{done}/{total}");
    })?;
    eprintln!();
    let mut out = std::io::stdout();
    writeln!(
        out,
        "{}x{}, {} AO rays per pixel\n",
        size.0, size.1, opts.rays
    )?;
    write!(out, "{}", to_markdown(&report.rows))?;
    writeln!(out, "\nreference AO noise {:.4}", report.reference_noise)?;
    if let Some(path) = std::env::var_os("PLOT") {
        plot_png(&report.rows).save(&path)?;
        writeln!(out, "\n{}", plot_legend(&report.rows))?;
    }
    Ok(())
}
