//! Line segments by region growing on the level-line field, after Grompone von Gioi et al.,
//! "LSD: a Line Segment Detector" (IPOL 2012), in a reduced form:
//!
//! 1. The image is box-downsampled by an integer factor so its longer side is at most
//!    `work_px` (default [`WORK_PX`]) and smoothed with a `[1 2 1]` kernel; 2x2 gradients give a magnitude and a
//!    level-line angle per pixel.
//! 2. Pixels whose magnitude exceeds LSD's quantisation bound `q / sin(tau)` (q = 2 grey
//!    levels, tau = 22.5 degrees) seed regions in order of decreasing magnitude; a region takes
//!    8-neighbours whose level-line angle is within tau of the region's mean angle.
//! 3. A region becomes a segment through its magnitude-weighted centroid along its principal
//!    axis. It is kept only when it is meaningful: the number of false alarms of `k` aligned
//!    pixels in a rectangle of `n` pixels, bounded by Hoeffding's inequality on the binomial
//!    tail with `p = tau / pi`, is below 1 (an a-contrario test: pure noise almost never passes,
//!    whatever its amplitude). No constant here was fitted to a dataset.

use std::f64::consts::PI;

use crate::simd::{Kernel, wide};
use crate::work::{WorkGrid, for_each_work_row};
use crate::{LumaRef, Region};

/// Default longer side of the working image: segments are found at this scale.
pub const WORK_PX: u32 = 1024;

/// Seeds need this many times the magnitude threshold (regions still take every pixel over the
/// threshold): weak seeds in texture grow only regions too small to be lines.
const SEED_FACTOR: f32 = 2.0;

/// The 8-neighbourhood, in the order of the padded index offsets in `detect`.
const NEIGHBOURS: [(isize, isize); 8] = [
    (-1, -1),
    (0, -1),
    (1, -1),
    (-1, 0),
    (1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
];

/// Angle tolerance of region growing (LSD's 22.5 degrees).
const TAU: f64 = PI / 8.0;

/// A line segment in input pixel coordinates (pixel centres at +0.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
    /// Width of the fitted rectangle, input pixels.
    pub width: f64,
}

impl Segment {
    pub fn length(&self) -> f64 {
        ((self.x1 - self.x0).powi(2) + (self.y1 - self.y0).powi(2)).sqrt()
    }

    pub fn midpoint(&self) -> (f64, f64) {
        (0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1))
    }

    /// Unit direction (x1 - x0, y1 - y0) / length.
    pub fn direction(&self) -> (f64, f64) {
        let l = self.length().max(1e-12);
        ((self.x1 - self.x0) / l, (self.y1 - self.y0) / l)
    }
}

/// The working image: grey levels 0..255 as f32, and the factor from working to input pixels.
struct Work {
    w: usize,
    h: usize,
    px: Vec<f32>,
    factor: f64,
}

/// Input pixels per working pixel: the integer factor that brings the longer side to at most
/// `work_px` (the split detector's working grid).
pub fn work_factor(width_px: u32, height_px: u32, work_px: u32) -> u32 {
    WorkGrid::factor_for(Region::new(0, 0, width_px, height_px), work_px)
}

/// The photo box-averaged onto the working grid (the split detector's streaming downsampling),
/// as grey levels 0..255, then smoothed.
fn working_image(image: LumaRef<'_>, work_px: u32) -> Work {
    let region = Region::new(0, 0, image.width_px(), image.height_px());
    let grid = WorkGrid::new(region, WorkGrid::factor_for(region, work_px));
    let (w, h) = (grid.width, grid.height);
    let mut px = vec![0.0f32; w * h];
    for_each_work_row(image, &grid, |j, row| {
        for (o, &v) in px[j * w..(j + 1) * w].iter_mut().zip(row) {
            *o = f32::from(v) / 257.0;
        }
    });
    Work {
        w,
        h,
        px: smooth(&px, w, h),
        factor: f64::from(grid.factor),
    }
}

/// Separable `[1 2 1] / 4` smoothing with edge clamping.
fn smooth(px: &[f32], w: usize, h: usize) -> Vec<f32> {
    let mut tmp = vec![0.0f32; w * h];
    for y in 0..h {
        let r = &px[y * w..(y + 1) * w];
        for x in 0..w {
            let l = r[x.saturating_sub(1)];
            let c = r[x];
            let rr = r[(x + 1).min(w - 1)];
            tmp[y * w + x] = 0.25 * (l + 2.0 * c + rr);
        }
    }
    let mut out = vec![0.0f32; w * h];
    for y in 0..h {
        let (u, d) = (y.saturating_sub(1), (y + 1).min(h - 1));
        for x in 0..w {
            out[y * w + x] = 0.25 * (tmp[u * w + x] + 2.0 * tmp[y * w + x] + tmp[d * w + x]);
        }
    }
    out
}

/// The 2x2 gradients of a working image, computed with [`wide`] (the divisions and roots
/// of a row at a time: the same operations on each pixel as one at a time).
struct Gradients {
    /// `|g|` at `(x, y)` (centred at working coordinate `(x + 1, y + 1)`), `(w - 1) x (h - 1)`.
    mag: Vec<f32>,
    /// Unit level-line direction `(-gy, gx) / |g|` (angle `atan2(gx, -gy)`), as `(cos, sin)`;
    /// `(0, 0)` where `|g|` is 0.
    dir: Vec<(f32, f32)>,
    /// The largest `|g|`.
    max_mag: f32,
}

impl Gradients {
    /// The kernel; `work` is at least 2 x 2.
    fn of(work: &Work) -> GradientsOf<'_> {
        GradientsOf(work)
    }
}

struct GradientsOf<'a>(&'a Work);

impl Kernel for GradientsOf<'_> {
    type Output = Gradients;

    #[inline(always)]
    fn run(self) -> Gradients {
        let work = self.0;
        let (w, h) = (work.w, work.h);
        let (gw, gh) = (w - 1, h - 1);
        let mut mag = vec![0.0f32; gw * gh];
        let mut dir = vec![(0.0f32, 0.0f32); gw * gh];
        let mut max_mag = 0.0f32;
        for y in 0..gh {
            let (up, down) = (&work.px[y * w..][..w], &work.px[(y + 1) * w..][..w]);
            let (mags, dirs) = (&mut mag[y * gw..][..gw], &mut dir[y * gw..][..gw]);
            for x in 0..gw {
                let (a, b, c, d) = (up[x], up[x + 1], down[x], down[x + 1]);
                let gx = 0.5 * (b + d - a - c);
                let gy = 0.5 * (c + d - a - b);
                let m = (gx * gx + gy * gy).sqrt();
                mags[x] = m;
                dirs[x] = if m > 0.0 {
                    (-gy / m, gx / m)
                } else {
                    (0.0, 0.0)
                };
            }
            max_mag = mags.iter().fold(max_mag, |acc, &m| acc.max(m));
        }
        Gradients { mag, dir, max_mag }
    }
}

/// Detects line segments in `image` at a working scale whose longer side is at most `work_px`;
/// coordinates are input pixels.
pub fn detect(image: LumaRef<'_>, work_px: u32) -> Vec<Segment> {
    let work = working_image(image, work_px);
    let (w, h) = (work.w, work.h);
    if w < 3 || h < 3 {
        return Vec::new();
    }
    // 2x2 gradient at (x, y) is centred at working coordinate (x + 1, y + 1).
    let (gw, gh) = (w - 1, h - 1);
    let Gradients { mag, dir, max_mag } = wide(Gradients::of(&work));
    let threshold = (2.0 / TAU.sin()) as f32;
    if max_mag <= threshold {
        return Vec::new();
    }
    // Pseudo-order: 1024 magnitude bins, strongest first.
    const BINS: usize = 1024;
    let bin_of = |m: f32| (((m / max_mag) * (BINS - 1) as f32) as usize).min(BINS - 1);
    let mut counts = vec![0usize; BINS + 1];
    let seed_min = SEED_FACTOR * threshold;
    for &m in &mag {
        if m > seed_min {
            counts[BINS - 1 - bin_of(m) + 1] += 1;
        }
    }
    for i in 1..=BINS {
        counts[i] += counts[i - 1];
    }
    let total = counts[BINS];
    let mut order = vec![0u32; total];
    for (i, &m) in mag.iter().enumerate() {
        if m > seed_min {
            let b = BINS - 1 - bin_of(m);
            order[counts[b]] = i as u32;
            counts[b] += 1;
        }
    }
    // Pixels under the threshold never join a region. `used` has a border of one taken pixel
    // (width gw + 2), so neighbours need no bounds checks.
    let pw = gw + 2;
    let mut used = vec![true; pw * (gh + 2)];
    for y in 0..gh {
        for x in 0..gw {
            used[(y + 1) * pw + x + 1] = mag[y * gw + x] <= threshold;
        }
    }
    let offsets: [isize; 8] = [
        -(pw as isize) - 1,
        -(pw as isize),
        -(pw as isize) + 1,
        -1,
        1,
        pw as isize - 1,
        pw as isize,
        pw as isize + 1,
    ];
    let log_tests = 2.5 * ((gw * gh) as f64).log10() + (11.0f64).log10();
    let p = TAU / PI;
    let mut region: Vec<(u32, u32)> = Vec::new();
    let mut stack: Vec<(u32, u32)> = Vec::new();
    let mut out = Vec::new();
    let cos_tau = TAU.cos() as f32;
    for &seed in &order {
        let (sxp, syp) = (seed as usize % gw, seed as usize / gw);
        let sp = (syp + 1) * pw + sxp + 1;
        if used[sp] {
            continue;
        }
        region.clear();
        stack.clear();
        used[sp] = true;
        stack.push((sxp as u32, syp as u32));
        let (mut sx, mut sy) = dir[seed as usize];
        let (mut ux, mut uy) = (sx, sy);
        while let Some((px, py)) = stack.pop() {
            region.push((px, py));
            let centre = (py as usize + 1) * pw + px as usize + 1;
            for (k, off) in offsets.iter().enumerate() {
                let jp = (centre as isize + off) as usize;
                if used[jp] {
                    continue;
                }
                let (dx, dy) = NEIGHBOURS[k];
                let (nx, ny) = (px as isize + dx, py as isize + dy);
                let j = ny as usize * gw + nx as usize;
                let (cj, sj) = dir[j];
                if cj * ux + sj * uy >= cos_tau {
                    used[jp] = true;
                    stack.push((nx as u32, ny as u32));
                    sx += cj;
                    sy += sj;
                    let n = (sx * sx + sy * sy).sqrt().max(1e-12);
                    (ux, uy) = (sx / n, sy / n);
                }
            }
        }
        if region.len() < 6 {
            continue;
        }
        if let Some(s) = fit(&region, gw, &mag, log_tests, p) {
            let f = work.factor;
            out.push(Segment {
                x0: s.0 * f,
                y0: s.1 * f,
                x1: s.2 * f,
                y1: s.3 * f,
                width: s.4 * f,
            });
        }
    }
    out
}

/// The segment `(x0, y0, x1, y1, width)` in working coordinates of a region, or `None` when
/// the region is not a meaningful line.
fn fit(
    region: &[(u32, u32)],
    gw: usize,
    mag: &[f32],
    log_tests: f64,
    p: f64,
) -> Option<(f64, f64, f64, f64, f64)> {
    let (mut sw, mut cx, mut cy) = (0.0f64, 0.0f64, 0.0f64);
    for &(px, py) in region {
        let m = f64::from(mag[py as usize * gw + px as usize]);
        let (x, y) = (f64::from(px), f64::from(py));
        sw += m;
        cx += m * x;
        cy += m * y;
    }
    cx /= sw;
    cy /= sw;
    let (mut cxx, mut cyy, mut cxy) = (0.0, 0.0, 0.0);
    for &(px, py) in region {
        let m = f64::from(mag[py as usize * gw + px as usize]);
        let (dx, dy) = (f64::from(px) - cx, f64::from(py) - cy);
        cxx += m * dx * dx;
        cyy += m * dy * dy;
        cxy += m * dx * dy;
    }
    let phi = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
    let (c, s) = (phi.cos(), phi.sin());
    let (mut umin, mut umax, mut vmin, mut vmax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(px, py) in region {
        let (dx, dy) = (f64::from(px) - cx, f64::from(py) - cy);
        let u = dx * c + dy * s;
        let v = -dx * s + dy * c;
        umin = umin.min(u);
        umax = umax.max(u);
        vmin = vmin.min(v);
        vmax = vmax.max(v);
    }
    let length = umax - umin + 1.0;
    let width = vmax - vmin + 1.0;
    if length < 2.0 * width || length < 8.0 {
        return None;
    }
    // a-contrario test: k aligned pixels (the region) among n (the rectangle).
    let n = (length * width).max(region.len() as f64);
    let k = region.len() as f64;
    let rate = k / n;
    if rate <= p {
        return None;
    }
    // Hoeffding/Chernoff: P[X >= k] <= exp(-n KL(rate || p)).
    let kl = rate * (rate / p).ln()
        + if rate < 1.0 {
            (1.0 - rate) * ((1.0 - rate) / (1.0 - p)).ln()
        } else {
            0.0
        };
    let log_nfa = log_tests - n * kl / std::f64::consts::LN_10;
    if log_nfa >= 0.0 {
        return None;
    }
    // Region pixel (x, y) holds the gradient centred at working coordinate (x + 1, y + 1).
    let (mx, my) = (
        cx + 1.0 + 0.5 * (umin + umax) * c,
        cy + 1.0 + 0.5 * (umin + umax) * s,
    );
    let half = 0.5 * length;
    Some((
        mx - half * c,
        my - half * s,
        mx + half * c,
        my + half * s,
        width,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: u32, h: u32, mut f: impl FnMut(u32, u32) -> u8) -> Vec<u8> {
        let mut v = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                v.push(f(x, y));
            }
        }
        v
    }

    #[test]
    fn the_dispatched_gradients_are_the_baseline_ones() {
        // `wide` (AVX2 where the processor has it) against the loop compiled for the
        // baseline, bit for bit, on noise with flat patches (zero gradients, no direction).
        let mut rng = crate::synth::Rng::new(5);
        let (w, h) = (67usize, 41usize);
        let px: Vec<f32> = (0..w * h)
            .map(|i| if (i % w) < 10 { 0.5 } else { rng.unit() as f32 })
            .collect();
        let work = Work {
            w,
            h,
            px,
            factor: 1.0,
        };
        let a = wide(Gradients::of(&work));
        let b = Gradients::of(&work).run();
        let bits = |g: &Gradients| {
            let dirs = g.dir.iter().flat_map(|&(c, s)| [c.to_bits(), s.to_bits()]);
            let mags = g.mag.iter().map(|m| m.to_bits());
            (mags.chain(dirs).collect::<Vec<_>>(), g.max_mag.to_bits())
        };
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(a.mag.len(), (w - 1) * (h - 1));
        // The flat patch has no gradient and no direction; elsewhere directions are unit.
        assert_eq!((a.mag[3], a.dir[3]), (0.0, (0.0, 0.0)));
        let (c, s) = a.dir[(w - 1) * 20 + 40];
        assert!((c * c + s * s - 1.0).abs() < 1e-5, "{c} {s}");
        assert!(a.max_mag > 0.0 && a.mag.iter().all(|&m| m <= a.max_mag));
    }

    #[test]
    fn a_step_edge_gives_one_segment_on_it() {
        let (w, h) = (200u32, 120u32);
        let px = image(w, h, |x, _| if x < 80 { 40 } else { 200 });
        let segs = detect(LumaRef::from_u8(w, h, &px).unwrap(), WORK_PX);
        let long: Vec<_> = segs.iter().filter(|s| s.length() > 60.0).collect();
        assert_eq!(long.len(), 1, "{segs:?}");
        let s = long[0];
        assert!(
            (s.x0 - 80.0).abs() < 1.0 && (s.x1 - 80.0).abs() < 1.0,
            "{s:?}"
        );
        assert!(s.length() > 100.0, "{s:?}");
    }

    #[test]
    fn constant_and_noise_images_give_no_long_segments() {
        let (w, h) = (300u32, 200u32);
        let flat = image(w, h, |_, _| 128);
        assert!(detect(LumaRef::from_u8(w, h, &flat).unwrap(), WORK_PX).is_empty());
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let noise = image(w, h, |_, _| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 56) as u8
        });
        let segs = detect(LumaRef::from_u8(w, h, &noise).unwrap(), WORK_PX);
        let total: f64 = segs.iter().map(Segment::length).sum();
        assert!(
            total < 100.0,
            "noise gave {} segments, {total:.0} px",
            segs.len()
        );
    }
}
