//! The facade's relief (`facade_render::relief`), the AO pass's height field: depths at the
//! leaves, edges within half a texel, open space outside and behind, degenerate scenes (no GPU).

use facade_core::Axis;
use facade_render::Scene;
use facade_render::relief::{MAX_SIDE, OPEN, Relief};

use crate::common;

/// The test wall (6.4 m x 4.8 m, 10 cm per pixel), its middle row cut into wall and two windows
/// recessed 0.4 m, and a ledge protruding 0.3 m along the top.
fn sample_scene() -> Scene {
    let mut doc = common::flat_doc();
    let root = doc.tree().root();
    let rows = doc.split(root, Axis::Y, &[4.0, 12.0, 36.0]).unwrap();
    let cols = doc
        .split(rows[2], Axis::X, &[8.0, 24.0, 40.0, 56.0])
        .unwrap();
    doc.set_depth(&[cols[1], cols[3]], -0.4).unwrap();
    doc.set_depth(&[rows[0]], 0.3).unwrap();
    Scene::from_facade(&doc)
}

#[test]
fn every_opaque_leaf_holds_its_depth_at_its_centre_and_nothing_is_solid_outside() {
    let scene = sample_scene();
    let r = Relief::new(&scene);
    assert!(r.width.max(r.height) <= MAX_SIDE && r.width > 1 && r.height > 1);
    let mut checked = 0;
    for l in &scene.leaves {
        let (a, b) = (l.leaf.min_m, l.leaf.max_m);
        if l.leaf.opacity < 1.0 || b.x - a.x < 2.0 * f64::from(r.texel_m) {
            continue;
        }
        let (cx, cy) = ((a.x + b.x) / 2.0, (a.y + b.y) / 2.0);
        assert_eq!(r.at(cx, cy), l.leaf.depth_m as f32, "{:?}", l.shape);
        checked += 1;
    }
    assert!(checked >= 6, "{checked}");
    assert!(scene.leaves.iter().any(|l| l.leaf.depth_m != 0.0));
    let (lo, hi) = scene.bounds_m;
    assert_eq!(r.at(lo.x - 0.01, lo.y + 0.5), OPEN);
    assert_eq!(r.at(hi.x + 0.01, lo.y + 0.5), OPEN);
    assert_eq!(r.at(lo.x + 0.5, hi.y + 0.01), OPEN);
    assert!(r.heights.iter().all(|h| h.is_finite()));
    assert_eq!(r.top_m, 0.3);
    // Behind the wall: solid down to the deepest recess's back, open beyond it.
    let mid = glam::DVec3::new((lo.x + hi.x) / 2.0, lo.y + 0.05, -0.2);
    assert_eq!(r.back_m, -0.4);
    assert!(r.solid(mid, 0.0));
    assert!(!r.solid(mid.with_z(-0.45), 0.0));
    assert!(
        r.solid(mid.with_z(-0.45), 0.5),
        "the AO's reach behind the back"
    );
    assert!(!r.solid(mid.with_z(0.01), 0.0));
}

#[test]
fn an_edge_is_placed_within_half_a_texel() {
    let scene = sample_scene();
    let r = Relief::new(&scene);
    let half = f64::from(r.texel_m) / 2.0 + 1e-6;
    for l in scene.leaves.iter().filter(|l| l.leaf.opacity >= 1.0) {
        let (a, b) = (l.leaf.min_m, l.leaf.max_m);
        if b.x - a.x < 4.0 * half || b.y - a.y < 4.0 * half {
            continue;
        }
        let cy = (a.y + b.y) / 2.0;
        let z = l.leaf.depth_m as f32;
        assert_eq!(r.at(a.x + half, cy), z);
        assert_eq!(r.at(b.x - half, cy), z);
    }
}

#[test]
fn an_empty_or_degenerate_scene_gives_one_open_texel() {
    let mut scene = sample_scene();
    scene.bounds_m = (glam::DVec3::ZERO, glam::DVec3::ZERO);
    let r = Relief::new(&scene);
    assert_eq!((r.width, r.height, r.heights.clone()), (1, 1, vec![OPEN]));
    scene.bounds_m = (glam::DVec3::splat(f64::NAN), glam::DVec3::ONE);
    assert_eq!(Relief::new(&scene).heights, vec![OPEN]);
}

/// The reach the AO pass reads once per pixel holds, for every point, at least the highest
/// front face within the radius of it (so a pixel it lets skip its rays has nothing to meet),
/// and inside the field nothing from farther than the radius and a few cells, so it is not the
/// scene's top everywhere: far from the ledge it is the wall's 0.
#[test]
fn the_reach_covers_everything_within_the_radius_and_no_more_than_a_few_cells() {
    let scene = sample_scene();
    let r = Relief::new(&scene);
    for radius in [0.2_f32, 0.5, 1.0] {
        let reach = r.reach(radius);
        let cell_m = r.texel_m * reach.cell_texels as f32;
        assert!(reach.width <= facade_render::relief::REACH_MAX_SIDE);
        let (w_m, h_m) = (r.width as f32 * r.texel_m, r.height as f32 * r.texel_m);
        let mut below_top = 0;
        let step = 0.21;
        // The brute force's pitch: the texel, or 2 cm (the scene's parts are tens of cm).
        let pitch = r.texel_m.max(0.02);
        let mut y = r.origin_m[1] - 0.5;
        while y < r.origin_m[1] + h_m + 0.5 {
            let mut x = r.origin_m[0] - 0.5;
            while x < r.origin_m[0] + w_m + 0.5 {
                let p = glam::Vec2::new(x, y);
                let held = r.reach_over(&reach, p, p);
                // What lies within the radius, and within a few cells more.
                let (mut within, mut near) = (OPEN, OPEN);
                let n = (radius / pitch).ceil() as i32 + 1;
                let far = radius + 2.5 * cell_m;
                let m = (far / pitch).ceil() as i32;
                for j in -m..=m {
                    for i in -m..=m {
                        let (dx, dy) = (i as f32 * pitch, j as f32 * pitch);
                        let z = r.at(f64::from(x + dx), f64::from(y + dy));
                        if i.abs() <= n && j.abs() <= n && dx.hypot(dy) <= radius {
                            within = within.max(z);
                        }
                        if dx.abs() <= far && dy.abs() <= far {
                            near = near.max(z);
                        }
                    }
                }
                assert!(
                    held >= within,
                    "radius {radius} at ({x}, {y}): {held} < {within}"
                );
                let inside = x >= r.origin_m[0] + far
                    && x <= r.origin_m[0] + w_m - far
                    && y >= r.origin_m[1] + far
                    && y <= r.origin_m[1] + h_m - far;
                // Beside the field the nearest cells stand in (conservative); inside, nothing
                // from farther than a few cells.
                if inside {
                    assert!(
                        held <= near,
                        "radius {radius} at ({x}, {y}): {held} > {near}"
                    );
                }
                below_top += usize::from(held < r.top_m);
                x += step;
            }
            y += step;
        }
        assert!(below_top > 100, "radius {radius}: {below_top}");
    }
}

/// The AO pass draws only the faces on which something can be occluded: it leaves out faces of
/// the wall away from the ground, the windows and the ledge, keeps every face of the recesses
/// and every side face, and on every face it leaves out no ray of the hemisphere meets anything within
/// the radius (the CPU reference, sampled over the face).
#[test]
fn the_ao_pass_leaves_out_only_faces_nothing_can_occlude() {
    use facade_render::ao_face_is_open as face_is_open;
    use facade_render::reference::ReferenceScene;
    let scene = sample_scene();
    let relief = Relief::new(&scene);
    let reference = ReferenceScene::new(&scene);
    let radius = 0.5_f32;
    let reach = relief.reach(radius);
    let (mut open, mut kept, mut blocked_seen) = (0, 0, false);
    for l in scene.leaves.iter().filter(|l| l.leaf.opacity >= 1.0) {
        for q in &l.quads {
            let corners = q.corners.map(|c| glam::Vec3::from(c.position_m));
            let lo = corners.into_iter().reduce(glam::Vec3::min).unwrap();
            let hi = corners.into_iter().reduce(glam::Vec3::max).unwrap();
            let n = glam::Vec3::from(q.corners[0].normal);
            let is_open = face_is_open(&relief, &reach, true, radius, (lo, hi), n);
            if l.leaf.depth_m < 0.0 || n.z < 0.999 {
                assert!(
                    !is_open,
                    "{:?}: a face of a recess or a side face is left out",
                    l.shape
                );
            }
            // Points over the face, a millimetre off it, and a fan of directions.
            let mut any_blocked = false;
            for (a, b) in (0..5).flat_map(|a| (0..5).map(move |b| (a, b))) {
                let t = glam::Vec3::new(a as f32 / 4.0, b as f32 / 4.0, 0.5);
                let p = (lo + (hi - lo) * t + n * 1e-3).as_dvec3();
                let nd = n.as_dvec3();
                let helper = if nd.x.abs() < 0.9 {
                    glam::DVec3::X
                } else {
                    glam::DVec3::Y
                };
                let (u, v) = (
                    nd.cross(helper).normalize(),
                    nd.cross(nd.cross(helper).normalize()),
                );
                for k in 0..48 {
                    let (phi, cos_t) = (k as f64 * 2.39996, 0.02 + 0.96 * (k % 12) as f64 / 11.0);
                    let sin_t = (1.0 - cos_t * cos_t).sqrt();
                    let d = nd * cos_t + (u * phi.cos() + v * phi.sin()) * sin_t;
                    if reference.blocked(p, d, f64::from(radius), true) {
                        any_blocked = true;
                    }
                }
            }
            if is_open {
                assert!(
                    !any_blocked,
                    "{:?}: a ray from a face left out meets something",
                    l.shape
                );
                open += 1;
            } else {
                kept += 1;
                blocked_seen |= any_blocked;
            }
        }
    }
    assert!(
        open >= 2 && kept >= 8 && blocked_seen,
        "open {open}, kept {kept}"
    );
}
