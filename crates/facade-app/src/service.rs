//! The service layer under the CLI and the editor: whole-document operations on files, with
//! the input and output policy applied (see `facade_core::check_output`, `open_input`).

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use facade_core::PhotoRef;
use facade_split::{BuildOptions, Built, LoadLimits, Luma};

use crate::cli::BadInput;

/// Largest photo file read, in bytes (512 MiB).
pub const MAX_PHOTO_BYTES: u64 = 512 << 20;

/// One photo of a batch and where its document goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PhotoJob {
    pub photo: PathBuf,
    pub document: PathBuf,
    /// The document exists and is kept (no --force).
    pub skip: bool,
}

/// A built and saved photo.
pub struct BuiltPhoto {
    pub built: Built,
    /// Detection and modeling, decoding and saving excluded.
    pub build_ms: f64,
}

/// Documents store paths as JSON strings: a path that is not UTF-8 is refused up front.
pub fn require_utf8(path: &Path) -> Result<(), BadInput> {
    if path.to_str().is_some() {
        return Ok(());
    }
    Err(BadInput(format!(
        "the path {} is not valid UTF-8; documents store paths as text, so rename the file",
        path.display()
    )))
}

/// A photo read as a regular file (special files refused), decoded with limits, with the
/// content hash of exactly the bytes decoded.
pub fn read_photo(
    path: &Path,
    limits: LoadLimits,
) -> anyhow::Result<(Luma, Option<Vec<u8>>, String)> {
    let (file, size) = facade_core::open_input(path, MAX_PHOTO_BYTES)?;
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(MAX_PHOTO_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {}", path.display()))?;
    decode_photo_bytes(path, &bytes, limits)
}

/// [`read_photo`] on bytes already read; `path` names the photo in errors.
pub fn decode_photo_bytes(
    path: &Path,
    bytes: &[u8],
    limits: LoadLimits,
) -> anyhow::Result<(Luma, Option<Vec<u8>>, String)> {
    let (luma, rgb) = facade_split::decode_photo(bytes, path, limits)?;
    require_two_px(path, luma.width_px(), luma.height_px())?;
    Ok((luma, rgb, facade_core::content_hash_of(bytes)))
}

/// A facade photo needs at least 2 px on each side (the document's smallest shape).
pub fn require_two_px(path: &Path, width_px: u32, height_px: u32) -> Result<(), BadInput> {
    if width_px >= 2 && height_px >= 2 {
        return Ok(());
    }
    Err(BadInput(format!(
        "{} is {width_px} x {height_px} px; a facade photo needs at least 2 px on each side",
        path.display()
    )))
}

/// The photo path as a document at `document` stores it: relative to the document's folder
/// when the photo lies in or below it, absolute otherwise.
pub fn stored_photo_path(photo: &Path, document: &Path) -> anyhow::Result<PathBuf> {
    let abs = |p: &Path| {
        let p = if p.as_os_str().is_empty() {
            Path::new(".")
        } else {
            p
        };
        std::path::absolute(p).with_context(|| format!("cannot resolve {}", p.display()))
    };
    let doc_dir = abs(document.parent().unwrap_or(Path::new("")))?;
    let photo_abs = abs(photo)?;
    Ok(photo_abs
        .strip_prefix(&doc_dir)
        .map_or(photo_abs.clone(), Path::to_path_buf))
}

/// Reads, builds and atomically saves one photo's document.
pub fn build_photo(job: &PhotoJob, options: &BuildOptions) -> anyhow::Result<BuiltPhoto> {
    require_utf8(&job.photo)?;
    require_utf8(&job.document)?;
    let (luma, rgb, content_hash) = read_photo(&job.photo, LoadLimits::default())?;
    let photo = PhotoRef {
        path: stored_photo_path(&job.photo, &job.document)?,
        width_px: luma.width_px(),
        height_px: luma.height_px(),
        content_hash,
    };
    let start = Instant::now();
    let built = facade_split::build_rgb(luma.view(), rgb.as_deref(), photo, options)
        .with_context(|| format!("cannot build {}", job.photo.display()))?;
    let build_ms = start.elapsed().as_secs_f64() * 1e3;
    built.doc.save(&job.document)?;
    Ok(BuiltPhoto { built, build_ms })
}

/// The output policy for a command's outputs (see `facade_core::check_outputs`), plus: each
/// named output must carry the extension of the format written (case-insensitive), so a PNG is
/// never written under `.jpg` nor an EXR under `.png`.
pub fn check_outputs_with_extensions(
    named: &[(Option<&Path>, &str)],
    inputs: &[&Path],
    force: bool,
) -> anyhow::Result<()> {
    let outputs: Vec<&Path> = named.iter().filter_map(|(p, _)| *p).collect();
    for (path, ext) in named {
        let Some(path) = path else { continue };
        let found = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if found.as_deref() != Some(*ext) {
            return Err(BadInput(format!(
                "{} must end in .{ext}: that is the format written",
                path.display()
            ))
            .into());
        }
    }
    facade_core::check_outputs(&outputs, inputs, force)?;
    Ok(())
}
