//! `facade rules DOC`: the facade's split grammar as CityEngine CGA (`--out X.cga`, the
//! default beside the document) or as JSON (`--out X.json`, which `facade resize` reads back;
//! `--json` prints it on stdout as one line).

use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::cli::BadInput;

/// Arguments of `facade rules`.
#[derive(clap::Args, Debug, Clone)]
pub struct RulesArgs {
    /// The facade document.
    pub document: PathBuf,
    /// Where to write the rules: `.cga` (CityEngine CGA) or `.json` (the grammar that
    /// `facade resize` reads) [default: beside the document, STEM.cga, unless --json].
    #[arg(long, short, value_name = "RULES")]
    pub out: Option<PathBuf>,
    /// Print the grammar as one JSON line on stdout.
    #[arg(long)]
    pub json: bool,
    /// Replace an existing output.
    #[arg(long)]
    pub force: bool,
    /// Use the photo even if its content hash differs from the one the document records (it
    /// must still have the recorded size: its pixels map to the shapes one to one).
    #[arg(long)]
    pub allow_changed_photo: bool,
}

/// The format an output path asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Cga,
    Json,
}

fn format_of(path: &Path) -> Result<Format, BadInput> {
    match crate::service::extension_of(path).as_deref() {
        Some("cga") => Ok(Format::Cga),
        Some("json") => Ok(Format::Json),
        _ => Err(BadInput(format!(
            "{} must end in .cga (CityEngine CGA) or .json (the grammar `facade resize` reads)",
            path.display()
        ))),
    }
}

/// Runs `facade rules`.
pub fn run(args: &RulesArgs) -> anyhow::Result<()> {
    let out = match (&args.out, args.json) {
        (Some(p), _) => Some(p.clone()),
        (None, false) => Some(args.document.with_extension("cga")),
        (None, true) => None,
    };
    let format = out.as_deref().map(format_of).transpose()?;
    let doc = facade_core::Facade::load(&args.document)?;
    let photo_path = doc.photo_path(&args.document);
    if let Some(out) = &out {
        crate::service::require_utf8(out)?;
        facade_core::check_output(
            out,
            &[args.document.as_path(), photo_path.as_path()],
            args.force,
        )?;
    }
    let (photo, changed) =
        crate::rules_service::read_source_photo(&photo_path, doc.photo(), args.allow_changed_photo)
            .with_context(|| format!("the photo of {} cannot be used", args.document.display()))?;
    if changed {
        eprintln!(
            "warning: {}",
            facade_core::PhotoError::allowed_change(&photo_path)
        );
    }
    // The photo as the rules file records it: relative to the file's folder, else absolute.
    let recorded = match &out {
        Some(o) => crate::service::stored_photo_path(&photo_path, o)?,
        None => std::path::absolute(&photo_path)
            .with_context(|| format!("cannot resolve {}", photo_path.display()))?,
    };
    let name = args.document.file_name().map_or_else(
        || args.document.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let start = std::time::Instant::now();
    let e = crate::rules_service::extract_rules(&doc, &name, recorded, &photo.luma)?;
    let ms = start.elapsed().as_secs_f64() * 1e3;
    let g = &e.grammar;
    if let (Some(out), Some(format)) = (&out, format) {
        let text = match format {
            Format::Cga => facade_core::rules::write_cga(g),
            Format::Json => {
                serde_json::to_string_pretty(g).context("cannot write the grammar as JSON")?
            }
        };
        facade_core::write_atomic(out, text.as_bytes())
            .with_context(|| format!("cannot write {}", out.display()))?;
        eprintln!(
            "wrote {}: {} ({ms:.1} ms)",
            out.display(),
            crate::rules_service::summary(g)
        );
    }
    if args.json {
        crate::cmd_doc::write_stdout_line(
            &serde_json::to_string(g).context("cannot write the grammar as JSON")?,
        )?;
    }
    Ok(())
}
