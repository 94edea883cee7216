//! The demo-like scene the examples measure: a 1024x768 synthetic facade photo at 1.5 cm per
//! pixel, five floors of six glass windows recessed 0.25 m.

use facade_core::{Axis, Facade, Material, PhotoRef};
use image::{Rgba, RgbaImage};

pub const W: u32 = 1024;
pub const H: u32 = 768;
pub const FLOORS: u32 = 5;
pub const COLUMNS: u32 = 6;

pub fn photo() -> RgbaImage {
    let (fh, cw) = (H / FLOORS, W / COLUMNS);
    RgbaImage::from_fn(W, H, |x, y| {
        let (fx, fy) = (x % cw, y % fh);
        let window = (cw / 4..cw * 3 / 4).contains(&fx) && (fh / 4..fh * 3 / 4).contains(&fy);
        if window {
            Rgba([50, 60, 80, 255])
        } else if y % 12 == 0 || (x + 12 * ((y / 12) % 2)) % 24 == 0 {
            Rgba([120, 105, 95, 255])
        } else {
            Rgba([180, 100, 75, 255])
        }
    })
}

pub fn document() -> Facade {
    let hash = format!("sha256:{}", "0".repeat(64));
    let photo = PhotoRef {
        path: "demo.png".into(),
        width_px: W,
        height_px: H,
        content_hash: hash,
    };
    let mut doc = Facade::new(photo, 0.015).expect("document");
    let (fh, cw) = (f64::from(H / FLOORS), f64::from(W / COLUMNS));
    let root = doc.tree().root();
    let floors = doc.split(
        root,
        Axis::Y,
        &(1..FLOORS).map(|i| f64::from(i) * fh).collect::<Vec<_>>(),
    );
    let mut windows = Vec::new();
    for floor in floors.expect("floors") {
        let top = doc.tree().get(floor).expect("floor").rect.y0;
        let bands = doc
            .split(floor, Axis::Y, &[top + fh / 4.0, top + fh * 3.0 / 4.0])
            .expect("bands");
        let xs: Vec<f64> = (0..COLUMNS)
            .flat_map(|c| {
                [
                    f64::from(c) * cw + cw / 4.0,
                    f64::from(c) * cw + cw * 3.0 / 4.0,
                ]
            })
            .collect();
        let cells = doc.split(bands[1], Axis::X, &xs).expect("cells");
        windows.extend(cells.iter().skip(1).step_by(2).copied());
    }
    doc.set_depth(&windows, -0.25).expect("depth");
    doc.set_material(&windows, Material::GLASS).expect("glass");
    doc
}
