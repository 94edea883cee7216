//! The textures a frame renders into, sized to the output.

/// Premultiplied linear colour with coverage alpha (G-buffer, glass, sky).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// View-space normals times coverage, coverage in alpha.
pub const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Reverse-Z depth.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// SSAO output: r the ambient occlusion, 0 (occluded) to 1 (open); g the view depth in metres
/// (0 where nothing was drawn); b, a the view normal, octahedral-encoded (`oct_encode` in
/// shaders/common.wgsl). The blur reads all it weighs from this one texture.
pub const AO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Blurred ambient occlusion.
pub const BLURRED_AO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;
/// The composed linear HDR frame, before exposure and the tone curve.
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The final image: sRGB-encoded values in a plain 8-bit target, encoded by the tone-map and
/// wireframe shaders (`srgb_encode` in common.wgsl). Not an `...Srgb` format, so a UI that
/// draws the texture (egui expects textures that are not sRGB-aware) shows the same colours as
/// the PNG.
pub const OUTPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Export data: view normal xyz, depth in metres. RGBA32F where the adapter can render to it
/// (Vulkan, Metal, DX12), else RGBA16F (some GL drivers): depth then has 11 significant bits
/// (about 5 mm at 10 m).
pub fn layers_format(adapter: &wgpu::Adapter) -> wgpu::TextureFormat {
    let renderable = |f| {
        adapter
            .get_texture_format_features(f)
            .allowed_usages
            .contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
    };
    if renderable(wgpu::TextureFormat::Rgba32Float) {
        wgpu::TextureFormat::Rgba32Float
    } else {
        wgpu::TextureFormat::Rgba16Float
    }
}

/// One render target.
pub struct Target {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl Target {
    fn new(
        device: &wgpu::Device,
        label: &str,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
        usage: wgpu::TextureUsages,
    ) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: usage | wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Self { texture, view }
    }
}

/// All targets of one output size.
pub struct Targets {
    pub width: u32,
    pub height: u32,
    pub color: Target,
    pub normal: Target,
    pub depth: Target,
    /// The composed linear HDR frame (compose writes it, the tone map reads it).
    pub hdr: Target,
    pub output: Target,
    /// The AO's targets, created on the first frame that runs SSAO (a scene without AO never
    /// allocates them).
    pub ao: Option<AoTargets>,
    /// Created on the first frame that asks for data layers.
    pub layers: Option<LayerTargets>,
    /// A copy of the image for a pass that filters it (reads and writes
    /// [`crate::passes::Resource::Output`]): the renderer copies the image here before the
    /// pass, which reads this and writes the image. Created on the first frame with such a pass.
    pub output_source: Option<Target>,
}

/// The targets of the AO and its blur.
pub struct AoTargets {
    /// How many frame pixels one AO texel spans along each axis: 1 or 2.
    pub scale: u32,
    /// SSAO output, at `1 / scale` of the frame's size.
    pub ao: Target,
    /// Blurred SSAO, full size (the blur also brings it to full size).
    pub ao_blurred: Target,
}

/// The linear HDR colour of the export layers: rgb the frame as composed (sky included), alpha
/// the geometry's coverage (the sky matte).
pub const LAYERS_COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The shape id of the export layers (an unsigned integer: renderable on every backend, GL
/// included, where 32-bit float targets are not).
pub const LAYERS_ID_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// The targets of the export layers.
pub struct LayerTargets {
    /// View normal xyz and depth in metres, in [`layers_format`].
    pub data: Target,
    /// In [`LAYERS_COLOR_FORMAT`].
    pub color: Target,
    /// In [`LAYERS_ID_FORMAT`].
    pub id: Target,
}

impl Targets {
    /// The targets of a `width` x `height` frame (the AO's and the layers' come when first
    /// needed).
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        use wgpu::TextureUsages as U;
        let sampled = U::TEXTURE_BINDING;
        Self {
            width,
            height,
            color: Target::new(
                device,
                "gbuffer color",
                width,
                height,
                COLOR_FORMAT,
                sampled,
            ),
            normal: Target::new(
                device,
                "gbuffer normal",
                width,
                height,
                NORMAL_FORMAT,
                sampled,
            ),
            depth: Target::new(
                device,
                "gbuffer depth",
                width,
                height,
                DEPTH_FORMAT,
                sampled,
            ),
            hdr: Target::new(device, "hdr", width, height, HDR_FORMAT, sampled),
            output: Target::new(
                device,
                "output",
                width,
                height,
                OUTPUT_FORMAT,
                sampled | U::COPY_SRC,
            ),
            ao: None,
            layers: None,
            output_source: None,
        }
    }

    /// The AO's targets at `1 / scale` of the frame's size (1 or 2; the blurred AO is always
    /// full size), created when first needed or when the scale changed.
    pub fn ao(&mut self, device: &wgpu::Device, scale: u32) -> &AoTargets {
        use wgpu::TextureUsages as U;
        let scale = scale.clamp(1, 2);
        if self.ao.as_ref().is_some_and(|a| a.scale != scale) {
            self.ao = None;
        }
        let (w, h) = (self.width, self.height);
        let (aw, ah) = (w.div_ceil(scale), h.div_ceil(scale));
        let sampled = U::TEXTURE_BINDING;
        self.ao.get_or_insert_with(|| AoTargets {
            scale,
            ao: Target::new(device, "ao", aw, ah, AO_FORMAT, sampled | U::COPY_SRC),
            ao_blurred: Target::new(
                device,
                "ao blurred",
                w,
                h,
                BLURRED_AO_FORMAT,
                sampled | U::COPY_SRC,
            ),
        })
    }

    /// The copy of the image a filtering pass reads, created when first needed.
    pub fn output_source(&mut self, device: &wgpu::Device) -> &Target {
        let (w, h) = (self.width, self.height);
        self.output_source.get_or_insert_with(|| {
            Target::new(
                device,
                "output source",
                w,
                h,
                OUTPUT_FORMAT,
                wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            )
        })
    }

    /// The layers targets, created when first needed.
    pub fn layers(&mut self, device: &wgpu::Device, format: wgpu::TextureFormat) -> &LayerTargets {
        let (w, h) = (self.width, self.height);
        self.layers.get_or_insert_with(|| {
            let target = |label, format| {
                Target::new(device, label, w, h, format, wgpu::TextureUsages::COPY_SRC)
            };
            LayerTargets {
                data: target("layers", format),
                color: target("layers colour", LAYERS_COLOR_FORMAT),
                id: target("layers shape id", LAYERS_ID_FORMAT),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_output_holds_encoded_values_in_a_format_egui_draws_as_they_are() {
        // egui-wgpu samples native textures as gamma-encoded values: an sRGB format would be
        // decoded on sampling and the editor's 3D view would show the frame too dark.
        assert!(!super::OUTPUT_FORMAT.is_srgb());
        assert_eq!(
            super::OUTPUT_FORMAT.block_copy_size(None),
            Some(4),
            "RGBA8, as the PNG"
        );
    }
}
