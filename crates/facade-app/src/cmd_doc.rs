//! `facade new` and `facade check`: make and validate documents.

use std::path::PathBuf;

use anyhow::Context as _;
use facade_core::Facade;

#[derive(Debug, clap::Args)]
pub struct NewArgs {
    /// The rectified facade photo (PNG or JPEG).
    pub photo: PathBuf,
    /// Where to write the document [default: the photo's name with the .facade extension].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Scale of the photo in metres per pixel.
    #[arg(long, default_value_t = Facade::DEFAULT_METRES_PER_PX)]
    pub metres_per_px: f64,
    /// Overwrite an existing document.
    #[arg(long)]
    pub force: bool,
    /// Rectify the photo first (from its lines, or from --corners); the rectified copy is
    /// written beside the document as STEM.rectified.png and the document records the
    /// original photo and the map.
    #[arg(long)]
    pub rectify: bool,
    #[command(flatten)]
    pub rectify_how: crate::cmd_rectify::RectifyHow,
}

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The document to check.
    pub document: PathBuf,
    /// Do not fail when the photo changed since the document was made.
    #[arg(long)]
    pub allow_changed_photo: bool,
}

pub fn new(args: &NewArgs) -> anyhow::Result<()> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.photo.with_extension(facade_core::DOCUMENT_EXTENSION));
    crate::service::require_utf8(&args.photo)?;
    crate::service::require_utf8(&out)?;
    // An input, a special file or a folder that cannot be written first; then the name, before
    // "exists, pass --force", which would only lead to the name's refusal.
    facade_core::check_outputs(&[out.as_path()], &[args.photo.as_path()], true)?;
    crate::service::require_document_extension(&out)?;
    facade_core::check_output(&out, &[args.photo.as_path()], args.force)?;
    let rectify = crate::cmd_rectify::rectify_plan(args.rectify, &args.rectify_how)?
        .map(|request| (request, crate::service::rectified_png_beside(&out)));
    if let Some((_, png)) = &rectify {
        crate::service::check_outputs_with_extensions(
            &[(Some(png.as_path()), "png")],
            &[args.photo.as_path()],
            args.force,
        )?;
    }
    // The document's own range, checked before any work or output.
    facade_core::ranges::METRES_PER_PX
        .check(args.metres_per_px)
        .context("invalid --metres-per-px")?;
    let (photo, from) = match rectify {
        Some((request, png)) => {
            let (r, photo, from) =
                crate::service::rectify_for_document(&args.photo, &png, &out, &request)?;
            for note in &r.rect.notes {
                tracing::info!("{}: {note}", args.photo.display());
            }
            eprintln!(
                "wrote {} ({} x {} px)",
                png.display(),
                photo.width_px,
                photo.height_px
            );
            (photo, Some(from))
        }
        None => (crate::service::photo_ref(&args.photo, &out)?, None),
    };
    let mut doc = Facade::new(photo, args.metres_per_px).context("invalid --metres-per-px")?;
    doc.set_rectified_from(from)?;
    doc.save(&out)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

pub fn check(args: &CheckArgs) -> anyhow::Result<()> {
    // The file's own format too: an older one is read as the current one, and saved so.
    let (doc, file_version) = crate::service::load_document_versioned(&args.document)?;
    match doc.verify_photo(&args.document) {
        Ok(_) => {}
        // Allowed: said as render and export say it, without the advice to allow it.
        Err(facade_core::PhotoError::Changed { path, .. }) if args.allow_changed_photo => {
            eprintln!(
                "warning: {}",
                facade_core::PhotoError::allowed_change(&path)
            );
        }
        Err(e) => return Err(e.into()),
    }
    // The photo must decode, at the recorded size: a cut or corrupt file fails here, not later
    // in render.
    let photo_path = doc.photo_path(&args.document);
    let (luma, _, _) = crate::service::read_photo(&photo_path, facade_split::LoadLimits::default())
        .with_context(|| format!("the photo of {} cannot be used", args.document.display()))?;
    if (luma.width_px(), luma.height_px()) != (doc.photo().width_px, doc.photo().height_px) {
        let found = (luma.width_px(), luma.height_px());
        let recorded = (doc.photo().width_px, doc.photo().height_px);
        let message = facade_core::PhotoError::size_differs(&photo_path, found, recorded);
        // A changed photo the user allowed may have another size; it is stretched over the
        // facade, so say so (as render does) rather than fail.
        if !args.allow_changed_photo {
            return Err(crate::cli::BadInput(format!(
                "{message}; {}",
                facade_core::PhotoError::SIZE_ADVICE
            ))
            .into());
        }
        eprintln!(
            "warning: {message}; {}",
            facade_core::PhotoError::SIZE_ALLOWED
        );
    }
    let (w, h) = doc.size_m();
    let mut summary = serde_json::json!({
        "document": args.document.display().to_string(),
        "format_version": file_version,
        "photo": doc.photo().path.display().to_string(),
        "width_px": doc.photo().width_px,
        "height_px": doc.photo().height_px,
        "size_m": [w, h],
        "shapes": doc.tree().len(),
        "leaves": doc.tree().leaves().count(),
        "groups": doc.groups().len(),
    });
    if file_version != u64::from(doc.format_version()) {
        summary["reads_as_format_version"] = doc.format_version().into();
        eprintln!(
            "warning: {} is format {file_version}; it reads as format {} and is saved so \
             when edited",
            args.document.display(),
            doc.format_version()
        );
    }
    write_stdout_line(&summary.to_string())
}

/// Prints one line to stdout, treating a closed pipe as success.
pub fn write_stdout_line(line: &str) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{line}").and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to standard output"),
    }
}
