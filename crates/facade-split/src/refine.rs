//! Sub-working-pixel refinement: a line found at the working resolution is moved to the
//! strongest source-resolution edge within one working pixel of it.

use facade_core::Axis;

use crate::Region;
use crate::luma::{LumaRef, SamplesRef};

/// Per window `(first, last)`, the summed absolute differences across boundaries
/// `first..=last` (between columns or rows `b - 1` and `b`), every `stride`-th pixel along
/// `along`, on the 16-bit scale (`scale` per sample unit). Across columns it runs along each
/// photo row once for all the windows' boundaries (contiguous reads, instead of a column pair
/// at a time; and the windows' rows are independent reads, where one window at a time waits on
/// a row's cache miss before the next); integer sums, so in any order.
fn energies<T: Copy + Into<i32>>(
    v: &[T],
    width_px: u32,
    scale: i64,
    axis: Axis,
    windows: &[(u32, u32)],
    along: (u32, u32),
    stride: usize,
) -> Vec<Vec<i64>> {
    let w = width_px as usize;
    let mut sums: Vec<Vec<i64>> = windows
        .iter()
        .map(|&(first, last)| vec![0i64; (last + 1 - first) as usize])
        .collect();
    match axis {
        Axis::X => {
            for y in (along.0 as usize..along.1 as usize).step_by(stride) {
                let row = &v[y * w..(y + 1) * w];
                for (sums, &(first, last)) in sums.iter_mut().zip(windows) {
                    let seg = &row[first as usize - 1..=last as usize];
                    for (s, pair) in sums.iter_mut().zip(seg.windows(2)) {
                        let (a, b): (i32, i32) = (pair[0].into(), pair[1].into());
                        *s += i64::from((b - a).abs());
                    }
                }
            }
        }
        Axis::Y => {
            let (x0, x1) = (along.0 as usize, along.1 as usize);
            for (sums, &(first, last)) in sums.iter_mut().zip(windows) {
                for (s, b) in sums.iter_mut().zip(first as usize..=last as usize) {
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
    }
    for s in sums.iter_mut().flatten() {
        *s *= scale;
    }
    sums
}

/// One line for [`refine`]: its position in photo pixels and the sign of its step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    pub position_px: f64,
    pub step: f64,
}

/// Each line moved to the boundary in `position_px ± radius_px` (strictly inside the region)
/// with the largest summed absolute difference across it, smoothed by `[1, 2, 1]`, or rather
/// the outermost (against the sign of `step`, see [`crate::evidence::outermost`]) local maximum
/// at least half as strong; the input position when the neighbourhood is flat. Along the line,
/// every `stride`-th pixel is read. All the lines in one pass over the pixels.
pub fn refine(
    image: LumaRef<'_>,
    region: Region,
    axis: Axis,
    lines: &[Line],
    radius_px: u32,
    stride: u32,
) -> Vec<f64> {
    let (lo, hi, along) = match axis {
        Axis::X => (region.x0, region.x1, (region.y0, region.y1)),
        Axis::Y => (region.y0, region.y1, (region.x0, region.x1)),
    };
    // Each line's window of boundaries, when it has one.
    let spans: Vec<Option<(u32, u32)>> = lines
        .iter()
        .map(|line| {
            let centre = line.position_px.round() as i64;
            let first = (centre - i64::from(radius_px) - 1).max(i64::from(lo) + 1);
            let last = (centre + i64::from(radius_px) + 1).min(i64::from(hi) - 1);
            // Compared before narrowing: a line far outside the region has no window.
            (first <= last).then_some((first as u32, last as u32))
        })
        .collect();
    let windows: Vec<(u32, u32)> = spans.iter().flatten().copied().collect();
    let stride = stride.max(1) as usize;
    let scale = i64::from(image.samples.unit());
    let mut energies = match image.samples {
        SamplesRef::U8(v) => energies(v, image.width_px, scale, axis, &windows, along, stride),
        SamplesRef::U16(v) => energies(v, image.width_px, scale, axis, &windows, along, stride),
    }
    .into_iter();
    lines
        .iter()
        .zip(&spans)
        .map(|(line, span)| match span {
            Some((first, _)) => {
                let energy = energies.next().unwrap_or_default();
                strongest(&energy, *first, line)
            }
            None => line.position_px,
        })
        .collect()
}

/// The refined position of `line` from the energies of its window's boundaries `first..`.
fn strongest(energy: &[i64], first: u32, line: &Line) -> f64 {
    let energy: Vec<f64> = energy.iter().map(|&e| e as f64).collect();
    let smooth: Vec<f64> = (1..energy.len().saturating_sub(1))
        .map(|i| energy[i - 1] + 2.0 * energy[i] + energy[i + 1])
        .collect();
    let strongest = smooth.iter().copied().fold(0.0, f64::max);
    if strongest <= 0.0 {
        return line.position_px;
    }
    // smooth[k] belongs to boundary first + 1 + k; pad so `outermost` sees every candidate.
    let mut padded = Vec::with_capacity(smooth.len() + 2);
    padded.push(0.0);
    padded.extend_from_slice(&smooth);
    padded.push(0.0);
    let k_max = (1..padded.len() - 1).max_by(|&a, &b| padded[a].total_cmp(&padded[b]));
    let Some(k) = k_max else {
        return line.position_px;
    };
    let k = crate::evidence::outermost(&padded, k, line.step, padded.len());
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
    fn lines_without_a_window_keep_their_positions_in_order() {
        let (w, h) = (41u32, 29u32);
        let (u8s, _) = crate::luma::test_samples(w, h);
        let image = LumaRef::from_u8(w, h, &u8s).unwrap();
        let region = Region::new(10, 0, 30, h);
        let line = |position_px: f64| Line {
            position_px,
            step: 1.0,
        };
        // Far left of the region, inside it, far right, non-finite, inside again.
        let lines = [
            line(-1e6),
            line(15.0),
            line(1e6),
            line(f64::NAN),
            line(25.0),
        ];
        let got = refine(image, region, Axis::X, &lines, 2, 1);
        assert_eq!(got.len(), lines.len());
        assert_eq!(got[0], -1e6);
        assert_eq!(got[2], 1e6);
        assert!(got[3].is_nan());
        // The ones inside match each refined alone, and stay near where they were.
        for i in [1, 4] {
            let alone = refine(image, region, Axis::X, &lines[i..=i], 2, 1);
            assert_eq!(got[i], alone[0]);
            assert!((got[i] - lines[i].position_px).abs() <= 3.0, "{}", got[i]);
        }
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
                // Several windows at once, one of them twice, and one alone.
                type Case<'a> = (Axis, &'a [(u32, u32)], (u32, u32));
                let cases: [Case<'_>; 5] = [
                    (Axis::X, &[(1, 40)], (0, 29)),
                    (Axis::X, &[(17, 23), (1, 6), (17, 23), (35, 40)], (3, 20)),
                    (Axis::Y, &[(1, 28)], (0, 41)),
                    (Axis::Y, &[(9, 12), (1, 3), (20, 28)], (5, 33)),
                    (Axis::X, &[], (0, 29)),
                ];
                for (axis, spans, along) in cases {
                    let got = match image.samples {
                        SamplesRef::U8(v) => energies(v, w, 257, axis, spans, along, stride),
                        SamplesRef::U16(v) => energies(v, w, 1, axis, spans, along, stride),
                    };
                    let want: Vec<Vec<i64>> = spans
                        .iter()
                        .map(|&span| naive(image, axis, span, along, stride))
                        .collect();
                    assert_eq!(got, want, "{axis:?} {spans:?} {along:?} stride {stride}");
                }
            }
        }
    }
}
