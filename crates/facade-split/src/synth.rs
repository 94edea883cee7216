//! A procedural, photo-like facade with exact ground-truth split lines, deterministic from a
//! seed: plaster or brick wall, a grid of framed windows with glass, mullions and sills, a door
//! on the ground floor, a lighting gradient, a blur like a JPEG's softness, and sensor noise.
//!
//! Ground truth follows the evaluation's definition: the top and bottom edges of every floor's
//! windows and the left and right edges of every window column, at whole pixels (row `y` is the
//! first row of the window, column `x` the first column).

use image::RgbImage;

use crate::{Luma, luma_of};

/// SplitMix64: a tiny, fast, well-mixed generator (Steele et al. 2014); plenty for textures.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u = self.unit().max(1e-12);
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * self.unit()).cos()
    }
}

/// What to generate.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthSpec {
    pub width_px: u32,
    pub height_px: u32,
    pub seed: u64,
    /// Floors (rows of windows), >= 1 (default 4).
    pub floors: u32,
    /// Window columns, >= 2 (default 5).
    pub columns: u32,
    /// Brick wall instead of plaster.
    pub brick: bool,
    /// Standard deviation of the added noise, in 8-bit levels (default 4).
    pub noise_levels: f64,
    /// Gaussian blur sigma in pixels, the JPEG-like softness (default 0.8).
    pub blur_px: f64,
    /// Brightness change across the facade, as a fraction (default 0.3: the right edge is 30 %
    /// brighter than the left, the top 15 % brighter than the bottom).
    pub lighting: f64,
}

impl Default for SynthSpec {
    fn default() -> Self {
        Self {
            width_px: 480,
            height_px: 400,
            seed: 1,
            floors: 4,
            columns: 5,
            brick: false,
            noise_levels: 4.0,
            blur_px: 0.8,
            lighting: 0.3,
        }
    }
}

/// A generated facade.
#[derive(Clone, Debug)]
pub struct SynthFacade {
    pub rgb: RgbImage,
    /// Ground-truth vertical lines (window lefts and rights), sorted, in pixels.
    pub truth_x: Vec<f64>,
    /// Ground-truth horizontal lines (window tops and bottoms), sorted, in pixels.
    pub truth_y: Vec<f64>,
    /// Ground-truth window boxes `[left, top, right, bottom]` in pixels, row by row.
    pub windows_px: Vec<[f64; 4]>,
    /// Ground-truth door box, reaching the bottom of the image.
    pub door_px: [f64; 4],
}

impl SynthFacade {
    /// The luminance the detector sees.
    pub fn luma(&self) -> Luma {
        luma_of(image::DynamicImage::ImageRgb8(self.rgb.clone()))
    }
}

/// A window-sized rectangle `[x0, x1) x [y0, y1)` in pixels.
#[derive(Clone, Copy, Debug)]
struct Box2 {
    x0: i64,
    y0: i64,
    x1: i64,
    y1: i64,
}

/// Generates the facade described by `spec`.
pub fn generate(spec: &SynthSpec) -> SynthFacade {
    let (w, h) = (
        i64::from(spec.width_px.max(16)),
        i64::from(spec.height_px.max(16)),
    );
    let mut rng = Rng::new(spec.seed);
    let (floors, cols) = (
        i64::from(spec.floors.max(1)),
        i64::from(spec.columns.max(2)),
    );
    // Layout: 6 % margins left and right, a 10 % roof band; floors share the rest equally.
    let (left, right, top) = (w * 6 / 100, w - w * 6 / 100, h / 10);
    let (pitch_x, pitch_y) = ((right - left) / cols, (h - top) / floors);
    let win_w = (pitch_x as f64 * rng.range(0.42, 0.58)) as i64;
    let win_h = (pitch_y as f64 * rng.range(0.5, 0.62)) as i64;
    let win_dy = (pitch_y as f64 * 0.2) as i64;
    let mut windows = Vec::new();
    for f in 0..floors {
        for c in 0..cols {
            let x0 = left + c * pitch_x + (pitch_x - win_w) / 2;
            let y0 = top + f * pitch_y + win_dy;
            windows.push(Box2 {
                x0,
                y0,
                x1: x0 + win_w,
                y1: y0 + win_h,
            });
        }
    }
    // The door replaces the middle ground-floor window and reaches the ground.
    let door_i = windows.len() - 1 - (cols as usize) / 2;
    let door = Box2 {
        y1: h,
        ..windows[door_i]
    };
    windows.remove(door_i);
    let mut truth_x: Vec<f64> = (0..cols)
        .flat_map(|c| {
            let x0 = left + c * pitch_x + (pitch_x - win_w) / 2;
            [x0 as f64, (x0 + win_w) as f64]
        })
        .collect();
    let mut truth_y: Vec<f64> = (0..floors)
        .flat_map(|f| {
            let y0 = top + f * pitch_y + win_dy;
            [y0 as f64, (y0 + win_h) as f64]
        })
        .collect();
    truth_x.sort_by(f64::total_cmp);
    truth_y.sort_by(f64::total_cmp);
    let mut px = crate::synth_paint::Canvas::new(w as usize, h as usize);
    crate::synth_paint::wall(&mut px, spec.brick, pitch_y, &mut rng);
    crate::synth_paint::roof(&mut px, top - pitch_y / 6);
    let frame = (win_w / 14).max(1);
    for b in &windows {
        let sill = Box2 {
            x0: b.x0 - frame * 2,
            y0: b.y1,
            x1: b.x1 + frame * 2,
            y1: b.y1 + frame * 2,
        };
        px.fill(sill.x0, sill.y0, sill.x1, sill.y1, [212.0, 206.0, 196.0]);
        crate::synth_paint::window(&mut px, (b.x0, b.y0, b.x1, b.y1), frame, &mut rng);
    }
    px.fill(door.x0, door.y0, door.x1, door.y1, [78.0, 52.0, 38.0]);
    px.fill(
        door.x0 + frame,
        door.y0 + frame,
        door.x1 - frame,
        door.y0 + 3 * frame,
        [60.0, 40.0, 30.0],
    );
    px.light(spec.lighting);
    px.blur(spec.blur_px);
    px.noise(spec.noise_levels, &mut rng);
    let as_px = |b: &Box2| [b.x0 as f64, b.y0 as f64, b.x1 as f64, b.y1 as f64];
    SynthFacade {
        rgb: px.into_rgb(),
        truth_x,
        truth_y,
        windows_px: windows.iter().map(as_px).collect(),
        door_px: as_px(&door),
    }
}
