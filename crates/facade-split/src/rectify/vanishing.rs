//! Vanishing points of line segments by MSAC (RANSAC with a truncated quadratic score) and a
//! least-squares refinement.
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
            let s = score(lines, v);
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
