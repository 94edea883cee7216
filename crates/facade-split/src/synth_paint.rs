//! Painting helpers of the facade generator: a float RGB canvas, wall textures, windows,
//! lighting, blur and noise.

use image::RgbImage;

use crate::synth::Rng;

/// A float RGB canvas, 8-bit scale (0..=255), row-major.
pub struct Canvas {
    w: usize,
    h: usize,
    px: Vec<[f64; 3]>,
}

impl Canvas {
    pub fn new(w: usize, h: usize) -> Self {
        Self {
            w,
            h,
            px: vec![[0.0; 3]; w * h],
        }
    }

    /// Fills `[x0, x1) x [y0, y1)` (clipped) with `rgb`.
    pub fn fill(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, rgb: [f64; 3]) {
        self.each(x0, y0, x1, y1, |_, _, p| *p = rgb);
    }

    fn each(
        &mut self,
        x0: i64,
        y0: i64,
        x1: i64,
        y1: i64,
        mut f: impl FnMut(usize, usize, &mut [f64; 3]),
    ) {
        let cx = |v: i64| v.clamp(0, self.w as i64) as usize;
        let cy = |v: i64| v.clamp(0, self.h as i64) as usize;
        let (x0, x1, y0, y1) = (cx(x0), cx(x1), cy(y0), cy(y1));
        for y in y0..y1 {
            for x in x0..x1 {
                f(x, y, &mut self.px[y * self.w + x]);
            }
        }
    }

    /// Multiplies by a lighting gradient: `1 + amount * (x/w - 0.5) + amount/2 * (0.5 - y/h)`.
    pub fn light(&mut self, amount: f64) {
        let (w, h) = (self.w as f64, self.h as f64);
        self.each(0, 0, self.w as i64, self.h as i64, |x, y, p| {
            let g = 1.0 + amount * (x as f64 / w - 0.5) + 0.5 * amount * (0.5 - y as f64 / h);
            p.iter_mut().for_each(|c| *c *= g);
        });
    }

    /// Separable Gaussian blur with sigma `sigma_px` (none under 0.3 px).
    pub fn blur(&mut self, sigma_px: f64) {
        if sigma_px < 0.3 {
            return;
        }
        let r = (3.0 * sigma_px).ceil() as i64;
        let k: Vec<f64> = (-r..=r)
            .map(|d| (-0.5 * (d as f64 / sigma_px).powi(2)).exp())
            .collect();
        let sum: f64 = k.iter().sum();
        let (w, h) = (self.w as i64, self.h as i64);
        for (dx, dy) in [(1i64, 0i64), (0, 1)] {
            let src = self.px.clone();
            for y in 0..h {
                for x in 0..w {
                    let mut acc = [0.0; 3];
                    for (i, kv) in k.iter().enumerate() {
                        let d = i as i64 - r;
                        let (sx, sy) = ((x + d * dx).clamp(0, w - 1), (y + d * dy).clamp(0, h - 1));
                        let s = src[(sy * w + sx) as usize];
                        (0..3).for_each(|c| acc[c] += kv * s[c]);
                    }
                    self.px[(y * w + x) as usize] = acc.map(|a| a / sum);
                }
            }
        }
    }

    /// Adds Gaussian noise of `sigma` levels (the same on all channels, like luminance noise).
    pub fn noise(&mut self, sigma: f64, rng: &mut Rng) {
        if sigma <= 0.0 {
            return;
        }
        for p in &mut self.px {
            let n = sigma * rng.normal();
            p.iter_mut().for_each(|c| *c += n);
        }
    }

    pub fn into_rgb(self) -> RgbImage {
        let raw: Vec<u8> = self
            .px
            .iter()
            .flat_map(|p| p.map(|c| c.round().clamp(0.0, 255.0) as u8))
            .collect();
        RgbImage::from_raw(self.w as u32, self.h as u32, raw).expect("canvas size")
    }
}

/// Smooth value noise in `[-1, 1]` on a lattice of `cell` pixels, from a hashed seed.
fn value_noise(x: f64, y: f64, cell: f64, seed: u64) -> f64 {
    let hash = |i: i64, j: i64| {
        let mut r = Rng::new(
            seed ^ (i as u64).wrapping_mul(0x9E37_79B9) ^ (j as u64).wrapping_mul(0x85EB_CA6B) << 1,
        );
        r.unit() * 2.0 - 1.0
    };
    let (fx, fy) = (x / cell, y / cell);
    let (i, j) = (fx.floor() as i64, fy.floor() as i64);
    let (tx, ty) = (fx - fx.floor(), fy - fy.floor());
    let s = |t: f64| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (s(tx), s(ty));
    let a = hash(i, j) + sx * (hash(i + 1, j) - hash(i, j));
    let b = hash(i, j + 1) + sx * (hash(i + 1, j + 1) - hash(i, j + 1));
    a + sy * (b - a)
}

/// Plaster (two octaves of value noise on a warm beige) or brick (courses about 1/11 of a floor
/// high, per-brick tone, lighter mortar).
pub fn wall(c: &mut Canvas, brick: bool, floor_px: i64, rng: &mut Rng) {
    let seed = rng.next_u64();
    let course = (floor_px / 11).max(3) as usize;
    let brick_w = course * 5 / 2;
    let (w, h) = (c.w as i64, c.h as i64);
    c.each(0, 0, w, h, |x, y, p| {
        let (xf, yf) = (x as f64, y as f64);
        if brick {
            let row = y / course;
            let shift = if row.is_multiple_of(2) {
                0
            } else {
                brick_w / 2
            };
            let col = (x + shift) / brick_w;
            let mortar = y % course == 0 || (x + shift) % brick_w == 0;
            let mut r = Rng::new(seed ^ ((row as u64) << 32) ^ col as u64);
            let tone = 1.0 + 0.12 * (r.unit() - 0.5);
            *p = if mortar {
                [175.0, 168.0, 158.0]
            } else {
                [150.0 * tone, 72.0 * tone, 56.0 * tone]
            };
        } else {
            let n =
                0.6 * value_noise(xf, yf, 23.0, seed) + 0.4 * value_noise(xf, yf, 5.0, seed ^ 7);
            let v = 1.0 + 0.06 * n;
            *p = [204.0 * v, 188.0 * v, 162.0 * v];
        }
    });
}

/// A darker roof band above `y_px`, with a light cornice line.
pub fn roof(c: &mut Canvas, y_px: i64) {
    c.fill(0, 0, c.w as i64, y_px, [96.0, 88.0, 84.0]);
    c.fill(0, y_px, c.w as i64, y_px + 2, [226.0, 222.0, 214.0]);
}

/// A window: dark (anthracite) frame of `frame` px, glass with a sky reflection gradient, a
/// mullion and a transom.
pub fn window(c: &mut Canvas, (x0, y0, x1, y1): (i64, i64, i64, i64), frame: i64, rng: &mut Rng) {
    c.fill(x0, y0, x1, y1, FRAME);
    let tint = rng.range(0.8, 1.2);
    let (gh, gw) = ((y1 - y0 - 2 * frame).max(1) as f64, (x1 - x0).max(1) as f64);
    c.each(x0 + frame, y0 + frame, x1 - frame, y1 - frame, |x, y, p| {
        let t = (y as f64 - (y0 + frame) as f64) / gh;
        let s = (x as f64 - x0 as f64) / gw;
        let v = tint * (70.0 + 45.0 * (1.0 - t) * (0.5 + 0.5 * s));
        *p = [v * 0.9, v, v * 1.15];
    });
    let (mx, my) = ((x0 + x1) / 2, y0 + (y1 - y0) / 3);
    c.fill(mx - frame / 2, y0, mx - frame / 2 + frame.max(1), y1, FRAME);
    c.fill(x0, my, x1, my + frame.max(1), FRAME);
}

/// Window frame colour: anthracite aluminium.
const FRAME: [f64; 3] = [58.0, 60.0, 64.0];
