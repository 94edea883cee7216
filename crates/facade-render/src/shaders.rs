//! WGSL sources. Each pass has one file in the top-level `shaders/` folder named like the pass's
//! Rust file; `common.wgsl` (the frame uniforms, the vertex layout, full-screen helpers) is
//! prepended to each of them.

/// Declarations shared by every pass.
pub const COMMON: &str = include_str!("../../../shaders/common.wgsl");

/// Every pass shader, by file stem (its pass's name), in frame order: each pass's descriptor
/// holds its source.
pub fn pass_shaders() -> impl Iterator<Item = (&'static str, &'static str)> {
    crate::passes::REGISTRY
        .iter()
        .map(|d| (d.kind.label(), d.shader))
}

/// Constants the shaders share with the document's ranges (`facade_core::ranges`), so a limit
/// is defined once.
pub fn range_constants() -> String {
    format!(
        "const SSAO_MAX_SAMPLES: u32 = {}u;\nconst SSAO_NOISE_SIDE: i32 = {};\n\
         const SHOULDER_KNEE: f32 = {:?};\nconst INVERSE_MAX: f32 = {:?};\n",
        facade_core::ranges::SSAO_MAX_SAMPLES,
        crate::passes::ssao::NOISE_SIDE,
        crate::optics::SHOULDER_KNEE as f32,
        crate::optics::INVERSE_MAX as f32,
    )
}

/// The full source of a pass module: the shared range constants, the common part, the files of
/// the passes it includes ([`crate::passes::PassDescriptor::includes`]), then the pass's own
/// file. Panics for a pass that is not registered (a programming error).
pub fn source(pass: crate::PassKind) -> String {
    let d = crate::passes::descriptor_of(pass)
        .unwrap_or_else(|| panic!("no pass named {} is registered", pass.label()));
    let included: String = d
        .includes
        .iter()
        .map(|&p| {
            let i = crate::passes::descriptor_of(p)
                .unwrap_or_else(|| panic!("no pass named {} is registered", p.label()));
            format!("{}\n", i.shader)
        })
        .collect();
    format!("{}{COMMON}\n{included}{}", range_constants(), d.shader)
}

/// Compiles a pass module.
pub fn module(device: &wgpu::Device, pass: crate::PassKind) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(pass.label()),
        source: wgpu::ShaderSource::Wgsl(source(pass).into()),
    })
}
