//! Resampling an 8-bit image through a homography.
//!
//! Each output pixel centre is mapped back into the input. Where the map magnifies or keeps
//! the scale (the local footprint is at most 1.25 input pixels across) the input is sampled
//! with the Catmull-Rom bicubic; where it shrinks, `n x n` bilinear taps spread over the
//! footprint (n = its size in input pixels, at most 4) are averaged, so minified parts do not
//! alias. Samples outside the input clamp to its edge. The loop runs under
//! [`crate::simd::wide`] (AVX2 where the processor has it), with the same operations in the
//! same order, so the output is the same byte for byte.

use super::homography::Homography;
use crate::simd::{Kernel, wide};

/// An interleaved 8-bit image (1 to 4 channels, row-major, no padding).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image8 {
    pub width_px: u32,
    pub height_px: u32,
    pub channels: u8,
    pub data: Vec<u8>,
}

impl From<image::RgbImage> for Image8 {
    fn from(rgb: image::RgbImage) -> Self {
        let (width_px, height_px) = rgb.dimensions();
        Self {
            width_px,
            height_px,
            channels: 3,
            data: rgb.into_raw(),
        }
    }
}

#[inline(always)]
fn catmull_rom(t: f32) -> [f32; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        0.5 * (-t3 + 2.0 * t2 - t),
        0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
        0.5 * (-3.0 * t3 + 4.0 * t2 + t),
        0.5 * (t3 - t2),
    ]
}

/// The interpolation filter where the map keeps or enlarges the scale (where it shrinks,
/// area-averaged bilinear taps are used with either).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    /// 2x2 taps: about three times faster.
    Bilinear,
    /// Catmull-Rom, 4x4 taps: sharper.
    #[default]
    Bicubic,
}

/// Warps `src` by `map` (input pixels -> output pixels) into a `width x height` image with the
/// default filter. `map` must be invertible (else the output is black); the caller checked the
/// output size against its limits.
pub fn warp(src: &Image8, map: &Homography, width_px: u32, height_px: u32) -> Image8 {
    warp_with(src, map, width_px, height_px, Filter::default())
}

/// [`warp`] with a chosen filter.
pub fn warp_with(
    src: &Image8,
    map: &Homography,
    width_px: u32,
    height_px: u32,
    filter: Filter,
) -> Image8 {
    let cubic = filter == Filter::Bicubic;
    let data = match src.channels {
        1 => wide(Warp::<1>::new(src, map, width_px, height_px, cubic)),
        2 => wide(Warp::<2>::new(src, map, width_px, height_px, cubic)),
        3 => wide(Warp::<3>::new(src, map, width_px, height_px, cubic)),
        _ => wide(Warp::<4>::new(src, map, width_px, height_px, cubic)),
    };
    Image8 {
        width_px,
        height_px,
        channels: src.channels,
        data,
    }
}

/// `floor` as an integer, without a libm call (exact for |v| < 2^52).
#[inline(always)]
fn floor_i(v: f64) -> i64 {
    let t = v as i64;
    if (t as f64) > v { t - 1 } else { t }
}

/// The resampling of one image, run with [`wide`].
struct Warp<'a, const C: usize> {
    src: &'a Image8,
    /// The inverse map (output pixels -> input pixels), `None` when `map` is singular.
    inv: Option<Homography>,
    width_px: u32,
    height_px: u32,
    cubic: bool,
}

impl<'a, const C: usize> Warp<'a, C> {
    fn new(src: &'a Image8, map: &Homography, width_px: u32, height_px: u32, cubic: bool) -> Self {
        Self {
            src,
            inv: map.inverse(),
            width_px,
            height_px,
            cubic,
        }
    }
}

impl<const C: usize> Kernel for Warp<'_, C> {
    type Output = Vec<u8>;

    #[inline(always)]
    fn run(self) -> Vec<u8> {
        let Self {
            src,
            inv,
            width_px,
            height_px,
            cubic,
        } = self;
        warp_n::<C>(src, inv, width_px, height_px, cubic)
    }
}

#[inline(always)]
fn warp_n<const C: usize>(
    src: &Image8,
    inv: Option<Homography>,
    width_px: u32,
    height_px: u32,
    cubic: bool,
) -> Vec<u8> {
    let (ow, oh) = (width_px as usize, height_px as usize);
    let mut data = vec![0u8; ow * oh * C];
    let Some(inv) = inv else {
        return data;
    };
    let m = inv.0;
    let sampler = Sampler::<C> {
        data: &src.data,
        w: i64::from(src.width_px),
        h: i64::from(src.height_px),
    };
    for v in 0..oh {
        let qy = v as f64 + 0.5;
        let row = &mut data[v * ow * C..(v + 1) * ow * C];
        // The homogeneous source point is linear along the row.
        let (mut nx, mut ny, mut nw) = (
            m[0] * 0.5 + m[1] * qy + m[2],
            m[3] * 0.5 + m[4] * qy + m[5],
            m[6] * 0.5 + m[7] * qy + m[8],
        );
        for out in row.chunks_exact_mut(C) {
            let w = nw;
            let rw = 1.0 / w;
            let (x, y) = (nx * rw, ny * rw);
            nx += m[0];
            ny += m[3];
            nw += m[6];
            if w.abs() < 1e-12 || !(x.is_finite() && y.is_finite()) {
                continue;
            }
            // Jacobian of the inverse map: the footprint of one output pixel in the input.
            let j = [
                (m[0] - m[6] * x) * rw,
                (m[1] - m[7] * x) * rw,
                (m[3] - m[6] * y) * rw,
                (m[4] - m[7] * y) * rw,
            ];
            // The square of the input pixels per output pixel along the output axes (the
            // footprint's longer side).
            let span2 = (j[0] * j[0] + j[2] * j[2]).max(j[1] * j[1] + j[3] * j[3]);
            let mut acc = [0.0f32; C];
            // `span <= 1.25` for `span = span2.sqrt()`, with no root where its rounding
            // cannot matter.
            if span2 <= 1.5625 || (span2 <= 1.5626 && span2.sqrt() <= 1.25) {
                if cubic {
                    sampler.bicubic(x - 0.5, y - 0.5, &mut acc);
                } else {
                    sampler.bilinear(x - 0.5, y - 0.5, &mut acc);
                }
            } else {
                let n = span2.sqrt().ceil().min(4.0) as usize;
                let mut tap = [0.0f32; C];
                for a in 0..n {
                    for b in 0..n {
                        let (da, db) = (
                            (a as f64 + 0.5) / n as f64 - 0.5,
                            (b as f64 + 0.5) / n as f64 - 0.5,
                        );
                        let sx = x + j[0] * da + j[1] * db;
                        let sy = y + j[2] * da + j[3] * db;
                        sampler.bilinear(sx - 0.5, sy - 0.5, &mut tap);
                        for c in 0..C {
                            acc[c] += tap[c];
                        }
                    }
                }
                let k = 1.0 / (n * n) as f32;
                for a in &mut acc {
                    *a *= k;
                }
            }
            for c in 0..C {
                out[c] = (acc[c].clamp(0.0, 255.0) + 0.5) as u8;
            }
        }
    }
    data
}

struct Sampler<'a, const C: usize> {
    data: &'a [u8],
    w: i64,
    h: i64,
}

impl<const C: usize> Sampler<'_, C> {
    #[inline(always)]
    fn px(&self, x: i64, y: i64, c: usize) -> f32 {
        let x = x.clamp(0, self.w - 1) as usize;
        let y = y.clamp(0, self.h - 1) as usize;
        f32::from(self.data[(y * self.w as usize + x) * C + c])
    }

    /// Catmull-Rom at continuous index coordinates (pixel `i` at `i`).
    #[inline(always)]
    fn bicubic(&self, x: f64, y: f64, out: &mut [f32; C]) {
        let (fx, fy) = (floor_i(x), floor_i(y));
        let (wx, wy) = (
            catmull_rom((x - fx as f64) as f32),
            catmull_rom((y - fy as f64) as f32),
        );
        let (ix, iy) = (fx - 1, fy - 1);
        if ix >= 0 && iy >= 0 && ix + 3 < self.w && iy + 3 < self.h {
            // Vertical pass over the 4 x C contiguous samples of each row (lanes the compiler
            // vectorises), then the horizontal one.
            let stride = self.w as usize * C;
            let base = iy as usize * stride + ix as usize * C;
            // Sample `k * C + c` of the 4 x C of a row is lane `k * C + c` (16 lanes hold
            // the 4 x C <= 16 of any channel count; the rest stay 0).
            let mut col = [0.0f32; 16];
            for (r, &wyr) in wy.iter().enumerate() {
                let mut bytes = [0u8; 16];
                bytes[..4 * C].copy_from_slice(&self.data[base + r * stride..][..4 * C]);
                let v = bytes.map(f32::from);
                for (t, v) in col.iter_mut().zip(v) {
                    *t += wyr * v;
                }
            }
            for (k, &wxk) in wx.iter().enumerate() {
                for c in 0..C {
                    out[c] += wxk * col[k * C + c];
                }
            }
        } else {
            for (r, wyr) in wy.iter().enumerate() {
                for (k, wxk) in wx.iter().enumerate() {
                    let w = wyr * wxk;
                    for (c, o) in out.iter_mut().enumerate() {
                        *o += w * self.px(ix + k as i64, iy + r as i64, c);
                    }
                }
            }
        }
    }

    #[inline(always)]
    fn bilinear(&self, x: f64, y: f64, out: &mut [f32; C]) {
        let (ix, iy) = (floor_i(x), floor_i(y));
        let (tx, ty) = ((x - ix as f64) as f32, (y - iy as f64) as f32);
        if ix >= 0 && iy >= 0 && ix + 1 < self.w && iy + 1 < self.h {
            let stride = self.w as usize * C;
            let i0 = iy as usize * stride + ix as usize * C;
            let (r0, r1) = (
                &self.data[i0..i0 + 2 * C],
                &self.data[i0 + stride..i0 + stride + 2 * C],
            );
            for c in 0..C {
                let a = f32::from(r0[c]) * (1.0 - tx) + f32::from(r0[C + c]) * tx;
                let b = f32::from(r1[c]) * (1.0 - tx) + f32::from(r1[C + c]) * tx;
                out[c] = a * (1.0 - ty) + b * ty;
            }
        } else {
            for (c, o) in out.iter_mut().enumerate() {
                let a = self.px(ix, iy, c) * (1.0 - tx) + self.px(ix + 1, iy, c) * tx;
                let b = self.px(ix, iy + 1, c) * (1.0 - tx) + self.px(ix + 1, iy + 1, c) * tx;
                *o = a * (1.0 - ty) + b * ty;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient(w: u32, h: u32) -> Image8 {
        let mut data = Vec::new();
        for y in 0..h {
            for x in 0..w {
                data.push(((x * 255) / (w - 1)) as u8);
                data.push(((y * 255) / (h - 1)) as u8);
            }
        }
        Image8 {
            width_px: w,
            height_px: h,
            channels: 2,
            data,
        }
    }

    #[test]
    fn the_identity_copies_and_a_shift_moves_pixels() {
        let src = gradient(40, 30);
        assert_eq!(warp(&src, &Homography::IDENTITY, 40, 30), src);
        let shifted = warp(
            &src,
            &Homography::scale_translate(1.0, 1.0, -3.0, 0.0),
            37,
            30,
        );
        for y in 0..30usize {
            for x in 0..37usize {
                assert_eq!(
                    shifted.data[(y * 37 + x) * 2],
                    src.data[(y * 40 + x + 3) * 2]
                );
            }
        }
    }

    /// A `w x h` image of `c` channels of pseudo-random bytes.
    fn noise(w: u32, h: u32, c: u8, seed: u64) -> Image8 {
        let mut rng = crate::synth::Rng::new(seed);
        Image8 {
            width_px: w,
            height_px: h,
            channels: c,
            data: (0..w * h * u32::from(c))
                .map(|_| (rng.unit() * 256.0) as u8)
                .collect(),
        }
    }

    #[test]
    fn the_dispatched_warp_is_the_baseline_one() {
        // A turned view (magnified, minified and edge-clamped parts), an exact 1.25 px
        // footprint (the bicubic's limit) and a strong shrink, for each channel count and
        // filter: `wide` (AVX2 where the processor has it) against the loop compiled for the
        // baseline, byte for byte.
        let turned = Homography::from_points(
            &[(0.0, 0.0), (60.0, 0.0), (60.0, 44.0), (0.0, 44.0)],
            &[(3.0, 5.0), (70.0, -4.0), (66.0, 58.0), (-2.0, 41.0)],
        )
        .expect("a valid quad");
        let maps = [
            turned,
            Homography::scale_translate(0.8, 0.8, 0.3, -0.2),
            Homography::scale_translate(0.3, 0.45, 0.0, 0.0),
        ];
        for c in 1..=4u8 {
            let src = noise(61, 45, c, u64::from(c));
            for map in &maps {
                for cubic in [false, true] {
                    let at_width = match c {
                        1 => wide(Warp::<1>::new(&src, map, 70, 60, cubic)),
                        2 => wide(Warp::<2>::new(&src, map, 70, 60, cubic)),
                        3 => wide(Warp::<3>::new(&src, map, 70, 60, cubic)),
                        _ => wide(Warp::<4>::new(&src, map, 70, 60, cubic)),
                    };
                    let baseline = match c {
                        1 => Warp::<1>::new(&src, map, 70, 60, cubic).run(),
                        2 => Warp::<2>::new(&src, map, 70, 60, cubic).run(),
                        3 => Warp::<3>::new(&src, map, 70, 60, cubic).run(),
                        _ => Warp::<4>::new(&src, map, 70, 60, cubic).run(),
                    };
                    assert_eq!(at_width, baseline, "{c} channels, cubic {cubic}, {map:?}");
                    // Not all black: the warp ran.
                    assert!(baseline.iter().any(|&v| v > 0));
                }
            }
        }
    }

    #[test]
    fn footprints_up_to_one_and_a_quarter_pixels_are_sampled_bicubically() {
        // Shrunk by 0.801 (a footprint of 1.248 input pixels) every output pixel is the
        // Catmull-Rom sample at its centre's preimage; by 0.79 (1.266 pixels) the footprint
        // is averaged instead, which differs on noise.
        let src = noise(50, 40, 3, 9);
        let sampler = Sampler::<3> {
            data: &src.data,
            w: 50,
            h: 40,
        };
        for (scale, bicubic) in [(0.801, true), (0.79, false)] {
            let out = warp(
                &src,
                &Homography::scale_translate(scale, scale, 0.0, 0.0),
                36,
                28,
            );
            let mut same = 0;
            for v in 0..28usize {
                for u in 0..36usize {
                    let (x, y) = ((u as f64 + 0.5) / scale, (v as f64 + 0.5) / scale);
                    let mut acc = [0.0f32; 3];
                    sampler.bicubic(x - 0.5, y - 0.5, &mut acc);
                    let want = acc.map(|a| (a.clamp(0.0, 255.0) + 0.5) as u8);
                    let got = &out.data[(v * 36 + u) * 3..][..3];
                    // The preimage as the warp computes it may differ in the last bits.
                    let near = got.iter().zip(want).all(|(&g, w)| g.abs_diff(w) <= 1);
                    same += usize::from(near);
                }
            }
            if bicubic {
                assert_eq!(same, 36 * 28, "scale {scale}");
            } else {
                assert!(same < 36 * 28 / 2, "scale {scale}: {same} bicubic pixels");
            }
        }
    }

    #[test]
    fn minifying_averages_instead_of_aliasing() {
        // A one-pixel checkerboard shrunk 4x must come out as flat mid-grey.
        let (w, h) = (64u32, 64u32);
        let data = (0..w * h)
            .map(|i| if (i % w + i / w) % 2 == 0 { 0 } else { 255 })
            .collect();
        let src = Image8 {
            width_px: w,
            height_px: h,
            channels: 1,
            data,
        };
        let small = warp(
            &src,
            &Homography::scale_translate(0.25, 0.25, 0.0, 0.0),
            16,
            16,
        );
        for &v in &small.data[16 * 2..16 * 14] {
            assert!((i32::from(v) - 128).abs() <= 12, "{v}");
        }
    }
}
