//! `facade build`: photos become modeled facade documents (windows recessed and glazed, doors
//! recessed), one photo or thousands, resumable and shardable.
//!
//! `--json` prints one line per photo built in this run: `{"image", "width", "height",
//! "splits_x", "splits_y", "windows", "doors", "build_ms", "document"}` in the pixels of the
//! photo the document models (with `--rectify`, the rectified copy, which `image` names, and
//! `source_image`, `homography`, `rectified_photo`). A photo whose document exists is skipped
//! unless `--force`; a summary line on stderr counts built, skipped and failed photos; a
//! failed photo exits 2 (after the others are built), standard output that cannot be written
//! exits 1. `--shard K/N` takes photos K, K+N, K+2N, ... of the sorted list (K from 0), so N
//! workers together build each photo exactly once; with `--rectify`, a folder's listing leaves
//! out the rectified copies its earlier builds wrote, so a rerun sees the same list.

use std::path::{Path, PathBuf};

use facade_split::{BuildOptions, Scale, ScaleSource};

use crate::cli::BadInput;
use crate::service::{self, PhotoJob};

/// Arguments of `facade build`.
#[derive(clap::Args, Debug, Clone)]
pub struct BuildArgs {
    /// Photos (PNG or JPEG, rectified) or folders of photos.
    #[arg(required = true, value_name = "PHOTO")]
    pub inputs: Vec<PathBuf>,
    /// The document to write (one photo only) [default: beside the photo, PHOTO.facade].
    #[arg(long, short, value_name = "DOC", conflicts_with = "out_dir")]
    pub out: Option<PathBuf>,
    /// Write each document into this folder as STEM.facade (created when missing).
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Print one JSON line per built photo on stdout.
    #[arg(long)]
    pub json: bool,
    /// Take every N-th photo starting at K (0 <= K < N): `--shard 0/4` .. `--shard 3/4`.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Rebuild photos whose document exists (replacing it).
    #[arg(long)]
    pub force: bool,
    /// Scale: the photo is this wide in metres [default: median storey pitch = --storey-m].
    #[arg(
        long,
        value_name = "M",
        conflicts_with = "storey_m",
        allow_negative_numbers = true
    )]
    pub width_m: Option<f64>,
    /// Scale: the median floor pitch of the window rows is this many metres.
    #[arg(long, value_name = "M", allow_negative_numbers = true, default_value_t = BuildOptions::DEFAULT_STOREY_M)]
    pub storey_m: f64,
    /// How far windows sit back from the wall, metres (0..=5).
    #[arg(long, value_name = "M", allow_negative_numbers = true, default_value_t = BuildOptions::DEFAULT_WINDOW_RECESS_M)]
    pub window_recess_m: f64,
    /// How far doors sit back from the wall, metres (0..=5).
    #[arg(long, value_name = "M", allow_negative_numbers = true, default_value_t = BuildOptions::DEFAULT_DOOR_RECESS_M)]
    pub door_recess_m: f64,
    /// Add a protruding sill ledge under each window.
    #[arg(long)]
    pub sills: bool,
    /// Element threshold: the overlap with a window (0..=1) the detector must predict for a
    /// candidate box to keep it as a window or door; lower finds more elements and more false
    /// ones. On a photo whose best box scores below 0.814, it is scaled by that score over 0.814
    /// (when that score is at least 0.5).
    #[arg(long, value_name = "S", allow_negative_numbers = true, default_value_t = facade_split::ElementParams::default().min_score)]
    pub min_score: f64,
    /// Detail: the working image's longer side in pixels (32..=4096; more for elongated
    /// photos). Higher finds smaller windows and places edges closer, and costs time.
    #[arg(long, value_name = "PX", default_value_t = facade_split::ElementParams::default().max_work_px)]
    pub work_px: u32,
    /// Rectify each photo first (from its lines, or from --corners); the rectified copy is
    /// written beside the document as STEM.rectified.png and the document records the
    /// original photo and the map.
    #[arg(long)]
    pub rectify: bool,
    #[command(flatten)]
    pub rectify_how: crate::cmd_rectify::RectifyHow,
    /// Write every element candidate with its features as JSON lines (one photo only; for
    /// scripts/train_elements.py).
    #[arg(long, value_name = "FILE", hide = true)]
    pub dump_candidates: Option<PathBuf>,
    /// Window-probability network weights in place of the embedded ones (for
    /// scripts/train_elements.py).
    #[arg(long, value_name = "FILE", hide = true)]
    pub network: Option<PathBuf>,
}

/// Parses `K/N` with `0 <= K < N`.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected K/N such as 0/4, got {s:?}"))?;
    let whole = |v: &str, what: &str| {
        v.trim().parse::<usize>().map_err(|e| {
            let why = match e.kind() {
                std::num::IntErrorKind::PosOverflow => "is too large",
                _ if v.trim().starts_with('-') => "is negative",
                _ => "is not a whole number",
            };
            format!("{what} in {s:?} {why}: K/N takes whole numbers with 0 <= K < N")
        })
    };
    let k = whole(k, "K")?;
    let n = whole(n, "N")?;
    if n == 0 || k >= n {
        return Err(format!("need 0 <= K < N, got {k}/{n}"));
    }
    Ok((k, n))
}

impl BuildArgs {
    /// Validates the numeric flags into build options.
    fn options(&self) -> Result<BuildOptions, BadInput> {
        let range = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(v)
            } else {
                Err(BadInput(format!(
                    "--{name} must be between {lo} and {hi}, got {}",
                    facade_core::Num(v)
                )))
            }
        };
        let scale = match self.width_m {
            Some(w) => Scale::WidthM(range("width-m", w, 0.01, 10_000.0)?),
            None => Scale::StoreyM(range("storey-m", self.storey_m, 0.5, 20.0)?),
        };
        let elements = facade_split::ElementParams {
            min_score: range("min-score", self.min_score, 0.0, 1.0)?,
            max_work_px: range("work-px", f64::from(self.work_px), 32.0, 4096.0)? as u32,
            dump_candidates: self.dump_candidates.clone(),
            network: self.network.clone(),
            ..facade_split::ElementParams::default()
        };
        Ok(BuildOptions {
            elements,
            window_recess_m: range("window-recess-m", self.window_recess_m, 0.0, 5.0)?,
            door_recess_m: range("door-recess-m", self.door_recess_m, 0.0, 5.0)?,
            sills: self.sills,
            scale,
            ..BuildOptions::default()
        })
    }

    /// Where the document of `photo` goes.
    fn output_for(&self, photo: &Path) -> PathBuf {
        let name = Path::new(photo.file_stem().unwrap_or(photo.as_os_str()))
            .with_extension(facade_core::DOCUMENT_EXTENSION);
        match (&self.out, &self.out_dir) {
            (Some(out), _) => out.clone(),
            (None, Some(dir)) => dir.join(name),
            (None, None) => photo.with_extension(facade_core::DOCUMENT_EXTENSION),
        }
    }
}

/// Runs `facade build`.
pub fn run(args: &BuildArgs) -> anyhow::Result<()> {
    let options = args.options()?;
    let rectify = crate::cmd_rectify::rectify_plan(args.rectify, &args.rectify_how)?;
    let own = |p: &Path| rectify.is_some() && own_rectified_copy(args, p);
    let (mut photos, empty_folders) = crate::cmd_split::expand_inputs_except(&args.inputs, &own)?;
    if let Some((k, n)) = args.shard {
        photos = photos.into_iter().skip(k).step_by(n).collect();
    }
    if args.out.is_some() && photos.len() != 1 {
        return Err(BadInput(format!(
            "--out takes exactly one photo, got {}; use --out-dir",
            photos.len()
        ))
        .into());
    }
    if let Some(dump) = &args.dump_candidates {
        if photos.len() != 1 {
            return Err(BadInput(format!(
                "--dump-candidates takes exactly one photo, got {}",
                photos.len()
            ))
            .into());
        }
        facade_core::check_output(dump, &[photos[0].as_path()], true)?;
    }
    if matches!(rectify, Some(service::RectifyRequest::Corners(_))) && photos.len() != 1 {
        return Err(BadInput(format!(
            "--corners takes exactly one photo, got {}",
            photos.len()
        ))
        .into());
    }
    let outputs: Vec<PathBuf> = photos.iter().map(|p| args.output_for(p)).collect();
    check_distinct_documents(&photos, &outputs)?;
    // Only now, so a command refused for its arguments leaves no empty folder behind.
    if let Some(dir) = &args.out_dir {
        create_out_dir(dir)?;
    }
    let jobs = plan_jobs(args, &photos, &outputs, rectify)?;
    let bar = crate::cmd_split::progress_bar(jobs.len());
    let (mut built, mut skipped, mut failed) = (0usize, 0usize, empty_folders);
    let mut stdout_failed = None;
    for plan in &jobs {
        let job = match plan {
            Plan::Job(job) => job,
            Plan::Refused(e) => {
                failed += 1;
                bar.suspend(|| eprintln!("error: {e:#}"));
                bar.inc(1);
                continue;
            }
        };
        bar.set_message(crate::cmd_split::file_name(&job.photo));
        if job.skip {
            skipped += 1;
        } else {
            let warn = |w: String| bar.suspend(|| eprintln!("warning: {w}"));
            match build_one(job, &options, args.json, &warn) {
                Ok(line) => {
                    built += 1;
                    // Standard output that cannot be written (a full disk) ends the batch:
                    // every later line would be lost too. The document is written.
                    if let Some(Err(e)) = line.map(|l| crate::cmd_doc::write_stdout_line(&l)) {
                        stdout_failed = Some((job.photo.clone(), e));
                        break;
                    }
                }
                Err(e) => {
                    failed += 1;
                    bar.suspend(|| eprintln!("error: {e:#}"));
                }
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let skipped_note = if skipped > 0 {
        " (document exists; --force rebuilds)"
    } else {
        ""
    };
    eprintln!("build: {built} built, {skipped} skipped{skipped_note}, {failed} failed");
    if let Some((lost, e)) = stdout_failed {
        return Err(e.context(format!(
            "the --json line of {} was lost, and the batch stopped after {built} built; the \
             documents are written, so a rerun skips them: rebuild that photo with --force \
             for its line",
            lost.display()
        )));
    }
    if failed > 0 {
        return Err(BadInput(format!(
            "{failed} of {} inputs failed (see above)",
            jobs.len() + empty_folders
        ))
        .into());
    }
    Ok(())
}

/// True when `p` is the rectified copy an earlier `build --rectify` of this command wrote: it
/// is named `STEM.rectified.png`, and the document this command gives photo `STEM` exists and
/// records `p` as its photo. Such a copy is an output, not a photo to build (a rerun in place
/// must see the same list, or its shards would shift); any other file of that name is kept
/// as a photo, and the output policy protects it.
fn own_rectified_copy(args: &BuildArgs, p: &Path) -> bool {
    let Some(name) = p.file_name().and_then(|n| n.to_str()) else {
        return false;
    };
    let suffix = ".rectified.png";
    if name.len() <= suffix.len() || !name.to_ascii_lowercase().ends_with(suffix) {
        return false;
    }
    let photo = p.with_file_name(format!("{}.png", &name[..name.len() - suffix.len()]));
    let document = args.output_for(&photo);
    let Ok(doc) = facade_core::Facade::load(&document) else {
        return false;
    };
    let recorded = doc.photo_path(&document);
    doc.rectified_from().is_some() && facade_core::InputSet::new(&[recorded.as_path()]).contains(p)
}

/// Two photos of one batch may not give the same document (one stem in two folders, or
/// `a.jpg` beside `a.png`): refused before any work, naming both photos.
fn check_distinct_documents(photos: &[PathBuf], outputs: &[PathBuf]) -> Result<(), BadInput> {
    let mut seen = std::collections::HashMap::with_capacity(outputs.len());
    for (photo, out) in photos.iter().zip(outputs) {
        let abs = std::path::absolute(out).unwrap_or_else(|_| out.clone());
        if let Some(first) = seen.insert(abs, photo) {
            return Err(BadInput(format!(
                "{} and {} would both be built as {}; rename one, or build them into \
                 separate --out-dir folders",
                first.display(),
                photo.display(),
                out.display()
            )));
        }
    }
    Ok(())
}

/// Creates `--out-dir` (and its parents); a path that is a file or a special file, or a
/// folder that cannot be made, is the user's to fix (exit 2), named with the reason.
pub(crate) fn create_out_dir(dir: &Path) -> anyhow::Result<()> {
    if let Ok(meta) = std::fs::metadata(dir)
        && !meta.is_dir()
    {
        return Err(anyhow::Error::from(BadInput(format!(
            "{} is not a folder; name a folder for the outputs (it is made when missing)",
            dir.display()
        ))));
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        let message = format!("cannot create the output folder {}: {e}", dir.display());
        // A folder the user may not write to (or a file in its path) is theirs to fix; a
        // full disk or an I/O error is a runtime failure.
        match e.kind() {
            std::io::ErrorKind::PermissionDenied
            | std::io::ErrorKind::NotADirectory
            | std::io::ErrorKind::AlreadyExists
            | std::io::ErrorKind::ReadOnlyFilesystem => BadInput(message).into(),
            _ => anyhow::anyhow!(message),
        }
    })
}

/// Checks every output path before any work: refused paths fail the command, existing
/// documents are skipped unless --force. A photo refused on its own ([`Plan::Refused`]) fails
/// alone in a batch, and fails the command when it is the only one.
fn plan_jobs(
    args: &BuildArgs,
    photos: &[PathBuf],
    outputs: &[PathBuf],
    rectify: Option<service::RectifyRequest>,
) -> anyhow::Result<Vec<Plan>> {
    // Every output is checked against every photo of the command, not only its own: a
    // rectified copy must never replace another photo of the batch.
    let inputs =
        facade_core::InputSet::new(&photos.iter().map(PathBuf::as_path).collect::<Vec<_>>());
    let mut jobs: Vec<Plan> = Vec::with_capacity(photos.len());
    for (photo, out) in photos.iter().zip(outputs) {
        match plan_one(args, photo, out, &inputs, rectify)? {
            Plan::Refused(e) if photos.len() == 1 => return Err(e),
            plan => jobs.push(plan),
        }
    }
    Ok(jobs)
}

/// One photo's plan: its job, or why that photo alone is refused; an error refuses the whole
/// command.
fn plan_one(
    args: &BuildArgs,
    photo: &Path,
    out: &Path,
    inputs: &facade_core::InputSet,
    rectify: Option<service::RectifyRequest>,
) -> anyhow::Result<Plan> {
    // A name a document cannot store fails that photo.
    if let Err(e) = service::require_utf8(photo) {
        return Ok(Plan::Refused(e.into()));
    }
    let skip = match facade_core::check_output_in(out, inputs, args.force) {
        Ok(_) => false,
        Err(facade_core::OutputError::Exists { .. }) => true,
        Err(e) => return Err(e.into()),
    };
    // After the input policy (so an input named as the output is called that), before the
    // skip: an existing image named as the document is no document to keep.
    service::require_document_extension(out)?;
    // A document of an earlier --rectify build stands on its copy: without it, skipping
    // would keep a document nothing can open.
    if skip && rectify.is_some() {
        let png = service::rectified_png_beside(out);
        if !png.exists() {
            return Ok(Plan::Refused(
                BadInput(format!(
                    "{} exists but its rectified photo {} does not; --force rebuilds both",
                    out.display(),
                    png.display()
                ))
                .into(),
            ));
        }
    }
    let rectify = match rectify {
        Some(request) if !skip => {
            let png = service::rectified_png_beside(out);
            service::require_extension(&png, "png")?;
            match facade_core::check_output_in(&png, inputs, args.force) {
                Ok(_) => {}
                // The rectified copy of a photo whose document is missing (a build cut off
                // between the two writes, or a file of the user's) is not replaced.
                Err(facade_core::OutputError::Exists { .. }) => {
                    return Ok(Plan::Refused(leftover_copy(&png, out)));
                }
                // The copy's name is another photo of the batch: that photo is kept.
                Err(e @ facade_core::OutputError::IsInput { .. }) => {
                    return Ok(Plan::Refused(e.into()));
                }
                Err(e) => return Err(e.into()),
            }
            Some((request, png))
        }
        _ => None,
    };
    Ok(Plan::Job(PhotoJob {
        photo: photo.to_path_buf(),
        document: out.to_path_buf(),
        skip,
        rectify,
    }))
}

/// A photo of the batch: its job, or why it is not built.
enum Plan {
    Job(PhotoJob),
    Refused(anyhow::Error),
}

/// The refusal of an existing rectified copy whose document does not exist.
fn leftover_copy(png: &Path, document: &Path) -> anyhow::Error {
    BadInput(format!(
        "{} exists but its document {} does not (a build cut off, or a file of yours); it is \
         not replaced: remove it, or pass --force to replace it",
        png.display(),
        document.display()
    ))
    .into()
}

/// Builds one photo; with `json`, returns its line for standard output. `warn` prints a
/// warning (above a progress bar).
fn build_one(
    job: &PhotoJob,
    options: &BuildOptions,
    json: bool,
    warn: &dyn Fn(String),
) -> anyhow::Result<Option<String>> {
    let done = service::build_photo(job, options)?;
    let b = &done.built;
    match b.scale {
        ScaleSource::StoreyPitch { pitch_px, storey_m } => tracing::info!(
            "{}: scale {:.4} m/px from the median storey pitch {pitch_px:.1} px = {storey_m} m",
            job.photo.display(),
            b.doc.metres_per_px()
        ),
        // Said without -v: a batch's user should know which documents are not to scale, or
        // flat.
        ScaleSource::Default => warn(format!(
            "{}: fewer than two window rows, so no storey pitch to measure: the default scale \
             {} m/px is assumed (pass --width-m)",
            job.photo.display(),
            b.doc.metres_per_px()
        )),
        ScaleSource::Given => {}
    }
    if !b.elements.in_colour {
        warn(format!(
            "{}: a grey photo; the window detector uses colour and finds fewer windows \
             without it (on grey copies of cmp-dev's held-out half, window F1 0.64 against 0.68 \
             in colour)",
            job.photo.display()
        ));
    }
    if b.windows.is_empty() && b.doors.is_empty() {
        warn(format!(
            "{}: no windows or doors found; the document is the photo on flat shapes",
            job.photo.display()
        ));
    }
    if let Some(note) = b.elements.threshold_note(options.elements.min_score) {
        tracing::info!("{}: {note}", job.photo.display());
    }
    if json {
        let round = |v: f64| (v * 100.0).round() / 100.0;
        let boxes = |v: &[[f64; 4]]| -> Vec<[f64; 4]> { v.iter().map(|b| b.map(round)).collect() };
        let line = serde_json::json!({
            "image": crate::cmd_split::file_name(&job.photo),
            "width": b.doc.photo().width_px,
            "height": b.doc.photo().height_px,
            "splits_x": b.splits_x().into_iter().map(round).collect::<Vec<_>>(),
            "splits_y": b.splits_y().into_iter().map(round).collect::<Vec<_>>(),
            "windows": boxes(&b.windows),
            "doors": boxes(&b.doors),
            "build_ms": (done.build_ms * 1000.0).round() / 1000.0,
            "document": job.document.display().to_string(),
        });
        let mut line = line;
        if let Some(from) = b.doc.rectified_from() {
            // The coordinates are the rectified photo's: the line names that photo, so a
            // scorer never reads them as the original's, and the original beside it.
            let rectified = b.doc.photo_path(&job.document);
            line["image"] = serde_json::json!(crate::cmd_split::file_name(&rectified));
            line["source_image"] = serde_json::json!(crate::cmd_split::file_name(&job.photo));
            line["homography"] = serde_json::json!(from.homography);
            line["rectified_photo"] = serde_json::json!(b.doc.photo().path.display().to_string());
        }
        return Ok(Some(line.to_string()));
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::parse_shard;

    #[test]
    fn shards_parse_and_say_what_is_wrong() {
        assert_eq!(parse_shard("0/4"), Ok((0, 4)));
        assert_eq!(parse_shard(" 3 / 4 "), Ok((3, 4)));
        for (bad, why) in [
            ("1/-2", "N in \"1/-2\" is negative"),
            ("0/99999999999999999999", "is too large"),
            ("x/4", "K in \"x/4\" is not a whole number"),
            ("4/4", "need 0 <= K < N"),
            ("0/0", "need 0 <= K < N"),
            ("3", "expected K/N"),
        ] {
            let e = parse_shard(bad).unwrap_err();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }
}
