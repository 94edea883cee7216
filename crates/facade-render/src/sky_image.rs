//! The sky as six cube faces of linear RGB on the CPU: procedural (the default), from six images,
//! or from an equirectangular panorama (PNG, JPEG, Radiance HDR or OpenEXR).

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::{RenderError, RenderResult};

/// Where the sky comes from.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum SkySource {
    /// The Preetham clear sky with a sun disc in the light's direction (see [`Daylight`]).
    #[default]
    Procedural,
    /// Six images in the order +x, -x, +y, -y, +z, -z, square and of one size.
    SixImages([PathBuf; 6]),
    /// One equirectangular panorama (longitude across, latitude down).
    Equirect(PathBuf),
}

/// Six square faces of linear RGBA, in cubemap order +x, -x, +y, -y, +z, -z; row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyCube {
    pub face_px: u32,
    pub faces: [Vec<[f32; 4]>; 6],
    /// The colour of the sun's light, luminance 1 (white for a loaded sky).
    pub sun_tint: [f32; 3],
    /// The colour of the sky's light on the scene (the mean of the upper hemisphere), luminance
    /// 1: bluish under a clear sky, warmer at sunset.
    pub ambient_tint: [f32; 3],
}

/// Rec. 709 luminance of linear RGB.
pub fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// `c` scaled to luminance 1 (white when `c` is black or not finite).
fn unit_luminance(c: Vec3) -> [f32; 3] {
    let l = luminance(c);
    if l.is_finite() && l > 1e-6 && c.is_finite() {
        (c / l).max(Vec3::ZERO).to_array()
    } else {
        [1.0; 3]
    }
}

/// The Perez sky luminance distribution, relative: `(1 + A e^(B / cos θ)) (1 + C e^(D γ) +
/// E cos² γ)` for a view `cos_theta` from the zenith and `gamma` from the sun.
fn perez(c: [f32; 5], cos_theta: f32, gamma: f32) -> f32 {
    let [a, b, cc, d, e] = c;
    (1.0 + a * (b / cos_theta.max(0.01)).exp())
        * (1.0 + cc * (d * gamma).exp() + e * gamma.cos().powi(2))
}

/// The clear-sky model of Preetham, Shirley and Smits (SIGGRAPH 1999) at turbidity `t`, for the
/// sun `theta_s` from the zenith (at most 90 degrees): the zenith colour (CIE xyY, Y in kcd/m²)
/// and the Perez coefficients of Y, x and y.
struct Preetham {
    /// The zenith colour divided by the Perez function at the zenith: per channel, the factor
    /// the Perez function of a view is multiplied by.
    zenith_over_perez: [f32; 3],
    coefficients: [[f32; 5]; 3],
}

impl Preetham {
    fn new(t: f32, theta_s: f32) -> Self {
        let theta_s = theta_s.clamp(0.0, std::f32::consts::FRAC_PI_2);
        let chi = (4.0 / 9.0 - t / 120.0) * (std::f32::consts::PI - 2.0 * theta_s);
        let y_z = (4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192;
        let cubic = |m: [[f32; 4]; 3]| {
            let th = [theta_s.powi(3), theta_s.powi(2), theta_s, 1.0];
            let row = |r: [f32; 4]| r.iter().zip(th).map(|(a, b)| a * b).sum::<f32>();
            t * t * row(m[0]) + t * row(m[1]) + row(m[2])
        };
        let x_z = cubic([
            [0.00166, -0.00375, 0.00209, 0.0],
            [-0.02903, 0.06377, -0.03202, 0.00394],
            [0.11693, -0.21196, 0.06052, 0.25886],
        ]);
        let yy_z = cubic([
            [0.00275, -0.00610, 0.00317, 0.0],
            [-0.04214, 0.08970, -0.04153, 0.00516],
            [0.15346, -0.26756, 0.06670, 0.26688],
        ]);
        let lin = |a: f32, b: f32| a * t + b;
        let zenith = [y_z.max(0.0), x_z, yy_z];
        let coefficients = [
            [
                lin(0.1787, -1.4630),
                lin(-0.3554, 0.4275),
                lin(-0.0227, 5.3251),
                lin(0.1206, -2.5771),
                lin(-0.0670, 0.3703),
            ],
            [
                lin(-0.0193, -0.2592),
                lin(-0.0665, 0.0008),
                lin(-0.0004, 0.2125),
                lin(-0.0641, -0.8989),
                lin(-0.0033, 0.0452),
            ],
            [
                lin(-0.0167, -0.2608),
                lin(-0.0950, 0.0092),
                lin(-0.0079, 0.2102),
                lin(-0.0441, -1.6537),
                lin(-0.0109, 0.0529),
            ],
        ];
        Self {
            zenith_over_perez: std::array::from_fn(|i| {
                zenith[i] / perez(coefficients[i], 1.0, theta_s)
            }),
            coefficients,
        }
    }

    /// Linear Rec. 709 RGB of the sky towards a view `cos_theta` from the zenith and `gamma`
    /// from the sun, in kcd/m².
    fn rgb(&self, cos_theta: f32, gamma: f32) -> Vec3 {
        let v: [f32; 3] = std::array::from_fn(|i| {
            let c = self.coefficients[i];
            self.zenith_over_perez[i] * perez(c, cos_theta, gamma)
        });
        let (yl, x, y) = (v[0].max(0.0), v[1], v[2].max(1e-4));
        let (cx, cz) = (x * yl / y, (1.0 - x - y) * yl / y);
        Vec3::new(
            3.2406 * cx - 1.5372 * yl - 0.4986 * cz,
            -0.9689 * cx + 1.8758 * yl + 0.0415 * cz,
            0.0557 * cx - 0.2040 * yl + 1.0570 * cz,
        )
        .max(Vec3::ZERO)
    }
}

/// Turbidity of the default sky (a clear day).
pub const SKY_TURBIDITY: f32 = 3.0;
/// The sky's luminance (kcd/m²) that is 1 in the renderer's units, where 1 is a white wall under
/// a sun of intensity 1 falling straight on it: 90 klx of direct sunlight over pi.
const SKY_KCD_PER_UNIT: f32 = 28.6;
/// The sun's disc: angular radius (about twice the real sun's, to cover a texel of the
/// procedural sky) and its radiance relative to a white wall in full sun.
const SUN_RADIUS_RAD: f32 = 0.012;
const SUN_RADIANCE: f32 = 40.0;
/// Colour of the sky at night (the sun 10 degrees or more below the horizon).
const NIGHT_SKY: Vec3 = Vec3::new(0.004, 0.006, 0.012);

/// The procedural daylight for the sun towards `to_sun`: the Preetham sky (in the renderer's
/// units, see [`SKY_KCD_PER_UNIT`]), a sun disc whose colour warms as the sun sinks, and below the
/// horizon the horizon's colour darkening downwards (the renderer draws its own ground). The
/// model holds for a sun above the horizon only: a sun below it fades the sky into
/// [`NIGHT_SKY`] over ten degrees. The model and the sun's colour are worked out once, in
/// [`Daylight::new`]; [`Daylight::radiance`] is finite for every direction and sun.
pub struct Daylight {
    sky: Preetham,
    to_sun: Vec3,
    /// The sun lifted to the horizon when it is below it (where the model is evaluated).
    sun_dir: Vec3,
    /// 1 by day, 0 at night, in between at twilight.
    day: f32,
    sun_rgb: Vec3,
}

impl Daylight {
    pub fn new(to_sun: Vec3) -> Self {
        let elevation = to_sun.y.clamp(-1.0, 1.0).asin();
        let theta_s = std::f32::consts::FRAC_PI_2 - elevation.max(0.0);
        Self {
            sky: Preetham::new(SKY_TURBIDITY, theta_s),
            to_sun,
            sun_dir: Vec3::new(to_sun.x, to_sun.y.max(0.0), to_sun.z).normalize_or(Vec3::Y),
            // Twilight: the model at the horizon, fading to night as the sun sinks 10 degrees.
            day: ((elevation + 0.1745) / 0.1745).clamp(0.0, 1.0),
            sun_rgb: Vec3::from(sun_tint(to_sun)) * SUN_RADIANCE,
        }
    }

    /// The sky's colour towards `d` (unit).
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        let up = Vec3::new(d.x, d.y.max(0.0), d.z).normalize_or(Vec3::Y);
        let gamma = up.dot(self.sun_dir).clamp(-1.0, 1.0).acos();
        let day = self.day;
        let mut c = self.sky.rgb(up.y, gamma) / SKY_KCD_PER_UNIT * day + NIGHT_SKY * (1.0 - day);
        if d.y < 0.0 {
            // Below the horizon: the horizon's colour, darker downwards.
            c *= 1.0 - 0.6 * (-d.y * 3.0).min(1.0);
        } else if d.dot(self.to_sun) > SUN_RADIUS_RAD.cos() && self.to_sun.y > -0.02 {
            c += self.sun_rgb * day;
        }
        if c.is_finite() { c } else { NIGHT_SKY }
    }
}

/// The colour of direct sunlight, luminance 1: white with the sun high, warmer as it sinks (the
/// longer path through the air scatters the blue out).
pub fn sun_tint(to_sun: Vec3) -> [f32; 3] {
    let s = to_sun.y.clamp(0.0, 1.0);
    let warm = (1.0 - s).powi(4);
    unit_luminance(Vec3::new(1.0, 1.0 - 0.35 * warm, 1.0 - 0.75 * warm))
}

/// Face size of the procedural sky, in pixels.
pub const PROCEDURAL_FACE_PX: u32 = 128;

/// The world direction through texel centre (s, t) in 0..1 of cube face `face` (the cubemap
/// convention of Vulkan, GL and WebGPU).
pub fn cube_direction(face: usize, s: f32, t: f32) -> Vec3 {
    let (sc, tc) = (2.0 * s - 1.0, 2.0 * t - 1.0);
    let d = match face {
        0 => Vec3::new(1.0, -tc, -sc),
        1 => Vec3::new(-1.0, -tc, sc),
        2 => Vec3::new(sc, 1.0, tc),
        3 => Vec3::new(sc, -1.0, -tc),
        4 => Vec3::new(sc, -tc, 1.0),
        _ => Vec3::new(-sc, -tc, -1.0),
    };
    d.normalize()
}

impl SkyCube {
    /// Fills each face texel from a function of the world direction; the tints are the upper
    /// hemisphere's mean colour and white.
    pub fn from_fn(face_px: u32, f: impl Fn(Vec3) -> Vec3) -> Self {
        let faces = std::array::from_fn(|face| {
            let mut texels = Vec::with_capacity((face_px * face_px) as usize);
            for y in 0..face_px {
                for x in 0..face_px {
                    let (s, t) = (
                        (x as f32 + 0.5) / face_px as f32,
                        (y as f32 + 0.5) / face_px as f32,
                    );
                    texels.push(f(cube_direction(face, s, t)).extend(1.0).to_array());
                }
            }
            texels
        });
        Self::with_faces(face_px, faces)
    }

    /// A cube of these faces, its ambient tint measured from them, its sun white.
    pub fn with_faces(face_px: u32, faces: [Vec<[f32; 4]>; 6]) -> Self {
        let mut sky = Self {
            face_px,
            faces,
            sun_tint: [1.0; 3],
            ambient_tint: [1.0; 3],
        };
        sky.ambient_tint = unit_luminance(sky.upper_mean());
        sky
    }

    /// The mean colour of the texels looking up (the sky dome's light, unweighted).
    pub fn upper_mean(&self) -> Vec3 {
        let n = self.face_px.max(1);
        let mut sum = glam::DVec3::ZERO;
        let mut count = 0u64;
        for (face, texels) in self.faces.iter().enumerate() {
            for (i, t) in texels.iter().enumerate() {
                let (x, y) = (i as u32 % n, i as u32 / n);
                let d = cube_direction(
                    face,
                    (x as f32 + 0.5) / n as f32,
                    (y as f32 + 0.5) / n as f32,
                );
                let c = Vec3::new(t[0], t[1], t[2]);
                if d.y > 0.0 && c.is_finite() {
                    sum += c.as_dvec3();
                    count += 1;
                }
            }
        }
        (sum / count.max(1) as f64).as_vec3()
    }

    /// The default sky: [`Daylight`] for the sun towards `to_sun` (unit, world frame), with the
    /// sun's colour as its sun tint.
    pub fn procedural(to_sun: Vec3) -> Self {
        let to_sun = to_sun.try_normalize().unwrap_or(Vec3::Y);
        let daylight = Daylight::new(to_sun);
        let mut sky = Self::from_fn(PROCEDURAL_FACE_PX, |d| daylight.radiance(d));
        sky.sun_tint = sun_tint(to_sun);
        sky
    }

    /// The mip chain of every face, halving with a box filter down to 1x1: level `k` holds the
    /// sky blurred over `2^k` texels, which rough glass samples.
    pub fn mips(&self) -> Vec<(u32, [Vec<[f32; 4]>; 6])> {
        let mut levels = vec![(self.face_px, self.faces.clone())];
        while levels.last().is_some_and(|l| l.0 > 1) {
            let (n, faces) = levels.last().expect("a level");
            let m = (n / 2).max(1);
            let next = std::array::from_fn(|f| {
                let src = &faces[f];
                let mut out = Vec::with_capacity((m * m) as usize);
                for y in 0..m {
                    for x in 0..m {
                        let mut acc = [0.0f32; 4];
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            let (sx, sy) = ((2 * x + dx).min(n - 1), (2 * y + dy).min(n - 1));
                            let t = src[(sy * n + sx) as usize];
                            for k in 0..4 {
                                acc[k] += t[k] / 4.0;
                            }
                        }
                        out.push(acc);
                    }
                }
                out
            });
            levels.push((m, next));
        }
        levels
    }

    /// Loads a sky.
    pub fn load(source: &SkySource, to_sun: Vec3) -> RenderResult<Self> {
        match source {
            SkySource::Procedural => Ok(Self::procedural(to_sun)),
            SkySource::SixImages(paths) => Self::from_six(paths),
            SkySource::Equirect(path) => Self::from_equirect(path),
        }
    }

    fn from_six(paths: &[PathBuf; 6]) -> RenderResult<Self> {
        let mut size = None;
        let mut faces: [Vec<[f32; 4]>; 6] = Default::default();
        for (face, path) in faces.iter_mut().zip(paths) {
            let img = open_linear(path)?;
            let (w, h) = img.dimensions();
            if w != h || size.is_some_and(|s| s != w) {
                return Err(sky_err(
                    path,
                    format!("faces must be square and of one size; this one is {w}x{h}"),
                ));
            }
            size = Some(w);
            *face = img.pixels().map(|p| p.0).collect();
        }
        Ok(Self::with_faces(size.unwrap_or(1), faces))
    }

    fn from_equirect(path: &Path) -> RenderResult<Self> {
        let img = open_linear(path)?;
        let (w, h) = img.dimensions();
        let face_px = (w / 4).clamp(16, 1024);
        Ok(Self::from_fn(face_px, |d| {
            let lon = d.x.atan2(-d.z);
            let lat = d.y.clamp(-1.0, 1.0).asin();
            let u = 0.5 + lon / std::f32::consts::TAU;
            let v = 0.5 - lat / std::f32::consts::PI;
            let x = ((u * w as f32) as u32).min(w - 1);
            let y = ((v * h as f32) as u32).min(h - 1);
            let p = img.get_pixel(x, y).0;
            Vec3::new(p[0], p[1], p[2])
        }))
    }
}

fn sky_err(path: &Path, detail: String) -> RenderError {
    RenderError::SkyImage {
        path: path.to_owned(),
        detail,
    }
}

/// Opens an image as linear RGBA floats (8-bit images are taken as sRGB).
fn open_linear(path: &Path) -> RenderResult<image::Rgba32FImage> {
    let img = crate::photo::read_image_file(path).map_err(|detail| sky_err(path, detail))?;
    let (w, h) = (img.width(), img.height());
    if w == 0 || h == 0 {
        return Err(sky_err(path, "the image is empty".into()));
    }
    let hdr = matches!(
        img,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    );
    let mut out = img.to_rgba32f();
    if !hdr {
        for p in out.pixels_mut() {
            for c in &mut p.0[..3] {
                *c = srgb_to_linear(*c);
            }
        }
    }
    Ok(out)
}

/// The sRGB transfer function, inverted.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
