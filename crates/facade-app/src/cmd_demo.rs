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
    /// Replace files in the output folder that an earlier `facade demo` did not write there,
    /// or that were changed since (its own earlier outputs are replaced without it).
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &DemoArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let dir = &args.out;
    // Everything that can be refused is, before anything is written.
    let backend: facade_render::Backend = args.backend.parse()?;
    // Every file the run writes, by the names it writes them under, checked first.
    let stem: std::ffi::OsString = match (&args.photo, args.scene) {
        (Some(photo), _) => photo
            .file_stem()
            .context("the photo path has no file name")?
            .to_owned(),
        (None, scene) => scene
            .map_or("sample", crate::scenes::SceneName::name)
            .into(),
    };
    let named = |ext: &str| {
        let mut n = stem.clone();
        n.push(format!(".{ext}"));
        PathBuf::from(n)
    };
    let mut outputs = vec![
        named(facade_core::DOCUMENT_EXTENSION),
        "frame.png".into(),
        "frame.exr".into(),
        named("glb"),
    ];
    if args.photo.is_none() {
        outputs.push(crate::sample::SAMPLE_PHOTO.into());
    }
    let inputs: Vec<&Path> = args.photo.as_deref().into_iter().collect();
    // As build's --out-dir: a file in its place, or a folder that cannot be made, is the
    // user's to fix (exit 2), said so.
    crate::cmd_build::create_out_dir(dir)?;
    let manifest = Manifest::read(dir);
    manifest.check(&outputs, &inputs, args.force)?;
    let doc_path = dir.join(&outputs[0]);
    let result = produce(args, backend, &doc_path);
    // Recorded whether or not the run finished: what it wrote is its own, so a rerun after a
    // failed render (no GPU, Ctrl-C) replaces it instead of refusing it as the user's.
    let recorded = manifest.record(&outputs);
    result?;
    recorded?;
    eprintln!("done in {:.2} s", start.elapsed().as_secs_f64());
    crate::cmd_doc::write_stdout_line(&std::path::absolute(dir)?.display().to_string())
}

/// Builds (or generates) the document at `doc_path`, renders it and exports it beside it.
fn produce(
    args: &DemoArgs,
    backend: facade_render::Backend,
    doc_path: &Path,
) -> anyhow::Result<()> {
    let dir = &args.out;
    let (doc, photo) = match (&args.photo, args.scene) {
        (Some(photo), _) => user_document(photo, doc_path)?,
        (None, scene) => sample_document(dir, scene, doc_path)?,
    };
    let glass = doc.glass_leaves().len();
    eprintln!(
        "facade: {} x {} px, {} leaves ({glass} glazed windows), {} groups",
        doc.photo().width_px,
        doc.photo().height_px,
        doc.tree().leaves().count(),
        doc.groups().len()
    );
    let image = facade_render::PhotoImage::load(&doc, doc_path, false)?;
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
    // The user's own photo is read, not written.
    let doc_path = doc_path.to_owned();
    let written: Vec<&PathBuf> = [&photo, &doc_path, &png, &exr, &glb]
        .into_iter()
        .filter(|p| args.photo.is_none() || **p != photo)
        .collect();
    for p in &written {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// The built-in sample, or a named scene on it: its photo written into `dir`, its document at
/// `doc_path`.
fn sample_document(
    dir: &Path,
    scene: Option<crate::scenes::SceneName>,
    doc_path: &Path,
) -> anyhow::Result<(facade_core::Facade, PathBuf)> {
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
    doc.save(doc_path)?;
    Ok((doc, photo))
}

/// The user's photo built into `doc_path` (its outputs checked by [`Manifest::check`]).
fn user_document(photo: &Path, doc_path: &Path) -> anyhow::Result<(facade_core::Facade, PathBuf)> {
    let job = crate::service::PhotoJob {
        photo: photo.to_owned(),
        document: doc_path.to_owned(),
        skip: false,
        rectify: None,
    };
    let done = crate::service::build_photo(&job, &facade_split::BuildOptions::default())?;
    Ok((done.built.doc, photo.to_owned()))
}

/// The files an earlier `facade demo` wrote into its output folder, with their content hashes
/// (`DIR/.facade-demo.json`): those it may replace again without `--force`, unless they were
/// changed since (an edited document is the user's work).
struct Manifest {
    dir: PathBuf,
    files: std::collections::BTreeMap<String, String>,
}

impl Manifest {
    const NAME: &str = ".facade-demo.json";

    /// The folder's manifest; none (or one that cannot be read) lists nothing.
    fn read(dir: &Path) -> Self {
        let files = facade_core::open_input(&dir.join(Self::NAME), 1 << 20)
            .ok()
            .and_then(|(f, _)| serde_json::from_reader(std::io::BufReader::new(f)).ok())
            .unwrap_or_default();
        Self {
            dir: dir.to_owned(),
            files,
        }
    }

    /// Refuses (exit 2) an output that exists and is not this folder's earlier demo output as
    /// it was written, unless `force`; and, as every command does, an output that is an input
    /// or a special file, or a folder in the output's place.
    fn check(&self, outputs: &[PathBuf], inputs: &[&Path], force: bool) -> anyhow::Result<()> {
        let paths: Vec<PathBuf> = outputs.iter().map(|n| self.dir.join(n)).collect();
        let refs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
        facade_core::check_outputs(&refs, inputs, true)?;
        if force {
            return Ok(());
        }
        for (name, path) in outputs.iter().zip(&paths) {
            if !path.exists() {
                continue;
            }
            let ours = self
                .files
                .get(name.to_string_lossy().as_ref())
                .is_some_and(|hash| facade_core::content_hash(path).is_ok_and(|now| now == *hash));
            if !ours {
                return Err(crate::cli::BadInput(format!(
                    "{} exists, and an earlier facade demo did not write it there (or it was \
                     changed since); pass --force to replace it, or --out another folder",
                    path.display()
                ))
                .into());
            }
        }
        Ok(())
    }

    /// Records the hashes of `outputs` as they are now (those that exist), keeping the other
    /// entries.
    fn record(mut self, outputs: &[PathBuf]) -> anyhow::Result<()> {
        for name in outputs {
            if let Ok(hash) = facade_core::content_hash(&self.dir.join(name)) {
                self.files.insert(name.to_string_lossy().into_owned(), hash);
            }
        }
        let path = self.dir.join(Self::NAME);
        let mut text = serde_json::to_string_pretty(&self.files)?;
        text.push('\n');
        facade_core::write_atomic(&path, text.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))
    }
}
