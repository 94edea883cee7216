//! Shared test helpers.

use facade_core::{Facade, PhotoRef, content_hash_of};

/// A document over a fake `w` x `h` photo at 1 cm per pixel.
pub fn doc(w: u32, h: u32) -> Facade {
    let photo = PhotoRef {
        path: "photo.png".into(),
        width_px: w,
        height_px: h,
        content_hash: content_hash_of(b"not a real photo"),
    };
    Facade::new(photo, 0.01).expect("valid document")
}
