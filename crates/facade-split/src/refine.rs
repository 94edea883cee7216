//! Sub-working-pixel refinement: a line found at the working resolution is moved to the
//! strongest source-resolution edge within one working pixel of it.

use facade_core::Axis;

use crate::Region;
use crate::luma::{LumaRef, SamplesRef};

/// The summed absolute differences across boundaries `first..=last` (between columns or rows
/// `b - 1` and `b`), every `stride`-th pixel along `along`, on the 16-bit scale (`scale` per
/// sample unit). Across columns it runs along each photo row once for all the boundaries
/// (contiguous reads, instead of a column pair at a time); integer sums, so in any order.
fn energies<T: Copy + Into<i32>>(
    v: &[T],
    width_px: u32,
    scale: i64,
    axis: Axis,
    (first, last): (u32, u32),
    along: (u32, u32),
    stride: usize,
) -> Vec<i64> {
    let w = width_px as usize;
    let (first, last) = (first as usize, last as usize);
    let mut sums = vec![0i64; last + 1 - first];
    match axis {
        Axis::X => {
            for y in (along.0 as usize..along.1 as usize).step_by(stride) {
                let row = &v[y * w + first - 1..=y * w + last];
                for (s, pair) in sums.iter_mut().zip(row.windows(2)) {
                    let (a, b): (i32, i32) = (pair[0].into(), pair[1].into());
                    *s += i64::from((b - a).abs());
                }
            }
        }
        Axis::Y => {
            let (x0, x1) = (along.0 as usize, along.1 as usize);
            for (s, b) in sums.iter_mut().zip(first..=last) {
                let (above, here) = (
                    &v[(b - 1) * w + x0..(b - 1) * w + x1],
                    &v[b * w + x0..b * w + x1],
                );
                // A local sum (adding to `*s` in memory waited on its store every sample).
                let d = |(&a, &b): (&T, &T)| -> i64 {
                    let (a, b): (i32, i32) = (a.into(), b.into());
                    i64::from((b - a).abs())
                };
                *s = if stride == 1 {
                    above.iter().zip(here).map(d).sum()
                } else {
                    above
                        .iter()
                        .step_by(stride)
                        .zip(here.iter().step_by(stride))
                        .map(d)
                        .sum()
                };
            }
        }
    }
    sums.iter_mut().for_each(|s| *s *= scale);
    sums
}

/// The boundary in `position_px ± radius_px` (strictly inside the region) with the largest
/// summed absolute difference across it, smoothed by `[1, 2, 1]`, or rather the outermost
/// (against the sign of `step`, see [`crate::evidence::outermost`]) local maximum at least
/// half as strong; the input position when the neighbourhood is flat. Along the line, every
/// `stride`-th pixel is read.
pub fn refine(
    image: LumaRef<'_>,
    region: Region,
    axis: Axis,
    position_px: f64,
    radius_px: u32,
    stride: u32,
    step: f64,
) -> f64 {
    let (lo, hi, along) = match axis {
        Axis::X => (region.x0, region.x1, (region.y0, region.y1)),
        Axis::Y => (region.y0, region.y1, (region.x0, region.x1)),
    };
    let centre = position_px.round() as i64;
    let first = (centre - i64::from(radius_px) - 1).max(i64::from(lo) + 1) as u32;
    let last = (centre + i64::from(radius_px) + 1).min(i64::from(hi) - 1) as u32;
    if first > last {
        return position_px;
    }
    let stride = stride.max(1) as usize;
    let scale = i64::from(image.samples.unit());
    let energy: Vec<f64> = match image.samples {
        SamplesRef::U8(v) => energies(v, image.width_px, scale, axis, (first, last), along, stride),
        SamplesRef::U16(v) => {
            energies(v, image.width_px, scale, axis, (first, last), along, stride)
        }
    }
    .into_iter()
    .map(|e| e as f64)
    .collect();
    let smooth: Vec<f64> = (1..energy.len().saturating_sub(1))
        .map(|i| energy[i - 1] + 2.0 * energy[i] + energy[i + 1])
        .collect();
    let strongest = smooth.iter().copied().fold(0.0, f64::max);
    if strongest <= 0.0 {
        return position_px;
    }
    // smooth[k] belongs to boundary first + 1 + k; pad so `outermost` sees every candidate.
    let mut padded = Vec::with_capacity(smooth.len() + 2);
    padded.push(0.0);
    padded.extend_from_slice(&smooth);
    padded.push(0.0);
    let k_max = (1..padded.len() - 1).max_by(|&a, &b| padded[a].total_cmp(&padded[b]));
    let Some(k) = k_max else { return position_px };
    let k = crate::evidence::outermost(&padded, k, step, padded.len());
    f64::from(first) + k as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sample `(x, y)` on the 16-bit scale.
    fn at(image: LumaRef<'_>, x: u32, y: u32) -> i32 {
        let i = y as usize * image.width_px as usize + x as usize;
        match image.samples {
            SamplesRef::U8(v) => i32::from(v[i]) * 257,
            SamplesRef::U16(v) => i32::from(v[i]),
        }
    }

    /// The definition: a boundary at a time, a sample pair at a time.
    fn naive(
        image: LumaRef<'_>,
        axis: Axis,
        (first, last): (u32, u32),
        along: (u32, u32),
        stride: usize,
    ) -> Vec<i64> {
        (first..=last)
            .map(|b| {
                (along.0..along.1)
                    .step_by(stride)
                    .map(|t| {
                        let d = match axis {
                            Axis::X => at(image, b, t) - at(image, b - 1, t),
                            Axis::Y => at(image, t, b) - at(image, t, b - 1),
                        };
                        i64::from(d.abs())
                    })
                    .sum()
            })
            .collect()
    }

    #[test]
    fn energies_match_the_pairwise_definition() {
        let (w, h) = (41u32, 29u32);
        let (u8s, u16s) = crate::luma::test_samples(w, h);
        let images = [
            LumaRef::from_u8(w, h, &u8s).unwrap(),
            LumaRef::from_u16(w, h, &u16s).unwrap(),
        ];
        for image in images {
            for stride in [1, 2, 5] {
                for (axis, span, along) in [
                    (Axis::X, (1, 40), (0, 29)),
                    (Axis::X, (17, 23), (3, 20)),
                    (Axis::Y, (1, 28), (0, 41)),
                    (Axis::Y, (9, 12), (5, 33)),
                ] {
                    let got = match image.samples {
                        SamplesRef::U8(v) => energies(v, w, 257, axis, span, along, stride),
                        SamplesRef::U16(v) => energies(v, w, 1, axis, span, along, stride),
                    };
                    assert_eq!(
                        got,
                        naive(image, axis, span, along, stride),
                        "{axis:?} {span:?} {along:?} stride {stride}"
                    );
                }
            }
        }
    }
}
