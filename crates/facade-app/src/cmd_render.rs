//! `facade render DOC --out frame.png [--size WxH] [--exr frame.exr] [--camera overrides]`:
//! renders one frame of a document offscreen.

use std::io::Write;
use std::path::{Path, PathBuf};

use facade_core::{Facade, OrbitCamera};
use facade_render::glam::DVec3;
use facade_render::{Backend, PhotoImage, Scene, SkySource};

/// Raw flags of `facade render`.
#[derive(clap::Args, Clone, Debug)]
pub struct RenderArgs {
    /// The facade document to render.
    pub doc: PathBuf,
    /// Where to write the image (PNG).
    #[arg(long, short, value_name = "PNG")]
    pub out: Option<PathBuf>,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size, value_name = "WxH")]
    pub size: (u32, u32),
    /// Also write a multilayer OpenEXR: parts `color` (`R`, `G`, `B`, half float: the exposed
    /// linear HDR frame before the tone curve, premultiplied by `A`, the sky matte), `sky`
    /// (`sky.R`, `sky.G`, `sky.B`), `depth` (`depth.Z`, metres from the eye along the view axis,
    /// 1e10 where nothing was drawn), `normal` (`normal.X`, `normal.Y`, `normal.Z`, view space),
    /// `ao` (`ao.Y`, 0 occluded to 1 open) and `shape` (`shape.id`, the leaf's id number).
    #[arg(long, value_name = "PATH")]
    pub exr: Option<PathBuf>,
    /// Graphics backend: auto, vulkan, gl, metal or dx12 (auto honours WGPU_BACKEND).
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// Render even if the photo's content hash differs from the document's.
    #[arg(long)]
    pub allow_changed_photo: bool,
    /// Camera yaw in degrees (0 looks at the wall from the front).
    #[arg(long, allow_negative_numbers = true)]
    pub yaw: Option<f64>,
    /// Camera pitch in degrees, -90..=90 (90 looks straight down).
    #[arg(long, allow_negative_numbers = true)]
    pub pitch: Option<f64>,
    /// Camera distance from the orbit centre, metres.
    #[arg(long, allow_negative_numbers = true)]
    pub distance: Option<f64>,
    /// Vertical field of view in degrees, 1..=170.
    #[arg(long, allow_negative_numbers = true)]
    pub fov: Option<f64>,
    /// Orbit centre X,Y,Z in world metres.
    #[arg(long, value_parser = parse_vec3, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub target: Option<DVec3>,
    /// Fit the whole facade on screen (after the overrides above), keeping yaw and pitch.
    #[arg(long)]
    pub fit: bool,
    /// Draw the shape edges.
    #[arg(long)]
    pub wireframe: bool,
    /// Exposure in EV on top of the calibrated one (a sunlit wall shows its photo's colour),
    /// -10..=10; default: the document's.
    #[arg(long, value_name = "EV", allow_negative_numbers = true)]
    pub exposure: Option<f64>,
    /// Tone curve: shoulder (linear to 0.8, then a soft shoulder), aces or clamp; default: the
    /// document's.
    #[arg(long, value_name = "CURVE", value_parser = parse_tone_map)]
    pub tone_map: Option<facade_core::ToneMap>,
    /// Sky panorama (equirectangular PNG, JPEG, HDR or EXR) instead of the procedural sky.
    #[arg(long, value_name = "PATH")]
    pub sky: Option<PathBuf>,
    /// Replace existing output files (never an input, a folder or a special file).
    #[arg(long)]
    pub force: bool,
    /// Print the frame's passes and their times as one line of JSON.
    #[arg(long)]
    pub stats: bool,
}

fn parse_tone_map(s: &str) -> Result<facade_core::ToneMap, String> {
    facade_core::ToneMap::ALL
        .into_iter()
        .find(|t| t.label().eq_ignore_ascii_case(s))
        .ok_or_else(|| format!("expected shoulder, aces or clamp, got {s:?}"))
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got {s:?}"))?;
    let n = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|e| format!("bad size {v:?} in {s:?}: {e}"))
    };
    Ok((n(w)?, n(h)?))
}

fn parse_vec3(s: &str) -> Result<DVec3, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|c| c.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("bad X,Y,Z {s:?}: {e}"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(DVec3::new(x, y, z)),
        _ => Err(format!("expected three finite numbers X,Y,Z, got {s:?}")),
    }
}

/// The document's camera with the overrides applied.
/// The document's camera with the flags' overrides, validated by the same ranges as a
/// document's camera (`facade_core::validate::camera`): a flag out of range is bad input.
fn camera(args: &RenderArgs, doc: &Facade) -> anyhow::Result<OrbitCamera> {
    let mut cam = doc.camera().clone();
    if let Some(v) = args.yaw {
        cam.yaw_deg = v;
    }
    if let Some(v) = args.pitch {
        cam.pitch_deg = v;
    }
    if let Some(v) = args.distance {
        cam.distance_m = v;
    }
    if let Some(v) = args.fov {
        cam.fov_y_deg = v;
    }
    if let Some(t) = args.target {
        cam.target_m = t;
    }
    if let Err(e) = facade_core::validate::camera(&cam) {
        return Err(crate::cli::BadInput(format!(
            "camera flags (--yaw, --pitch, --distance, --fov, --target): {e}"
        ))
        .into());
    }
    if args.fit {
        let boxes = Scene::from_facade(doc).leaf_boxes_m();
        let aspect = f64::from(args.size.0.max(1)) / f64::from(args.size.1.max(1));
        facade_render::camera::focus(&mut cam, &boxes, aspect, 0.05);
    }
    Ok(cam)
}

/// Runs `facade render`.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    if args.out.is_none() && args.exr.is_none() {
        anyhow::bail!(facade_render::RenderError::NoOutput);
    }
    let backend: Backend = args.backend.parse()?;
    let doc = crate::service::load_document(&args.doc)?;
    let sources = doc.input_paths(&args.doc);
    let mut inputs: Vec<&Path> = sources.iter().map(PathBuf::as_path).collect();
    inputs.extend(args.sky.as_deref());
    crate::service::check_outputs_with_extensions(
        &[(args.out.as_deref(), "png"), (args.exr.as_deref(), "exr")],
        &inputs,
        args.force,
    )?;
    let cam = camera(args, &doc)?;
    let photo = PhotoImage::load(&doc, &args.doc, args.allow_changed_photo)?;
    let mut settings = doc.render_settings().clone();
    settings.wireframe |= args.wireframe;
    if let Some(ev) = args.exposure {
        settings.exposure_ev = ev;
    }
    if let Some(t) = args.tone_map {
        settings.tone_map = t;
    }
    if let Err(e) = facade_core::validate::render(&settings) {
        return Err(crate::cli::BadInput(format!("--exposure: {e}")).into());
    }
    let sky = args
        .sky
        .clone()
        .map_or(SkySource::Procedural, SkySource::Equirect);
    let job = crate::service::RenderJob {
        doc: &doc,
        photo: &photo,
        camera: &cam,
        settings: &settings,
        sky: &sky,
        size: args.size,
        backend,
        png: args.out.as_deref(),
        exr: args.exr.as_deref(),
    };
    let stats = crate::service::render_to_files(&job)?;
    for written in [args.out.as_deref(), args.exr.as_deref()]
        .into_iter()
        .flatten()
    {
        eprintln!("wrote {}", written.display());
    }
    if args.stats {
        writeln!(std::io::stdout().lock(), "{}", stats.to_json())?;
    }
    Ok(())
}
