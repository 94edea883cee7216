//! The frame plan: which passes a frame runs, in order, decided from the scene and the settings
//! so a frame only does the work the scene calls for.
//!
//! Order and conditions (this issue):
//!
//! 1. [`PassKind::Shadow`], only when shadows are on, something in view can be shadowed
//!    (relief on the facade; for a flat facade, its shadow on the ground when that is not
//!    hidden behind the wall, see [`wall_shadow_visible`]) and the map kept by the renderer is
//!    stale (the light, the geometry or the shadow settings changed; a camera move reuses it).
//! 2. [`PassKind::GBuffer`], always; its direct term samples the shadow map when shadows are on.
//! 3. [`PassKind::Ssao`], only when AO is on and something can occlude (relief, or the
//!    wall-ground crease); it reads the G-buffer depth and normals.
//! 4. [`PassKind::Blur`], only when SSAO runs and its blur is on.
//! 5. [`PassKind::Sky`], only when the sky is on and some of it can be seen (not when the
//!    ground covers the whole frame, see [`sky_visible`]).
//! 6. [`PassKind::Compose`], always; multiplies by the (blurred) AO only when SSAO ran, into the
//!    linear HDR frame.
//! 7. [`PassKind::Glass`], only when the scene has glass, reflections are on and some glass is on
//!    screen ([`any_box_in_view`]): the reflection mixed into the HDR frame after the AO (which
//!    darkens diffuse light only).
//! 8. [`PassKind::ToneMap`], always: exposure and the tone curve, into the image.
//! 9. [`PassKind::Wireframe`], only when the wireframe is on.
//! 10. [`PassKind::Layers`], only when the caller asks for data layers (EXR export).
//!
//! Every pass left out is listed in [`FramePlan::skipped`] with the reason.

use facade_core::RenderSettings;

/// The passes, in the order a frame runs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PassKind {
    Shadow,
    GBuffer,
    Ssao,
    Blur,
    Sky,
    Compose,
    Glass,
    ToneMap,
    Wireframe,
    Layers,
}

impl PassKind {
    /// All passes in frame order.
    pub const ALL: [Self; 10] = [
        Self::Shadow,
        Self::GBuffer,
        Self::Ssao,
        Self::Blur,
        Self::Sky,
        Self::Compose,
        Self::Glass,
        Self::ToneMap,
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
            Self::ToneMap => "tonemap",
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
    /// Some shadow can be seen: relief on the facade, or the wall's shadow on the ground in
    /// view.
    pub shadow_in_view: bool,
    /// Some glass lies inside the view frustum.
    pub glass_in_view: bool,
    /// Some sky can be seen (the ground does not cover the whole frame).
    pub sky_in_view: bool,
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
            shadow_in_view: true,
            glass_in_view: true,
            sky_in_view: true,
            has_glass,
            reflections: settings.reflections,
            sky: settings.sky,
            wireframe: settings.wireframe,
            layers,
        }
    }

    /// The same inputs, with whether the scene has relief (a leaf off the wall) or a ground,
    /// and, for a flat facade on the ground, whether its shadow on the ground is in view.
    pub fn with_scene(self, relief: bool, ground: bool, ground_shadow_in_view: bool) -> Self {
        Self {
            relief_or_ground: relief || ground,
            shadow_in_view: relief || (ground && ground_shadow_in_view),
            ..self
        }
    }

    /// The same inputs, with whether glass is on screen and whether sky can be seen.
    pub fn with_view(self, glass_in_view: bool, sky_in_view: bool) -> Self {
        Self {
            glass_in_view,
            sky_in_view,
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
/// Why a flat facade whose ground shadow is out of sight needs no shadow map.
pub const HIDDEN_SHADOW_REASON: &str =
    "flat facade: its shadow on the ground is behind the wall, out of sight";

/// Why a frame whose glass is all off screen runs no glass pass.
pub const NO_GLASS_IN_VIEW_REASON: &str = "no glass on screen";
/// Why a frame that sees only the ground (and the facade) runs no sky pass.
pub const NO_SKY_IN_VIEW_REASON: &str = "the ground fills the frame: no sky in view";

/// Whether any of `boxes_m` can show in `view`: a box is out of view when all its corners lie
/// outside one side of the frustum (left, right, bottom, top, or behind the near plane); boxes
/// that straddle a corner of the frustum count as in view (the answer errs on running).
pub fn any_box_in_view(
    view: &crate::camera::ViewProjection,
    boxes_m: &[(glam::DVec3, glam::DVec3)],
) -> bool {
    boxes_m.iter().any(|&(lo, hi)| {
        let corners: Vec<glam::DVec4> = (0..8)
            .map(|k| {
                let p = glam::DVec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                view.clip_from_world * p.extend(1.0)
            })
            .collect();
        let outside = |f: &dyn Fn(&glam::DVec4) -> bool| corners.iter().all(f);
        // Reverse-Z, infinite far plane: in front of the near plane is z <= w.
        !(outside(&|c| c.x < -c.w)
            || outside(&|c| c.x > c.w)
            || outside(&|c| c.y < -c.w)
            || outside(&|c| c.y > c.w)
            || outside(&|c| c.z > c.w || c.w <= 0.0))
    })
}

/// Whether any sky can be seen in `view` above a ground square `ground_xz` (its x and z
/// extent at y = 0; none without a ground): not when the rays through the four corners of the
/// frame all reach the ground inside it, since the ground is convex and the rays between them
/// then reach it too. The facade's own cover is not counted (the answer errs on running).
pub fn sky_visible(
    view: &crate::camera::ViewProjection,
    ground_xz: Option<(glam::DVec2, glam::DVec2)>,
) -> bool {
    let Some((lo, hi)) = ground_xz else {
        return true;
    };
    let eye = view.eye_m;
    if !(eye.is_finite() && eye.y > 0.0) {
        return true;
    }
    let corner_hits_ground = |x: f64, y: f64| {
        let near = view
            .world_from_clip
            .project_point3(glam::DVec3::new(x, y, 1.0));
        let mid = view
            .world_from_clip
            .project_point3(glam::DVec3::new(x, y, 0.5));
        let d = mid - near;
        if !(d.is_finite() && d.y < 0.0) {
            return false;
        }
        let t = -eye.y / d.y;
        let p = eye + d * t;
        p.x >= lo.x && p.x <= hi.x && p.z >= lo.y && p.z <= hi.y
    };
    ![(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .all(|&(x, y)| corner_hits_ground(x, y))
}

/// Whether the shadow that a flat wall (`bounds_m`: x and y extent, at one z, standing on the
/// ground y = 0) casts on the ground under a light shining along `light_dir` can be seen from
/// `eye_m`. No: when the light does not reach the ground from above, when it runs along the
/// wall, or when the eye is on the wall's other side and every corner of the shadow is seen
/// through the wall. Yes otherwise (the frustum is not checked: the answer errs on running).
pub fn wall_shadow_visible(
    bounds_m: (glam::DVec3, glam::DVec3),
    light_dir: glam::DVec3,
    eye_m: glam::DVec3,
) -> bool {
    let (lo, hi) = bounds_m;
    let Some(d) = light_dir.try_normalize() else {
        return false;
    };
    if d.y > -1e-9 || d.z.abs() < 1e-9 {
        return false;
    }
    if !eye_m.is_finite() {
        return true;
    }
    let z = lo.z;
    let t = hi.y / -d.y;
    let corners = [
        glam::DVec3::new(lo.x, 0.0, z),
        glam::DVec3::new(hi.x, 0.0, z),
        glam::DVec3::new(lo.x + t * d.x, 0.0, z + t * d.z),
        glam::DVec3::new(hi.x + t * d.x, 0.0, z + t * d.z),
    ];
    let eye_side = eye_m.z - z;
    if eye_side * d.z >= 0.0 || eye_m.y < 0.0 {
        // The eye is on the shadow's side of the wall (or under the ground): in sight.
        return true;
    }
    let eps = 1e-6 * (hi - lo).length().max(1.0);
    corners.iter().any(|p| {
        // Where the line of sight to `p` crosses the wall's plane.
        let s = (z - eye_m.z) / (p.z - eye_m.z);
        let q = eye_m + (*p - eye_m) * s.clamp(0.0, 1.0);
        let inside = q.x >= lo.x - eps && q.x <= hi.x + eps && q.y >= -eps && q.y <= hi.y + eps;
        !inside
    })
}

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
                PassKind::GBuffer | PassKind::Compose | PassKind::ToneMap => None,
                PassKind::Shadow if !i.shadows => Some("shadows off"),
                PassKind::Shadow if !i.relief_or_ground => Some(FLAT_REASON),
                PassKind::Shadow if !i.shadow_in_view => Some(HIDDEN_SHADOW_REASON),
                PassKind::Shadow if !i.shadow_map_stale => {
                    Some("shadow map reused: light, geometry and settings unchanged")
                }
                PassKind::Shadow => None,
                PassKind::Glass if !i.has_glass => Some("no glass"),
                PassKind::Glass if !i.reflections => Some("reflections off"),
                PassKind::Glass if !i.glass_in_view => Some(NO_GLASS_IN_VIEW_REASON),
                PassKind::Glass => None,
                PassKind::Ssao | PassKind::Blur if !i.ssao => Some("ambient occlusion off"),
                PassKind::Ssao | PassKind::Blur if !i.relief_or_ground => Some(FLAT_REASON),
                PassKind::Blur if !i.ao_blur => Some("AO blur off"),
                PassKind::Ssao | PassKind::Blur => None,
                PassKind::Sky if !i.sky => Some("sky off"),
                PassKind::Sky if !i.sky_in_view => Some(NO_SKY_IN_VIEW_REASON),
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
