//! `facade demo`: the main job on the built-in default. Generates the sample facade, splits it
//! automatically, recesses and glazes the windows, renders it, and writes the photo, the
//! document, a PNG frame, a multilayer EXR and a binary glTF into a folder it prints.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Your own rectified facade photo: built (`facade build`), rendered and exported instead
    /// of the built-in sample.
    #[arg(value_name = "PHOTO", conflicts_with = "scene")]
    pub photo: Option<PathBuf>,
    /// A named test scene built on the sample instead: balconies (1.5 m slabs with hidden
    /// undersides), loggias (1.5 m deep windows), cornice (a 0.8 m overhang) or grazing (shallow
    /// relief under a low sun); written as NAME.facade, rendered from its first camera.
    #[arg(long, value_enum, value_name = "NAME")]
    pub scene: Option<crate::scenes::SceneName>,
    /// Output folder.
    #[arg(long, short, default_value = "facade-demo")]
    pub out: PathBuf,
    /// Frame size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = crate::cmd_render::parse_size)]
    pub size: (u32, u32),
    /// Graphics backend: auto, vulkan, gl, metal or dx12.
    #[arg(long, default_value = "auto")]
    pub backend: String,
}

pub fn run(args: &DemoArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let dir = &args.out;
    let (doc, photo, doc_path) = match (&args.photo, args.scene) {
        (Some(photo), _) => user_document(photo, dir)?,
        (None, Some(scene)) => sample_document(dir, Some(scene))?,
        (None, None) => sample_document(dir, None)?,
    };
    let glass = doc.glass_leaves().len();
    eprintln!(
        "facade: {} x {} px, {} leaves ({glass} glazed windows), {} groups",
        doc.photo().width_px,
        doc.photo().height_px,
        doc.tree().leaves().count(),
        doc.groups().len()
    );
    let backend: facade_render::Backend = args.backend.parse()?;
    let image = facade_render::PhotoImage::load(&doc, &doc_path, false)?;
    let aspect = f64::from(args.size.0) / f64::from(args.size.1.max(1));
    let [camera, _] = crate::scenes::cameras(&doc, aspect);
    let (png, exr, glb) = (
        dir.join("frame.png"),
        dir.join("frame.exr"),
        doc_path.with_extension("glb"),
    );
    let job = crate::service::RenderJob {
        doc: &doc,
        photo: &image,
        camera: &camera,
        settings: doc.render_settings(),
        sky: &facade_render::SkySource::Procedural,
        size: args.size,
        backend,
        png: Some(&png),
        exr: Some(&exr),
    };
    let stats = crate::service::render_to_files(&job)?;
    crate::service::export_glb(&doc, &image, &photo, &glb, false)?;
    eprintln!("frame: {}", stats.to_json());
    for p in [&photo, &doc_path, &png, &exr, &glb] {
        eprintln!("wrote {}", p.display());
    }
    eprintln!("done in {:.2} s", start.elapsed().as_secs_f64());
    crate::cmd_doc::write_stdout_line(&std::path::absolute(dir)?.display().to_string())
}

/// The built-in sample, or a named scene on it: its photo and document written into `dir`.
fn sample_document(
    dir: &Path,
    scene: Option<crate::scenes::SceneName>,
) -> anyhow::Result<(facade_core::Facade, PathBuf, PathBuf)> {
    let (mut doc, photo) = match scene {
        Some(s) => crate::scenes::build(s, dir)?,
        None => crate::sample::build(dir)?,
    };
    let mut photo_ref = doc.photo().clone();
    photo_ref.path = photo
        .file_name()
        .context("the sample photo has no file name")?
        .into();
    doc.set_photo(photo_ref)?;
    let stem = scene.map_or("sample", crate::scenes::SceneName::name);
    let doc_path = dir.join(format!("{stem}.{}", facade_core::DOCUMENT_EXTENSION));
    doc.save(&doc_path)?;
    Ok((doc, photo, doc_path))
}

/// The user's photo built into `dir/STEM.facade` (replacing an earlier demo's document).
fn user_document(
    photo: &Path,
    dir: &Path,
) -> anyhow::Result<(facade_core::Facade, PathBuf, PathBuf)> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let stem = photo
        .file_stem()
        .context("the photo path has no file name")?;
    let doc_path = dir.join(Path::new(stem).with_extension(facade_core::DOCUMENT_EXTENSION));
    let outputs = [
        doc_path.clone(),
        dir.join("frame.png"),
        dir.join("frame.exr"),
        doc_path.with_extension("glb"),
    ];
    let outputs: Vec<&Path> = outputs.iter().map(PathBuf::as_path).collect();
    facade_core::check_outputs(&outputs, &[photo], true)?;
    let job = crate::service::PhotoJob {
        photo: photo.to_owned(),
        document: doc_path.clone(),
        skip: false,
        rectify: None,
    };
    let done = crate::service::build_photo(&job, &facade_split::BuildOptions::default())?;
    Ok((done.built.doc, photo.to_owned(), doc_path))
}
