//! Rectification: a photo taken from the street becomes a fronto-parallel view of the facade.
//!
//! # Method
//!
//! 1. **Segments** ([`segments`]): an LSD-style line segment detector at about 1 MP.
//! 2. **Vanishing points** ([`vanishing`]): MSAC over pairs of segments, weighted by length,
//!    first for the vertical direction (segments within 40 degrees of the image vertical, with
//!    the vertical point at infinity as a prior hypothesis), then for the horizontal one (the
//!    remaining segments within 50 degrees of the image horizontal, at least 45 degrees away
//!    from the vertical), each refined by least squares on its consistent segments.
//! 3. **Camera**: square pixels and the principal point at the image centre. The focal length
//!    is [`RectifyOptions::focal_px`] when the caller knows it (the app reads the photo's EXIF,
//!    [`exif`]); otherwise it comes from the orthogonality of the two directions when both vanishing points are
//!    finite enough to tell (each at least 2 degrees off the image plane); otherwise it is
//!    assumed to be the longer image side ([`DEFAULT_FOCAL_PER_SIDE`], a 36 mm lens on a
//!    full-frame camera), and the result says so. With one direction missing, the facade is
//!    assumed seen without yaw (no horizontal lines) or without pitch (no vertical lines).
//! 4. **Homography**: the virtual camera is turned to face the facade, `K R^T K^-1`, followed by
//!    a shear that makes the horizontals exactly horizontal when the focal length was assumed.
//!    A photo whose map moves no corner by more than [`UNCHANGED_FRACTION`] of its diagonal
//!    beyond a scale and shift is already rectified and comes back unchanged.
//! 5. **Crop and scale**: the output is the extent of the facade's lines (the 1st to 99th
//!    percentile of their endpoints, widened by 1 %) within the mapped photo's bounds
//!    ([`Crop::Facade`]; corners the photo does not cover repeat its edge), or the largest
//!    axis-aligned rectangle of it that the photo covers ([`Crop::Inscribed`]), scaled so that
//!    it holds as many pixels as the part of the photo it shows.
//!    Resampling: [`warp`] (bicubic, area-averaged where the map shrinks).
//!
//! Manual rectification ([`from_corners`]) takes the facade's four corners in any order: the
//! vanishing points of its opposite edges give the aspect ratio the same way, and the corners
//! map exactly to the output's corners.

pub mod exif;
pub mod homography;
pub mod segments;
mod vanishing;
pub mod warp;

use std::time::Instant;

pub use homography::{Homography, fit_similarity, similarity_residual};
pub use segments::Segment;
pub use warp::{Filter, Image8, warp, warp_with};

use self::homography::{V3, cross, dot, unit};
use crate::{LumaRef, SplitError};

/// Assumed focal length per pixel of the longer image side when the photo cannot tell it.
pub const DEFAULT_FOCAL_PER_SIDE: f64 = 1.0;

/// A map that moves no photo corner by more than this fraction of the diagonal (beyond a
/// uniform scale and shift) counts as "already rectified".
pub const UNCHANGED_FRACTION: f64 = 0.005;

/// How a rectification was decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// From the photo's line segments.
    Automatic,
    /// From four corners the user gave.
    Corners,
}

/// Where the focal length came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FocalSource {
    /// From the orthogonality of the two vanishing directions.
    Estimated,
    /// [`DEFAULT_FOCAL_PER_SIDE`] (a vanishing point too close to infinity to tell).
    Assumed,
    /// Given by the caller ([`RectifyOptions::focal_px`]).
    Given,
}

/// The decided rectification of one photo.
#[derive(Clone, Debug, PartialEq)]
pub struct Rectification {
    /// Input pixel coordinates -> output pixel coordinates (pixel centres at +0.5).
    pub homography: Homography,
    pub width_px: u32,
    pub height_px: u32,
    pub out_width_px: u32,
    pub out_height_px: u32,
    /// The photo was already rectified: the map is the identity and the output is the input.
    pub unchanged: bool,
    pub method: Method,
    pub focal_px: f64,
    pub focal_source: FocalSource,
    /// Line segments found, and how many are consistent with the vertical and horizontal
    /// vanishing points (0 with `--corners`).
    pub segments: usize,
    pub vertical_lines: usize,
    pub horizontal_lines: usize,
    /// Assumptions made, in words (for the log).
    pub notes: Vec<String>,
    /// Milliseconds spent deciding (segments, vanishing points, crop), resampling excluded.
    pub ms: f64,
}

/// What part of the rectified photo is kept.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Crop {
    /// The whole extent of the facade's lines within the photo's mapped bounds; corners the
    /// photo does not cover repeat its nearest edge pixels.
    #[default]
    Facade,
    /// The largest rectangle of the facade's extent that the photo covers: every output pixel
    /// comes from the photo, at the price of the parts of the facade outside it.
    Inscribed,
}

/// What rectification may use besides the photo.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RectifyOptions {
    pub limits: OutputLimits,
    /// Longer side of the working image line segments are found on (default
    /// [`segments::WORK_PX`]): lower is faster and less precise.
    pub work_px: u32,
    pub crop: Crop,
    /// The focal length in pixels when known (from the camera's data); otherwise it is
    /// estimated, or assumed where the photo cannot tell.
    pub focal_px: Option<f64>,
}

impl Default for RectifyOptions {
    fn default() -> Self {
        Self {
            limits: OutputLimits::default(),
            work_px: segments::WORK_PX,
            crop: Crop::default(),
            focal_px: None,
        }
    }
}

/// Limits on the output size, checked before anything is allocated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OutputLimits {
    pub max_side_px: u32,
    pub max_pixels: u64,
}

impl Default for OutputLimits {
    fn default() -> Self {
        Self {
            max_side_px: facade_core::MAX_PHOTO_SIDE_PX,
            // Three 8-bit channels within the decoded-photo limit.
            max_pixels: facade_core::MAX_PHOTO_DECODED_BYTES / 3,
        }
    }
}

struct Camera {
    centre: (f64, f64),
    f0: f64,
}

impl Camera {
    fn new(width_px: u32, height_px: u32) -> Self {
        Self {
            centre: (0.5 * f64::from(width_px), 0.5 * f64::from(height_px)),
            f0: DEFAULT_FOCAL_PER_SIDE * f64::from(width_px.max(height_px)),
        }
    }

    /// Normalised homogeneous point of a pixel.
    fn norm(&self, (x, y): (f64, f64)) -> V3 {
        [
            (x - self.centre.0) / self.f0,
            (y - self.centre.1) / self.f0,
            1.0,
        ]
    }
}

/// Decides the rectification of `image` from its line segments.
pub fn estimate(image: LumaRef<'_>, options: &RectifyOptions) -> Result<Rectification, SplitError> {
    let limits = options.limits;
    let start = Instant::now();
    let (w, h) = (image.width_px(), image.height_px());
    let segs = segments::detect(image, options.work_px);
    let work_factor = f64::from(segments::work_factor(w, h, options.work_px));
    let cam = Camera::new(w, h);
    let lines = vanishing::lines(&segs, cam.centre, cam.f0, work_factor);
    let diag = f64::from(w).hypot(f64::from(h));
    // Support needed for a direction: three segments and a quarter of the diagonal in length.
    let supported = |vp: &vanishing::Vp| vp.inliers.len() >= 3 && vp.inlier_length >= 0.25 * diag;
    let cos40 = 40f64.to_radians().cos();
    let cos50 = 50f64.to_radians().cos();
    let vertical_candidates: Vec<_> = lines
        .iter()
        .copied()
        .filter(|l| l.dir.1.abs() >= cos40)
        .collect();
    // A vertical vanishing point lies well above or below the image: its direction is within
    // 45 degrees of the image's y axis under the assumed focal length.
    let vertical = vanishing::estimate(
        &vertical_candidates,
        [0.0, 1.0, 0.0],
        |v| vanishing::angle_deg(v, [0.0, 1.0, 0.0]) > 45.0,
        600,
    )
    .filter(supported);
    let taken: std::collections::HashSet<usize> = vertical
        .as_ref()
        .map(|v| v.inliers.iter().copied().collect())
        .unwrap_or_default();
    let horizontal_candidates: Vec<_> = lines
        .iter()
        .copied()
        .filter(|l| l.dir.0.abs() >= cos50 && !taken.contains(&l.index))
        .collect();
    let vdir = vertical.as_ref().map(|v| v.v);
    let horizontal = vanishing::estimate(
        &horizontal_candidates,
        [1.0, 0.0, 0.0],
        |v| {
            vanishing::angle_deg(v, [1.0, 0.0, 0.0]) > 60.0
                || vdir.is_some_and(|d| vanishing::angle_deg(v, d) < 45.0)
        },
        600,
    )
    .filter(supported);
    if vertical.is_none() && horizontal.is_none() {
        return Err(SplitError::NoLines {
            segments: segs.len(),
        });
    }
    let mut notes = Vec::new();
    let frame = camera_frame(
        vertical.as_ref().map(|v| v.v),
        horizontal.as_ref().map(|v| v.v),
        options.focal_px.map(|f| f / cam.f0),
        &mut notes,
    )?;
    let h0 = facing_homography(&cam, &frame);
    let corners = photo_corners(w, h);
    let mut result = Rectification {
        homography: Homography::IDENTITY,
        width_px: w,
        height_px: h,
        out_width_px: w,
        out_height_px: h,
        unchanged: true,
        method: Method::Automatic,
        focal_px: frame.lambda * cam.f0,
        focal_source: frame.focal_source,
        segments: segs.len(),
        vertical_lines: vertical.as_ref().map_or(0, |v| v.inliers.len()),
        horizontal_lines: horizontal.as_ref().map_or(0, |v| v.inliers.len()),
        notes,
        ms: 0.0,
    };
    let moved = h0
        .apply_all(&corners)
        .map(|m| homography::fit_residual(&corners, &m, false));
    if moved.is_some_and(|r| r <= UNCHANGED_FRACTION * diag) {
        result.notes.push(format!(
            "the photo is already rectified: no corner would move more than {:.1} px",
            UNCHANGED_FRACTION * diag
        ));
        result.ms = start.elapsed().as_secs_f64() * 1e3;
        return Ok(result);
    }
    // The facade's extent: percentiles of the consistent segments' endpoints, mapped.
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for vp in vertical.iter().chain(horizontal.iter()) {
        for &i in &vp.inliers {
            let s = &segs[i];
            for p in [(s.x0, s.y0), (s.x1, s.y1)] {
                if h0.w(p.0, p.1) > 0.0
                    && let Some(q) = h0.apply(p.0, p.1)
                {
                    xs.push(q.0);
                    ys.push(q.1);
                }
            }
        }
    }
    let support = percentile_box(&mut xs, &mut ys);
    let region = visible_region(&h0, w, h);
    let rect = support
        .and_then(|b| clip_to_box(&region, b))
        .and_then(|poly| match options.crop {
            Crop::Inscribed => largest_inscribed_rect(&poly),
            Crop::Facade => bounding_box(&poly),
        })
        .ok_or(SplitError::Rectify {
            reason: "the facade's lines do not span a usable part of the photo",
        })?;
    let (map, out_w, out_h) = fit_output(&h0, rect, limits)?;
    result.homography = map;
    result.out_width_px = out_w;
    result.out_height_px = out_h;
    result.unchanged = false;
    result.ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(result)
}

/// Decides the rectification that maps the facade corners `corners` (input pixels, any
/// order) to the corners of the output.
pub fn from_corners(
    width_px: u32,
    height_px: u32,
    corners: [(f64, f64); 4],
    options: &RectifyOptions,
) -> Result<Rectification, SplitError> {
    let limits = options.limits;
    let start = Instant::now();
    let diag = f64::from(width_px).hypot(f64::from(height_px));
    let (w, h) = (f64::from(width_px), f64::from(height_px));
    for &(x, y) in &corners {
        if !(x.is_finite() && y.is_finite()) || x < -w || x > 2.0 * w || y < -h || y > 2.0 * h {
            return Err(SplitError::BadCorners {
                reason: format!(
                    "corner ({}, {}) is not a finite point within one photo size of the \
                     {width_px} x {height_px} px photo",
                    facade_core::Num(x),
                    facade_core::Num(y)
                ),
            });
        }
    }
    let [tl, tr, br, bl] = sort_corners(corners);
    // Convex, not collinear: every turn has the same sign and a real area.
    let quad = [tl, tr, br, bl];
    let min_turn = 1e-3 * diag * diag;
    let turns: [f64; 4] = std::array::from_fn(|k| {
        let (a, b, c) = (quad[k], quad[(k + 1) % 4], quad[(k + 2) % 4]);
        (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0)
    });
    if turns.iter().any(|&t| t <= 0.0) {
        return Err(SplitError::BadCorners {
            reason: "the corners do not form a convex quadrilateral (three are collinear, \
                     one lies inside the others, or two coincide)"
                .into(),
        });
    }
    if turns.iter().any(|&t| t <= min_turn) {
        return Err(SplitError::BadCorners {
            reason: format!(
                "the corners enclose too small or too thin a quadrilateral: its sides must be \
                 about {:.0} px or more on this {width_px} x {height_px} px photo",
                min_turn.sqrt().ceil()
            ),
        });
    }
    let cam = Camera::new(width_px, height_px);
    let line = |a, b| cross(cam.norm(a), cam.norm(b));
    let vh = unit(cross(line(tl, tr), line(bl, br)));
    let vv = unit(cross(line(tl, bl), line(tr, br)));
    let (Some(vh), Some(vv)) = (vh, vv) else {
        return Err(SplitError::BadCorners {
            reason: "the corners' edges give no vanishing points".into(),
        });
    };
    let mut notes = Vec::new();
    let frame = camera_frame(
        Some(vv),
        Some(vh),
        options.focal_px.map(|f| f / cam.f0),
        &mut notes,
    )?;
    let h0 = facing_homography(&cam, &frame);
    let mapped = h0.apply_all(&quad).ok_or_else(|| SplitError::BadCorners {
        reason: "a corner lies beyond the horizon of the facade's plane".into(),
    })?;
    let width = 0.5 * (dist(mapped[0], mapped[1]) + dist(mapped[3], mapped[2]));
    let height = 0.5 * (dist(mapped[0], mapped[3]) + dist(mapped[1], mapped[2]));
    let area = polygon_area(&quad);
    let s = (area / (width * height)).sqrt();
    let (out_w, out_h) = output_size(s * width, s * height, limits)?;
    let (ow, oh) = (f64::from(out_w), f64::from(out_h));
    let map = Homography::from_points(&quad, &[(0.0, 0.0), (ow, 0.0), (ow, oh), (0.0, oh)])
        .ok_or_else(|| SplitError::BadCorners {
            reason: "the corners give no homography".into(),
        })?;
    Ok(Rectification {
        homography: map,
        width_px,
        height_px,
        out_width_px: out_w,
        out_height_px: out_h,
        unchanged: false,
        method: Method::Corners,
        focal_px: frame.lambda * cam.f0,
        focal_source: frame.focal_source,
        segments: 0,
        vertical_lines: 0,
        horizontal_lines: 0,
        notes,
        ms: start.elapsed().as_secs_f64() * 1e3,
    })
}

/// Sorts four points into top-left, top-right, bottom-right, bottom-left: by angle around
/// their centroid (clockwise on screen), starting from the one with the smallest `x + y`.
pub fn sort_corners(points: [(f64, f64); 4]) -> [(f64, f64); 4] {
    let (cx, cy) = points
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / 4.0, a.1 + p.1 / 4.0));
    let mut p = points;
    p.sort_by(|a, b| {
        let ta = (a.1 - cy).atan2(a.0 - cx);
        let tb = (b.1 - cy).atan2(b.0 - cx);
        ta.total_cmp(&tb)
    });
    let first = (0..4)
        .min_by(|&i, &j| (p[i].0 + p[i].1).total_cmp(&(p[j].0 + p[j].1)))
        .unwrap_or(0);
    [
        p[first],
        p[(first + 1) % 4],
        p[(first + 2) % 4],
        p[(first + 3) % 4],
    ]
}

/// The rotation from the camera to the facade's frame, as decided from the vanishing points.
struct Frame {
    /// Facade right, facade down, into the facade (camera coordinates, unit, orthonormal).
    r: [V3; 3],
    /// Focal length in units of the assumed one.
    lambda: f64,
    focal_source: FocalSource,
    /// `tan` of the horizontals' residual slope after the rotation, removed by a shear.
    shear: f64,
}

/// Lowest angle, degrees, of a vanishing direction off the image plane for it to tell the focal
/// length.
const MIN_FINITE_DEG: f64 = 2.0;

fn camera_frame(
    vertical: Option<V3>,
    horizontal: Option<V3>,
    given: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<Frame, SplitError> {
    let finite = |v: V3| v[2].abs() >= MIN_FINITE_DEG.to_radians().sin();
    let mut lambda = 1.0;
    let mut focal_source = FocalSource::Assumed;
    if let Some(g) = given.filter(|g| g.is_finite() && *g > 0.0) {
        lambda = g;
        focal_source = FocalSource::Given;
    } else if let (Some(v), Some(hz)) = (vertical, horizontal) {
        if finite(v) && finite(hz) {
            let ratio = -(v[0] * hz[0] + v[1] * hz[1]) / (v[2] * hz[2]);
            if ratio > 0.0 && (0.3..=3.0).contains(&ratio.sqrt()) {
                lambda = ratio.sqrt();
                focal_source = FocalSource::Estimated;
            } else {
                notes.push(
                    "the vanishing points give no plausible focal length: assumed the longer image side"
                        .into(),
                );
            }
        } else {
            notes.push(
                "a vanishing point is too close to infinity to tell the focal length: assumed \
                 the longer image side"
                    .into(),
            );
        }
    }
    let dir = |v: V3| unit([v[0] / lambda, v[1] / lambda, v[2]]);
    let z = [0.0, 0.0, 1.0];
    let (r1, r2) = match (vertical.and_then(dir), horizontal.and_then(dir)) {
        (Some(mut d2), dh) => {
            if d2[1] < 0.0 {
                d2 = d2.map(|c| -c);
            }
            let r1 = match dh {
                Some(mut d1) => {
                    if d1[0] < 0.0 {
                        d1 = d1.map(|c| -c);
                    }
                    let k = dot(d1, d2);
                    unit([d1[0] - k * d2[0], d1[1] - k * d2[1], d1[2] - k * d2[2]])
                }
                None => {
                    notes
                        .push("no horizontal lines: the facade is assumed seen without yaw".into());
                    unit(cross(d2, z)).map(|r| if r[0] < 0.0 { r.map(|c| -c) } else { r })
                }
            };
            (r1, Some(d2))
        }
        (None, Some(mut d1)) => {
            if d1[0] < 0.0 {
                d1 = d1.map(|c| -c);
            }
            notes.push("no vertical lines: the facade is assumed seen without pitch".into());
            let r2 = unit(cross(z, d1)).map(|r| if r[1] < 0.0 { r.map(|c| -c) } else { r });
            (Some(d1), r2)
        }
        (None, None) => (None, None),
    };
    let (Some(r1), Some(r2)) = (r1, r2) else {
        return Err(SplitError::Rectify {
            reason: "the vanishing directions are degenerate",
        });
    };
    let r3 = cross(r1, r2);
    let shear = match horizontal.and_then(dir) {
        Some(d1) if dot(d1, r1).abs() > 1e-9 => dot(d1, r2) / dot(d1, r1),
        _ => 0.0,
    };
    Ok(Frame {
        r: [r1, r2, r3],
        lambda,
        focal_source,
        shear,
    })
}

/// `shear * K R^T K^-1` in pixels: the virtual camera turned to face the facade.
fn facing_homography(cam: &Camera, frame: &Frame) -> Homography {
    let f = cam.f0 * frame.lambda;
    let (cx, cy) = cam.centre;
    let k = [f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0];
    let k_inv = [1.0 / f, 0.0, -cx / f, 0.0, 1.0 / f, -cy / f, 0.0, 0.0, 1.0];
    let [r1, r2, r3] = frame.r;
    let rt = [
        r1[0], r1[1], r1[2], r2[0], r2[1], r2[2], r3[0], r3[1], r3[2],
    ];
    let shear = [
        1.0,
        0.0,
        0.0,
        -frame.shear,
        1.0,
        frame.shear * cx,
        0.0,
        0.0,
        1.0,
    ];
    let m = homography::mul(&shear, &homography::mul(&k, &homography::mul(&rt, &k_inv)));
    Homography(m).normalized()
}

fn photo_corners(w: u32, h: u32) -> [(f64, f64); 4] {
    let (w, h) = (f64::from(w), f64::from(h));
    [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
}

impl Homography {
    /// Maps every point, or `None` when one does not map (or lies behind the horizon).
    fn apply_all<const N: usize>(&self, pts: &[(f64, f64); N]) -> Option<[(f64, f64); N]> {
        let mut out = [(0.0, 0.0); N];
        for (o, p) in out.iter_mut().zip(pts) {
            if self.w(p.0, p.1) <= 0.0 {
                return None;
            }
            *o = self.apply(p.0, p.1)?;
        }
        Some(out)
    }
}

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

fn polygon_area(poly: &[(f64, f64)]) -> f64 {
    let n = poly.len();
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum::<f64>()
        .abs()
}

/// The 1st..99th percentile box of the points, widened by 1 % of its size.
fn percentile_box(xs: &mut [f64], ys: &mut [f64]) -> Option<[f64; 4]> {
    if xs.len() < 4 {
        return None;
    }
    let pick = |v: &mut [f64]| {
        v.sort_by(f64::total_cmp);
        let n = v.len() - 1;
        (v[n / 100], v[n - n / 100])
    };
    let (x0, x1) = pick(xs);
    let (y0, y1) = pick(ys);
    let (mx, my) = (0.01 * (x1 - x0), 0.01 * (y1 - y0));
    (x1 > x0 && y1 > y0).then_some([x0 - mx, y0 - my, x1 + mx, y1 + my])
}

/// The photo mapped by `h0`, as a convex polygon: the photo rectangle clipped to where the
/// map's scale stays within 4x of its scale at the centre (the horizon is never reached).
fn visible_region(h0: &Homography, w: u32, h: u32) -> Vec<(f64, f64)> {
    let (cx, cy) = (0.5 * f64::from(w), 0.5 * f64::from(h));
    let wc = h0.w(cx, cy);
    let [_, _, _, _, _, _, g, hh, i] = h0.0;
    // Keep w * sign(wc) >= wc / 4: the half-plane g x + h y + i >= wc / 4 (for wc > 0).
    let s = wc.signum();
    let (a, b, c) = (s * g, s * hh, s * i - 0.25 * wc.abs());
    let rect = photo_corners(w, h);
    let clipped = clip_half_plane(&rect, a, b, c);
    clipped
        .iter()
        .filter_map(|&(x, y)| h0.apply(x, y))
        .collect()
}

/// Sutherland-Hodgman: the part of convex `poly` where `a x + b y + c >= 0`.
fn clip_half_plane(poly: &[(f64, f64)], a: f64, b: f64, c: f64) -> Vec<(f64, f64)> {
    let f = |p: (f64, f64)| a * p.0 + b * p.1 + c;
    let mut out = Vec::new();
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (fp, fq) = (f(p), f(q));
        if fp >= 0.0 {
            out.push(p);
        }
        if (fp >= 0.0) != (fq >= 0.0) {
            let t = fp / (fp - fq);
            out.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
        }
    }
    out
}

fn clip_to_box(poly: &[(f64, f64)], b: [f64; 4]) -> Option<Vec<(f64, f64)>> {
    let mut p = poly.to_vec();
    for (a, bb, c) in [
        (1.0, 0.0, -b[0]),
        (-1.0, 0.0, b[2]),
        (0.0, 1.0, -b[1]),
        (0.0, -1.0, b[3]),
    ] {
        p = clip_half_plane(&p, a, bb, c);
        if p.len() < 3 {
            return None;
        }
    }
    Some(p)
}

/// The largest axis-aligned rectangle `[x0, y0, x1, y1]` inside a convex polygon (rows sampled
/// at 256 heights; for a convex polygon the widest span between two rows is set at those rows).
fn largest_inscribed_rect(poly: &[(f64, f64)]) -> Option<[f64; 4]> {
    let (ymin, ymax) = poly
        .iter()
        .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.1), a.1.max(p.1)));
    if ymax.partial_cmp(&ymin) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    const ROWS: usize = 256;
    let span = |y: f64| {
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for k in 0..poly.len() {
            let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
            if (p.1 - y) * (q.1 - y) <= 0.0 && p.1 != q.1 {
                let x = p.0 + (y - p.1) / (q.1 - p.1) * (q.0 - p.0);
                lo = lo.min(x);
                hi = hi.max(x);
            } else if p.1 == y {
                lo = lo.min(p.0);
                hi = hi.max(p.0);
            }
        }
        (lo, hi)
    };
    let rows: Vec<(f64, f64, f64)> = (0..=ROWS)
        .map(|i| {
            let y = ymin + (ymax - ymin) * i as f64 / ROWS as f64;
            let (lo, hi) = span(y);
            (y, lo, hi)
        })
        .collect();
    let mut best: Option<(f64, [f64; 4])> = None;
    for i in 0..rows.len() {
        for j in i + 1..rows.len() {
            let (ya, la, ha) = rows[i];
            let (yb, lb, hb) = rows[j];
            let (x0, x1) = (la.max(lb), ha.min(hb));
            if x1 <= x0 {
                continue;
            }
            let area = (x1 - x0) * (yb - ya);
            if best.is_none_or(|(a, _)| area > a) {
                best = Some((area, [x0, ya, x1, yb]));
            }
        }
    }
    best.map(|(_, r)| r)
}

fn bounding_box(poly: &[(f64, f64)]) -> Option<[f64; 4]> {
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for p in poly {
        b = [b[0].min(p.0), b[1].min(p.1), b[2].max(p.0), b[3].max(p.1)];
    }
    (b[2] > b[0] && b[3] > b[1]).then_some(b)
}

fn output_size(w: f64, h: f64, limits: OutputLimits) -> Result<(u32, u32), SplitError> {
    let too_large = || SplitError::RectifyTooLarge {
        width_px: w,
        height_px: h,
        max_side_px: limits.max_side_px,
    };
    if !(w.is_finite() && h.is_finite()) {
        return Err(too_large());
    }
    let (ow, oh) = (w.round().max(2.0), h.round().max(2.0));
    if ow > f64::from(limits.max_side_px)
        || oh > f64::from(limits.max_side_px)
        || ow * oh > limits.max_pixels as f64
    {
        return Err(too_large());
    }
    Ok((ow as u32, oh as u32))
}

/// The output map: `h0`, then `rect` moved to the origin and scaled so that the output holds as
/// many pixels as the part of the photo it shows.
fn fit_output(
    h0: &Homography,
    rect: [f64; 4],
    limits: OutputLimits,
) -> Result<(Homography, u32, u32), SplitError> {
    let [x0, y0, x1, y1] = rect;
    let inv = h0.inverse().ok_or(SplitError::Rectify {
        reason: "the rectifying map is singular",
    })?;
    let pre: Vec<(f64, f64)> = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        .iter()
        .map(|&(x, y)| inv.apply(x, y))
        .collect::<Option<_>>()
        .ok_or(SplitError::Rectify {
            reason: "the output rectangle does not map back into the photo",
        })?;
    let s = (polygon_area(&pre) / ((x1 - x0) * (y1 - y0))).sqrt();
    let (ow, oh) = output_size(s * (x1 - x0), s * (y1 - y0), limits)?;
    // One scale for both axes (the rounding of the output size moves the far edges by under a
    // pixel instead of changing the aspect ratio).
    let place = Homography::scale_translate(s, s, -x0 * s, -y0 * s);
    Ok((h0.then(&place), ow, oh))
}

/// What a fronto-parallel `width x height` photo looks like from a camera that keeps the
/// facade's centre on its axis but looks at it turned by `yaw`, `pitch` and `roll` (degrees),
/// with focal length `focal_px`, square pixels and the principal point at the photo's centre:
/// the plane-induced map `K [r1 r2 D z] A`, where `A` takes photo pixels to facade-plane
/// coordinates at the distance `D` at which the photo was taken. For tests and benches.
pub fn camera_turn(
    width_px: u32,
    height_px: u32,
    focal_px: f64,
    yaw_deg: f64,
    pitch_deg: f64,
    roll_deg: f64,
) -> Homography {
    let (cx, cy) = (0.5 * f64::from(width_px), 0.5 * f64::from(height_px));
    let f = focal_px;
    let (sy, cyw) = yaw_deg.to_radians().sin_cos();
    let (sp, cp) = pitch_deg.to_radians().sin_cos();
    let (sr, cr) = roll_deg.to_radians().sin_cos();
    let ry = [cyw, 0.0, sy, 0.0, 1.0, 0.0, -sy, 0.0, cyw];
    let rx = [1.0, 0.0, 0.0, 0.0, cp, -sp, 0.0, sp, cp];
    let rz = [cr, -sr, 0.0, sr, cr, 0.0, 0.0, 0.0, 1.0];
    let r = homography::mul(&rz, &homography::mul(&rx, &ry));
    // [r1 r2 D z] with D = f (the distance cancels up to scale).
    let m = [r[0], r[1], 0.0, r[3], r[4], 0.0, r[6], r[7], 1.0];
    let k = [f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0];
    let a = [1.0 / f, 0.0, -cx / f, 0.0, 1.0 / f, -cy / f, 0.0, 0.0, 1.0];
    Homography(homography::mul(&k, &homography::mul(&m, &a))).normalized()
}

/// `src` warped by `map` and cut to `crop` (`[x0, y0, x1, y1]` in `map`'s output, its size
/// rounded down), and the map from `src` to that image. For tests and benches: a photo as a
/// turned camera sees it, cropped to its valid area.
pub fn warp_to_crop(src: &Image8, map: &Homography, crop: [f64; 4]) -> (Image8, Homography) {
    let to_crop = map.then(&Homography::scale_translate(1.0, 1.0, -crop[0], -crop[1]));
    let (w, h) = (
        (crop[2] - crop[0]).floor().max(1.0) as u32,
        (crop[3] - crop[1]).floor().max(1.0) as u32,
    );
    (warp(src, &to_crop, w, h), to_crop)
}

/// The largest axis-aligned rectangle `[x0, y0, x1, y1]` of valid pixels in the image of a
/// `width x height` photo under `map` (what a photo warped by `map` is cropped to).
pub fn valid_area(map: &Homography, width_px: u32, height_px: u32) -> Option<[f64; 4]> {
    largest_inscribed_rect(&visible_region(map, width_px, height_px))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_sort_whatever_their_order() {
        let want = [(10.0, 12.0), (90.0, 5.0), (95.0, 70.0), (8.0, 80.0)];
        for perm in [[0, 1, 2, 3], [3, 1, 0, 2], [2, 0, 3, 1], [1, 3, 2, 0]] {
            let p = perm.map(|i| want[i]);
            assert_eq!(sort_corners(p), want);
        }
    }

    #[test]
    fn the_inscribed_rectangle_of_a_rectangle_is_itself() {
        let r =
            largest_inscribed_rect(&[(0.0, 0.0), (10.0, 0.0), (10.0, 5.0), (0.0, 5.0)]).unwrap();
        assert!(
            r.iter()
                .zip([0.0, 0.0, 10.0, 5.0])
                .all(|(a, b)| (a - b).abs() < 1e-9)
        );
        // A diamond: the largest rectangle is half its area.
        let d =
            largest_inscribed_rect(&[(5.0, 0.0), (10.0, 5.0), (5.0, 10.0), (0.0, 5.0)]).unwrap();
        let area = (d[2] - d[0]) * (d[3] - d[1]);
        assert!((area - 25.0).abs() < 0.5, "{d:?}");
    }
}
