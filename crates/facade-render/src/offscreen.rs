//! One-call offscreen rendering of a document into images.

use facade_core::{Facade, OrbitCamera, RenderSettings};

use crate::{
    FrameInput, FrameStats, PhotoImage, RenderContext, RenderResult, Renderer, Scene, SkyCube,
    SkySource,
};

/// Per-pixel data of a frame, row-major from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub struct Layers {
    pub width_px: u32,
    pub height_px: u32,
    /// xyz: view-space unit normal (0 where nothing was drawn); w: view depth in metres (0 where
    /// nothing was drawn).
    pub normal_depth: Vec<[f32; 4]>,
    /// Whether the values went through 32-bit floats; false where the adapter cannot render to
    /// RGBA32F and 16-bit floats were used (depth then has a relative precision of about 1e-3).
    pub full_precision: bool,
    /// The ambient occlusion the frame composed (blurred when the blur ran), 0 occluded to 1
    /// open, row-major; all 1 when the frame ran no SSAO (nothing to occlude, or AO off).
    pub ao: Vec<f32>,
    /// rgb: the frame's linear HDR colour times the exposure, before the tone curve and the sRGB
    /// encoding of the image (the sky included; the wireframe overlay not); a: the geometry's
    /// coverage, 1 on the facade and the ground, 0 on the sky (the sky matte). Half-float
    /// precision.
    pub color: Vec<[f32; 4]>,
    /// The shape id of the nearest opaque leaf under each pixel (its number: `s12` is 12), 0 on
    /// the ground and the sky.
    pub shape_id: Vec<u32>,
}

/// A rendered frame on the CPU.
#[derive(Clone, Debug)]
pub struct OffscreenFrame {
    /// The image, sRGB-encoded RGBA8.
    pub color: image::RgbaImage,
    pub layers: Option<Layers>,
    pub stats: FrameStats,
    /// Messages for the user (photo changed or downscaled).
    pub warnings: Vec<String>,
}

/// What [`render_offscreen`] renders.
#[derive(Clone, Debug)]
pub struct OffscreenRequest<'a> {
    pub doc: &'a Facade,
    pub photo: &'a PhotoImage,
    pub camera: &'a OrbitCamera,
    pub settings: &'a RenderSettings,
    pub sky: &'a SkySource,
    pub width_px: u32,
    pub height_px: u32,
    pub layers: bool,
}

/// Builds the scene of the document, uploads it, renders one frame and reads it back.
pub fn render_offscreen(
    ctx: &RenderContext,
    req: &OffscreenRequest<'_>,
) -> RenderResult<OffscreenFrame> {
    ctx.check_size(req.width_px, req.height_px)?;
    if req.layers {
        ctx.check_layers_size(req.width_px, req.height_px)?;
    }
    let scene = Scene::from_facade_with(req.doc, req.settings);
    let to_sun = req
        .doc
        .light()
        .direction()
        .map_or(glam::Vec3::Y, |d| -d.as_vec3());
    let sky = SkyCube::load(req.sky, to_sun)?;
    let mut renderer = Renderer::new(ctx)?;
    let gpu = renderer.upload(ctx, &scene, req.photo, &sky)?;
    let input = FrameInput {
        camera: req.camera,
        light: req.doc.light(),
        settings: req.settings,
        width_px: req.width_px,
        height_px: req.height_px,
        layers: req.layers,
    };
    let stats = renderer.render(ctx, &gpu, &input)?;
    let color = renderer.read_output(ctx)?;
    let mut layers = renderer.read_layers(ctx)?;
    if let Some(l) = &mut layers {
        l.ao = renderer
            .read_ao(ctx)?
            .unwrap_or_else(|| vec![1.0; l.normal_depth.len()]);
    }
    let mut warnings = req.photo.warnings.clone();
    warnings.extend(gpu.warnings.iter().cloned());
    Ok(OffscreenFrame {
        color,
        layers,
        stats,
        warnings,
    })
}
