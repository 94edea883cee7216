//! The sky as six cube faces of linear RGB on the CPU: procedural (the default), from six images,
//! or from an equirectangular panorama (PNG, JPEG, Radiance HDR or OpenEXR).

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::{RenderError, RenderResult};

/// Where the sky comes from.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum SkySource {
    /// A clear-sky gradient with a sun disc in the light's direction.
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
    /// Fills each face texel from a function of the world direction.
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
        Self { face_px, faces }
    }

    /// A clear sky: blue at the zenith, pale at the horizon, a warm grey below it, and a sun
    /// towards `to_sun` (unit, world frame).
    pub fn procedural(to_sun: Vec3) -> Self {
        let to_sun = to_sun.try_normalize().unwrap_or(Vec3::Y);
        Self::from_fn(PROCEDURAL_FACE_PX, |d| {
            let zenith = Vec3::new(0.18, 0.36, 0.78);
            let horizon = Vec3::new(0.70, 0.80, 0.92);
            let below = Vec3::new(0.30, 0.28, 0.26);
            let base = if d.y >= 0.0 {
                horizon.lerp(zenith, d.y.sqrt())
            } else {
                horizon.lerp(below, (-d.y * 4.0).min(1.0))
            };
            let c = d.dot(to_sun).max(0.0);
            let sun = if c > 0.9995 { 6.0 } else { 0.0 };
            base + Vec3::new(1.0, 0.9, 0.7) * (c.powi(64) * 0.4 + sun)
        })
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
        Ok(Self {
            face_px: size.unwrap_or(1),
            faces,
        })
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
    let img = image::open(path).map_err(|e| sky_err(path, e.to_string()))?;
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
