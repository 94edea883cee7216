//! The service layer under the CLI and the editor: whole-document operations on files, with
//! the input and output policy applied (see `facade_core::check_output`, `open_input`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use facade_core::{PhotoRef, RectifiedFrom};
use facade_split::rectify::{self, Image8, Rectification, RectifyOptions};
use facade_split::{BuildOptions, Built, LoadLimits, Luma};
use image::ImageEncoder as _;

use crate::cli::BadInput;

/// Largest photo file read, in bytes (512 MiB).
pub const MAX_PHOTO_BYTES: u64 = facade_core::MAX_PHOTO_FILE_BYTES;

/// One photo of a batch and where its document goes.
#[derive(Clone, Debug, PartialEq)]
pub struct PhotoJob {
    pub photo: PathBuf,
    pub document: PathBuf,
    /// The document exists and is kept (no --force).
    pub skip: bool,
    /// Rectify the photo first, writing the rectified copy to this PNG beside the document.
    pub rectify: Option<(RectifyRequest, PathBuf)>,
}

/// How to rectify a photo.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RectifyRequest {
    /// From the photo's lines.
    Automatic {
        focal_px: Option<f64>,
        crop: rectify::Crop,
    },
    /// From the facade's four corners in the photo (any order).
    Corners([(f64, f64); 4]),
}

/// A rectified photo, decoded and encoded.
pub struct Rectified {
    pub rect: Rectification,
    /// The rectified pixels (the source's, unchanged, when `rect.unchanged`).
    pub image: Image8,
    pub luma: Luma,
    /// The rectified photo as PNG bytes (sRGB chunks).
    pub png: Vec<u8>,
    pub source_hash: String,
    /// Resampling time in milliseconds (0 when unchanged).
    pub warp_ms: f64,
    /// The focal length came from the photo's EXIF data.
    pub focal_from_exif: bool,
}

/// Rectifies the photo `path` (read as a regular file, decoded within the limits). Errors name
/// the file; a photo without usable lines is bad input (exit 2) that suggests `--corners`.
pub fn rectify_file(path: &Path, request: &RectifyRequest) -> anyhow::Result<Rectified> {
    rectify_pixels(path, &read_pixels(path)?, request)
}

/// A photo decoded for rectification: 8-bit pixels (RGB, or grey for a grey photo), its
/// luminance and the content hash of its bytes.
pub struct Pixels {
    pub image: Image8,
    pub luma: Luma,
    pub hash: String,
    /// The focal length in pixels from the photo's EXIF data, when it has one.
    pub exif_focal_px: Option<f64>,
}

/// Loads a document and checks its render settings against the passes' declarations (a
/// setting of a pass this build does not have, or outside its pass's range, is bad input
/// naming the file), so every command that renders reads a document the renderer takes as is.
pub fn load_document(path: &Path) -> anyhow::Result<facade_core::Facade> {
    load_document_versioned(path).map(|(doc, _)| doc)
}

/// [`load_document`], with the `format_version` the file has.
pub fn load_document_versioned(path: &Path) -> anyhow::Result<(facade_core::Facade, u64)> {
    let (doc, version) = facade_core::Facade::load_versioned(path)?;
    facade_render::check_settings(doc.render_settings())
        .map_err(|e| BadInput(format!("{}: {e}", path.display())))?;
    Ok((doc, version))
}

/// The bytes of `path`, read only when it is a regular file of at most `max_bytes` (special
/// files are refused before anything blocks on them).
pub fn read_input(path: &Path, max_bytes: u64) -> anyhow::Result<Vec<u8>> {
    Ok(facade_core::read_input(path, max_bytes)?)
}

/// The extension of `path` in lower case, when it has one.
pub fn extension_of(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// The luminance of the photo at `path`, read as a regular file within the limits (special
/// files refused before anything blocks on them) and decoded with them.
pub fn read_luma(path: &Path) -> anyhow::Result<Luma> {
    let bytes = read_input(path, MAX_PHOTO_BYTES)?;
    Ok(facade_split::decode_luma(
        &bytes,
        path,
        LoadLimits::default(),
    )?)
}

/// Reads and decodes `path` as a regular file within the limits.
pub fn read_pixels(path: &Path) -> anyhow::Result<Pixels> {
    let bytes = read_input(path, MAX_PHOTO_BYTES)?;
    let (luma, rgb) = facade_split::decode_photo(&bytes, path, LoadLimits::default())?;
    require_two_px(path, luma.width_px(), luma.height_px())?;
    let (w, h) = (luma.width_px(), luma.height_px());
    let image = match rgb {
        Some(rgb) => Image8 {
            width_px: w,
            height_px: h,
            channels: 3,
            data: rgb,
        },
        None => Image8 {
            width_px: w,
            height_px: h,
            channels: 1,
            data: luma_bytes(&luma),
        },
    };
    Ok(Pixels {
        exif_focal_px: rectify::exif::focal_px(&bytes, w, h),
        image,
        luma,
        hash: facade_core::content_hash_of(&bytes),
    })
}

/// Rectifies decoded pixels; `path` names the photo in errors.
pub fn rectify_pixels(
    path: &Path,
    pixels: &Pixels,
    request: &RectifyRequest,
) -> anyhow::Result<Rectified> {
    let Pixels {
        image: source,
        luma,
        hash: source_hash,
        exif_focal_px,
    } = pixels;
    let exif_focal_px = *exif_focal_px;
    let (w, h) = (luma.width_px(), luma.height_px());
    // A focal length given on the command line wins over the photo's EXIF data.
    let (focal_px, focal_from_exif, crop) = match request {
        RectifyRequest::Automatic {
            focal_px: Some(f),
            crop,
        } => (Some(*f), false, *crop),
        RectifyRequest::Automatic {
            focal_px: None,
            crop,
        } => (exif_focal_px, exif_focal_px.is_some(), *crop),
        RectifyRequest::Corners(_) => (None, false, rectify::Crop::default()),
    };
    let options = RectifyOptions {
        focal_px,
        crop,
        ..RectifyOptions::default()
    };
    let rect = match request {
        RectifyRequest::Automatic { .. } => rectify::estimate(luma.view(), &options),
        RectifyRequest::Corners(c) => rectify::from_corners(w, h, *c, &options),
    }
    .with_context(|| format!("cannot rectify {}", path.display()))?;
    let mut rect = rect;
    if focal_from_exif {
        rect.notes.push(format!(
            "focal length {:.0} px from the photo's EXIF data (35 mm equivalent)",
            rect.focal_px
        ));
    }
    let start = Instant::now();
    let (image, warp_ms) = if rect.unchanged {
        (source.clone(), 0.0)
    } else {
        let out = rectify::warp(
            source,
            &rect.homography,
            rect.out_width_px,
            rect.out_height_px,
        );
        (out, start.elapsed().as_secs_f64() * 1e3)
    };
    let (w2, h2) = (image.width_px, image.height_px);
    let (out_luma, color) = if image.channels == 3 {
        (
            facade_split::luma_of_rgb8(w2, h2, &image.data)?,
            image::ExtendedColorType::Rgb8,
        )
    } else {
        (
            Luma::from_u8(w2, h2, image.data.clone())?,
            image::ExtendedColorType::L8,
        )
    };
    let png = encode_png(&image.data, image.width_px, image.height_px, color)
        .context("cannot encode the rectified photo as PNG")?;
    Ok(Rectified {
        rect,
        luma: out_luma,
        image,
        png,
        source_hash: source_hash.clone(),
        warp_ms,
        focal_from_exif,
    })
}

/// PNG bytes of 8-bit samples, with sRGB chunks.
fn encode_png(
    data: &[u8],
    width_px: u32,
    height_px: u32,
    color: image::ExtendedColorType,
) -> anyhow::Result<Vec<u8>> {
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png).write_image(data, width_px, height_px, color)?;
    Ok(facade_render::export::png::with_srgb_chunks(png))
}

/// PNG bytes (sRGB chunks) of 8-bit RGB samples.
pub fn encode_png_rgb(rgb: &[u8], width_px: u32, height_px: u32) -> anyhow::Result<Vec<u8>> {
    encode_png(rgb, width_px, height_px, image::ExtendedColorType::Rgb8)
        .context("cannot encode the photo as PNG")
}

/// 8-bit samples of a luminance image (16-bit ones rounded).
fn luma_bytes(luma: &Luma) -> Vec<u8> {
    match luma.samples() {
        facade_split::Samples::U8(v) => v.clone(),
        facade_split::Samples::U16(v) => v
            .iter()
            .map(|&s| ((u32::from(s) + 128) / 257) as u8)
            .collect(),
    }
}

/// The record a document made from `rectified` keeps of the original photo `source`.
pub fn rectified_from(
    rectified: &Rectified,
    source: &Path,
    document: &Path,
    request: &RectifyRequest,
) -> anyhow::Result<RectifiedFrom> {
    Ok(RectifiedFrom {
        path: stored_photo_path(source, document)?,
        width_px: rectified.rect.width_px,
        height_px: rectified.rect.height_px,
        content_hash: rectified.source_hash.clone(),
        homography: rectified.rect.homography.0,
        corners: match request {
            RectifyRequest::Corners(c) => Some(rectify::sort_corners(*c).map(|(x, y)| [x, y])),
            RectifyRequest::Automatic { .. } => None,
        },
    })
}

/// Rectifies `photo` into `png` (written atomically) and returns the rectified photo with its
/// reference as a document at `document` stores it.
pub fn rectify_for_document(
    photo: &Path,
    png: &Path,
    document: &Path,
    request: &RectifyRequest,
) -> anyhow::Result<(Rectified, PhotoRef, RectifiedFrom)> {
    require_utf8(png)?;
    let r = rectify_file(photo, request)?;
    facade_core::write_atomic(png, &r.png)
        .with_context(|| format!("cannot write {}", png.display()))?;
    let photo_ref = PhotoRef {
        path: stored_photo_path(png, document)?,
        width_px: r.image.width_px,
        height_px: r.image.height_px,
        content_hash: facade_core::content_hash_of(&r.png),
    };
    let from = rectified_from(&r, photo, document, request)?;
    Ok((r, photo_ref, from))
}

/// Where a rectified photo goes by default: beside `path` (the photo `rectify` reads, or the
/// document `new` and `build` write), `STEM.rectified.png`.
pub fn rectified_png_beside(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "photo".into());
    path.with_file_name(format!("{stem}.rectified.png"))
}

/// A built and saved photo.
pub struct BuiltPhoto {
    pub built: Built,
    /// Detection and modeling, decoding and saving excluded.
    pub build_ms: f64,
}

/// A document is written under the `.facade` extension (any case): a document named `b.png`
/// would be taken for an image by every other tool, and `facade` finds documents by it.
pub fn require_document_extension(path: &Path) -> Result<(), BadInput> {
    require_extension(path, facade_core::DOCUMENT_EXTENSION)
}

/// `path` must end in `.ext` (any case), the extension of the format written to it.
pub(crate) fn require_extension(path: &Path, ext: &str) -> Result<(), BadInput> {
    if extension_of(path).as_deref() == Some(ext) {
        return Ok(());
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase());
    if name.as_deref() == Some(&format!(".{ext}")) {
        return Err(BadInput(format!(
            "{} has no name before .{ext}: name the file, such as out.{ext}",
            path.display()
        )));
    }
    Err(BadInput(format!(
        "{} must end in .{ext}: that is the format written",
        path.display()
    )))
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
    let bytes = read_input(path, MAX_PHOTO_BYTES)?;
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
    let (luma, rgb, photo, from) = match &job.rectify {
        Some((request, png)) => {
            let (r, photo, from) = rectify_for_document(&job.photo, png, &job.document, request)?;
            let rgb = (r.image.channels == 3).then_some(r.image.data);
            (r.luma, rgb, photo, Some(from))
        }
        None => {
            let (luma, rgb, content_hash) = read_photo(&job.photo, LoadLimits::default())?;
            let photo = PhotoRef {
                path: stored_photo_path(&job.photo, &job.document)?,
                width_px: luma.width_px(),
                height_px: luma.height_px(),
                content_hash,
            };
            (luma, rgb, photo, None)
        }
    };
    let start = Instant::now();
    let mut built = facade_split::build_rgb(luma.view(), rgb.as_deref(), photo, options)
        .with_context(|| format!("cannot build {}", job.photo.display()))?;
    let build_ms = start.elapsed().as_secs_f64() * 1e3;
    built.doc.set_rectified_from(from)?;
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
        if let Some(path) = path {
            require_extension(path, ext)?;
        }
    }
    facade_core::check_outputs(&outputs, inputs, force)?;
    Ok(())
}

// Files the CLI and the editor both write: renders, GLB exports, photo references.

/// The photo reference for a photo, with its path relative to the document's folder when the
/// photo lies in or below it. The photo is decoded in full (a regular file, within the
/// limits): a cut or corrupt photo is refused here, not when the document is rendered; size
/// and hash come from the bytes decoded.
pub fn photo_ref(photo: &Path, document: &Path) -> anyhow::Result<PhotoRef> {
    let (luma, _, content_hash) = read_photo(photo, LoadLimits::default())?;
    require_two_px(photo, luma.width_px(), luma.height_px())?;
    Ok(PhotoRef {
        path: stored_photo_path(photo, document)?,
        width_px: luma.width_px(),
        height_px: luma.height_px(),
        content_hash,
    })
}

/// Where and how to render, for [`render_to_files`] (also used by `facade demo`).
pub struct RenderJob<'a> {
    pub doc: &'a facade_core::Facade,
    pub photo: &'a facade_render::PhotoImage,
    pub camera: &'a facade_core::OrbitCamera,
    pub settings: &'a facade_core::RenderSettings,
    pub sky: &'a facade_render::SkySource,
    pub size: (u32, u32),
    pub backend: facade_render::Backend,
    pub png: Option<&'a Path>,
    pub exr: Option<&'a Path>,
}

/// Renders one frame and writes the PNG and/or EXR. Warnings go to stderr.
pub fn render_to_files(job: &RenderJob<'_>) -> anyhow::Result<facade_render::FrameStats> {
    let ctx = facade_render::RenderContext::new(&facade_render::ContextOptions {
        backend: job.backend,
        prefer_software: false,
    })?;
    let req = facade_render::OffscreenRequest {
        doc: job.doc,
        photo: job.photo,
        camera: job.camera,
        settings: job.settings,
        sky: job.sky,
        width_px: job.size.0,
        height_px: job.size.1,
        layers: job.exr.is_some(),
    };
    let frame = facade_render::render_offscreen(&ctx, &req)?;
    for w in &frame.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(png) = job.png {
        let bytes = facade_render::export::png::encode_srgb(&frame.color)?;
        facade_core::write_atomic(png, &bytes)
            .with_context(|| format!("cannot write {}", png.display()))?;
    }
    if let (Some(exr), Some(layers)) = (job.exr, &frame.layers) {
        facade_render::export::exr::write_exr(exr, layers)?;
    }
    Ok(frame.stats)
}

/// Writes the GLB of `doc`, whose photo (already checked) is `photo`, found at `photo_path`:
/// one closed slab, or with `closed` a closed box per leaf. PNG and JPEG photos are embedded as
/// they are; others are re-encoded as PNG.
pub fn export_glb(
    doc: &facade_core::Facade,
    photo: &facade_render::PhotoImage,
    photo_path: &Path,
    out: &Path,
    closed: bool,
) -> anyhow::Result<()> {
    let embedded = match std::fs::read(photo_path)
        .ok()
        .and_then(facade_render::export::glb::EmbeddedImage::from_encoded)
    {
        Some(e) => e,
        None => facade_render::export::glb::EmbeddedImage::png(&photo.rgba)?,
    };
    let back_z = facade_render::slab_back_z(&doc.leaf_boxes());
    let faces = if closed {
        facade_render::Faces::Closed { back_z }
    } else {
        facade_render::Faces::Solid { back_z }
    };
    let scene = facade_render::Scene::from_facade_faces(doc, doc.render_settings(), faces);
    facade_render::export::glb::write_glb(out, &scene, &embedded)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::require_extension;
    use std::path::Path;

    #[test]
    fn an_output_must_carry_its_formats_extension() {
        assert!(require_extension(Path::new("a/b.PNG"), "png").is_ok());
        let e = require_extension(Path::new("b.jpg"), "png").unwrap_err().0;
        assert!(e.contains("b.jpg must end in .png"), "{e}");
        let e = require_extension(Path::new("d/.facade"), "facade")
            .unwrap_err()
            .0;
        assert!(e.contains("d/.facade has no name before .facade"), "{e}");
    }
}
