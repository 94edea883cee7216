//! The frame plan: which passes a frame runs, in order, decided from the scene and the settings
//! so a frame only does the work the scene calls for.
//!
//! Order and conditions (this issue):
//!
//! 1. [`PassKind::GBuffer`], always.
//! 2. [`PassKind::Glass`], only when the scene has glass and reflections are on.
//! 3. [`PassKind::Sky`], only when the sky is on.
//! 4. [`PassKind::Compose`], always.
//! 5. [`PassKind::Wireframe`], only when the wireframe is on.
//! 6. [`PassKind::Layers`], only when the caller asks for data layers (EXR export).
//!
//! The lighting passes of the next step slot in without changing the others: a shadow map pass
//! before the G-buffer (re-rendered only when the light, geometry or shadow settings change, its
//! result sampled by the G-buffer's direct term), SSAO and its bilateral blur after the glass
//! pass (only when AO is on, reading the G-buffer depth and normals), and compose multiplying the
//! colour by the blurred AO when it ran.

use facade_core::RenderSettings;

/// The passes, in the order a frame runs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PassKind {
    GBuffer,
    Glass,
    Sky,
    Compose,
    Wireframe,
    Layers,
}

impl PassKind {
    /// All passes in frame order.
    pub const ALL: [Self; 6] = [
        Self::GBuffer,
        Self::Glass,
        Self::Sky,
        Self::Compose,
        Self::Wireframe,
        Self::Layers,
    ];

    /// The debug label of the pass (also its file name and WGSL file stem).
    pub fn label(self) -> &'static str {
        match self {
            Self::GBuffer => "gbuffer",
            Self::Glass => "glass",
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
}

impl PlanInputs {
    pub fn new(settings: &RenderSettings, has_glass: bool, layers: bool) -> Self {
        Self {
            has_glass,
            reflections: settings.reflections,
            sky: settings.sky,
            wireframe: settings.wireframe,
            layers,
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
                PassKind::GBuffer | PassKind::Compose => true,
                PassKind::Glass => inputs.has_glass && inputs.reflections,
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
