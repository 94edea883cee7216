//! A CPU reference for the lighting passes, ray traced against the same quads the GPU draws:
//! hard shadows (one ray per pixel toward the light from the G-buffer position) and
//! bounded-radius ambient occlusion (cosine-weighted hemisphere rays of the SSAO radius), with
//! the error measures the accuracy bench reports.
//!
//! Casters are the opaque leaves' quads (the GPU's shadow map draws those); the ground occludes
//! AO but casts no shadow (as on the GPU). The positions come from a frame's data layers (view
//! depth and normal), so the reference sees the same camera and resolution. Brute force over the
//! quads, split over threads by rows: fine for test scenes and a few hundred leaves at small sizes.

use glam::{DMat4, DVec3};

use crate::camera::ViewProjection;
use crate::{Layers, Scene};

/// An axis-aligned rectangle: corner, two edges.
#[derive(Clone, Copy, Debug)]
struct Rect {
    origin: DVec3,
    edge_u: DVec3,
    edge_v: DVec3,
    normal: DVec3,
}

impl Rect {
    fn from_corners(c: [DVec3; 4]) -> Self {
        let (edge_u, edge_v) = (c[1] - c[0], c[3] - c[0]);
        Self {
            origin: c[0],
            edge_u,
            edge_v,
            normal: edge_u.cross(edge_v).normalize_or_zero(),
        }
    }

    /// Distance along the unit `dir` to the rectangle, either side, if in `0..max_t`.
    fn hit(&self, origin: DVec3, dir: DVec3, max_t: f64) -> bool {
        let denom = self.normal.dot(dir);
        if denom.abs() < 1e-12 {
            return false;
        }
        let t = self.normal.dot(self.origin - origin) / denom;
        if !(t > 0.0 && t < max_t) {
            return false;
        }
        let rel = origin + dir * t - self.origin;
        let u = rel.dot(self.edge_u) / self.edge_u.length_squared();
        let v = rel.dot(self.edge_v) / self.edge_v.length_squared();
        (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)
    }
}

/// Whether the segment `origin + dir * (0..max_t)` meets the box `lo..hi` (slab test).
fn meets_box(lo: DVec3, hi: DVec3, origin: DVec3, dir: DVec3, max_t: f64) -> bool {
    let inv = dir.recip();
    let (a, b) = ((lo - origin) * inv, (hi - origin) * inv);
    let (near, far) = (a.min(b), a.max(b));
    // NaN (0 * inf on a slab edge) counts as a hit: the quads decide.
    let t0 = near.max_element().max(0.0);
    let t1 = far.min_element().min(max_t);
    t0.is_nan() || t1.is_nan() || t0 <= t1
}

/// The occluders of a scene: each opaque leaf's quads with their bounding box.
#[derive(Clone, Debug)]
pub struct ReferenceScene {
    leaves: Vec<(DVec3, DVec3, Vec<Rect>)>,
    ground: Option<Rect>,
}

impl ReferenceScene {
    pub fn new(scene: &Scene) -> Self {
        let rect = |q: &crate::Quad| {
            Rect::from_corners(q.corners.map(|v| glam::Vec3::from(v.position_m).as_dvec3()))
        };
        let leaves = scene
            .leaves
            .iter()
            .filter(|l| l.leaf.opacity >= 1.0 && !l.quads.is_empty())
            .map(|l| {
                let rects: Vec<Rect> = l.quads.iter().map(rect).collect();
                let points = rects
                    .iter()
                    .flat_map(|r| [r.origin, r.origin + r.edge_u + r.edge_v]);
                let (lo, hi) = points.fold(
                    (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
                    |(lo, hi), p| (lo.min(p), hi.max(p)),
                );
                let pad = DVec3::splat(1e-6 * (1.0 + hi.abs().max_element()));
                (lo - pad, hi + pad, rects)
            })
            .collect();
        Self {
            leaves,
            ground: scene.ground.as_ref().map(rect),
        }
    }

    /// Whether the ray from `origin` along the unit `dir` meets a leaf (or, `with_ground`, the
    /// ground) within `max_t` metres.
    pub fn blocked(&self, origin: DVec3, dir: DVec3, max_t: f64, with_ground: bool) -> bool {
        (with_ground && self.ground.is_some_and(|g| g.hit(origin, dir, max_t)))
            || self.leaves.iter().any(|(lo, hi, rects)| {
                meets_box(*lo, *hi, origin, dir, max_t)
                    && rects.iter().any(|r| r.hit(origin, dir, max_t))
            })
    }
}

/// Reference values per pixel, row-major; NaN where nothing was drawn.
#[derive(Clone, Debug)]
pub struct ReferenceImages {
    /// 1 lit, 0 in shadow (0 too where the surface faces away from the light).
    pub shadow: Vec<f32>,
    /// Unoccluded share of cosine-weighted rays within the radius, raised to `strength`.
    pub ao: Vec<f32>,
}

/// What [`trace`] computes.
#[derive(Clone, Copy, Debug)]
pub struct TraceOptions {
    /// Unit direction the light travels in.
    pub light_dir: DVec3,
    pub radius_m: f64,
    pub strength: f64,
    /// AO rays per pixel: the largest square number of them stratified (jittered on a grid over
    /// the unit square before the cosine mapping), the rest plain random.
    pub ao_rays: u32,
    /// Seed of the per-pixel random numbers; two traces with different seeds have independent
    /// noise (their difference measures the reference's own error).
    pub seed: u64,
}

/// World position and normal of each drawn pixel of `layers` seen through `view`.
fn surface(view: &ViewProjection, layers: &Layers, index: usize) -> Option<(DVec3, DVec3)> {
    let [nx, ny, nz, depth_m] = layers.normal_depth[index].map(f64::from);
    if depth_m <= 0.0 {
        return None;
    }
    let (w, h) = (f64::from(layers.width_px), f64::from(layers.height_px));
    let (x, y) = (
        (index as u32 % layers.width_px) as f64,
        (index as u32 / layers.width_px) as f64,
    );
    let ndc_x = (x + 0.5) / w * 2.0 - 1.0;
    let ndc_y = 1.0 - (y + 0.5) / h * 2.0;
    let p = &view.clip_from_view;
    let p_view = DVec3::new(
        ndc_x * depth_m / p.x_axis.x,
        ndc_y * depth_m / p.y_axis.y,
        -depth_m,
    );
    let world: &DMat4 = &view.world_from_view;
    let n = world
        .transform_vector3(DVec3::new(nx, ny, nz))
        .normalize_or_zero();
    Some((world.transform_point3(p_view), n))
}

/// Cosine-weighted direction around `n` from two uniform numbers.
fn cosine_dir(n: DVec3, u1: f64, u2: f64) -> DVec3 {
    let (t, b) = n.any_orthonormal_pair();
    let (r, phi) = (u1.sqrt(), std::f64::consts::TAU * u2);
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u1).max(0.0).sqrt()).normalize()
}

/// Traces the reference of a frame, on all cores.
pub fn trace(
    scene: &ReferenceScene,
    view: &ViewProjection,
    layers: &Layers,
    options: &TraceOptions,
) -> ReferenceImages {
    trace_with_progress(scene, view, layers, options, &mut |_, _| {})
}

/// [`trace`], calling `progress(rows done, rows)` from the calling thread about ten times a
/// second while the worker threads take rows one at a time.
pub fn trace_with_progress(
    scene: &ReferenceScene,
    view: &ViewProjection,
    layers: &Layers,
    options: &TraceOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> ReferenceImages {
    let n = layers.normal_depth.len();
    let w = (layers.width_px as usize).max(1);
    let mut shadow = vec![f32::NAN; n];
    let mut ao = vec![f32::NAN; n];
    let rows_total = n.div_ceil(w);
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
    let rows = std::sync::Mutex::new(shadow.chunks_mut(w).zip(ao.chunks_mut(w)).enumerate());
    let done = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads.min(rows_total))
            .map(|_| {
                s.spawn(|| {
                    // The lock is held only while taking a row. A poisoned lock means another
                    // worker panicked; the scope re-raises that panic.
                    let next_row = || rows.lock().ok().and_then(|mut r| r.next());
                    while let Some((y, (sh, a))) = next_row() {
                        for (x, (sh, a)) in sh.iter_mut().zip(a.iter_mut()).enumerate() {
                            if let Some((lit, open)) =
                                trace_pixel(scene, view, layers, options, y * w + x)
                            {
                                (*sh, *a) = (lit, open);
                            }
                        }
                        done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    }
                })
            })
            .collect();
        while !workers.iter().all(|t| t.is_finished()) {
            progress(done.load(std::sync::atomic::Ordering::Relaxed), rows_total);
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
    });
    progress(rows_total, rows_total);
    ReferenceImages { shadow, ao }
}

fn trace_pixel(
    scene: &ReferenceScene,
    view: &ViewProjection,
    layers: &Layers,
    o: &TraceOptions,
    index: usize,
) -> Option<(f32, f32)> {
    let (p, n) = surface(view, layers, index)?;
    let eps = 1e-4 * (1.0 + p.abs().max_element()) + 1e-4 * o.radius_m;
    let start = p + n * eps;
    let to_light = -o.light_dir;
    let lit = n.dot(to_light) > 0.0 && !scene.blocked(start, to_light, f64::INFINITY, false);
    let mut state =
        ((index as u64) ^ o.seed.rotate_left(32)).wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let rays = o.ao_rays.max(1);
    let side = f64::from(rays).sqrt().floor() as u32;
    let open = (0..rays)
        .filter(|&i| {
            let (u1, u2) = if i < side * side {
                let (cell_x, cell_y) = (f64::from(i % side), f64::from(i / side));
                let side = f64::from(side);
                ((cell_x + next()) / side, (cell_y + next()) / side)
            } else {
                (next(), next())
            };
            !scene.blocked(start, cosine_dir(n, u1, u2), o.radius_m, true)
        })
        .count();
    let ao = (open as f64 / f64::from(rays)).powf(o.strength);
    Some((if lit { 1.0 } else { 0.0 }, ao as f32))
}

/// AO error over pixels where both have a value: (RMSE, 95th percentile of absolute error).
pub fn ao_error(gpu: &[f32], reference: &[f32]) -> (f64, f64) {
    let mut errors: Vec<f64> = gpu
        .iter()
        .zip(reference)
        .filter(|(g, r)| g.is_finite() && r.is_finite())
        .map(|(g, r)| f64::from((g - r).abs()))
        .collect();
    if errors.is_empty() {
        return (0.0, 0.0);
    }
    errors.sort_by(f64::total_cmp);
    let rmse = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    let p95 = errors[((errors.len() - 1) as f64 * 0.95).round() as usize];
    (rmse, p95)
}

/// Reference AO below this counts a pixel as occluded.
pub const OCCLUDED_BELOW: f32 = 0.98;

/// AO measured where it matters: over the pixels the reference has occluded.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OccludedAo {
    /// RMSE over the occluded pixels, 0..=1.
    pub rmse: f64,
    /// Mean of GPU minus reference over them: positive when the GPU occludes too little.
    pub bias: f64,
    /// Share of the occlusion recovered, `sum(1 - gpu) / sum(1 - reference)` over them (1 is
    /// all of it; above 1 too much).
    pub recovered: f64,
    /// How many pixels the reference has occluded.
    pub pixels: usize,
}

/// [`OccludedAo`] of `gpu` against `reference` (pixels where either is not finite are left out;
/// all zero when no pixel is occluded).
pub fn occluded_ao(gpu: &[f32], reference: &[f32]) -> OccludedAo {
    let (mut sq, mut sum, mut open_gpu, mut open_ref, mut n) = (0.0, 0.0, 0.0, 0.0, 0usize);
    for (&g, &r) in gpu.iter().zip(reference) {
        if !(g.is_finite() && r.is_finite()) || r >= OCCLUDED_BELOW {
            continue;
        }
        let (g, r) = (f64::from(g.clamp(0.0, 1.0)), f64::from(r));
        sq += (g - r) * (g - r);
        sum += g - r;
        open_gpu += 1.0 - g;
        open_ref += 1.0 - r;
        n += 1;
    }
    if n == 0 {
        return OccludedAo::default();
    }
    OccludedAo {
        rmse: (sq / n as f64).sqrt(),
        bias: sum / n as f64,
        recovered: if open_ref > 0.0 {
            open_gpu / open_ref
        } else {
            1.0
        },
        pixels: n,
    }
}

/// The shadowed pixels (factor below 0.5) of the GPU against the reference's, every receiving
/// pixel compared, edges included.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShadowOverlap {
    /// Of the pixels the GPU shadows, the share the reference shadows too.
    pub precision: f64,
    /// Of the pixels the reference shadows, the share the GPU shadows too.
    pub recall: f64,
    /// Intersection over union of the two shadowed sets.
    pub iou: f64,
    /// How many pixels the reference has in shadow.
    pub shadowed: usize,
}

/// [`ShadowOverlap`] of `gpu` against `reference` (1 for each measure when neither shadows
/// anything).
pub fn shadow_overlap(gpu: &[f32], reference: &[f32]) -> ShadowOverlap {
    let (mut both, mut only_gpu, mut only_ref) = (0usize, 0usize, 0usize);
    for (&g, &r) in gpu.iter().zip(reference) {
        if !(g.is_finite() && r.is_finite()) {
            continue;
        }
        match (g < 0.5, r < 0.5) {
            (true, true) => both += 1,
            (true, false) => only_gpu += 1,
            (false, true) => only_ref += 1,
            (false, false) => {}
        }
    }
    let ratio = |a: usize, b: usize| if b == 0 { 1.0 } else { a as f64 / b as f64 };
    ShadowOverlap {
        precision: ratio(both, both + only_gpu),
        recall: ratio(both, both + only_ref),
        iou: ratio(both, both + only_gpu + only_ref),
        shadowed: both + only_ref,
    }
}

/// Share of receiving pixels whose GPU shadow factor (0..1) is on the other side of 0.5 from
/// the reference, leaving out pixels within `band_px` (per pixel) of a reference shadow edge;
/// with the number of pixels compared and how many of them the reference has in shadow.
pub fn shadow_mismatch(
    gpu: &[f32],
    reference: &[f32],
    width_px: u32,
    band_px: &[u32],
) -> (f64, usize, usize) {
    let w = width_px as usize;
    let h = reference.len() / w.max(1);
    let (mut counted, mut wrong, mut dark) = (0usize, 0usize, 0usize);
    for (i, (&g, &r)) in gpu.iter().zip(reference).enumerate() {
        if !(g.is_finite() && r.is_finite()) {
            continue;
        }
        let (x, y, b) = (i % w, i / w, band_px[i] as usize);
        let near_edge = (y.saturating_sub(b)..(y + b + 1).min(h)).any(|yy| {
            (x.saturating_sub(b)..(x + b + 1).min(w))
                .any(|xx| reference[yy * w + xx].is_finite() && reference[yy * w + xx] != r)
        });
        if near_edge {
            continue;
        }
        counted += 1;
        dark += usize::from(r < 0.5);
        wrong += usize::from((g >= 0.5) != (r >= 0.5));
    }
    let share = if counted == 0 {
        0.0
    } else {
        wrong as f64 / counted as f64
    };
    (share, counted, dark)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn occluded_ao_measures_only_the_occluded_pixels_and_what_is_recovered() {
        // Two open pixels (ignored), two occluded ones where the GPU recovers half the occlusion.
        let reference = [1.0, 0.99, 0.6, 0.8, f32::NAN];
        let gpu = [0.5, 0.5, 0.8, 0.9, 0.0];
        let o = occluded_ao(&gpu, &reference);
        assert_eq!(o.pixels, 2);
        assert!((o.bias - 0.15).abs() < 1e-6, "{o:?}");
        assert!(
            (o.rmse - ((0.04 + 0.01) / 2.0f64).sqrt()).abs() < 1e-6,
            "{o:?}"
        );
        assert!((o.recovered - 0.3 / 0.6).abs() < 1e-6, "{o:?}");
        assert_eq!(occluded_ao(&[1.0], &[1.0]), OccludedAo::default());
    }

    #[test]
    fn shadow_overlap_counts_every_pixel_edges_included() {
        // Reference shadows 4 pixels; the GPU gets 3 of them and one more.
        let reference = [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, f32::NAN];
        let gpu = [0.0, 0.2, 0.4, 0.7, 0.1, 1.0, 1.0, 0.0];
        let s = shadow_overlap(&gpu, &reference);
        assert_eq!(s.shadowed, 4);
        assert!((s.precision - 0.75).abs() < 1e-12);
        assert!((s.recall - 0.75).abs() < 1e-12);
        assert!((s.iou - 3.0 / 5.0).abs() < 1e-12);
        let none = shadow_overlap(&[1.0], &[1.0]);
        assert_eq!((none.precision, none.recall, none.iou), (1.0, 1.0, 1.0));
    }
}
