//! The built-in sample facade: a generated photo, split automatically, windows recessed and
//! glazed. `facade` with no arguments opens it; `facade demo` renders it.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use facade_core::{Facade, Material, PhotoRef};
use facade_split::synth::{SynthSpec, generate};

/// Pixel size of the sample photo.
pub const SAMPLE_SIZE_PX: (u32, u32) = (640, 480);
/// Scale of the sample: the facade is 16 m wide.
pub const SAMPLE_METRES_PER_PX: f64 = 0.025;
/// The sample photo's file name in the folder [`build`] writes it to.
pub const SAMPLE_PHOTO: &str = "sample-facade.png";
/// How far the sample's windows sit back from the wall, metres.
pub const WINDOW_RECESS_M: f64 = -0.25;

/// Writes the sample photo into `dir` and returns the document over it and the photo's path.
/// The document's photo path is absolute, so it can be saved anywhere.
pub fn build(dir: &Path) -> anyhow::Result<(Facade, PathBuf)> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let spec = SynthSpec {
        width_px: SAMPLE_SIZE_PX.0,
        height_px: SAMPLE_SIZE_PX.1,
        seed: 7,
        ..SynthSpec::default()
    };
    let facade = generate(&spec);
    let photo = dir.join(SAMPLE_PHOTO);
    let mut png = Vec::new();
    facade
        .rgb
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .context("cannot encode the sample photo")?;
    facade_core::write_atomic(&photo, &png)
        .with_context(|| format!("cannot write {}", photo.display()))?;
    let photo_ref = PhotoRef {
        path: std::path::absolute(&photo)?,
        width_px: spec.width_px,
        height_px: spec.height_px,
        content_hash: facade_core::content_hash_of(&png),
    };
    let luma = facade.luma();
    let options = facade_split::SubdivideOptions::default();
    let mut doc = facade_split::subdivide(luma.view(), photo_ref, SAMPLE_METRES_PER_PX, &options)?;
    let windows = window_leaves(&doc, &facade.truth_x, &facade.truth_y);
    if !windows.is_empty() {
        doc.set_depth(&windows, WINDOW_RECESS_M)?;
        doc.set_material(&windows, Material::GLASS)?;
    }
    Ok((doc, photo))
}

/// Leaves whose centre lies inside a window of the generated photo (between a pair of
/// consecutive ground-truth lines on both axes).
fn window_leaves(doc: &Facade, truth_x: &[f64], truth_y: &[f64]) -> Vec<facade_core::ShapeId> {
    let inside = |v: f64, lines: &[f64]| lines.chunks_exact(2).any(|p| v > p[0] && v < p[1]);
    doc.tree()
        .leaves()
        .filter(|l| {
            let (cx, cy) = ((l.rect.x0 + l.rect.x1) / 2.0, (l.rect.y0 + l.rect.y1) / 2.0);
            inside(cx, truth_x)
                && inside(cy, truth_y)
                && l.rect.width() < doc.photo().width_px as f64 / 3.0
        })
        .map(|l| l.id)
        .collect()
}
