//! The one definition of every bounded quantity of a document: document validation, the CLI's
//! flags, the editor's widgets and the renderer's limits (the shaders' array sizes included)
//! all read these, so a range is changed in one place.

use std::ops::RangeInclusive;

use crate::error::{EditResult, in_range};

/// A closed range and the quantity's name for messages.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub what: &'static str,
    pub min: f64,
    pub max: f64,
}

impl Bounds {
    /// `value` when it is finite and within the bounds, else an error naming the quantity.
    pub fn check(&self, value: f64) -> EditResult<f64> {
        in_range(self.what, value, self.min, self.max)
    }

    /// `value` brought into the bounds, for renderers that must stay finite whatever they are
    /// given (NaN stays NaN, as with `f64::clamp`).
    pub fn clamp(&self, value: f64) -> f64 {
        value.clamp(self.min, self.max)
    }

    /// [`Self::clamp`] for whole-number quantities.
    pub fn clamp_u32(&self, value: u32) -> u32 {
        value.clamp(self.min as u32, self.max as u32)
    }

    pub fn f64s(&self) -> RangeInclusive<f64> {
        self.min..=self.max
    }

    pub fn f32s(&self) -> RangeInclusive<f32> {
        (self.min as f32)..=(self.max as f32)
    }

    /// For whole-number quantities.
    pub fn u32s(&self) -> RangeInclusive<u32> {
        (self.min as u32)..=(self.max as u32)
    }

    /// `min..=max` as text, as help texts write it.
    pub fn text(&self) -> String {
        format!("{}..={}", self.min, self.max)
    }
}

const fn b(what: &'static str, min: f64, max: f64) -> Bounds {
    Bounds { what, min, max }
}

pub const METRES_PER_PX: Bounds = b("metres per pixel", 1e-9, 1e6);
pub const OPACITY: Bounds = b("opacity", 0.0, 1.0);
pub const IOR: Bounds = b("index of refraction", 1.0, 3.0);
pub const ROUGHNESS: Bounds = b("roughness", 0.0, 1.0);
pub const EXPOSURE_EV: Bounds = b("exposure in EV", -10.0, 10.0);
pub const LIGHT_INTENSITY: Bounds = b("light intensity", 0.0, 100.0);
pub const AMBIENT: Bounds = b("ambient light", 0.0, 10.0);
pub const CAMERA_TARGET_M: Bounds = b("camera target coordinate in metres", -1e7, 1e7);
pub const CAMERA_YAW_DEG: Bounds = b("camera yaw in degrees", -1e6, 1e6);
pub const CAMERA_PITCH_DEG: Bounds = b("camera pitch in degrees", -90.0, 90.0);
pub const CAMERA_DISTANCE_M: Bounds = b("camera distance in metres", 1e-4, 1e7);
pub const CAMERA_FOV_DEG: Bounds = b("vertical field of view in degrees", 1.0, 170.0);
/// A power of two within these bounds.
pub const SHADOW_MAP_PX: Bounds = b("shadow map size in texels", 256.0, 8192.0);
/// An odd width within these bounds.
pub const PCF_KERNEL: Bounds = b("PCF kernel width in texels", 1.0, 9.0);
pub const SHADOW_SLOPE_BIAS: Bounds = b("shadow slope bias in texels", 0.0, 16.0);
pub const SSAO_SAMPLES: Bounds = b("SSAO samples", 4.0, 64.0);
pub const SSAO_RADIUS_M: Bounds = b("SSAO radius in metres", 0.01, 10.0);
pub const SSAO_STRENGTH: Bounds = b("SSAO strength", 0.0, 4.0);

/// The largest SSAO sample count, for array sizes (the shader's kernel, its uniform buffer).
pub const SSAO_MAX_SAMPLES: usize = SSAO_SAMPLES.max as usize;
/// The largest shadow map side, texels.
pub const SHADOW_MAP_MAX_PX: u32 = SHADOW_MAP_PX.max as u32;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_check_and_convert() {
        assert!(SSAO_SAMPLES.check(64.0).is_ok());
        assert!(SSAO_SAMPLES.check(65.0).is_err());
        assert!(SSAO_SAMPLES.check(f64::NAN).is_err());
        assert_eq!(SSAO_SAMPLES.u32s(), 4..=64);
        assert_eq!(SSAO_MAX_SAMPLES, 64);
        assert_eq!(
            (SSAO_SAMPLES.clamp_u32(100), SSAO_SAMPLES.clamp_u32(0)),
            (64, 4)
        );
        assert_eq!(
            (SSAO_RADIUS_M.clamp(0.0), SSAO_RADIUS_M.clamp(99.0)),
            (0.01, 10.0)
        );
        assert_eq!(CAMERA_PITCH_DEG.text(), "-90..=90");
    }
}
