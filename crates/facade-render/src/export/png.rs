//! PNG frames that say they are sRGB: the `image` crate's encoder writes no colour chunk, so
//! viewers and compositors would have to guess. An `sRGB` chunk (rendering intent perceptual)
//! and the `gAMA` chunk the PNG specification pairs with it (1/2.2, for readers without sRGB
//! support) go right after the header.

use crate::{RenderError, RenderResult};

/// Encodes an sRGB RGBA8 image as PNG with `sRGB` and `gAMA` chunks.
pub fn encode_srgb(image: &image::RgbaImage) -> RenderResult<Vec<u8>> {
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| RenderError::Encode {
            what: "PNG",
            detail: e.to_string(),
        })?;
    Ok(with_srgb_chunks(bytes))
}

/// End of the signature (8 bytes) and the IHDR chunk (4 length + 4 type + 13 data + 4 CRC).
const AFTER_IHDR: usize = 33;

/// `png` with `sRGB` and `gAMA` chunks inserted after IHDR; unchanged when it does not start
/// with a PNG signature and IHDR.
pub fn with_srgb_chunks(png: Vec<u8>) -> Vec<u8> {
    if png.len() < AFTER_IHDR || &png[..8] != b"\x89PNG\r\n\x1a\n" || &png[12..16] != b"IHDR" {
        return png;
    }
    let mut out = Vec::with_capacity(png.len() + 29);
    out.extend_from_slice(&png[..AFTER_IHDR]);
    out.extend_from_slice(&chunk(b"sRGB", &[0]));
    out.extend_from_slice(&chunk(b"gAMA", &45455u32.to_be_bytes()));
    out.extend_from_slice(&png[AFTER_IHDR..]);
    out
}

fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut c = Vec::with_capacity(12 + data.len());
    c.extend_from_slice(&(data.len() as u32).to_be_bytes());
    c.extend_from_slice(kind);
    c.extend_from_slice(data);
    let crc = crc32(&c[4..]);
    c.extend_from_slice(&crc.to_be_bytes());
    c
}

/// The CRC-32 of PNG chunks (ISO 3309, reflected polynomial 0xEDB88320), bit by bit: the chunks
/// are a few bytes.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = u32::MAX;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_matches_the_png_specification() {
        // Every PNG ends with IEND, whose CRC is AE 42 60 82.
        assert_eq!(crc32(b"IEND"), 0xAE42_6082);
    }

    #[test]
    fn the_chunks_follow_the_header_and_the_image_still_decodes() {
        let img = image::RgbaImage::from_fn(5, 3, |x, y| {
            image::Rgba([x as u8 * 40, y as u8 * 80, 7, 255])
        });
        let png = encode_srgb(&img).expect("encodes");
        assert_eq!(&png[AFTER_IHDR + 4..AFTER_IHDR + 8], b"sRGB");
        assert_eq!(png[AFTER_IHDR + 8], 0, "perceptual intent");
        assert_eq!(&png[AFTER_IHDR + 17..AFTER_IHDR + 21], b"gAMA");
        let back = image::load_from_memory(&png).expect("decodes").to_rgba8();
        assert_eq!(back, img);
        // The png crate checks every chunk's CRC and reads the colour chunks.
        let decoder = png::Decoder::new(std::io::Cursor::new(&png));
        let reader = decoder.read_info().expect("valid chunks");
        assert!(reader.info().srgb.is_some(), "sRGB chunk read");
    }

    #[test]
    fn other_bytes_are_left_alone() {
        assert_eq!(with_srgb_chunks(b"not a png".to_vec()), b"not a png");
    }
}
