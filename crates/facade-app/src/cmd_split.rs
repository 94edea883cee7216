//! `facade split`: detect split lines in photos, print them, optionally build a document.
//!
//! `facade split IMAGE --json` prints one JSON line per image:
//! `{"image": NAME, "width": W, "height": H, "splits_x": [px...], "splits_y": [px...],
//! "detect_ms": MS}` with the top-level split lines of the whole image in original pixels;
//! `detect_ms` times the detection alone (decoding excluded). Folders are expanded to the PNG
//! and JPEG files in them (sorted, not recursive); with more than one image a progress bar runs
//! on stderr. `--out DOC.facade` (one image only) writes a full document: the photo split into
//! floors and tiles, with `--groups` also groups of similar tiles.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use facade_split::{Params, SplitError, SubdivideOptions};

use crate::cli::BadInput;

/// Arguments of `facade split`.
#[derive(clap::Args, Debug, Clone)]
pub struct SplitArgs {
    /// Photos (PNG or JPEG, 8 or 16 bit) or folders of photos.
    #[arg(required = true, value_name = "IMAGE")]
    pub inputs: Vec<PathBuf>,
    /// Print one JSON object per image on its own line.
    #[arg(long)]
    pub json: bool,
    /// Write a facade document (`.facade`) with the photo split into floors and tiles.
    #[arg(long, short, value_name = "DOC")]
    pub out: Option<PathBuf>,
    /// With --out: replace an existing document (never an input or a special file).
    #[arg(long)]
    pub force: bool,
    /// With --out: also propose groups of similar tiles.
    #[arg(long)]
    pub groups: bool,
    /// Scale of the document written by --out, in metres per photo pixel.
    #[arg(long, default_value_t = 0.01, value_name = "M")]
    pub metres_per_px: f64,
    /// Working resolution: longer side in pixels after box downsampling (the gradient scale),
    /// 8..=4096.
    #[arg(long, default_value_t = Params::default().max_work_px, value_name = "PX")]
    pub work_px: u32,
    /// Line threshold: minimum prominence in units of the evidence profile's mean.
    #[arg(long, default_value_t = Params::default().threshold, value_name = "T")]
    pub threshold: f64,
    /// Profile smoothing sigma as a fraction of the region size.
    #[arg(long, default_value_t = Params::default().sigma_frac, value_name = "F")]
    pub sigma: f64,
    /// Window-structure weighting window as a fraction of the region size (0 = off).
    #[arg(long, default_value_t = Params::default().step_frac, value_name = "F")]
    pub step: f64,
}

impl SplitArgs {
    /// Validates the flags into detector parameters.
    fn params(&self) -> Result<Params, BadInput> {
        let frac = |name: &str, v: f64| {
            if (0.0..=0.5).contains(&v) {
                Ok(v)
            } else {
                Err(BadInput(format!(
                    "--{name} must be between 0 and 0.5, got {}",
                    facade_core::Num(v)
                )))
            }
        };
        if !(8..=4096).contains(&self.work_px) {
            return Err(BadInput(format!(
                "--work-px must be between 8 and 4096, got {}",
                self.work_px
            )));
        }
        // The document's own range, as `new` checks it, before any work.
        facade_core::ranges::METRES_PER_PX
            .check(self.metres_per_px)
            .map_err(|e| BadInput(format!("invalid --metres-per-px: {e}")))?;
        if !(self.threshold.is_finite() && self.threshold >= 0.0) {
            return Err(BadInput(format!(
                "--threshold must be >= 0, got {}",
                self.threshold
            )));
        }
        Ok(Params {
            max_work_px: self.work_px,
            sigma_frac: frac("sigma", self.sigma)?,
            step_frac: frac("step", self.step)?,
            threshold: self.threshold,
            ..Params::default()
        })
    }
}

/// Runs `facade split`.
pub fn run(args: &SplitArgs) -> anyhow::Result<()> {
    let params = args.params()?;
    let (files, empty_folders) = expand_inputs(&args.inputs)?;
    if args.out.is_some() && files.len() != 1 {
        return Err(BadInput(format!(
            "--out takes exactly one image, got {}",
            files.len()
        ))
        .into());
    }
    if let Some(out) = &args.out {
        crate::service::require_utf8(&files[0])?;
        crate::service::require_utf8(out)?;
        // With the folder tried for a new file: a document that cannot be written is refused
        // before the lines are found and printed.
        facade_core::check_outputs(&[out.as_path()], &[files[0].as_path()], args.force)?;
        crate::service::require_document_extension(out)?;
    } else if args.groups {
        return Err(BadInput("--groups needs --out DOC: groups live in a document".into()).into());
    }
    if files.len() == 1 && empty_folders == 0 {
        return run_one(&files[0], args, &params);
    }
    let bar = progress_bar(files.len());
    let mut failed = empty_folders;
    for file in &files {
        bar.set_message(file_name(file));
        if let Err(e) = run_one(file, args, &params) {
            failed += 1;
            bar.suspend(|| eprintln!("error: {e:#}"));
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    if failed > 0 {
        return Err(BadInput(format!(
            "{failed} of {} inputs failed (see above)",
            files.len() + empty_folders
        ))
        .into());
    }
    Ok(())
}

/// A progress bar on stderr (drawn only on a terminal).
pub(crate) fn progress_bar(len: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {eta} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

pub(crate) fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Files named directly, and the PNG/JPEG files of named folders (sorted), and how many
/// folders held none. Like a bad file in a batch, an empty folder is reported here and the
/// rest goes on (the caller counts it as failed); with nothing at all to do it is the error.
pub(crate) fn expand_inputs(inputs: &[PathBuf]) -> anyhow::Result<(Vec<PathBuf>, usize)> {
    expand_inputs_except(inputs, &|_| false)
}

/// [`expand_inputs`], leaving out the images of a folder's listing for which `own` is true
/// (outputs of the command itself; a photo named on the command line is always kept).
pub(crate) fn expand_inputs_except(
    inputs: &[PathBuf],
    own: &dyn Fn(&Path) -> bool,
) -> anyhow::Result<(Vec<PathBuf>, usize)> {
    let mut files = Vec::new();
    let mut empty = Vec::new();
    for input in inputs {
        if !input.is_dir() {
            files.push(input.clone());
            continue;
        }
        let mut found: Vec<PathBuf> = std::fs::read_dir(input)
            .with_context(|| format!("cannot list folder {}", input.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            // Not only regular files: a FIFO or a broken link named like an image is listed,
            // so it fails with its reason and is counted, instead of vanishing from the batch.
            .filter(|p| !p.is_dir() && is_image_name(p) && !own(p))
            .collect();
        if found.is_empty() {
            empty.push(format!(
                "folder {} holds no PNG or JPEG files",
                input.display()
            ));
            continue;
        }
        found.sort();
        files.extend(found);
    }
    if files.is_empty()
        && let Some(first) = empty.first()
    {
        return Err(BadInput(first.clone()).into());
    }
    for e in &empty {
        eprintln!("error: {e}; skipped");
    }
    Ok((files, empty.len()))
}

fn is_image_name(path: &Path) -> bool {
    matches!(
        crate::service::extension_of(path).as_deref(),
        Some("png" | "jpg" | "jpeg")
    )
}

/// Detects, prints and (with --out) writes the document for one image.
fn run_one(path: &Path, args: &SplitArgs, params: &Params) -> anyhow::Result<()> {
    let luma = crate::service::read_luma(path)?;
    // A document this photo cannot make is refused before the lines are found and printed.
    if args.out.is_some() {
        facade_core::Facade::check_scale(luma.width_px(), luma.height_px(), args.metres_per_px)
            .map_err(|e| {
                BadInput(format!(
                    "invalid --metres-per-px for {}: {e}",
                    path.display()
                ))
            })?;
    }
    let start = Instant::now();
    let splits = facade_split::top_level_splits(luma.view(), params)?;
    let detect_ms = start.elapsed().as_secs_f64() * 1e3;
    let round =
        |v: Vec<f64>| -> Vec<f64> { v.into_iter().map(|p| (p * 100.0).round() / 100.0).collect() };
    let (xs, ys) = (
        round(splits.x.positions_px()),
        round(splits.y.positions_px()),
    );
    let mut out = std::io::stdout().lock();
    if args.json {
        let line = serde_json::json!({
            "image": file_name(path), "width": luma.width_px(), "height": luma.height_px(),
            "splits_x": xs, "splits_y": ys, "detect_ms": (detect_ms * 1000.0).round() / 1000.0,
        });
        writeln!(out, "{line}")?;
    } else {
        writeln!(
            out,
            "{}: {} x {} px, {} vertical lines at x {:?}, {} horizontal lines at y {:?} ({detect_ms:.2} ms)",
            file_name(path),
            luma.width_px(),
            luma.height_px(),
            xs.len(),
            xs,
            ys.len(),
            ys,
        )?;
    }
    if let Some(doc_path) = &args.out {
        crate::service::require_two_px(path, luma.width_px(), luma.height_px())?;
        write_document(path, doc_path, &luma, args, params)?;
    }
    Ok(())
}

fn write_document(
    photo: &Path,
    doc_path: &Path,
    luma: &facade_split::Luma,
    args: &SplitArgs,
    params: &Params,
) -> anyhow::Result<()> {
    let content_hash = facade_core::content_hash(photo).map_err(|source| SplitError::Io {
        path: photo.to_owned(),
        source,
    })?;
    let photo_ref = facade_core::PhotoRef {
        path: photo_path_for(photo, doc_path),
        width_px: luma.width_px(),
        height_px: luma.height_px(),
        content_hash,
    };
    let options = SubdivideOptions {
        params: params.clone(),
        groups: args.groups,
    };
    let doc = facade_split::subdivide(luma.view(), photo_ref, args.metres_per_px, &options)?;
    doc.save(doc_path)?;
    Ok(())
}

/// The photo path as the document stores it: relative to the document's folder when the photo
/// is inside it, absolute otherwise.
fn photo_path_for(photo: &Path, doc_path: &Path) -> PathBuf {
    let abs_photo = std::fs::canonicalize(photo).unwrap_or_else(|_| photo.to_owned());
    let doc_dir = doc_path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    match std::fs::canonicalize(doc_dir) {
        Ok(dir) => abs_photo
            .strip_prefix(&dir)
            .map_or_else(|_| abs_photo.clone(), Path::to_path_buf),
        Err(_) => abs_photo,
    }
}
