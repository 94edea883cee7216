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
