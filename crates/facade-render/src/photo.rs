//! The photo of a document as an image: found, checked against its hash, decoded, and fitted to
//! the device's texture limit.

use std::path::Path;

use facade_core::{Facade, PhotoError};
use image::RgbaImage;

use crate::{RenderError, RenderResult};

/// Reads and decodes an image file (a photo, a sky) as every command does: only a regular
/// file of at most [`facade_core::MAX_PHOTO_FILE_BYTES`] is read (a FIFO or a device is
/// refused before anything blocks on it), a JPEG cut short is refused (a decoder would fill
/// the missing part), and a header over the shared limits is refused before any pixel buffer
/// exists. The error says what is wrong with the file.
pub(crate) fn read_image_file(path: &Path) -> Result<image::DynamicImage, String> {
    // The caller names the file, so the reason alone.
    let bytes =
        facade_core::read_input(path, facade_core::MAX_PHOTO_FILE_BYTES).map_err(|e| match e {
            facade_core::InputError::Open { source, .. } => source.to_string(),
            facade_core::InputError::NotRegular { kind, .. } => {
                format!("it is {kind}, not a regular file; only regular files are read")
            }
            facade_core::InputError::TooLarge { size, max, .. } => {
                format!("it is {size} bytes; files over {max} bytes are refused")
            }
        })?;
    if facade_core::jpeg_bytes_truncated(&bytes) {
        return Err(
            "the JPEG data ends before its end-of-image marker: the file is truncated".into(),
        );
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(facade_core::MAX_PHOTO_SIDE_PX);
    limits.max_image_height = Some(facade_core::MAX_PHOTO_SIDE_PX);
    limits.max_alloc = Some(facade_core::MAX_PHOTO_DECODED_BYTES);
    let mut reader = image::ImageReader::new(std::io::Cursor::new(&bytes))
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    reader.limits(limits);
    reader.decode().map_err(|e| match e {
        image::ImageError::Limits(_) => format!(
            "it is over the limit every command shares, {} px per side or {} bytes decoded; \
             downscale it first",
            facade_core::MAX_PHOTO_SIDE_PX,
            facade_core::MAX_PHOTO_DECODED_BYTES
        ),
        other => other.to_string(),
    })
}

/// A decoded photo, with what was noticed while loading it.
#[derive(Clone, Debug)]
pub struct PhotoImage {
    pub rgba: RgbaImage,
    /// Messages for the user (a changed photo that was allowed, a downscale).
    pub warnings: Vec<String>,
}

impl PhotoImage {
    /// An in-memory photo.
    pub fn from_rgba(rgba: RgbaImage) -> Self {
        Self {
            rgba,
            warnings: Vec::new(),
        }
    }

    /// Loads the photo of the document saved at `doc_path`. A photo whose content hash differs
    /// from the document's is refused unless `allow_changed`; then it is used with a warning.
    pub fn load(doc: &Facade, doc_path: &Path, allow_changed: bool) -> RenderResult<Self> {
        let mut warnings = Vec::new();
        let path = match doc.verify_photo(doc_path) {
            Ok(path) => path,
            Err(PhotoError::Changed { path, .. }) if allow_changed => {
                warnings.push(PhotoError::allowed_change(&path));
                path
            }
            Err(e) => return Err(e.into()),
        };
        let rgba = read_image_file(&path)
            .map_err(|detail| RenderError::PhotoDecode {
                path: path.clone(),
                detail,
            })?
            .to_rgba8();
        let want = (doc.photo().width_px, doc.photo().height_px);
        if rgba.dimensions() != want {
            if !allow_changed {
                return Err(RenderError::PhotoSize {
                    path,
                    found_w: rgba.width(),
                    found_h: rgba.height(),
                    want_w: want.0,
                    want_h: want.1,
                });
            }
            warnings.push(format!(
                "{}; {}",
                PhotoError::size_differs(&path, rgba.dimensions(), want),
                PhotoError::SIZE_ALLOWED
            ));
        }
        Ok(Self { rgba, warnings })
    }

    /// The image fitted into `max_side_px` (aspect kept), with a warning when it had to shrink.
    pub fn fitted(&self, max_side_px: u32) -> (RgbaImage, Option<String>) {
        let (w, h) = self.rgba.dimensions();
        if w <= max_side_px && h <= max_side_px {
            return (self.rgba.clone(), None);
        }
        let scale = f64::from(max_side_px) / f64::from(w.max(h));
        let nw = ((f64::from(w) * scale).floor() as u32).clamp(1, max_side_px);
        let nh = ((f64::from(h) * scale).floor() as u32).clamp(1, max_side_px);
        let small =
            image::imageops::resize(&self.rgba, nw, nh, image::imageops::FilterType::Triangle);
        let warning = format!(
            "the photo is {w}x{h} px, larger than this device's texture limit of {max_side_px} px; it was downscaled to {nw}x{nh} px"
        );
        (small, Some(warning))
    }
}

/// The mip chain of an image, halving down to 1x1 (box filter via `Triangle`).
pub fn mip_chain(base: RgbaImage) -> Vec<RgbaImage> {
    let mut levels = vec![base];
    loop {
        let last = levels.last().expect("at least the base level");
        let (w, h) = last.dimensions();
        if w == 1 && h == 1 {
            break;
        }
        let next = image::imageops::resize(
            last,
            (w / 2).max(1),
            (h / 2).max(1),
            image::imageops::FilterType::Triangle,
        );
        levels.push(next);
    }
    levels
}
