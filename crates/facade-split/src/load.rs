//! Decoding photos into luminance, with limits checked before anything is allocated.

use std::io::{BufRead, Cursor, Seek};
use std::path::Path;

use image::{DynamicImage, ImageError, ImageReader};

use crate::{Luma, SplitError};

/// Size limits for decoding. The header is read first and checked against `max_side_px`, so a
/// file that claims 100,000 x 100,000 px is refused before any pixel buffer exists; the decoder
/// also gets `max_alloc_bytes` as a hard cap on what it allocates. The default is the one set
/// every command shares ([`facade_core::MAX_PHOTO_SIDE_PX`],
/// [`facade_core::MAX_PHOTO_DECODED_BYTES`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoadLimits {
    /// Largest width or height in pixels (default 16,384).
    pub max_side_px: u32,
    /// Largest decoded buffer in bytes (default 2 GiB).
    pub max_alloc_bytes: u64,
}

impl Default for LoadLimits {
    fn default() -> Self {
        Self {
            max_side_px: facade_core::MAX_PHOTO_SIDE_PX,
            max_alloc_bytes: facade_core::MAX_PHOTO_DECODED_BYTES,
        }
    }
}

/// Loads an image file (any format this build of `image` decodes: PNG, JPEG; 8 or 16 bits; grey,
/// grey+alpha, RGB, RGBA) as luminance. Alpha is ignored.
pub fn load_luma(path: &Path, limits: LoadLimits) -> Result<Luma, SplitError> {
    let open = || {
        std::fs::File::open(path)
            .map(std::io::BufReader::new)
            .map_err(|source| SplitError::Io {
                path: path.to_owned(),
                source,
            })
    };
    decode_with(open, path, limits)
}

/// Decodes image bytes in memory; `name` only labels errors.
pub fn decode_luma(bytes: &[u8], name: &Path, limits: LoadLimits) -> Result<Luma, SplitError> {
    decode_with(|| Ok(Cursor::new(bytes)), name, limits)
}

/// Decodes image bytes in memory into luminance and, for a colour image, its 8-bit RGB samples
/// (row-major, `3 * width * height`); `name` only labels errors.
pub fn decode_photo(
    bytes: &[u8],
    name: &Path,
    limits: LoadLimits,
) -> Result<(Luma, Option<Vec<u8>>), SplitError> {
    let image = decode_image(|| Ok(Cursor::new(bytes)), name, limits)?;
    let rgb = image
        .color()
        .has_color()
        .then(|| image.to_rgb8().into_raw());
    Ok((luma_of(image), rgb))
}

fn decode_with<R: BufRead + Seek>(
    open: impl Fn() -> Result<R, SplitError>,
    path: &Path,
    limits: LoadLimits,
) -> Result<Luma, SplitError> {
    decode_image(open, path, limits).map(luma_of)
}

fn decode_image<R: BufRead + Seek>(
    open: impl Fn() -> Result<R, SplitError>,
    path: &Path,
    limits: LoadLimits,
) -> Result<DynamicImage, SplitError> {
    let decode_err = |e: &dyn std::fmt::Display| SplitError::Decode {
        path: path.to_owned(),
        message: e.to_string().trim().to_owned(),
    };
    if jpeg_is_truncated(open()?) {
        return Err(decode_err(
            &"the JPEG data ends before its end-of-image marker: the file is truncated",
        ));
    }
    let reader = |r: R| {
        ImageReader::new(r)
            .with_guessed_format()
            .map_err(|e| decode_err(&e))
    };
    let (width_px, height_px) = reader(open()?)?
        .into_dimensions()
        .map_err(|e| decode_err(&e))?;
    let too_large = || SplitError::TooLarge {
        path: path.to_owned(),
        width_px,
        height_px,
        max_side_px: limits.max_side_px,
        max_alloc_bytes: limits.max_alloc_bytes,
    };
    if width_px > limits.max_side_px || height_px > limits.max_side_px {
        return Err(too_large());
    }
    let mut image_limits = image::Limits::default();
    image_limits.max_image_width = Some(limits.max_side_px);
    image_limits.max_image_height = Some(limits.max_side_px);
    image_limits.max_alloc = Some(limits.max_alloc_bytes);
    let mut r = reader(open()?)?;
    r.limits(image_limits);
    r.decode().map_err(|e| match e {
        ImageError::Limits(_) => too_large(),
        other => decode_err(&other),
    })
}

/// Rec. 709 luma weights in 1/10,000.
const LUMA_WEIGHTS: [u32; 3] = [2126, 7152, 722];

/// Converts a decoded image to luminance. Grey 8/16-bit images are used as they are; colour
/// images become 16-bit luma `(2126 R + 7152 G + 722 B) / 10000` on the 16-bit scale, computed
/// so that an 8-bit image and its 16-bit widening (`v * 257`) give the same samples.
pub fn luma_of(image: DynamicImage) -> Luma {
    let (w, h) = (image.width(), image.height());
    let samples16: Vec<u16> = match image {
        DynamicImage::ImageLuma8(img) => {
            return Luma::from_u8(w, h, img.into_raw()).expect("decoder sizes match");
        }
        DynamicImage::ImageLuma16(img) => img.into_raw(),
        DynamicImage::ImageLumaA8(img) => img.pixels().map(|p| u16::from(p.0[0]) * 257).collect(),
        DynamicImage::ImageLumaA16(img) => img.pixels().map(|p| p.0[0]).collect(),
        DynamicImage::ImageRgb8(img) => img.pixels().map(|p| weigh8(p[0], p[1], p[2])).collect(),
        DynamicImage::ImageRgba8(img) => img.pixels().map(|p| weigh8(p[0], p[1], p[2])).collect(),
        DynamicImage::ImageRgb16(img) => img
            .pixels()
            .map(|p| weigh(u32::from(p[0]), u32::from(p[1]), u32::from(p[2])) as u16)
            .collect(),
        DynamicImage::ImageRgba16(img) => img
            .pixels()
            .map(|p| weigh(u32::from(p[0]), u32::from(p[1]), u32::from(p[2])) as u16)
            .collect(),
        other => other.into_luma16().into_raw(),
    };
    Luma::from_u16(w, h, samples16).expect("decoder sizes match")
}

/// The weighted sum of 16-bit channels, rounded.
fn weigh(r: u32, g: u32, b: u32) -> u32 {
    let [wr, wg, wb] = LUMA_WEIGHTS;
    (wr * r + wg * g + wb * b + 5000) / 10_000
}

/// 8-bit channels scaled to 16 bits (x257) before weighing, so 8- and 16-bit inputs agree.
fn weigh8(r: u8, g: u8, b: u8) -> u16 {
    weigh(257 * u32::from(r), 257 * u32::from(g), 257 * u32::from(b)) as u16
}

/// The luminance of interleaved 8-bit RGB samples (`3 * width * height`), as [`luma_of`]
/// computes it for an RGB image, without a copy of the samples.
pub fn luma_of_rgb8(width_px: u32, height_px: u32, rgb: &[u8]) -> Result<Luma, SplitError> {
    let n = width_px as usize * height_px as usize;
    if rgb.len() != 3 * n {
        return Err(SplitError::BufferSize {
            width_px,
            height_px,
            expected: 3 * n,
            found: rgb.len(),
        });
    }
    let samples = rgb
        .chunks_exact(3)
        .map(|p| weigh8(p[0], p[1], p[2]))
        .collect();
    Luma::from_u16(width_px, height_px, samples)
}

/// [`facade_core::jpeg_is_truncated`] of a seekable file, reading only its first two bytes
/// and its last [`facade_core::JPEG_TAIL_BYTES`].
fn jpeg_is_truncated<R: std::io::Read + Seek>(mut r: R) -> bool {
    use std::io::SeekFrom;
    let mut head = [0u8; 2];
    if r.read_exact(&mut head).is_err() || head != [0xFF, 0xD8] {
        return false;
    }
    let Ok(len) = r.seek(SeekFrom::End(0)) else {
        return false;
    };
    let start = len.saturating_sub(facade_core::JPEG_TAIL_BYTES).max(2);
    if r.seek(SeekFrom::Start(start)).is_err() {
        return false;
    }
    let mut tail = Vec::with_capacity((len - start) as usize);
    if r.read_to_end(&mut tail).is_err() {
        return false;
    }
    facade_core::jpeg_is_truncated(&head, &tail)
}
