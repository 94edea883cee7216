//! WGSL sources. Each pass has one file in the top-level `shaders/` folder named like the pass's
//! Rust file; `common.wgsl` (the frame uniforms, the vertex layout, full-screen helpers) is
//! prepended to each of them.

/// Declarations shared by every pass.
pub const COMMON: &str = include_str!("../../../shaders/common.wgsl");

/// Every pass shader, by file stem.
pub const PASS_SHADERS: &[(&str, &str)] = &[
    ("shadow", include_str!("../../../shaders/shadow.wgsl")),
    ("gbuffer", include_str!("../../../shaders/gbuffer.wgsl")),
    ("glass", include_str!("../../../shaders/glass.wgsl")),
    ("ssao", include_str!("../../../shaders/ssao.wgsl")),
    ("blur", include_str!("../../../shaders/blur.wgsl")),
    ("sky", include_str!("../../../shaders/sky.wgsl")),
    ("compose", include_str!("../../../shaders/compose.wgsl")),
    ("tonemap", include_str!("../../../shaders/tonemap.wgsl")),
    ("wireframe", include_str!("../../../shaders/wireframe.wgsl")),
    ("layers", include_str!("../../../shaders/layers.wgsl")),
];

/// Constants the shaders share with the document's ranges (`facade_core::ranges`), so a limit
/// is defined once.
pub fn range_constants() -> String {
    format!(
        "const SSAO_MAX_SAMPLES: u32 = {}u;\nconst SHOULDER_KNEE: f32 = {:?};\n\
         const INVERSE_MAX: f32 = {:?};\n",
        facade_core::ranges::SSAO_MAX_SAMPLES,
        crate::optics::SHOULDER_KNEE as f32,
        crate::optics::INVERSE_MAX as f32,
    )
}

/// The full source of a pass module: the shared range constants, the common part, then the pass.
pub fn source(name: &str) -> String {
    let pass = PASS_SHADERS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
        .unwrap_or_else(|| panic!("no shader named {name}"));
    format!("{}{COMMON}\n{pass}", range_constants())
}

/// Compiles a pass module.
pub fn module(device: &wgpu::Device, name: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(source(name).into()),
    })
}
