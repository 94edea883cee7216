//! Test documents, a synthetic photo, shared GPU contexts and image comparison.

use std::path::PathBuf;
use std::sync::OnceLock;

use facade_core::{Axis, Facade, Material, PhotoRef, ShapeId};
use facade_render::{Backend, ContextOptions, PhotoImage, RenderContext};
use image::{Rgba, RgbaImage};

pub const PHOTO_W: u32 = 64;
pub const PHOTO_H: u32 = 48;
/// The windows of the synthetic photo, photo pixels `[x0, x1)` by rows `[12, 36)`.
pub const WINDOW_COLUMNS: [(u32, u32); 2] = [(8, 24), (40, 56)];
pub const WINDOW_ROWS: (u32, u32) = (12, 36);

/// A 64x48 brick wall with two dark windows with light frames.
pub fn test_photo() -> RgbaImage {
    RgbaImage::from_fn(PHOTO_W, PHOTO_H, |x, y| {
        let in_window = WINDOW_COLUMNS.iter().any(|&(x0, x1)| (x0..x1).contains(&x))
            && (WINDOW_ROWS.0..WINDOW_ROWS.1).contains(&y);
        let frame = WINDOW_COLUMNS
            .iter()
            .any(|&(x0, x1)| x == x0 || x == x1 - 1)
            || y == WINDOW_ROWS.0
            || y == WINDOW_ROWS.1 - 1;
        if in_window && frame {
            Rgba([230, 225, 210, 255])
        } else if in_window {
            Rgba([40, 55, 80, 255])
        } else if y % 4 == 0 || (x + 4 * ((y / 4) % 2)) % 8 == 0 {
            Rgba([120, 100, 90, 255])
        } else {
            Rgba([175, 95, 70, 255])
        }
    })
}

pub fn photo_ref() -> PhotoRef {
    PhotoRef {
        path: "photo.png".into(),
        width_px: PHOTO_W,
        height_px: PHOTO_H,
        content_hash: format!("sha256:{}", "0".repeat(64)),
    }
}

pub fn photo_image() -> PhotoImage {
    PhotoImage::from_rgba(test_photo())
}

/// A document over the synthetic photo, 10 cm per pixel (6.4 m x 4.8 m).
pub fn flat_doc() -> Facade {
    Facade::new(photo_ref(), 0.1).expect("valid document")
}

/// The whole facade as one box protruding 0.8 m.
pub fn single_box() -> Facade {
    let mut doc = flat_doc();
    let root = doc.tree().root();
    doc.set_depth(&[root], 0.8).expect("depth");
    doc
}

/// Three rows; the middle one split into wall, window, wall, window, wall. Returns the document
/// and the two window leaves.
pub fn window_grid(depth_m: f64) -> (Facade, [ShapeId; 2]) {
    let mut doc = flat_doc();
    let root = doc.tree().root();
    let rows = doc.split(root, Axis::Y, &[12.0, 36.0]).expect("rows");
    let cols = doc
        .split(rows[1], Axis::X, &[8.0, 24.0, 40.0, 56.0])
        .expect("columns");
    let windows = [cols[1], cols[3]];
    doc.set_depth(&windows, depth_m).expect("depth");
    (doc, windows)
}

/// The window grid with glass windows.
pub fn glass_grid() -> Facade {
    let (mut doc, windows) = window_grid(-0.4);
    doc.set_material(&windows, Material::GLASS)
        .expect("material");
    doc
}

/// Backends the image tests run on: `FACADE_TEST_BACKENDS` (comma list), default `vulkan,gl`.
pub fn test_backends() -> Vec<Backend> {
    let list = std::env::var("FACADE_TEST_BACKENDS").unwrap_or_else(|_| "vulkan,gl".into());
    list.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.parse().expect("backend name"))
        .collect()
}

/// One shared context per backend for the whole test binary (tests run in parallel threads).
pub fn context(backend: Backend) -> &'static RenderContext {
    static VULKAN: OnceLock<Result<RenderContext, String>> = OnceLock::new();
    static GL: OnceLock<Result<RenderContext, String>> = OnceLock::new();
    static OTHER: OnceLock<Result<RenderContext, String>> = OnceLock::new();
    let cell = match backend {
        Backend::Vulkan => &VULKAN,
        Backend::Gl => &GL,
        _ => &OTHER,
    };
    let made = cell.get_or_init(|| {
        RenderContext::new(&ContextOptions {
            backend,
            prefer_software: true,
        })
        .map_err(|e| e.to_string())
    });
    match made {
        Ok(ctx) => ctx,
        Err(e) => panic!(
            "GPU test needs a {backend:?} adapter and found none: {e}\n\
             Install the software drivers (Debian/Ubuntu: apt-get install mesa-vulkan-drivers libegl-mesa0 libgl1-mesa-dri) \
             or set FACADE_TEST_BACKENDS to the backends this machine has."
        ),
    }
}

pub fn references_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/references")
}

/// Pixel comparison result: share of pixels whose largest channel difference exceeds the
/// tolerance, and the largest difference seen.
pub fn differing_share(a: &RgbaImage, b: &RgbaImage, tolerance: u8) -> (f64, u8) {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes differ");
    let mut over = 0usize;
    let mut worst = 0u8;
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d = (0..4).map(|c| p.0[c].abs_diff(q.0[c])).max().unwrap_or(0);
        worst = worst.max(d);
        if d > tolerance {
            over += 1;
        }
    }
    (over as f64 / (a.width() * a.height()) as f64, worst)
}
