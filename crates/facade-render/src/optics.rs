//! The optics the shaders compute, on the CPU: the glass's Fresnel reflectance and the tone
//! curves with their inverses. The WGSL versions (`fresnel_dielectric` in shaders/glass.wgsl,
//! `tone_map_channel` and `inverse_tone_map_channel` in shaders/common.wgsl) follow these line by
//! line; the tests check these against the textbook formulas and the GPU against these.

use facade_core::ToneMap;

/// Unpolarised Fresnel reflectance of a dielectric of index `ior` lit from air at `cos_i` (the
/// cosine of the angle from the normal), exact: the mean of the s and p reflectances, written
/// with `g = sqrt(n² - 1 + c²)` as in Walter et al. 2007. 1 where the light cannot enter.
pub fn fresnel_dielectric(cos_i: f64, ior: f64) -> f64 {
    let c = cos_i.clamp(0.0, 1.0);
    let g2 = ior * ior - 1.0 + c * c;
    if g2 <= 0.0 {
        return 1.0;
    }
    let g = g2.sqrt();
    let a = (g - c) / (g + c);
    let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    (0.5 * a * a * (1.0 + b * b)).clamp(0.0, 1.0)
}

/// Where the shoulder curve leaves the identity.
pub const SHOULDER_KNEE: f64 = 0.8;

/// The largest photo value the inverse curves take (1 itself has no finite preimage under the
/// shoulder).
pub const INVERSE_MAX: f64 = 1.0 - 1.0 / 512.0;

/// The tone curve of one linear channel value.
pub fn tone_map(x: f64, curve: ToneMap) -> f64 {
    let v = x.max(0.0);
    match curve {
        ToneMap::Shoulder => {
            let k = SHOULDER_KNEE;
            if v > k {
                k + (1.0 - k) * (1.0 - (-(v - k) / (1.0 - k)).exp())
            } else {
                v
            }
        }
        ToneMap::Aces => (v * (2.51 * v + 0.03) / (v * (2.43 * v + 0.59) + 0.14)).clamp(0.0, 1.0),
        ToneMap::Clamp => v.min(1.0),
    }
}

/// The inverse of [`tone_map`] on 0..=[`INVERSE_MAX`] (larger values are taken as that).
pub fn inverse_tone_map(y: f64, curve: ToneMap) -> f64 {
    let v = y.clamp(0.0, INVERSE_MAX);
    match curve {
        ToneMap::Shoulder => {
            let k = SHOULDER_KNEE;
            if v > k {
                k - (1.0 - k) * (1.0 - (v - k) / (1.0 - k)).ln()
            } else {
                v
            }
        }
        ToneMap::Aces => {
            let (qa, qb, qc) = (v * 2.43 - 2.51, v * 0.59 - 0.03, v * 0.14);
            ((-qb - (qb * qb - 4.0 * qa * qc).max(0.0).sqrt()) / (2.0 * qa)).max(0.0)
        }
        ToneMap::Clamp => v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Fresnel equations as textbooks write them: Snell's law for the refracted angle, then
    /// the s and p amplitude ratios.
    fn fresnel_textbook(theta_i: f64, n: f64) -> f64 {
        let (ci, si) = (theta_i.cos(), theta_i.sin());
        let ct = (1.0 - (si / n).powi(2)).sqrt();
        let rs = (ci - n * ct) / (ci + n * ct);
        let rp = (n * ci - ct) / (n * ci + ct);
        (rs * rs + rp * rp) / 2.0
    }

    #[test]
    fn fresnel_matches_the_fresnel_equations_at_0_45_75_and_89_degrees() {
        for n in [1.33, 1.5, 1.7] {
            for deg in [0.0_f64, 45.0, 75.0, 89.0] {
                let want = fresnel_textbook(deg.to_radians(), n);
                let got = fresnel_dielectric(deg.to_radians().cos(), n);
                assert!(
                    (got - want).abs() < 1e-9,
                    "n {n}, {deg} deg: {got} against {want}"
                );
            }
        }
        // Window glass: 4 % head-on, most of the light at grazing angles, 1 at 90 degrees.
        let head_on = fresnel_dielectric(1.0, 1.5);
        assert!((head_on - 0.04).abs() < 1e-12, "{head_on}");
        assert!(fresnel_dielectric(89f64.to_radians().cos(), 1.5) > 0.9);
        assert_eq!(fresnel_dielectric(0.0, 1.5), 1.0);
        // Monotonic in the angle.
        let mut last = 0.0;
        for k in 0..=90 {
            let f = fresnel_dielectric(f64::from(k).to_radians().cos(), 1.5);
            assert!(f >= last - 1e-12, "{k}: {f} < {last}");
            last = f;
        }
        assert!(
            fresnel_dielectric(0.5, 1.0).abs() < 1e-12,
            "no interface, no reflection"
        );
    }

    #[test]
    fn tone_curves_map_0_to_0_rise_monotonically_and_invert() {
        for curve in ToneMap::ALL {
            assert_eq!(tone_map(0.0, curve), 0.0, "{curve:?}");
            assert_eq!(
                tone_map(-3.0, curve),
                0.0,
                "{curve:?}: negative light is black"
            );
            let mut last = 0.0;
            for i in 1..=4000 {
                let x = f64::from(i) * 0.005;
                let y = tone_map(x, curve);
                assert!(y >= last && y <= 1.0 + 1e-12, "{curve:?} at {x}: {y}");
                if last < 1.0 - 1e-9 {
                    assert!(y > last, "{curve:?} strictly rising at {x}");
                }
                last = y;
            }
            for i in 0..=510 {
                let y = f64::from(i) / 512.0;
                let back = tone_map(inverse_tone_map(y, curve), curve);
                assert!((back - y).abs() < 1e-9, "{curve:?}: {y} -> {back}");
            }
        }
        // The shoulder is the identity below its knee and keeps highlights under 1.
        assert_eq!(tone_map(0.5, ToneMap::Shoulder), 0.5);
        assert!(tone_map(100.0, ToneMap::Shoulder) < 1.0 + 1e-12);
        assert!(tone_map(100.0, ToneMap::Shoulder) > 0.999);
    }
}
