//! The frame plan: which passes a frame runs, in order, decided from the scene and the settings
//! so a frame only does the work the scene calls for.
//!
//! The order is the registry's ([`crate::passes::REGISTRY`]) and each pass's run condition
//! is in its descriptor, next to the pass: `facade render --stats` lists what ran and what was
//! left out. The conditions read the settings and what the scene and the view hold
//! ([`PlanInputs`]): the shadow map runs only when something in view can be shadowed (relief
//! on the facade; for a flat facade, its shadow on the ground when that is not hidden behind
//! the wall, see [`wall_shadow_visible`]) and the kept map is stale (a camera move reuses it);
//! SSAO and its blur only when something can occlude; the sky only when some of it can be
//! seen ([`sky_visible`]); the glass only when some glass is on screen ([`any_box_in_view`]);
//! the compose pass multiplies in the AO the plan says ran ([`FramePlan::composed_ao`]).
//!
//! Every pass left out is listed in [`FramePlan::skipped`] with the reason.

use facade_core::RenderSettings;

use crate::passes::{REGISTRY, descriptor_of};

/// A pass, by its name (the label of its descriptor, its file in `passes/` and its WGSL file's
/// stem). Passes order as the registry lists them, which is the order a frame runs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PassKind(&'static str);

impl PassKind {
    /// The pass named `label`; [`Self::is_registered`] says whether the registry has it.
    pub const fn named(label: &'static str) -> Self {
        Self(label)
    }

    pub const SHADOW: Self = Self("shadow");
    pub const GBUFFER: Self = Self("gbuffer");
    pub const SSAO: Self = Self("ssao");
    pub const BLUR: Self = Self("blur");
    pub const SKY: Self = Self("sky");
    pub const COMPOSE: Self = Self("compose");
    pub const GLASS: Self = Self("glass");
    pub const TONEMAP: Self = Self("tonemap");
    pub const WIREFRAME: Self = Self("wireframe");
    pub const LAYERS: Self = Self("layers");

    /// Every registered pass, in frame order.
    pub fn all() -> impl Iterator<Item = Self> {
        REGISTRY.iter().map(|d| d.kind)
    }

    /// The debug label of the pass (also its file name and WGSL file stem).
    pub fn label(self) -> &'static str {
        self.0
    }

    /// Whether the registry has this pass.
    pub fn is_registered(self) -> bool {
        descriptor_of(self).is_some()
    }

    /// The pass's place in the frame (passes not registered come last).
    fn order(self) -> usize {
        REGISTRY
            .iter()
            .position(|d| d.kind == self)
            .unwrap_or(usize::MAX)
    }
}

impl PartialOrd for PassKind {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for PassKind {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        (self.order(), self.0).cmp(&(other.order(), other.0))
    }
}

/// What the plan depends on: the settings, and what the scene and the view hold.
#[derive(Clone, Copy, Debug)]
pub struct PlanInputs<'a> {
    pub settings: &'a RenderSettings,
    pub has_glass: bool,
    /// The caller asks for the data layers (EXR export).
    pub layers: bool,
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

impl<'a> PlanInputs<'a> {
    /// The inputs of a frame with no shadow map kept yet (see [`Self::with_shadow_map_stale`]).
    pub fn new(settings: &'a RenderSettings, has_glass: bool, layers: bool) -> Self {
        Self {
            settings,
            shadow_map_stale: true,
            relief_or_ground: true,
            shadow_in_view: true,
            glass_in_view: true,
            sky_in_view: true,
            has_glass,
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

/// Which AO the compose pass multiplies in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComposedAo {
    /// SSAO did not run: no AO.
    None,
    /// SSAO ran without its blur.
    Raw,
    /// SSAO and its blur ran.
    Blurred,
}

impl FramePlan {
    /// Asks each registered pass's run condition, in frame order.
    pub fn new(inputs: PlanInputs<'_>) -> Self {
        let (mut passes, mut skipped) = (Vec::new(), Vec::new());
        for d in REGISTRY {
            match (d.skip)(&inputs) {
                None => passes.push(d.kind),
                Some(reason) => skipped.push((d.kind, reason)),
            }
        }
        Self { passes, skipped }
    }

    pub fn contains(&self, pass: PassKind) -> bool {
        self.passes.contains(&pass)
    }

    /// The AO the compose pass reads, from the passes that run.
    pub fn composed_ao(&self) -> ComposedAo {
        match (self.contains(PassKind::SSAO), self.contains(PassKind::BLUR)) {
            (false, _) => ComposedAo::None,
            (true, false) => ComposedAo::Raw,
            (true, true) => ComposedAo::Blurred,
        }
    }
}
