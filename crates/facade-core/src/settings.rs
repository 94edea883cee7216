//! Plain-data settings the document saves: light, camera and render quality. No GPU types here;
//! facade-render reads these. Every field documents its unit, range and default, and
//! [`crate::validate`] enforces the ranges when a document is loaded or a setting is edited.

use std::collections::BTreeMap;

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A directional light (the sun), given as a position and the point it looks at, as the seed
/// does; only the direction `look_at_m - position_m` matters for shading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DirectionalLight {
    /// Where the light is, world metres. Must differ from `look_at_m`. Default: up, right and in
    /// front of the facade centre.
    pub position_m: DVec3,
    /// The point it shines at, world metres. Default: the facade centre.
    pub look_at_m: DVec3,
    /// Strength of the direct light, 0..=100, default 1.
    pub intensity: f64,
    /// Strength of the sky (ambient) light, 0..=10, default 0.35.
    pub ambient: f64,
}

impl Default for DirectionalLight {
    fn default() -> Self {
        Self {
            position_m: DVec3::new(-10.0, 25.0, 30.0),
            look_at_m: DVec3::ZERO,
            intensity: 1.0,
            ambient: 0.35,
        }
    }
}

impl DirectionalLight {
    /// Unit direction the light travels in (from the light towards the scene), if defined.
    pub fn direction(&self) -> Option<DVec3> {
        (self.look_at_m - self.position_m).try_normalize()
    }

    /// The sun's place as azimuth and elevation in degrees: the direction from the light's
    /// target to the light, azimuth 0 in front of the wall (+z) and 90 to its right (+x);
    /// (0, 90) when the light sits on its target.
    pub fn sun_angles_deg(&self) -> (f64, f64) {
        let d = self.position_m - self.look_at_m;
        let len = d.length();
        if !(len.is_finite() && len > 0.0) {
            return (0.0, 90.0);
        }
        (
            d.x.atan2(d.z).to_degrees(),
            (d.y / len).clamp(-1.0, 1.0).asin().to_degrees(),
        )
    }

    /// The light moved to azimuth and elevation `angles` (degrees, as
    /// [`Self::sun_angles_deg`]) about its target, at its distance (40 m when it has none).
    pub fn with_sun_angles_deg(&self, angles: (f64, f64)) -> Self {
        let d = (self.position_m - self.look_at_m).length();
        let d = if d.is_finite() && d > 0.0 { d } else { 40.0 };
        let (az, el) = (angles.0.to_radians(), angles.1.to_radians());
        let dir = DVec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos());
        Self {
            position_m: self.look_at_m + dir * d,
            ..self.clone()
        }
    }
}

/// An orbit camera around `target_m`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OrbitCamera {
    /// The orbit centre, world metres. Default: the origin (documents set the facade centre).
    pub target_m: DVec3,
    /// Rotation about the world up axis in degrees, any finite value; 0 looks straight at the
    /// wall from the front (+z). Default 0.
    pub yaw_deg: f64,
    /// Elevation in degrees, -90..=90 (90 looks straight down). Default 10.
    pub pitch_deg: f64,
    /// Distance from the target, metres, 1e-4..=1e7. Default 30.
    pub distance_m: f64,
    /// Vertical field of view in degrees, 1..=170. Default 45.
    pub fov_y_deg: f64,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            target_m: DVec3::ZERO,
            yaw_deg: 0.0,
            pitch_deg: 10.0,
            distance_m: 30.0,
            fov_y_deg: 45.0,
        }
    }
}

impl OrbitCamera {
    /// The camera for the same facade drawn `k` times larger (a new scale): its target and
    /// distance scaled, the distance kept in its range; its angles as they were.
    pub fn scale_with_facade(&mut self, k: f64) {
        let range = &crate::ranges::CAMERA_DISTANCE_M;
        self.target_m *= k;
        self.distance_m = (self.distance_m * k).clamp(range.min, range.max);
    }

    /// Camera position in world metres.
    pub fn eye_m(&self) -> DVec3 {
        let (yaw, pitch) = (self.yaw_deg.to_radians(), self.pitch_deg.to_radians());
        let dir = DVec3::new(
            yaw.sin() * pitch.cos(),
            pitch.sin(),
            yaw.cos() * pitch.cos(),
        );
        self.target_m + dir * self.distance_m
    }
}

/// Shadow-map settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShadowSettings {
    /// Whether the directional light casts shadows. Default true.
    pub enabled: bool,
    /// Shadow map width and height in texels, a power of two in 256..=8192. Default 2048.
    pub map_size_px: u32,
    /// PCF kernel width in texels (1 = a single hard tap), odd, 1..=9. Default 3.
    pub pcf_kernel: u32,
    /// Depth bias in shadow-map texels applied along the slope, 0..=16. Default 1.5.
    pub slope_bias_texels: f64,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            map_size_px: 2048,
            pcf_kernel: 3,
            slope_bias_texels: 1.5,
        }
    }
}

/// Screen-space ambient occlusion settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SsaoSettings {
    /// Whether SSAO runs. Default true.
    pub enabled: bool,
    /// Cosine-weighted rays per pixel, each marched in 8 steps through the facade's relief,
    /// 4..=64. Default 8 (with the blur on, more rays barely lower the error; see
    /// docs/accuracy.md).
    pub samples: u32,
    /// Sampling radius in metres, 0.01..=10. Default 0.5.
    pub radius_m: f64,
    /// Whether the depth-aware bilateral blur runs on the AO. Default true.
    pub blur: bool,
    /// Strength of the darkening, 0..=4. Default 1.
    pub strength: f64,
    /// Whether the AO is computed at half the frame's width and height (a quarter of the
    /// pixels) and brought to full size by the blur's second pass, which weighs the half-size
    /// values by their distance from each full-size pixel's plane. Default false; the `low`
    /// preset turns it on (docs/accuracy.md has what it saves in time and costs in accuracy).
    pub half_resolution: bool,
}

impl Default for SsaoSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            samples: 8,
            radius_m: 0.5,
            blur: true,
            strength: 1.0,
            half_resolution: false,
        }
    }
}

/// Everything that decides how a frame looks and what it costs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RenderSettings {
    pub shadows: ShadowSettings,
    pub ssao: SsaoSettings,
    /// Glass reflects the sky cubemap. Default true.
    pub reflections: bool,
    /// Draw the edges of the shapes. Default false.
    pub wireframe: bool,
    /// Draw the sky behind the facade. Default true.
    pub sky: bool,
    /// Draw the ground plane. Default true.
    pub ground: bool,
    /// Exposure in EV on top of the calibrated one (which makes a sunlit wall show its photo's
    /// own colour), -10..=10. Default 0.
    pub exposure_ev: f64,
    /// The curve from the linear HDR frame to the image. Default [`ToneMap::Shoulder`].
    pub tone_map: ToneMap,
    /// The settings of passes that the document format does not name itself, by pass and
    /// setting (`{"fxaa": {"enabled": true}}`). Each pass declares its own settings, their
    /// ranges and defaults in the renderer (facade-render's pass descriptors), which checks
    /// these against them; a setting left out takes its pass's default. Empty by default.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub effects: BTreeMap<String, BTreeMap<String, EffectValue>>,
}

/// The value of one setting in [`RenderSettings::effects`]: a switch or a number.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum EffectValue {
    Switch(bool),
    Number(f64),
}

impl EffectValue {
    /// The value as a number: a switch is 1 when on, 0 when off.
    pub fn as_f64(self) -> f64 {
        match self {
            Self::Switch(on) => f64::from(u8::from(on)),
            Self::Number(v) => v,
        }
    }
}

impl RenderSettings {
    /// The value of `pass`'s setting `key` in [`Self::effects`], if the document sets it.
    pub fn effect(&self, pass: &str, key: &str) -> Option<EffectValue> {
        self.effects.get(pass).and_then(|m| m.get(key)).copied()
    }

    /// Sets `pass`'s setting `key` in [`Self::effects`].
    pub fn set_effect(&mut self, pass: &str, key: &str, value: EffectValue) {
        self.effects
            .entry(pass.to_owned())
            .or_default()
            .insert(key.to_owned(), value);
    }
}

/// The tone curve from the linear HDR frame to the displayed image. The photo's colours are
/// taken through the inverse of the same curve, so a sunlit, unoccluded wall shows the photo's
/// own colour whatever the curve; the curves differ in how shadows, AO and highlights (sky
/// reflections, the sun's glint) come out.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ToneMap {
    /// Linear up to 0.8, then an exponential shoulder towards 1: shading stays linear over most
    /// of the range and only highlights are compressed.
    #[default]
    Shoulder,
    /// The ACES filmic curve (Narkowicz's fit): more contrast, highlights rolled off early, so
    /// shadows and AO show less on bright walls.
    Aces,
    /// A clamp to 0..1.
    Clamp,
}

impl ToneMap {
    pub const ALL: [Self; 3] = [Self::Shoulder, Self::Aces, Self::Clamp];

    pub const fn label(self) -> &'static str {
        match self {
            Self::Shoulder => "shoulder",
            Self::Aces => "ACES",
            Self::Clamp => "clamp",
        }
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self::MEDIUM
    }
}

impl RenderSettings {
    const fn preset(map_size_px: u32, pcf_kernel: u32, samples: u32, half_ao: bool) -> Self {
        Self {
            shadows: ShadowSettings {
                enabled: true,
                map_size_px,
                pcf_kernel,
                slope_bias_texels: 1.5,
            },
            ssao: SsaoSettings {
                enabled: true,
                samples,
                radius_m: 0.5,
                blur: true,
                strength: 1.0,
                half_resolution: half_ao,
            },
            reflections: true,
            wireframe: false,
            sky: true,
            ground: true,
            exposure_ev: 0.0,
            tone_map: ToneMap::Shoulder,
            effects: BTreeMap::new(),
        }
    }

    /// Fast: 1024 px shadows, a single hard PCF tap, 4 AO rays at half resolution.
    pub const LOW: Self = Self::preset(1024, 1, 4, true);
    /// The default: 2048 px shadows, 3x3 PCF, 8 AO rays at full resolution.
    pub const MEDIUM: Self = Self::preset(2048, 3, 8, false);
    /// 4096 px shadows, 5x5 PCF, 16 AO rays at full resolution.
    pub const HIGH: Self = Self::preset(4096, 5, 16, false);
    /// The most the renderer does: 8192 px shadows, 9x9 PCF, 64 AO rays at full resolution.
    pub const REFERENCE: Self = Self::preset(8192, 9, 64, false);

    /// The named presets, for menus.
    pub const PRESETS: [(&'static str, Self); 4] = [
        ("low", Self::LOW),
        ("medium", Self::MEDIUM),
        ("high", Self::HIGH),
        ("reference", Self::REFERENCE),
    ];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pass_settings_round_trip_by_name_and_bad_names_are_refused() {
        let json = r#"{"effects": {"fxaa": {"enabled": true, "edge_threshold": 0.2}}}"#;
        let s: RenderSettings = serde_json::from_str(json).unwrap();
        assert_eq!(s.effect("fxaa", "enabled"), Some(EffectValue::Switch(true)));
        assert_eq!(
            s.effect("fxaa", "edge_threshold").map(EffectValue::as_f64),
            Some(0.2)
        );
        assert_eq!(s.effect("fxaa", "missing"), None);
        assert!(crate::validate::render(&s).is_ok());
        let back: RenderSettings =
            serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
        // No effects: the field is left out, so documents without new passes are unchanged.
        let plain = serde_json::to_value(RenderSettings::default()).unwrap();
        assert!(plain.get("effects").is_none());
        for (pass, key) in [
            ("FXAA", "enabled"),
            ("fxaa", "edge threshold"),
            ("", "x"),
            ("9a", "x"),
        ] {
            let mut bad = RenderSettings::default();
            bad.set_effect(pass, key, EffectValue::Switch(true));
            assert!(crate::validate::render(&bad).is_err(), "{pass:?}.{key:?}");
        }
        let mut nan = RenderSettings::default();
        nan.set_effect("fxaa", "edge_threshold", EffectValue::Number(f64::NAN));
        assert!(crate::validate::render(&nan).is_err());
    }

    #[test]
    fn sun_angles_round_trip_and_keep_the_distance() {
        let light = DirectionalLight::default();
        let d = (light.position_m - light.look_at_m).length();
        for angles in [(0.0, 45.0), (60.0, 25.0), (-120.0, -5.0), (179.0, 1.0)] {
            let moved = light.with_sun_angles_deg(angles);
            let (az, el) = moved.sun_angles_deg();
            assert!(
                (az - angles.0).abs() < 1e-9 && (el - angles.1).abs() < 1e-9,
                "{angles:?}"
            );
            assert!(((moved.position_m - moved.look_at_m).length() - d).abs() < 1e-9);
            assert_eq!(moved.look_at_m, light.look_at_m);
        }
        let on_target = DirectionalLight {
            position_m: DVec3::ONE,
            look_at_m: DVec3::ONE,
            ..light
        };
        assert_eq!(on_target.sun_angles_deg(), (0.0, 90.0));
    }
}
