//! Ray picking, including rays parallel to faces and zero-thickness boxes.

mod common;

use common::doc;
use facade_core::{Axis, Ray, ray_box};
use glam::DVec3;

#[test]
fn picks_the_nearest_leaf() {
    // 200 x 100 px at 1 cm/px: a 2 m x 1 m wall; right half protrudes 0.5 m.
    let mut d = doc(200, 100);
    let root = d.tree().root();
    let kids = d.split(root, Axis::X, &[100.0]).unwrap();
    d.set_depth(&[kids[1]], 0.5).unwrap();
    let ray = Ray {
        origin_m: DVec3::new(1.5, 0.5, 10.0),
        dir: DVec3::new(0.0, 0.0, -1.0),
    };
    let hit = d.pick(&ray).expect("hits the protruding half");
    assert_eq!(hit.shape, kids[1]);
    assert!(
        (hit.t - 9.5).abs() < 1e-12 && (hit.point_m.z - 0.5).abs() < 1e-12,
        "{hit:?}"
    );
    // The left half has depth 0: a zero-thickness box, hit at the wall plane.
    let ray = Ray {
        origin_m: DVec3::new(0.5, 0.5, 10.0),
        dir: DVec3::new(0.0, 0.0, -2.0),
    };
    let hit = d.pick(&ray).expect("hits the flat half");
    assert_eq!(hit.shape, kids[0]);
    assert!((hit.t - 5.0).abs() < 1e-12, "t is in units of dir: {hit:?}");
    // Missing entirely, or pointing away.
    assert!(
        d.pick(&Ray {
            origin_m: DVec3::new(5.0, 0.5, 10.0),
            dir: DVec3::NEG_Z
        })
        .is_none()
    );
    assert!(
        d.pick(&Ray {
            origin_m: DVec3::new(0.5, 0.5, 10.0),
            dir: DVec3::Z
        })
        .is_none()
    );
}

#[test]
fn rays_parallel_to_faces() {
    let (min, max) = (DVec3::new(0.0, 0.0, -1.0), DVec3::new(1.0, 1.0, 0.0));
    // Along x, inside the y and z slabs: hits at the x = 0 face.
    let r = Ray {
        origin_m: DVec3::new(-3.0, 0.5, -0.5),
        dir: DVec3::X,
    };
    assert_eq!(ray_box(&r, min, max), Some(3.0));
    // Along x but outside the z slab: misses, no NaN from 0 * inf.
    let r = Ray {
        origin_m: DVec3::new(-3.0, 0.5, 0.5),
        dir: DVec3::X,
    };
    assert_eq!(ray_box(&r, min, max), None);
    // Exactly on a face plane, grazing along it: counts as a hit (closed box).
    let r = Ray {
        origin_m: DVec3::new(-3.0, 1.0, 0.0),
        dir: DVec3::X,
    };
    assert_eq!(ray_box(&r, min, max), Some(3.0));
    // Origin inside the box: t = 0.
    let r = Ray {
        origin_m: DVec3::new(0.5, 0.5, -0.5),
        dir: DVec3::new(0.3, -0.2, 0.0),
    };
    assert_eq!(ray_box(&r, min, max), Some(0.0));
    // Zero-thickness box, ray in its plane.
    let flat = (DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 1.0, 0.0));
    let r = Ray {
        origin_m: DVec3::new(0.5, -1.0, 0.0),
        dir: DVec3::Y,
    };
    assert_eq!(ray_box(&r, flat.0, flat.1), Some(1.0));
    let r = Ray {
        origin_m: DVec3::new(0.5, -1.0, 1e-9),
        dir: DVec3::Y,
    };
    assert_eq!(ray_box(&r, flat.0, flat.1), None);
}

#[test]
fn degenerate_rays_hit_nothing() {
    let d = doc(100, 100);
    for dir in [
        DVec3::ZERO,
        DVec3::new(f64::NAN, 0.0, -1.0),
        DVec3::new(0.0, 0.0, f64::NEG_INFINITY),
    ] {
        assert!(
            d.pick(&Ray {
                origin_m: DVec3::new(0.5, 0.5, 5.0),
                dir
            })
            .is_none(),
            "{dir:?}"
        );
    }
    assert!(
        d.pick(&Ray {
            origin_m: DVec3::splat(f64::NAN),
            dir: DVec3::NEG_Z
        })
        .is_none()
    );
}

#[test]
fn every_leaf_is_pickable_through_its_centre() {
    let mut d = doc(300, 200);
    let root = d.tree().root();
    let floors = d.split(root, Axis::Y, &[50.0, 120.0]).unwrap();
    for (i, f) in floors.iter().enumerate() {
        let kids = d.split(*f, Axis::X, &[60.0, 200.0]).unwrap();
        d.set_depth(&[kids[1]], -0.1 * (i as f64 + 1.0)).unwrap();
    }
    for b in d.leaf_boxes() {
        let c = (b.min_m + b.max_m) / 2.0;
        let ray = Ray {
            origin_m: DVec3::new(c.x, c.y, 50.0),
            dir: DVec3::new(0.0, 0.0, -1.0),
        };
        assert_eq!(d.pick(&ray).map(|h| h.shape), Some(b.shape));
        let p = c.truncate();
        let leaf = d
            .tree()
            .leaf_at((p.x / 0.01).floor(), 200.0 - (p.y / 0.01).floor() - 1.0);
        assert_eq!(leaf, Some(b.shape), "leaf_at agrees with the box");
    }
}
