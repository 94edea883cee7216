//! The camera's focal length from a photo's EXIF data (`FocalLengthIn35mmFilm`), in pixels.

use std::io::Cursor;

/// Diagonal of the 36 x 24 mm frame the 35 mm equivalent refers to.
const FULL_FRAME_DIAGONAL_MM: f64 = 43.267;

/// The focal length in pixels of a `width x height` photo whose encoded bytes are `bytes`, from
/// its EXIF `FocalLengthIn35mmFilm` tag (the 35 mm equivalent matches the diagonal field of
/// view); `None` when the photo has no such tag or its data is unreadable.
pub fn focal_px(bytes: &[u8], width_px: u32, height_px: u32) -> Option<f64> {
    let reader = image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .ok()?;
    let mut decoder = reader.into_decoder().ok()?;
    let exif = image::ImageDecoder::exif_metadata(&mut decoder).ok()??;
    let mm = focal_35mm(&exif)?;
    let diag = f64::from(width_px).hypot(f64::from(height_px));
    Some(f64::from(mm) * diag / FULL_FRAME_DIAGONAL_MM)
}

/// `FocalLengthIn35mmFilm` (tag 0xA405 in the EXIF IFD) from TIFF-structured EXIF data.
pub fn focal_35mm(tiff: &[u8]) -> Option<u16> {
    let le = match tiff.get(0..2)? {
        b"II" => true,
        b"MM" => false,
        _ => return None,
    };
    let u16_at = |o: usize| -> Option<u16> {
        let b: [u8; 2] = tiff.get(o..o + 2)?.try_into().ok()?;
        Some(if le {
            u16::from_le_bytes(b)
        } else {
            u16::from_be_bytes(b)
        })
    };
    let u32_at = |o: usize| -> Option<u32> {
        let b: [u8; 4] = tiff.get(o..o + 4)?.try_into().ok()?;
        Some(if le {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    };
    if u16_at(2)? != 42 {
        return None;
    }
    // (type, value field offset) of `tag` in the IFD at `ifd`.
    let find = |ifd: usize, tag: u16| -> Option<(u16, usize)> {
        let n = usize::from(u16_at(ifd)?);
        (0..n.min(1000)).find_map(|i| {
            let e = ifd + 2 + 12 * i;
            (u16_at(e)? == tag).then_some((u16_at(e + 2)?, e + 8))
        })
    };
    let ifd0 = u32_at(4)? as usize;
    let (_, exif_ptr) = find(ifd0, 0x8769)?;
    let exif_ifd = u32_at(exif_ptr)? as usize;
    let (kind, value) = find(exif_ifd, 0xA405)?;
    // SHORT (3) as the standard says; LONG (4) from some writers.
    let mm = match kind {
        3 => u16_at(value)?,
        4 => u16::try_from(u32_at(value)?).ok()?,
        _ => return None,
    };
    (mm > 0).then_some(mm)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Little- or big-endian TIFF with IFD0 -> EXIF IFD -> FocalLengthIn35mmFilm = `mm`.
    pub(crate) fn tiff(le: bool, mm: u16) -> Vec<u8> {
        let w16 = |v: u16| if le { v.to_le_bytes() } else { v.to_be_bytes() };
        let w32 = |v: u32| if le { v.to_le_bytes() } else { v.to_be_bytes() };
        let mut t = Vec::new();
        t.extend_from_slice(if le { b"II" } else { b"MM" });
        t.extend_from_slice(&w16(42));
        t.extend_from_slice(&w32(8));
        // IFD0 at 8: one entry, ExifIFDPointer -> 26.
        t.extend_from_slice(&w16(1));
        t.extend_from_slice(&w16(0x8769));
        t.extend_from_slice(&w16(4));
        t.extend_from_slice(&w32(1));
        t.extend_from_slice(&w32(26));
        t.extend_from_slice(&w32(0));
        // EXIF IFD at 26: one entry, FocalLengthIn35mmFilm SHORT.
        t.extend_from_slice(&w16(1));
        t.extend_from_slice(&w16(0xA405));
        t.extend_from_slice(&w16(3));
        t.extend_from_slice(&w32(1));
        t.extend_from_slice(&w16(mm));
        t.extend_from_slice(&w16(0));
        t.extend_from_slice(&w32(0));
        t
    }

    #[test]
    fn reads_the_35mm_focal_in_both_byte_orders() {
        assert_eq!(focal_35mm(&tiff(true, 26)), Some(26));
        assert_eq!(focal_35mm(&tiff(false, 50)), Some(50));
        assert_eq!(focal_35mm(&tiff(true, 0)), None, "0 means unknown");
    }

    #[test]
    fn truncated_or_foreign_data_gives_none() {
        let t = tiff(true, 26);
        for n in 0..t.len() {
            let _ = focal_35mm(&t[..n]);
        }
        assert_eq!(focal_35mm(&t[..30]), None);
        assert_eq!(focal_35mm(b"not tiff data at all"), None);
        // A loop of IFD pointers cannot hang: the pointer here targets IFD0 itself.
        let mut looped = t.clone();
        looped[18..22].copy_from_slice(&8u32.to_le_bytes());
        assert_eq!(focal_35mm(&looped), None);
    }
}
