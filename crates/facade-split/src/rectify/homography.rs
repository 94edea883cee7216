//! Plane homographies (3x3, row-major) and the small linear algebra rectification needs.
//!
//! Pixel convention everywhere: x right, y down, continuous coordinates with pixel centres at
//! `+0.5` (pixel `(i, j)` covers `[i, i+1) x [j, j+1)`).

#![expect(
    clippy::needless_range_loop,
    reason = "3x3 and 8x9 matrix code reads best with row and column indices"
)]

use serde::{Deserialize, Serialize};

/// A plane projective map `(x, y) -> (h11 x + h12 y + h13, h21 x + h22 y + h23) / (h31 x + h32 y
/// + h33)`, stored row-major. Kept normalised so that the largest absolute entry is 1, or
/// `h33 = 1` where that is well defined ([`Homography::normalized`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Homography(pub [f64; 9]);

impl Default for Homography {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Homography {
    pub const IDENTITY: Self = Self([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);

    /// `(sx, sy)` scaling then `(tx, ty)` translation.
    pub fn scale_translate(sx: f64, sy: f64, tx: f64, ty: f64) -> Self {
        Self([sx, 0.0, tx, 0.0, sy, ty, 0.0, 0.0, 1.0])
    }

    /// The map `p -> next(self(p))`.
    pub fn then(&self, next: &Self) -> Self {
        Self(mul(&next.0, &self.0)).normalized()
    }

    /// Maps a point; `None` where the point maps to infinity or behind the camera's horizon
    /// (denominator <= tiny), or where the result is not finite.
    pub fn apply(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        let [a, b, c, d, e, f, g, h, i] = self.0;
        let w = g * x + h * y + i;
        if w.abs() <= 1e-12 * (g.abs() * x.abs() + h.abs() * y.abs() + i.abs()).max(1e-300) {
            return None;
        }
        let (u, v) = ((a * x + b * y + c) / w, (d * x + e * y + f) / w);
        (u.is_finite() && v.is_finite()).then_some((u, v))
    }

    /// The homogeneous denominator at `(x, y)` (its sign says which side of the horizon).
    pub fn w(&self, x: f64, y: f64) -> f64 {
        self.0[6] * x + self.0[7] * y + self.0[8]
    }

    /// The inverse map, or `None` for a singular or non-finite matrix.
    pub fn inverse(&self) -> Option<Self> {
        if !self.is_finite() {
            return None;
        }
        let m = &self.0;
        let scale = m.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if scale == 0.0 {
            return None;
        }
        let n: Vec<f64> = m.iter().map(|v| v / scale).collect();
        let det = n[0] * (n[4] * n[8] - n[5] * n[7]) - n[1] * (n[3] * n[8] - n[5] * n[6])
            + n[2] * (n[3] * n[7] - n[4] * n[6]);
        if det.abs() < 1e-14 {
            return None;
        }
        let inv = [
            (n[4] * n[8] - n[5] * n[7]),
            -(n[1] * n[8] - n[2] * n[7]),
            (n[1] * n[5] - n[2] * n[4]),
            -(n[3] * n[8] - n[5] * n[6]),
            (n[0] * n[8] - n[2] * n[6]),
            -(n[0] * n[5] - n[2] * n[3]),
            (n[3] * n[7] - n[4] * n[6]),
            -(n[0] * n[7] - n[1] * n[6]),
            (n[0] * n[4] - n[1] * n[3]),
        ];
        Some(Self(inv.map(|v| v / det)).normalized())
    }

    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }

    /// Scaled so that `h33 = 1` when `|h33|` is not tiny against the other entries, else so that
    /// the largest entry has magnitude 1. The map is unchanged.
    pub fn normalized(&self) -> Self {
        let max = self.0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if max == 0.0 || !max.is_finite() {
            return *self;
        }
        let d = if self.0[8].abs() > 1e-9 * max {
            self.0[8]
        } else {
            max
        };
        Self(self.0.map(|v| v / d))
    }

    /// The 2x2 Jacobian `[[du/dx, du/dy], [dv/dx, dv/dy]]` at `(x, y)`, or `None` at the horizon.
    pub fn jacobian(&self, x: f64, y: f64) -> Option<[f64; 4]> {
        let (u, v) = self.apply(x, y)?;
        let [a, b, _, d, e, _, g, h, _] = self.0;
        let w = self.w(x, y);
        Some([
            (a - g * u) / w,
            (b - h * u) / w,
            (d - g * v) / w,
            (e - h * v) / w,
        ])
    }

    /// The homography taking the four `src` points to the four `dst` points (direct linear
    /// transform with `h33 = 1`, solved by Gaussian elimination with partial pivoting), or
    /// `None` when three of the points are collinear.
    pub fn from_points(src: &[(f64, f64); 4], dst: &[(f64, f64); 4]) -> Option<Self> {
        if has_collinear_triple(src) || has_collinear_triple(dst) {
            return None;
        }
        // Condition both point sets (centre and scale) before solving.
        let norm = |pts: &[(f64, f64); 4]| {
            let (cx, cy) = pts
                .iter()
                .fold((0.0, 0.0), |(a, b), p| (a + p.0 / 4.0, b + p.1 / 4.0));
            let spread = pts
                .iter()
                .map(|p| ((p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sqrt())
                .sum::<f64>()
                / 4.0;
            let s = if spread > 0.0 { 1.0 / spread } else { 1.0 };
            Self::scale_translate(s, s, -s * cx, -s * cy)
        };
        let (ns, nd) = (norm(src), norm(dst));
        let mut a = [[0.0f64; 9]; 8];
        for k in 0..4 {
            let (x, y) = ns.apply(src[k].0, src[k].1)?;
            let (u, v) = nd.apply(dst[k].0, dst[k].1)?;
            a[2 * k] = [x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, u];
            a[2 * k + 1] = [0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y, v];
        }
        let h = solve8(a)?;
        let core = Self([h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0]);
        let back = nd.inverse()?;
        let out = ns.then(&core).then(&back);
        out.is_finite().then_some(out)
    }
}

/// True when three of the four points are (nearly) collinear.
fn has_collinear_triple(p: &[(f64, f64); 4]) -> bool {
    let spread = p
        .iter()
        .flat_map(|a| p.iter().map(move |b| (a.0 - b.0).hypot(a.1 - b.1)))
        .fold(0.0f64, f64::max);
    if !(spread > 0.0 && spread.is_finite()) {
        return true;
    }
    [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]
        .iter()
        .any(|&(i, j, k)| {
            let area =
                (p[j].0 - p[i].0) * (p[k].1 - p[i].1) - (p[j].1 - p[i].1) * (p[k].0 - p[i].0);
            area.abs() <= 1e-9 * spread * spread
        })
}

/// Solves the 8x8 system whose augmented rows are `a` (8 coefficients and the right-hand side).
fn solve8(mut a: [[f64; 9]; 8]) -> Option<[f64; 8]> {
    for col in 0..8 {
        let pivot = (col..8).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        for row in 0..8 {
            if row != col {
                let f = a[row][col] / a[col][col];
                if f != 0.0 {
                    for k in col..9 {
                        a[row][k] -= f * a[col][k];
                    }
                }
            }
        }
    }
    let mut x = [0.0; 8];
    for (i, xi) in x.iter_mut().enumerate() {
        *xi = a[i][8] / a[i][i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Row-major 3x3 product `a * b`.
pub(crate) fn mul(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    let mut out = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            out[3 * r + c] = (0..3).map(|k| a[3 * r + k] * b[3 * k + c]).sum();
        }
    }
    out
}

pub(crate) type V3 = [f64; 3];

pub(crate) fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn unit(a: V3) -> Option<V3> {
    let n = dot(a, a).sqrt();
    (n > 1e-300 && n.is_finite()).then(|| a.map(|v| v / n))
}

/// Eigenvector of the smallest eigenvalue of a symmetric 3x3 matrix (cyclic Jacobi sweeps).
pub(crate) fn smallest_eigenvector(m: [[f64; 3]; 3]) -> V3 {
    let mut a = m;
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let diag = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= 1e-15 * diag.max(1e-300) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let k = (0..3)
        .min_by(|&i, &j| a[i][i].total_cmp(&a[j][j]))
        .unwrap_or(0);
    [v[0][k], v[1][k], v[2][k]]
}

/// How far a map is from a similarity at `points`: the largest distance, after the best
/// least-squares similarity (rotation, uniform scale, translation) from `points` to their
/// images, between an image and its similarity prediction, divided by the similarity's scale
/// (so in the units of `points`, whatever the map's output scale). `None` where a point does
/// not map or the fit degenerates.
pub fn similarity_residual(map: &Homography, points: &[(f64, f64)]) -> Option<f64> {
    let mapped: Vec<(f64, f64)> = points
        .iter()
        .map(|&(x, y)| map.apply(x, y))
        .collect::<Option<_>>()?;
    let (a, b, ..) = similarity_params(points, &mapped, true);
    let scale = a.hypot(b);
    (scale > 1e-12).then(|| fit_residual(points, &mapped, true) / scale)
}

/// The least-squares similarity (rotation, uniform scale, translation) from `src` to `dst`.
pub fn fit_similarity(src: &[(f64, f64)], dst: &[(f64, f64)]) -> Homography {
    let (a, b, sx, sy, dx, dy) = similarity_params(src, dst, true);
    // q = d + [a -b; b a] (p - s)
    Homography([
        a,
        -b,
        dx - a * sx + b * sy,
        b,
        a,
        dy - b * sx - a * sy,
        0.0,
        0.0,
        1.0,
    ])
}

/// `(a, b, sx, sy, dx, dy)`: the similarity `q = d + [a -b; b a] (p - s)` fitted by least
/// squares (with `b = 0` unless `rotate`).
fn similarity_params(
    src: &[(f64, f64)],
    dst: &[(f64, f64)],
    rotate: bool,
) -> (f64, f64, f64, f64, f64, f64) {
    let n = src.len() as f64;
    let (sx, sy) = src
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let (dx, dy) = dst
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let (mut num_a, mut num_b, mut den) = (0.0, 0.0, 0.0);
    for (p, q) in src.iter().zip(dst) {
        let (px, py) = (p.0 - sx, p.1 - sy);
        let (qx, qy) = (q.0 - dx, q.1 - dy);
        num_a += px * qx + py * qy;
        num_b += px * qy - py * qx;
        den += px * px + py * py;
    }
    let (a, b) = if den > 0.0 {
        (num_a / den, if rotate { num_b / den } else { 0.0 })
    } else {
        (1.0, 0.0)
    };
    (a, b, sx, sy, dx, dy)
}

/// The largest residual of the least-squares fit from `src` to `dst` of a similarity
/// (`rotate`), or of a uniform scale and translation only (no rotation).
pub(crate) fn fit_residual(src: &[(f64, f64)], dst: &[(f64, f64)], rotate: bool) -> f64 {
    let (a, b, sx, sy, dx, dy) = similarity_params(src, dst, rotate);
    src.iter()
        .zip(dst)
        .map(|(p, q)| {
            let (px, py) = (p.0 - sx, p.1 - sy);
            let (ex, ey) = (dx + a * px - b * py, dy + b * px + a * py);
            ((q.0 - ex).powi(2) + (q.1 - ey).powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: (f64, f64), b: (f64, f64)) -> bool {
        (a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6
    }

    #[test]
    fn four_points_map_exactly_and_invert() {
        let src = [(0.0, 0.0), (100.0, 0.0), (100.0, 50.0), (0.0, 50.0)];
        let dst = [(10.0, 5.0), (130.0, 20.0), (120.0, 90.0), (3.0, 60.0)];
        let h = Homography::from_points(&src, &dst).expect("a homography");
        for (s, d) in src.iter().zip(&dst) {
            assert!(close(h.apply(s.0, s.1).unwrap(), *d));
        }
        let inv = h.inverse().unwrap();
        for (s, d) in src.iter().zip(&dst) {
            assert!(close(inv.apply(d.0, d.1).unwrap(), *s));
        }
        assert!(similarity_residual(&h.then(&inv), &src).unwrap() < 1e-6);
        assert!(similarity_residual(&h, &src).unwrap() > 3.0);
    }

    #[test]
    fn collinear_points_have_no_homography() {
        let src = [(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (0.0, 5.0)];
        let dst = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        assert!(Homography::from_points(&src, &dst).is_none());
        assert!(Homography([0.0; 9]).inverse().is_none());
        assert!(Homography([f64::NAN; 9]).inverse().is_none());
    }

    #[test]
    fn smallest_eigenvector_of_a_diagonal_and_a_rotated_matrix() {
        let e = smallest_eigenvector([[3.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]);
        assert!((e[1].abs() - 1.0).abs() < 1e-12);
        // The null space of lines through (1, 2, 1): l1 = (1, 0, -1), l2 = (0, 1, -2).
        let l = [[1.0, 0.0, -1.0], [0.0, 1.0, -2.0], [2.0, -1.0, 0.0]];
        let mut m = [[0.0; 3]; 3];
        for li in l {
            for r in 0..3 {
                for c in 0..3 {
                    m[r][c] += li[r] * li[c];
                }
            }
        }
        let v = smallest_eigenvector(m);
        assert!((v[0] / v[2] - 1.0).abs() < 1e-9 && (v[1] / v[2] - 2.0).abs() < 1e-9);
    }
}
