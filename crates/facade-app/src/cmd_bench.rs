//! `facade bench accuracy DOC [--out DIR]`: sweeps the lighting quality knobs of the renderer
//! against the CPU ray-traced reference and writes `accuracy.md`, `accuracy.csv`,
//! `accuracy.svg` (error against time per frame) and `accuracy_ao.png` (the default preset's AO
//! beside the reference's) into the output folder.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::accuracy::{self, AccuracyOptions, AccuracyReport};
use anyhow::Context;
use facade_core::Facade;
use facade_render::{Backend, PhotoImage, RenderError};

use crate::cli::BadInput;
use crate::cmd_render::parse_size;

/// The benchmarks of `facade bench`.
#[derive(clap::Subcommand, Clone, Debug)]
pub enum BenchCommand {
    /// Error against cost of each lighting quality knob (SSAO samples, radius, blur, shadow map
    /// size, PCF kernel), compared with a ray-traced reference.
    Accuracy(AccuracyArgs),
    /// How close a head-on render stays to its photo (overall, wall, glass) and how much more
    /// the glass reflects at a grazing view; writes fidelity.md and fidelity.png (photo,
    /// head-on, oblique).
    Fidelity(FidelityArgs),
}

/// Raw flags of `facade bench fidelity`.
#[derive(clap::Args, Clone, Debug)]
pub struct FidelityArgs {
    /// The facade document to measure.
    pub doc: PathBuf,
    /// Folder for fidelity.md and fidelity.png (made if missing).
    #[arg(long, value_name = "DIR", default_value = "facade-bench")]
    pub out: PathBuf,
    /// The oblique view's angle from the wall normal, degrees, 0..=85.
    #[arg(long, default_value_t = 70.0, value_name = "DEG")]
    pub oblique: f64,
    /// The oblique view's eye height above the facade's foot, metres (0..=1000; 1.6: a person
    /// on the pavement), or `mid` for the facade's mid-height, looking level.
    #[arg(long, default_value = "1.6", value_name = "M|mid", value_parser = parse_eye)]
    pub eye: Eye,
    /// The longer side of the frames, pixels, 16..=4096.
    #[arg(long, default_value_t = 768, value_name = "PX")]
    pub max_side: u32,
    /// Print one JSON line instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub common: BenchFlags,
}

/// The oblique view's eye height (`--eye`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eye(pub Option<f64>);

fn parse_eye(text: &str) -> Result<Eye, String> {
    if text == "mid" {
        return Ok(Eye(None));
    }
    match text.parse::<f64>() {
        Ok(m) if (0.0..=1000.0).contains(&m) => Ok(Eye(Some(m))),
        _ => Err(format!(
            "expected metres in 0..=1000 or `mid`, got {text:?}"
        )),
    }
}

/// The files `bench fidelity` writes into its folder.
const FIDELITY_FILES: [&str; 2] = ["fidelity.md", "fidelity.png"];

/// The flags every bench takes.
#[derive(clap::Args, Clone, Debug)]
pub struct BenchFlags {
    /// Graphics backend: auto, vulkan, gl, metal or dx12 (auto honours WGPU_BACKEND).
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// Measure even if the photo's content hash differs from the document's.
    #[arg(long)]
    pub allow_changed_photo: bool,
    /// Replace the result files already in --out.
    #[arg(long)]
    pub force: bool,
}

/// Raw flags of `facade bench accuracy`.
#[derive(clap::Args, Clone, Debug)]
pub struct AccuracyArgs {
    /// The facade document to measure.
    pub doc: PathBuf,
    /// Folder for accuracy.md, accuracy.csv, accuracy.svg and accuracy_ao.png (made if missing).
    #[arg(long, value_name = "DIR", default_value = "facade-bench")]
    pub out: PathBuf,
    /// Frame size in pixels, WIDTHxHEIGHT. The reference's cost grows with the pixel count.
    #[arg(long, default_value = "320x180", value_parser = parse_size, value_name = "WxH")]
    pub size: (u32, u32),
    /// Reference ambient-occlusion rays per pixel, 1..=4096.
    #[arg(long, default_value_t = 256, value_name = "N")]
    pub rays: u32,
    /// Timed frames per setting (after one warm-up frame), 1..=100; times are their median.
    #[arg(long, default_value_t = 5, value_name = "N")]
    pub frames: u32,
    /// Print one JSON object (the rows with every metric, the reference's noise, the frame size
    /// and the adapter) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Camera yaw in degrees instead of the document's (0 looks at the wall from the front;
    /// negative values turn to the left).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub yaw: Option<f64>,
    #[command(flatten)]
    pub common: BenchFlags,
}

/// The files `bench accuracy` writes into its folder.
const OUTPUT_FILES: [&str; 4] = [
    "accuracy.md",
    "accuracy.csv",
    "accuracy.svg",
    "accuracy_ao.png",
];

/// The output policy for the bench's folder, before any work: `--out` is a folder (made when
/// missing) and each result file in it is a new name or, with `--force`, a regular file that is
/// none of the inputs.
fn check_out(
    bench: &str,
    out: &Path,
    files: &[&str],
    inputs: &[&Path],
    force: bool,
) -> anyhow::Result<()> {
    match std::fs::symlink_metadata(out) {
        Ok(meta) if !meta.is_dir() => {
            return Err(BadInput(format!(
                "--out {} is not a folder: bench {bench} writes {} into a folder",
                out.display(),
                files.join(", ")
            ))
            .into());
        }
        Ok(_) => {}
        Err(_) => std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create {}", out.display()))?,
    }
    let paths: Vec<PathBuf> = files.iter().map(|n| out.join(n)).collect();
    let refs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
    facade_core::check_outputs(&refs, inputs, force)?;
    Ok(())
}

/// Loads a bench's document and photo after checking its output folder (before any work);
/// photo warnings go to stderr.
fn load_for_bench(
    bench: &str,
    doc_path: &Path,
    out: &Path,
    files: &[&str],
    flags: &BenchFlags,
) -> anyhow::Result<(Facade, PhotoImage)> {
    let doc = crate::service::load_document(doc_path)?;
    let sources = doc.input_paths(doc_path);
    check_out(
        bench,
        out,
        files,
        &sources.iter().map(PathBuf::as_path).collect::<Vec<_>>(),
        flags.force,
    )?;
    let photo = PhotoImage::load(&doc, doc_path, flags.allow_changed_photo).map_err(classify)?;
    for w in &photo.warnings {
        eprintln!("warning: {w}");
    }
    Ok((doc, photo))
}

/// Runs `facade bench`.
pub fn run(cmd: &BenchCommand) -> anyhow::Result<()> {
    match cmd {
        BenchCommand::Accuracy(args) => run_accuracy(args),
        BenchCommand::Fidelity(args) => run_fidelity(args),
    }
}

fn run_fidelity(args: &FidelityArgs) -> anyhow::Result<()> {
    if !(0.0..=85.0).contains(&args.oblique) {
        return Err(BadInput(format!(
            "--oblique must be 0..=85 degrees, got {}",
            args.oblique
        ))
        .into());
    }
    if !(16..=4096).contains(&args.max_side) {
        return Err(BadInput(format!(
            "--max-side must be 16..=4096, got {}",
            args.max_side
        ))
        .into());
    }
    let backend: Backend = args
        .common
        .backend
        .parse()
        .map_err(|e: RenderError| BadInput(e.to_string()))?;
    let (doc, photo) = load_for_bench(
        "fidelity",
        &args.doc,
        &args.out,
        &FIDELITY_FILES,
        &args.common,
    )?;
    let ctx = facade_render::RenderContext::new(&facade_render::ContextOptions {
        backend,
        prefer_software: false,
    })?;
    let options = crate::fidelity::FidelityOptions {
        max_side_px: args.max_side,
        oblique_deg: args.oblique,
        oblique_eye_m: args.eye.0,
        settings: doc.render_settings().clone(),
    };
    let r = crate::fidelity::measure(&ctx, &doc, &photo, &options)?;
    let name = args
        .doc
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let table = format!(
        "| document | frame | overall | wall | glass | glass luma photo / head-on / {:.0} deg | reflection head-on / {:.0} deg | targets |\n\
         |---|---|---|---|---|---|---|---|\n\
         | {name} | {}x{} | {:.3} | {:.3} | {:.3} | {:.3} / {:.3} / {:.3} | {:+.3} / {:+.3} | {} |\n",
        args.oblique,
        args.oblique,
        r.width_px,
        r.height_px,
        r.overall,
        r.wall,
        r.glass,
        r.glass_luma_photo,
        r.glass_luma_head_on,
        r.glass_luma_oblique,
        r.reflection_head_on,
        r.reflection_oblique,
        if r.passes() { "met" } else { "not met" },
    );
    let markdown = format!(
        "Photo fidelity of {name} at its render settings ({}): mean absolute difference from the \
         photo in sRGB 0..1, head-on ({} wall and {} glass pixels), and the glass's mean luma \
         head-on and {:.0} degrees off the wall normal ({} glass pixels), and what the reflection \
         adds to it (the frame minus the same frame with reflections off). Targets: glass <= {}, \
         overall <= {}, the reflection brightening the glass more at the oblique view. Frames {:.0} and {:.0} ms on \
         {}.\n\n{table}",
        ctx.describe(),
        r.wall_pixels,
        r.glass_pixels,
        args.oblique,
        r.oblique_glass_pixels,
        crate::fidelity::GLASS_TARGET,
        crate::fidelity::OVERALL_TARGET,
        r.head_on_ms,
        r.oblique_ms,
        ctx.describe(),
    );
    let mut png_bytes = Vec::new();
    r.picture
        .write_to(
            &mut std::io::Cursor::new(&mut png_bytes),
            image::ImageFormat::Png,
        )
        .context("cannot encode fidelity.png")?;
    for (file, bytes) in FIDELITY_FILES.iter().zip([markdown.as_bytes(), &png_bytes]) {
        let path = args.out.join(file);
        facade_core::write_atomic(&path, bytes)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        let line = serde_json::json!({
            "document": name,
            "overall": r.overall,
            "wall": r.wall,
            "glass": r.glass,
            "glass_pixels": r.glass_pixels,
            "glass_luma_photo": r.glass_luma_photo,
            "glass_luma_head_on": r.glass_luma_head_on,
            "glass_luma_oblique": r.glass_luma_oblique,
            "reflection_head_on": r.reflection_head_on,
            "reflection_oblique": r.reflection_oblique,
            "oblique_deg": args.oblique,
            "oblique_eye_m": args.eye.0,
            "oblique_glass_pixels": r.oblique_glass_pixels,
            "passes": r.passes(),
        });
        writeln!(out, "{line}")?;
    } else {
        write!(out, "{table}")?;
    }
    Ok(())
}

/// The flags checked into the sweep's options.
fn options(args: &AccuracyArgs) -> anyhow::Result<AccuracyOptions> {
    if !(1..=4096).contains(&args.rays) {
        return Err(BadInput(format!("--rays must be 1..=4096, got {}", args.rays)).into());
    }
    if !(1..=100).contains(&args.frames) {
        return Err(BadInput(format!("--frames must be 1..=100, got {}", args.frames)).into());
    }
    if args.size.0 == 0 || args.size.1 == 0 {
        let (w, h) = args.size;
        return Err(BadInput(format!("--size must be at least 1x1, got {w}x{h}")).into());
    }
    if args.yaw.is_some_and(|y| !y.is_finite()) {
        return Err(BadInput("--yaw must be a finite number of degrees".into()).into());
    }
    let backend: Backend = args
        .common
        .backend
        .parse()
        .map_err(|e: RenderError| BadInput(e.to_string()))?;
    Ok(AccuracyOptions {
        size: args.size,
        rays: args.rays,
        frames: args.frames,
        yaw_deg: args.yaw,
        backend,
    })
}

/// A renderer error as exit code 2 when it is the user's input that is wrong.
fn classify(e: RenderError) -> anyhow::Error {
    if e.is_bad_input() {
        BadInput(e.to_string()).into()
    } else {
        e.into()
    }
}

fn run_accuracy(args: &AccuracyArgs) -> anyhow::Result<()> {
    let opts = options(args)?;
    let (doc, photo) = load_for_bench(
        "accuracy",
        &args.doc,
        &args.out,
        &OUTPUT_FILES,
        &args.common,
    )?;
    let started = std::time::Instant::now();
    let report = sweep_with_bar(&doc, &photo, &opts)?;
    let markdown = to_markdown_file(&report, &opts, started.elapsed().as_secs_f64());
    write_outputs(&args.out, &report, &markdown)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        let json = serde_json::json!({
            "rows": accuracy::to_json(&report.rows),
            "reference_noise": report.reference_noise,
            "size": [report.size.0, report.size.1],
            "adapter": report.adapter,
        });
        writeln!(out, "{json}")?;
        return Ok(());
    }
    write!(out, "{}", accuracy::to_markdown(&report.rows))?;
    writeln!(
        out,
        "\nreference AO noise {:.4} (RMSE of two independent traces / sqrt 2)",
        report.reference_noise
    )?;
    Ok(())
}

/// Runs the sweep with a progress bar on stderr.
fn sweep_with_bar(
    doc: &Facade,
    photo: &PhotoImage,
    opts: &AccuracyOptions,
) -> anyhow::Result<AccuracyReport> {
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message("reference rows traced, then frames rendered");
    let report = accuracy::sweep(doc, photo, opts, &mut |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    report.map_err(classify)
}

/// The Markdown file: how it was measured (including where), the table, the reference's own
/// noise and the plot's legend.
fn to_markdown_file(report: &AccuracyReport, opts: &AccuracyOptions, seconds: f64) -> String {
    format!(
        "Lighting accuracy against cost, {}x{} px, {} reference AO rays per pixel, times the median \
         of {} frames ({seconds:.1} s in all).\n\nAdapter: {}. CPU threads: {}.\n\n{}\n\
         Reference AO noise: {:.4} (RMSE between two independent traces, divided by the square root \
         of 2); it is part of every AO error above. Shadow rows compare {} receiving pixels outside \
         the edge band at the medium map size, {} of them in shadow in the reference.\n\n{}\n\n\
         accuracy_ao.png: {}.\n",
        opts.size.0,
        opts.size.1,
        opts.rays,
        opts.frames,
        report.adapter,
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        accuracy::to_markdown(&report.rows),
        report.reference_noise,
        report.shadow_pixels.0,
        report.shadow_pixels.1,
        accuracy::plot_legend(&report.rows),
        accuracy::AO_COMPARISON_CAPTION
    )
}

/// An image as PNG bytes.
fn png(img: &image::RgbImage) -> anyhow::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .context("cannot encode a PNG")?;
    Ok(bytes)
}

/// Writes the result files into `dir`, which [`check_out`] made and checked.
fn write_outputs(dir: &Path, report: &AccuracyReport, markdown: &str) -> anyhow::Result<()> {
    let plot = accuracy::plot_svg(&report.rows);
    let ao = png(&accuracy::ao_comparison_png(report))?;
    let csv = accuracy::to_csv(&report.rows);
    let contents: [&[u8]; 4] = [markdown.as_bytes(), csv.as_bytes(), plot.as_bytes(), &ao];
    for (name, bytes) in OUTPUT_FILES.into_iter().zip(contents) {
        let path = dir.join(name);
        facade_core::write_atomic(&path, bytes)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
