//! Multilayer OpenEXR of a frame, one part per layer: `color` (channels `R`, `G`, `B`, `A`,
//! linear), `depth` (`depth.Z`, view depth in metres; [`BACKGROUND_DEPTH`] where nothing was
//! drawn, as Blender writes, never 0, which compositors read as "at the camera") and `normal`
//! (`normal.X`, `normal.Y`, `normal.Z`, the view-space unit normal, 0 where nothing was drawn)
//! and `ao` (`ao.Y`, the ambient occlusion the compose multiplied by, 0 occluded to 1 open; 1
//! where the frame needed no AO).
//! Every channel name is unique across the file, so a reader that merges the parts and drops
//! their names (Blender does) still finds each value.

use std::path::Path;

use exr::prelude::*;

use crate::sky_image::srgb_to_linear;
use crate::{Layers, RenderError, RenderResult};

/// The depth written where nothing was drawn (metres).
pub const BACKGROUND_DEPTH: f32 = 1e10;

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
    let depth: Vec<f32> = data(3)
        .into_iter()
        .map(|d| if d > 0.0 { d } else { BACKGROUND_DEPTH })
        .collect();
    let depth_layer = layer("depth", vec![channel("depth.Z", depth)]);
    let normal_layer = layer(
        "normal",
        vec![
            channel("normal.X", data(0)),
            channel("normal.Y", data(1)),
            channel("normal.Z", data(2)),
        ],
    );
    let ao = if layers.ao.len() == layers.normal_depth.len() {
        layers.ao.iter().map(|v| v.clamp(0.0, 1.0)).collect()
    } else {
        vec![1.0; layers.normal_depth.len()]
    };
    let ao_layer = layer("ao", vec![channel("ao.Y", ao)]);
    let image = Image::from_layers(
        ImageAttributes::new(IntegerBounds::from_dimensions(size)),
        vec![color_layer, depth_layer, normal_layer, ao_layer],
    );
    image.write().to_file(path).map_err(|e| RenderError::Write {
        path: path.to_owned(),
        detail: e.to_string(),
    })
}
