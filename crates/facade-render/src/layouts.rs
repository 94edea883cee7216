//! Bind group layouts shared by several passes, created once with the renderer.

/// The layouts; group 0 of every pass is `frame`.
pub struct Layouts {
    /// The frame uniforms (WGSL `frame`).
    pub frame: wgpu::BindGroupLayout,
    /// The photo texture and its sampler (G-buffer pass).
    pub photo: wgpu::BindGroupLayout,
    /// The sky cubemap and its sampler (glass and sky passes).
    pub sky: wgpu::BindGroupLayout,
    /// One unfiltered float texture read with `textureLoad` (compose pass).
    pub color: wgpu::BindGroupLayout,
    /// The depth buffer and the normals (layers and SSAO passes).
    pub depth_normal: wgpu::BindGroupLayout,
    /// The shadow uniforms alone (shadow pass).
    pub shadow_uniform: wgpu::BindGroupLayout,
    /// The shadow uniforms, the shadow map and its comparison sampler (G-buffer pass).
    pub shadow_sample: wgpu::BindGroupLayout,
    /// The SSAO uniforms (kernel), the rotation noise texture and the relief's reach (SSAO pass).
    pub ssao: wgpu::BindGroupLayout,
    /// Three unfilterable textures: the SSAO pass's depth, normals and the scene's relief.
    pub three_textures: wgpu::BindGroupLayout,
    /// Four unfilterable textures: the compose-with-AO pass's colour, AO, depth and normals.
    pub four_textures: wgpu::BindGroupLayout,
}

/// A uniform buffer of `size` bytes at `binding`, read by both shader stages.
pub(crate) fn uniform_entry(binding: u32, size: usize) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size as u64),
        },
        count: None,
    }
}

fn texture_entry(
    binding: u32,
    sample_type: wgpu::TextureSampleType,
    view_dimension: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension,
            multisampled: false,
        },
        count: None,
    }
}

fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

impl Layouts {
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = |label: &str, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        let float = wgpu::TextureSampleType::Float { filterable: true };
        let unfiltered = wgpu::TextureSampleType::Float { filterable: false };
        let d2 = wgpu::TextureViewDimension::D2;
        let frame = layout(
            "frame layout",
            &[uniform_entry(
                0,
                size_of::<crate::uniforms::FrameUniforms>(),
            )],
        );
        let photo = layout(
            "photo layout",
            &[texture_entry(0, float, d2), sampler_entry(1)],
        );
        let sky = layout(
            "sky layout",
            &[
                texture_entry(0, float, wgpu::TextureViewDimension::Cube),
                sampler_entry(1),
            ],
        );
        let color = layout("color layout", &[texture_entry(0, unfiltered, d2)]);
        let depth_normal = layout(
            "depth and normal layout",
            // Depth bound as unfilterable float: GLSL has no texelFetch on depth samplers.
            &[
                texture_entry(0, unfiltered, d2),
                texture_entry(1, unfiltered, d2),
            ],
        );
        let three_textures = layout(
            "three textures layout",
            &[
                texture_entry(0, unfiltered, d2),
                texture_entry(1, unfiltered, d2),
                texture_entry(2, unfiltered, d2),
            ],
        );
        let four_textures = layout(
            "four textures layout",
            &[
                texture_entry(0, unfiltered, d2),
                texture_entry(1, unfiltered, d2),
                texture_entry(2, unfiltered, d2),
                texture_entry(3, unfiltered, d2),
            ],
        );
        let shadow_size = size_of::<crate::passes::shadow::ShadowUniforms>();
        let shadow_uniform = layout("shadow layout", &[uniform_entry(0, shadow_size)]);
        let shadow_sample = layout(
            "shadow sampling layout",
            &[
                uniform_entry(0, shadow_size),
                texture_entry(1, wgpu::TextureSampleType::Depth, d2),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
            ],
        );
        let ssao = layout(
            "ssao layout",
            &[
                uniform_entry(0, size_of::<crate::passes::ssao::SsaoUniforms>()),
                texture_entry(1, unfiltered, d2),
                texture_entry(2, unfiltered, d2),
            ],
        );
        Self {
            frame,
            photo,
            sky,
            color,
            depth_normal,
            three_textures,
            four_textures,
            shadow_uniform,
            shadow_sample,
            ssao,
        }
    }

    /// A pipeline layout of the frame group followed by `groups`.
    pub fn pipeline(
        &self,
        device: &wgpu::Device,
        label: &str,
        groups: &[&wgpu::BindGroupLayout],
    ) -> wgpu::PipelineLayout {
        let mut all: Vec<Option<&wgpu::BindGroupLayout>> = vec![Some(&self.frame)];
        all.extend(groups.iter().map(|g| Some(*g)));
        device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &all,
            immediate_size: 0,
        })
    }
}
