//! Multilayer OpenEXR of a frame: `color` (linear R, G, B, A), `depth` (Z, view depth in
//! metres, 0 where nothing was drawn) and `normal` (X, Y, Z, view-space unit normal).

use std::path::Path;

use exr::prelude::*;

use crate::sky_image::srgb_to_linear;
use crate::{Layers, RenderError, RenderResult};

/// Writes `color` (sRGB RGBA8, converted to linear) and `layers` into one EXR file.
pub fn write_exr(path: &Path, color: &image::RgbaImage, layers: &Layers) -> RenderResult<()> {
    let (w, h) = color.dimensions();
    if (w, h) != (layers.width_px, layers.height_px) {
        return Err(RenderError::Write {
            path: path.to_owned(),
            detail: "colour and layers differ in size".into(),
        });
    }
    let size = (w as usize, h as usize);
    let channel = |name: &str, values: Vec<f32>| AnyChannel::new(name, FlatSamples::F32(values));
    let color_channel = |c: usize| {
        color
            .pixels()
            .map(|p| {
                if c == 3 {
                    f32::from(p.0[3]) / 255.0
                } else {
                    srgb_to_linear(f32::from(p.0[c]) / 255.0)
                }
            })
            .collect()
    };
    let data = |c: usize| {
        layers
            .normal_depth
            .iter()
            .map(|t| t[c])
            .collect::<Vec<f32>>()
    };
    let layer = |name: &str, channels: Vec<AnyChannel<FlatSamples>>| {
        Layer::new(
            size,
            LayerAttributes::named(name),
            Encoding::SMALL_LOSSLESS,
            AnyChannels::sort(SmallVec::from_vec(channels)),
        )
    };
    let color_layer = layer(
        "color",
        vec![
            channel("R", color_channel(0)),
            channel("G", color_channel(1)),
            channel("B", color_channel(2)),
            channel("A", color_channel(3)),
        ],
    );
    let depth_layer = layer("depth", vec![channel("Z", data(3))]);
    let normal_layer = layer(
        "normal",
        vec![
            channel("X", data(0)),
            channel("Y", data(1)),
            channel("Z", data(2)),
        ],
    );
    let image = Image::from_layers(
        ImageAttributes::new(IntegerBounds::from_dimensions(size)),
        vec![color_layer, depth_layer, normal_layer],
    );
    image.write().to_file(path).map_err(|e| RenderError::Write {
        path: path.to_owned(),
        detail: e.to_string(),
    })
}
