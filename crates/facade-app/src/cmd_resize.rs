//! `facade resize SOURCE [--width-m W] [--height-m H] --out DOC2`: the facade evaluated by its
//! rules at another size. SOURCE is a document (its rules extracted, its own sizes kept: the
//! document's own size gives back its tree) or a grammar file from `facade rules --out X.json`
//! or `--out X.cga` (the rules' mean sizes). Writes DOC2 and its photo, DOC2's stem with
//! `.png`, each leaf copied from the source tile it derives from. `--json` prints one line: `{"document",
//! "photo", "width_px", "height_px", "size_m", "leaves", "repeats": [{"rule", "from", "to"}],
//! "ms"}` (`from` is null from rules alone, which do not record the source's count).

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use facade_core::rules::Grammar;

use crate::cli::BadInput;
use crate::rules_service::{self, ResizeSource};

/// Largest grammar file read (64 MiB).
const MAX_RULES_BYTES: u64 = 64 << 20;

/// Arguments of `facade resize`.
#[derive(clap::Args, Debug, Clone)]
pub struct ResizeArgs {
    /// A facade document (.facade), or a grammar written by `facade rules --out RULES.json`
    /// (or RULES.cga).
    pub source: PathBuf,
    /// The new width in metres [default: the source's; `facade check DOC` prints its size_m].
    /// With neither size, the facade is written at its own size (its tree given back).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub width_m: Option<f64>,
    /// The new height in metres [default: the source's].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub height_m: Option<f64>,
    /// The document to write; its photo goes beside it as STEM.png.
    #[arg(long, short, value_name = "DOC")]
    pub out: PathBuf,
    /// Print a summary as one JSON line on stdout.
    #[arg(long)]
    pub json: bool,
    /// Replace existing outputs.
    #[arg(long)]
    pub force: bool,
    /// Use the photo even if its content hash differs from the one the source records (it
    /// must still have the recorded size: its pixels map to the shapes one to one).
    #[arg(long)]
    pub allow_changed_photo: bool,
}

/// What SOURCE is, from its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SourceKind {
    Document,
    Json,
    Cga,
}

fn source_kind(path: &Path) -> Result<SourceKind, BadInput> {
    match crate::service::extension_of(path).as_deref() {
        Some(e) if e == facade_core::DOCUMENT_EXTENSION => Ok(SourceKind::Document),
        Some("json") => Ok(SourceKind::Json),
        Some("cga") => Ok(SourceKind::Cga),
        _ => Err(BadInput(format!(
            "{}: resize reads a facade document (.facade) or the rules `facade rules` writes \
             (.json or .cga)",
            path.display()
        ))),
    }
}

/// Reads a grammar file (a regular file within the size limit; JSON, or the CGA that `facade
/// rules` writes), validated.
pub fn read_grammar(path: &Path) -> anyhow::Result<Grammar> {
    let text = String::from_utf8(crate::service::read_input(path, MAX_RULES_BYTES)?)
        .map_err(|_| BadInput(format!("{} is not UTF-8 text", path.display())))?;
    let g: Grammar = if source_kind(path)? == SourceKind::Cga {
        facade_core::rules::parse_cga(&text).map_err(|e| {
            BadInput(format!(
                "{} is not CGA as `facade rules` writes it: {e}",
                path.display()
            ))
        })?
    } else {
        serde_json::from_str(&text)
            .map_err(|e| BadInput(format!("{} is not a facade grammar: {e}", path.display())))?
    };
    g.validate()
        .map_err(|e| BadInput(format!("{}: {e}", path.display())))?;
    Ok(g)
}

/// Runs `facade resize`.
pub fn run(args: &ResizeArgs) -> anyhow::Result<()> {
    let is_rules = source_kind(&args.source)? != SourceKind::Document;
    let photo_out = rules_service::resized_photo_beside(&args.out);
    crate::service::require_utf8(&args.out)?;
    let (grammar, doc) = if is_rules {
        (Some(read_grammar(&args.source)?), None)
    } else {
        (None, Some(facade_core::Facade::load(&args.source)?))
    };
    let source_photo: PathBuf = match (&grammar, &doc) {
        (Some(g), _) => {
            let dir = args.source.parent().unwrap_or(Path::new(""));
            dir.join(&g.source.photo)
        }
        (_, Some(d)) => d.photo_path(&args.source),
        _ => unreachable!("a grammar or a document"),
    };
    // A rectified document stands on its original photo too: never written over.
    let original = doc
        .as_ref()
        .and_then(|d| d.original_photo_path(&args.source));
    let mut inputs = vec![args.source.as_path(), source_photo.as_path()];
    inputs.extend(original.as_deref());
    crate::service::check_outputs_with_extensions(
        &[
            (Some(args.out.as_path()), facade_core::DOCUMENT_EXTENSION),
            (Some(photo_out.as_path()), "png"),
        ],
        &inputs,
        args.force,
    )?;
    let expected = match (&grammar, &doc) {
        (Some(g), _) => facade_core::PhotoRef {
            path: g.source.photo.clone(),
            width_px: g.source.width_px,
            height_px: g.source.height_px,
            content_hash: g.source.content_hash.clone(),
        },
        (_, Some(d)) => d.photo().clone(),
        _ => unreachable!("a grammar or a document"),
    };
    let (pixels, changed) =
        rules_service::read_source_photo(&source_photo, &expected, args.allow_changed_photo)
            .with_context(|| format!("the photo of {} cannot be used", args.source.display()))?;
    if changed {
        eprintln!(
            "warning: {}",
            facade_core::PhotoError::allowed_change(&source_photo)
        );
    }
    let extraction;
    let source = match (&grammar, &doc) {
        (Some(g), _) => ResizeSource::Rules(g),
        (_, Some(d)) => {
            let name = args
                .source
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
            extraction =
                rules_service::extract_rules(d, &name, source_photo.clone(), &pixels.luma)?;
            ResizeSource::Document(&extraction)
        }
        _ => unreachable!("a grammar or a document"),
    };
    let own_width = match (&grammar, &doc) {
        (Some(g), _) => g.size_m[0],
        (_, Some(d)) => d.size_m().0,
        _ => unreachable!("a grammar or a document"),
    };
    let width_m = args.width_m.unwrap_or(own_width);
    // To the millimetre (the source's own width can have 17 digits), or as `Num` writes
    // sizes beyond that range.
    let num = |v: f64| {
        if (1e-3..1e12).contains(&v.abs()) {
            ((v * 1000.0).round() / 1000.0).to_string()
        } else {
            facade_core::Num(v).to_string()
        }
    };
    let size = match args.height_m {
        Some(h) => format!("{} m x {} m", num(width_m), num(h)),
        None => format!("{} m wide", num(width_m)),
    };
    let r = rules_service::resize(
        source,
        &pixels,
        width_m,
        args.height_m,
        &args.out,
        &photo_out,
    )
    .with_context(|| format!("cannot resize {} to {size}", args.source.display()))?;
    facade_core::write_atomic(&photo_out, &r.png)
        .with_context(|| format!("cannot write {}", photo_out.display()))?;
    let doc2 = &r.resized.doc;
    doc2.save(&args.out)?;
    let (w, h) = doc2.size_m();
    let repeats = rules_service::changed_counts(&r.resized.repeat_counts);
    eprintln!(
        "wrote {} and {} ({} x {} px, {w:.2} m x {h:.2} m, {} leaves; {}) in {:.0} ms",
        args.out.display(),
        photo_out.display(),
        doc2.photo().width_px,
        doc2.photo().height_px,
        doc2.tree().leaves().count(),
        if repeats.is_empty() {
            "no repeat changed its count".to_owned()
        } else {
            format!("copies of {}", repeats.join(", "))
        },
        r.ms
    );
    if args.json {
        let line = serde_json::json!({
            "document": args.out.display().to_string(),
            "photo": photo_out.display().to_string(),
            "width_px": doc2.photo().width_px,
            "height_px": doc2.photo().height_px,
            "size_m": [w, h],
            "leaves": doc2.tree().leaves().count(),
            "repeats": r.resized.repeat_counts.iter().map(|(rule, a, b)| serde_json::json!({"rule": rule, "from": (*a > 0).then_some(*a), "to": b})).collect::<Vec<_>>(),
            "ms": (r.ms * 1000.0).round() / 1000.0,
        });
        crate::cmd_doc::write_stdout_line(&line.to_string())?;
    }
    Ok(())
}
