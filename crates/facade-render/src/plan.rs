//! The frame plan: which passes a frame runs, in order, decided from the scene and the settings
//! so a frame only does the work the scene calls for.
//!
//! Order and conditions (this issue):
//!
//! 1. [`PassKind::Shadow`], only when shadows are on and the map kept by the renderer is stale
//!    (the light, the geometry or the shadow settings changed; a camera move reuses it).
//! 2. [`PassKind::GBuffer`], always; its direct term samples the shadow map when shadows are on.
//! 3. [`PassKind::Glass`], only when the scene has glass and reflections are on.
//! 4. [`PassKind::Ssao`], only when AO is on (reads the G-buffer depth and normals).
//! 5. [`PassKind::Blur`], only when AO and its blur are on.
//! 6. [`PassKind::Sky`], only when the sky is on.
//! 7. [`PassKind::Compose`], always; multiplies by the (blurred) AO only when SSAO ran.
//! 8. [`PassKind::Wireframe`], only when the wireframe is on.
//! 9. [`PassKind::Layers`], only when the caller asks for data layers (EXR export).

use facade_core::RenderSettings;

/// The passes, in the order a frame runs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PassKind {
    Shadow,
    GBuffer,
    Glass,
    Ssao,
    Blur,
    Sky,
    Compose,
    Wireframe,
    Layers,
}

impl PassKind {
    /// All passes in frame order.
    pub const ALL: [Self; 9] = [
        Self::Shadow,
        Self::GBuffer,
        Self::Glass,
        Self::Ssao,
        Self::Blur,
        Self::Sky,
        Self::Compose,
        Self::Wireframe,
        Self::Layers,
    ];

    /// The debug label of the pass (also its file name and WGSL file stem).
    pub fn label(self) -> &'static str {
        match self {
            Self::Shadow => "shadow",
            Self::GBuffer => "gbuffer",
            Self::Glass => "glass",
            Self::Ssao => "ssao",
            Self::Blur => "blur",
            Self::Sky => "sky",
            Self::Compose => "compose",
            Self::Wireframe => "wireframe",
            Self::Layers => "layers",
        }
    }
}

/// What the plan depends on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlanInputs {
    pub has_glass: bool,
    pub reflections: bool,
    pub sky: bool,
    pub wireframe: bool,
    pub layers: bool,
    /// Shadows are on.
    pub shadows: bool,
    /// SSAO is on.
    pub ssao: bool,
    /// The bilateral blur of the AO is on.
    pub ao_blur: bool,
    /// The kept shadow map does not hold this frame's light, geometry and shadow settings.
    pub shadow_map_stale: bool,
}

impl PlanInputs {
    /// The inputs of a frame with no shadow map kept yet (see [`Self::with_shadow_map_stale`]).
    pub fn new(settings: &RenderSettings, has_glass: bool, layers: bool) -> Self {
        Self {
            shadows: settings.shadows.enabled,
            ssao: settings.ssao.enabled,
            ao_blur: settings.ssao.blur,
            shadow_map_stale: true,
            has_glass,
            reflections: settings.reflections,
            sky: settings.sky,
            wireframe: settings.wireframe,
            layers,
        }
    }

    /// The same inputs, with whether the kept shadow map is stale.
    pub fn with_shadow_map_stale(self, stale: bool) -> Self {
        Self {
            shadow_map_stale: stale,
            ..self
        }
    }
}

/// The passes one frame runs, in order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FramePlan {
    pub passes: Vec<PassKind>,
}

impl FramePlan {
    pub fn new(inputs: PlanInputs) -> Self {
        let passes = PassKind::ALL
            .into_iter()
            .filter(|p| match p {
                PassKind::Shadow => inputs.shadows && inputs.shadow_map_stale,
                PassKind::GBuffer | PassKind::Compose => true,
                PassKind::Glass => inputs.has_glass && inputs.reflections,
                PassKind::Ssao => inputs.ssao,
                PassKind::Blur => inputs.ssao && inputs.ao_blur,
                PassKind::Sky => inputs.sky,
                PassKind::Wireframe => inputs.wireframe,
                PassKind::Layers => inputs.layers,
            })
            .collect();
        Self { passes }
    }

    pub fn contains(&self, pass: PassKind) -> bool {
        self.passes.contains(&pass)
    }
}
