//! The frame plan: which passes a frame runs, in order, decided from the scene and the settings
//! so a frame only does the work the scene calls for.
//!
//! Order and conditions (this issue):
//!
//! 1. [`PassKind::Shadow`], only when shadows are on, something in the scene can be shadowed
//!    (relief on the facade, or a ground the wall can shadow: a flat facade without ground
//!    cannot shadow itself) and the map kept by the renderer is stale (the light, the geometry
//!    or the shadow settings changed; a camera move reuses it).
//! 2. [`PassKind::GBuffer`], always; its direct term samples the shadow map when shadows are on.
//! 3. [`PassKind::Glass`], only when the scene has glass and reflections are on.
//! 4. [`PassKind::Ssao`], only when AO is on and something can occlude (relief, or the
//!    wall-ground crease); it reads the G-buffer depth and normals.
//! 5. [`PassKind::Blur`], only when SSAO runs and its blur is on.
//!
//! Every pass left out is listed in [`FramePlan::skipped`] with the reason.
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
    /// Something in the scene can be shadowed or occluded: relief on the facade, or a ground.
    pub relief_or_ground: bool,
}

impl PlanInputs {
    /// The inputs of a frame with no shadow map kept yet (see [`Self::with_shadow_map_stale`]).
    pub fn new(settings: &RenderSettings, has_glass: bool, layers: bool) -> Self {
        Self {
            shadows: settings.shadows.enabled,
            ssao: settings.ssao.enabled,
            ao_blur: settings.ssao.blur,
            shadow_map_stale: true,
            relief_or_ground: true,
            has_glass,
            reflections: settings.reflections,
            sky: settings.sky,
            wireframe: settings.wireframe,
            layers,
        }
    }

    /// The same inputs, with whether the scene has relief (a leaf off the wall) or a ground.
    pub fn with_scene(self, relief: bool, ground: bool) -> Self {
        Self {
            relief_or_ground: relief || ground,
            ..self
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

/// Why a flat facade without ground needs neither shadows nor AO.
pub const FLAT_REASON: &str = "flat facade and no ground: nothing can be shadowed or occluded";

/// The passes one frame runs, in order, and the ones it leaves out with the reason.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FramePlan {
    pub passes: Vec<PassKind>,
    pub skipped: Vec<(PassKind, &'static str)>,
}

impl FramePlan {
    pub fn new(inputs: PlanInputs) -> Self {
        let i = inputs;
        let why = |p: PassKind| -> Option<&'static str> {
            match p {
                PassKind::GBuffer | PassKind::Compose => None,
                PassKind::Shadow if !i.shadows => Some("shadows off"),
                PassKind::Shadow if !i.relief_or_ground => Some(FLAT_REASON),
                PassKind::Shadow if !i.shadow_map_stale => {
                    Some("shadow map reused: light, geometry and settings unchanged")
                }
                PassKind::Shadow => None,
                PassKind::Glass if !i.has_glass => Some("no glass"),
                PassKind::Glass if !i.reflections => Some("reflections off"),
                PassKind::Glass => None,
                PassKind::Ssao | PassKind::Blur if !i.ssao => Some("ambient occlusion off"),
                PassKind::Ssao | PassKind::Blur if !i.relief_or_ground => Some(FLAT_REASON),
                PassKind::Blur if !i.ao_blur => Some("AO blur off"),
                PassKind::Ssao | PassKind::Blur => None,
                PassKind::Sky if !i.sky => Some("sky off"),
                PassKind::Sky => None,
                PassKind::Wireframe if !i.wireframe => Some("wireframe off"),
                PassKind::Wireframe => None,
                PassKind::Layers if !i.layers => Some("no data layers asked for"),
                PassKind::Layers => None,
            }
        };
        let (mut passes, mut skipped) = (Vec::new(), Vec::new());
        for p in PassKind::ALL {
            match why(p) {
                None => passes.push(p),
                Some(reason) => skipped.push((p, reason)),
            }
        }
        Self { passes, skipped }
    }

    pub fn contains(&self, pass: PassKind) -> bool {
        self.passes.contains(&pass)
    }
}
