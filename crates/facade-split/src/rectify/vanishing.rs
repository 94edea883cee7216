//! Vanishing points of line segments by MSAC (RANSAC with a truncated quadratic score) and a
//! least-squares refinement. A hypothesis is scored 64 lines at a time under
//! [`crate::simd::wide`], and its scoring stops once even the lines left could not lift it
//! above the best so far (it could not win); the scores that are kept are those of the
//! line-by-line sum, bit for bit.
//!
//! Coordinates are normalised: `(p - c) / f0` for pixel `p`, image centre `c` and the assumed
//! focal length `f0`, so a vanishing point is a unit 3-vector that is also the 3-D direction of
//! its lines under that focal length (`z = 0`: parallel lines in the image, a point at
//! infinity).

#![expect(
    clippy::needless_range_loop,
    reason = "3x3 and 8x9 matrix code reads best with row and column indices"
)]

use super::homography::{V3, cross, dot, smallest_eigenvector, unit};
use super::segments::Segment;
use crate::simd::{Kernel, wide};

/// A segment in normalised coordinates with what the fit needs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Line {
    /// Unit homogeneous line through the endpoints.
    pub l: V3,
    pub mid: (f64, f64),
    pub dir: (f64, f64),
    /// Length in input pixels (the weight).
    pub len: f64,
    /// Largest sine of the angle between the segment and the direction to a vanishing point
    /// that still counts as consistent (from the segment's length at the working scale).
    pub sin_tol: f64,
    /// Index in the input list.
    pub index: usize,
}

/// Normalises segments. `work_factor` is input pixels per working pixel (detection precision).
pub(crate) fn lines(
    segments: &[Segment],
    centre: (f64, f64),
    f0: f64,
    work_factor: f64,
) -> Vec<Line> {
    let n = |x: f64, y: f64| ((x - centre.0) / f0, (y - centre.1) / f0);
    segments
        .iter()
        .enumerate()
        .filter_map(|(index, s)| {
            let (ax, ay) = n(s.x0, s.y0);
            let (bx, by) = n(s.x1, s.y1);
            let l = unit(cross([ax, ay, 1.0], [bx, by, 1.0]))?;
            let len = s.length();
            // 1.5 working pixels of endpoint slack, kept within 0.5 .. 3 degrees.
            let tol = (1.5 * work_factor / (0.5 * len))
                .clamp(0.5f64.to_radians().sin(), 3.0f64.to_radians().sin());
            Some(Line {
                l,
                mid: (0.5 * (ax + bx), 0.5 * (ay + by)),
                dir: s.direction(),
                len,
                sin_tol: tol,
                index,
            })
        })
        .collect()
}

/// Sine of the angle between a line's direction and the direction from its midpoint to `v`;
/// `None` when `v` lies on the midpoint.
fn sin_to(line: &Line, v: V3) -> Option<f64> {
    let (tx, ty) = (v[0] - line.mid.0 * v[2], v[1] - line.mid.1 * v[2]);
    let t = (tx * tx + ty * ty).sqrt();
    if t < 1e-12 {
        return None;
    }
    Some(((line.dir.0 * ty - line.dir.1 * tx) / t).abs())
}

fn consistent(line: &Line, v: V3) -> bool {
    sin_to(line, v).is_some_and(|s| s <= line.sin_tol)
}

/// MSAC score: each line contributes its length times `1 - (sin / tol)^2` where positive.
fn score(lines: &[Line], v: V3) -> f64 {
    lines
        .iter()
        .map(|line| match sin_to(line, v) {
            Some(s) if s < line.sin_tol => line.len * (1.0 - (s / line.sin_tol).powi(2)),
            _ => 0.0,
        })
        .sum()
}

/// Lines [`Scores::above`] takes at a time.
const BLOCK: usize = 64;

/// The fields of the lines that [`score`] reads, one array each, padded to whole blocks
/// with lines of no length (which add exactly 0).
struct Scores {
    mid_x: Vec<f64>,
    mid_y: Vec<f64>,
    dir_x: Vec<f64>,
    dir_y: Vec<f64>,
    tol: Vec<f64>,
    len: Vec<f64>,
    /// `rest[b]`: the total length of block `b` and the blocks after it.
    rest: Vec<f64>,
}

impl Scores {
    fn new(lines: &[Line]) -> Self {
        let n = lines.len().div_ceil(BLOCK) * BLOCK;
        let field = |f: &dyn Fn(&Line) -> f64, pad: f64| {
            let mut v: Vec<f64> = lines.iter().map(f).collect();
            v.resize(n, pad);
            v
        };
        let len = field(&|l| l.len, 0.0);
        let mut rest: Vec<f64> = len.chunks_exact(BLOCK).map(|b| b.iter().sum()).collect();
        for b in (0..rest.len().saturating_sub(1)).rev() {
            rest[b] += rest[b + 1];
        }
        Self {
            mid_x: field(&|l| l.mid.0, 0.0),
            mid_y: field(&|l| l.mid.1, 0.0),
            dir_x: field(&|l| l.dir.0, 0.0),
            dir_y: field(&|l| l.dir.1, 0.0),
            tol: field(&|l| l.sin_tol, 1.0),
            len,
            rest,
        }
    }

    /// [`score`] of `v` (the same operations, the lines summed in the same order) where it
    /// exceeds `floor`; else at most `floor`, skipping the last blocks once even their whole
    /// length could not lift the sum above it.
    fn above(&self, v: V3, floor: f64) -> f64 {
        wide(ScoreAbove {
            scores: self,
            v,
            floor,
        })
    }
}

struct ScoreAbove<'a> {
    scores: &'a Scores,
    v: V3,
    floor: f64,
}

impl Kernel for ScoreAbove<'_> {
    type Output = f64;

    #[inline(always)]
    fn run(self) -> f64 {
        let Self {
            scores: t,
            v,
            floor,
        } = self;
        let mut sum = 0.0f64;
        let fields = t.mid_x.chunks_exact(BLOCK).zip(t.mid_y.chunks_exact(BLOCK));
        let dirs = t.dir_x.chunks_exact(BLOCK).zip(t.dir_y.chunks_exact(BLOCK));
        let weights = t.tol.chunks_exact(BLOCK).zip(t.len.chunks_exact(BLOCK));
        for (((mx, my), (dx, dy)), ((tol, len), &rest)) in
            fields.zip(dirs).zip(weights.zip(&t.rest))
        {
            // The sum so far and every remaining length, with room for the roundings of
            // both sums (relative 1e-6, far above n times the unit roundoff).
            if (sum + rest) * (1.0 + 1e-6) < floor {
                return sum.min(floor);
            }
            let mut part = [0.0f64; BLOCK];
            for (k, p) in part.iter_mut().enumerate() {
                // `sin_to`, then the contribution, as `score` computes them.
                let (tx, ty) = (v[0] - mx[k] * v[2], v[1] - my[k] * v[2]);
                let r = (tx * tx + ty * ty).sqrt();
                let s = ((dx[k] * ty - dy[k] * tx) / r).abs();
                let c = len[k] * (1.0 - (s / tol[k]).powi(2));
                *p = if r >= 1e-12 && s < tol[k] { c } else { 0.0 };
            }
            sum = part.iter().fold(sum, |a, &c| a + c);
        }
        sum
    }
}

/// A vanishing point and the lines consistent with it.
#[derive(Clone, Debug)]
pub(crate) struct Vp {
    pub v: V3,
    /// Indices into the input segment list.
    pub inliers: Vec<usize>,
    pub inlier_length: f64,
}

/// A deterministic xorshift generator (the result must not depend on anything but the image).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The best-supported vanishing point of `lines`, also trying `prior` (a point at infinity),
/// with `reject(v)` excluding hypotheses. `iterations` random pairs, drawn with probability
/// proportional to length.
pub(crate) fn estimate(
    lines: &[Line],
    prior: V3,
    reject: impl Fn(V3) -> bool,
    iterations: usize,
) -> Option<Vp> {
    if lines.is_empty() {
        return None;
    }
    let total: f64 = lines.iter().map(|l| l.len).sum();
    let mut cumulative = Vec::with_capacity(lines.len());
    let mut acc = 0.0;
    for l in lines {
        acc += l.len;
        cumulative.push(acc);
    }
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    let pick = |rng: &mut Rng| {
        let t = rng.unit() * total;
        cumulative.partition_point(|&c| c < t).min(lines.len() - 1)
    };
    let mut best = (score(lines, prior), prior);
    if reject(prior) {
        best.0 = 0.0;
    }
    let scores = Scores::new(lines);
    if lines.len() >= 2 {
        for _ in 0..iterations {
            let i = pick(&mut rng);
            let j = pick(&mut rng);
            if i == j {
                continue;
            }
            let Some(v) = unit(cross(lines[i].l, lines[j].l)) else {
                continue;
            };
            if reject(v) {
                continue;
            }
            let s = scores.above(v, best.0);
            if s > best.0 {
                best = (s, v);
            }
        }
    }
    if best.0 <= 0.0 {
        return None;
    }
    // Refine on the consistent lines: the unit v minimising sum(len * (l . v)^2), then re-select.
    let mut v = best.1;
    for _ in 0..3 {
        let inl: Vec<&Line> = lines.iter().filter(|l| consistent(l, v)).collect();
        if inl.len() < 2 {
            break;
        }
        let mut m = [[0.0; 3]; 3];
        for line in &inl {
            for r in 0..3 {
                for c in 0..3 {
                    m[r][c] += line.len * line.l[r] * line.l[c];
                }
            }
        }
        let refined = smallest_eigenvector(m);
        if reject(refined) || score(lines, refined) < 0.9 * score(lines, v) {
            break;
        }
        v = refined;
    }
    let inliers: Vec<&Line> = lines.iter().filter(|l| consistent(l, v)).collect();
    Some(Vp {
        v,
        inlier_length: inliers.iter().map(|l| l.len).sum(),
        inliers: inliers.iter().map(|l| l.index).collect(),
    })
}

/// The angle in degrees between two vanishing directions (0..=90).
pub(crate) fn angle_deg(a: V3, b: V3) -> f64 {
    dot(a, b).abs().min(1.0).acos().to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` lines of random midpoints, directions, tolerances and lengths, some of them
    /// through `through` (a midpoint on the vanishing point: no direction to it).
    fn random_lines(n: usize, seed: u64, through: (f64, f64)) -> Vec<Line> {
        let mut rng = crate::synth::Rng::new(seed);
        (0..n)
            .map(|index| {
                let a = rng.unit() * std::f64::consts::TAU;
                let mid = if index % 17 == 5 {
                    through
                } else {
                    (rng.unit() * 2.0 - 1.0, rng.unit() * 2.0 - 1.0)
                };
                Line {
                    l: [a.sin(), -a.cos(), 0.0],
                    mid,
                    dir: (a.cos(), a.sin()),
                    len: 1.0 + rng.unit() * 200.0,
                    sin_tol: 0.01 + rng.unit() * 0.05,
                    index,
                }
            })
            .collect()
    }

    #[test]
    fn blocked_scores_are_the_line_by_line_ones() {
        // Counts on either side of a block; vanishing points finite, at infinity and on some
        // lines' midpoints.
        for n in [1usize, 63, 64, 65, 200] {
            let lines = random_lines(n, n as u64, (0.25, -0.5));
            let scores = Scores::new(&lines);
            for v in [
                [0.0, 1.0, 0.0],
                [1.0, 0.0, 0.0],
                unit([0.25, -0.5, 1.0]).expect("unit"),
                unit([3.0, 40.0, 1.0]).expect("unit"),
            ] {
                let want = score(&lines, v);
                // No floor: every line, bit for bit, at the dispatched and baseline widths.
                let all = scores.above(v, f64::NEG_INFINITY);
                assert_eq!(all.to_bits(), want.to_bits(), "{n} lines, {v:?}");
                let baseline = ScoreAbove {
                    scores: &scores,
                    v,
                    floor: f64::NEG_INFINITY,
                }
                .run();
                assert_eq!(baseline.to_bits(), want.to_bits());
                // Under the score the exact score; above it at most the floor.
                for floor in [0.0, 0.5 * want, 0.999 * want, want, 1.001 * want, 1e9] {
                    let got = scores.above(v, floor);
                    if want > floor {
                        assert_eq!(got.to_bits(), want.to_bits(), "floor {floor}");
                    } else {
                        assert!(got <= floor, "floor {floor}: {got} > it");
                    }
                }
            }
        }
    }

    #[test]
    fn a_floor_out_of_reach_skips_the_remaining_blocks() {
        // A block of lines pointing away from `v` (they add nothing), then nine of lines
        // pointing at it (each adds its whole length). With a floor above the score but
        // under the score and the first block's length, the first block is summed and then
        // nothing: what comes back is 0, where the full sum would be the score.
        let mut lines = random_lines(10 * BLOCK, 3, (0.0, 0.0));
        for (i, l) in lines.iter_mut().enumerate() {
            l.mid = (0.0, 0.0);
            l.dir = if i < BLOCK { (1.0, 0.0) } else { (0.0, 1.0) };
        }
        let v = [0.0, 1.0, 0.0];
        let scores = Scores::new(&lines);
        let full = score(&lines, v);
        let away: f64 = lines[..BLOCK].iter().map(|l| l.len).sum();
        assert!(full > 0.0 && score(&lines[..BLOCK], v) == 0.0);
        assert_eq!(scores.above(v, full + 0.5 * away), 0.0, "full {full}");
        // A floor the score exceeds gets the score.
        assert_eq!(scores.above(v, 0.99 * full).to_bits(), full.to_bits());
    }
}
