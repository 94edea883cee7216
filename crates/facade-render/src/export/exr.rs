//! Multilayer OpenEXR of a frame, one part per layer, every channel name unique across the file
//! (so a reader that merges the parts and drops their names, as Blender does, still finds each
//! value):
//!
//! | part | channels | type | holds |
//! |---|---|---|---|
//! | `color` | `R`, `G`, `B`, `A` | half | the frame's exposed linear HDR colour (before the tone curve), premultiplied by `A`, the sky matte (1 on the facade and the ground, 0 on the sky) |
//! | `sky` | `sky.R`, `sky.G`, `sky.B` | half | the sky (or background) where the matte lets it through: `color + sky` is the whole frame |
//! | `depth` | `depth.Z` | float | view depth in metres; [`BACKGROUND_DEPTH`] where nothing was drawn, as Blender writes, never 0 (which compositors read as "at the camera") |
//! | `normal` | `normal.X`, `normal.Y`, `normal.Z` | float | the view-space unit normal, 0 where nothing was drawn |
//! | `ao` | `ao.Y` | float | the ambient occlusion the compose multiplied by, 0 occluded to 1 open; 1 where the frame needed no AO |
//! | `shape` | `shape.id` | float | the shape id of the nearest opaque leaf (`s12` is 12; exact integers), 0 on the ground and the sky |
//!
//! The colour is the renderer's own linear HDR frame times the exposure, before the tone curve
//! and the sRGB encoding of the image, without the wireframe overlay: a sunlit wall holds its
//! photo's linear colour taken back through the tone curve.

use std::path::Path;

use exr::prelude::*;

use crate::{Layers, RenderError, RenderResult};

/// The depth written where nothing was drawn (metres).
pub const BACKGROUND_DEPTH: f32 = 1e10;

/// Writes `layers` into one EXR file.
pub fn write_exr(path: &Path, layers: &Layers) -> RenderResult<()> {
    let (w, h) = (layers.width_px, layers.height_px);
    let n = w as usize * h as usize;
    if layers.normal_depth.len() != n || layers.color.len() != n || layers.shape_id.len() != n {
        return Err(RenderError::Write {
            path: path.to_owned(),
            detail: "the layers differ in size".into(),
            kind: std::io::ErrorKind::InvalidInput,
        });
    }
    let size = (w as usize, h as usize);
    let channel = |name: &str, values: Vec<f32>| AnyChannel::new(name, FlatSamples::F32(values));
    let half_channel = |name: &str, values: Vec<f32>| {
        let halves = values.into_iter().map(f16::from_f32).collect();
        AnyChannel::new(name, FlatSamples::F16(halves))
    };
    // Finite and never negative: a half float saturates to infinity above 65504.
    let hdr = |v: f32| {
        if v.is_finite() {
            v.clamp(0.0, 65504.0)
        } else {
            0.0
        }
    };
    let matte = |p: &[f32; 4]| p[3].clamp(0.0, 1.0);
    // Channel `c` of the frame weighted per pixel by the matte (`color`) or by what the matte
    // lets through (`sky`): the two add up to the frame.
    let weighted = |c: usize, sky: bool| -> Vec<f32> {
        layers
            .color
            .iter()
            .map(|p| hdr(p[c]) * if sky { 1.0 - matte(p) } else { matte(p) })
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
            half_channel("R", weighted(0, false)),
            half_channel("G", weighted(1, false)),
            half_channel("B", weighted(2, false)),
            half_channel("A", layers.color.iter().map(matte).collect()),
        ],
    );
    let sky_layer = layer(
        "sky",
        ["sky.R", "sky.G", "sky.B"]
            .iter()
            .enumerate()
            .map(|(c, name)| half_channel(name, weighted(c, true)))
            .collect(),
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
    let ids = layers.shape_id.iter().map(|&id| id as f32).collect();
    let shape_layer = layer("shape", vec![channel("shape.id", ids)]);
    let image = Image::from_layers(
        ImageAttributes::new(IntegerBounds::from_dimensions(size)),
        vec![
            color_layer,
            sky_layer,
            depth_layer,
            normal_layer,
            ao_layer,
            shape_layer,
        ],
    );
    // Atomically, as every file we write: a failed or killed write leaves the previous file.
    facade_core::write_atomic_with(path, |f| {
        image
            .write()
            .to_buffered(std::io::BufWriter::new(f))
            .map_err(|e| match e {
                Error::Io(io) => io,
                other => std::io::Error::other(other.to_string()),
            })
    })
    .map_err(|e| RenderError::Write {
        path: path.to_owned(),
        detail: e.to_string(),
        kind: e.kind(),
    })
}
