//! `facade export DOC --gltf model.glb`: the facade as binary glTF 2.0.

use std::path::PathBuf;

use facade_core::Facade;
use facade_render::PhotoImage;

/// Raw flags of `facade export`.
#[derive(clap::Args, Clone, Debug)]
pub struct ExportArgs {
    /// The facade document to export.
    pub doc: PathBuf,
    /// Where to write the binary glTF (.glb): a root node `facade` with one node per leaf named
    /// after its shape id (at the centre of the leaf on the wall plane), the photo embedded as
    /// the texture, glass as a transmissive dielectric. The facade is written as one closed slab
    /// (no faces between leaves of one depth, a back 0.3 m behind the deepest recess).
    #[arg(long, short = 'o', visible_alias = "out", value_name = "PATH")]
    pub gltf: PathBuf,
    /// Write every leaf as its own closed box (front, four sides and a back on the slab's back
    /// plane) instead of one slab: each node is then a solid of its own, and neighbours touch
    /// with coincident faces.
    #[arg(long)]
    pub closed: bool,
    /// Export even if the photo's content hash differs from the document's.
    #[arg(long)]
    pub allow_changed_photo: bool,
    /// Replace an existing output file (never an input, a folder or a special file).
    #[arg(long)]
    pub force: bool,
}

/// Runs `facade export`.
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let doc = Facade::load(&args.doc)?;
    let sources = doc.input_paths(&args.doc);
    crate::service::check_outputs_with_extensions(
        &[(Some(args.gltf.as_path()), "glb")],
        &sources.iter().map(PathBuf::as_path).collect::<Vec<_>>(),
        args.force,
    )?;
    let photo = PhotoImage::load(&doc, &args.doc, args.allow_changed_photo)?;
    for w in &photo.warnings {
        eprintln!("warning: {w}");
    }
    crate::service::export_glb(
        &doc,
        &photo,
        &doc.photo_path(&args.doc),
        &args.gltf,
        args.closed,
    )?;
    eprintln!("wrote {}", args.gltf.display());
    Ok(())
}
