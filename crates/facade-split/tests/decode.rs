//! Decoding errors are typed and name the file; huge headers never allocate.

use std::io::Cursor;
use std::path::Path;

use facade_split::{LoadLimits, SplitError, decode_luma, load_luma};

fn png_bytes(w: u32, h: u32) -> Vec<u8> {
    let img = image::GrayImage::from_fn(w, h, |x, y| image::Luma([((x * 7 + y * 3) % 256) as u8]));
    let mut out = Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .expect("encodes");
    out.into_inner()
}

/// CRC-32 (IEEE) as PNG chunks need it.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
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

fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut body = kind.to_vec();
    body.extend_from_slice(data);
    let mut out = (data.len() as u32).to_be_bytes().to_vec();
    out.extend_from_slice(&body);
    out.extend_from_slice(&crc32(&body).to_be_bytes());
    out
}

/// A PNG whose header claims `w x h` RGB pixels, with a token IDAT and IEND.
fn png_claiming(w: u32, h: u32) -> Vec<u8> {
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    out.extend(chunk(b"IHDR", &ihdr));
    out.extend(chunk(
        b"IDAT",
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    ));
    out.extend(chunk(b"IEND", &[]));
    out
}

#[test]
fn valid_png_decodes() {
    let l = decode_luma(
        &png_bytes(40, 30),
        Path::new("ok.png"),
        LoadLimits::default(),
    )
    .expect("decodes");
    assert_eq!((l.width_px(), l.height_px()), (40, 30));
}

#[test]
fn truncated_png_is_a_decode_error_naming_the_file() {
    let bytes = png_bytes(64, 64);
    for cut in [bytes.len() / 2, 40, 8, 0] {
        let err =
            decode_luma(&bytes[..cut], Path::new("cut.png"), LoadLimits::default()).unwrap_err();
        assert!(matches!(err, SplitError::Decode { .. }), "{cut}: {err:?}");
        assert!(err.to_string().contains("cut.png"), "{err}");
        assert!(err.is_bad_input());
    }
}

#[test]
fn huge_header_is_too_large_without_allocating() {
    let bytes = png_claiming(100_000, 100_000);
    let err = decode_luma(&bytes, Path::new("huge.png"), LoadLimits::default()).unwrap_err();
    match &err {
        SplitError::TooLarge {
            width_px,
            height_px,
            ..
        } => assert_eq!((*width_px, *height_px), (100_000, 100_000)),
        other => panic!("expected TooLarge, got {other:?}"),
    }
    assert!(
        err.to_string().contains("huge.png") && err.to_string().contains("100000"),
        "{err}"
    );
    // Within the side limit but over the allocation cap: refused by the decoder's limits.
    let limits = LoadLimits {
        max_side_px: 40_000,
        max_alloc_bytes: 1 << 20,
    };
    let err = decode_luma(&png_claiming(30_000, 30_000), Path::new("big.png"), limits).unwrap_err();
    assert!(matches!(err, SplitError::TooLarge { .. }), "{err:?}");
}

#[test]
fn files_on_disk_name_their_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("broken.jpg");
    std::fs::write(&path, b"\xff\xd8\xff\xe0 not really a jpeg").expect("writes");
    let err = load_luma(&path, LoadLimits::default()).unwrap_err();
    assert!(
        matches!(err, SplitError::Decode { .. }) && err.to_string().contains("broken.jpg"),
        "{err}"
    );
    let err = load_luma(&dir.path().join("missing.png"), LoadLimits::default()).unwrap_err();
    assert!(
        matches!(err, SplitError::Io { .. }) && err.to_string().contains("missing.png"),
        "{err}"
    );
}

#[test]
fn luma_of_rgb8_matches_luma_of_an_rgb_image() {
    let img = image::RgbImage::from_fn(7, 5, |x, y| {
        image::Rgb([(x * 37) as u8, (y * 51) as u8, (x * y * 13) as u8])
    });
    let want = facade_split::luma_of(image::DynamicImage::ImageRgb8(img.clone()));
    let got = facade_split::luma_of_rgb8(7, 5, img.as_raw()).unwrap();
    assert_eq!(got, want);
    assert!(facade_split::luma_of_rgb8(7, 5, &img.as_raw()[1..]).is_err());
}
