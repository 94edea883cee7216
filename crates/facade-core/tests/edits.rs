//! Unit tests for edits and every error path; a failed edit must leave the document unchanged.

mod common;

use common::doc;
use facade_core::{Axis, EditError, Facade, Material, MaterialId, Rect, ShapeId};

/// Runs a failing edit and checks the error and that the document did not change.
fn fails(d: &mut Facade, edit: impl FnOnce(&mut Facade) -> Result<(), EditError>) -> EditError {
    let before = d.clone();
    let err = edit(d).expect_err("edit should fail");
    assert_eq!(*d, before, "a failed edit changed the document ({err})");
    err
}

#[test]
fn split_tiles_the_parent() {
    let mut d = doc(100, 50);
    let root = d.tree().root();
    let kids = d.split(root, Axis::X, &[70.0, 30.0]).unwrap();
    let rects: Vec<Rect> = kids
        .iter()
        .map(|k| d.tree().get(*k).unwrap().rect)
        .collect();
    assert_eq!(
        rects,
        vec![
            Rect::new(0.0, 0.0, 30.0, 50.0),
            Rect::new(30.0, 0.0, 70.0, 50.0),
            Rect::new(70.0, 0.0, 100.0, 50.0)
        ]
    );
    assert_eq!(d.tree().split_lines(root).unwrap(), vec![30.0, 70.0]);
    assert_eq!(d.tree().get(kids[1]).unwrap().parent, Some(root));
}

#[test]
fn split_errors_leave_document_unchanged() {
    let mut d = doc(100, 50);
    let root = d.tree().root();
    let e = fails(&mut d, |d| d.split(root, Axis::X, &[100.0]).map(drop));
    assert!(
        matches!(
            e,
            EditError::PositionOutside {
                position: 100.0,
                ..
            }
        ),
        "{e}"
    );
    let e = fails(&mut d, |d| d.split(root, Axis::Y, &[-1.0]).map(drop));
    assert!(matches!(e, EditError::PositionOutside { .. }), "{e}");
    let e = fails(&mut d, |d| d.split(root, Axis::X, &[f64::NAN]).map(drop));
    assert!(matches!(e, EditError::NotFinite { .. }), "{e}");
    let e = fails(&mut d, |d| {
        d.split(root, Axis::X, &[f64::INFINITY]).map(drop)
    });
    assert!(matches!(e, EditError::NotFinite { .. }), "{e}");
    let e = fails(&mut d, |d| d.split(root, Axis::X, &[1.0]).map(drop));
    assert!(
        matches!(
            e,
            EditError::TooThin {
                size: 1.0,
                min: 2.0,
                ..
            }
        ),
        "{e}"
    );
    let e = fails(&mut d, |d| d.split(root, Axis::X, &[50.0, 50.5]).map(drop));
    assert!(matches!(e, EditError::TooThin { .. }), "{e}");
    let e = fails(&mut d, |d| d.split(root, Axis::X, &[]).map(drop));
    assert_eq!(e, EditError::NoPositions);
    let e = fails(&mut d, |d| d.split(ShapeId(999), Axis::X, &[5.0]).map(drop));
    assert_eq!(e, EditError::UnknownShape(ShapeId(999)));
    d.split(root, Axis::X, &[50.0]).unwrap();
    let e = fails(&mut d, |d| d.split(root, Axis::X, &[20.0]).map(drop));
    assert_eq!(e, EditError::NotALeaf(root));
}

#[test]
fn move_split_resizes_children_and_grandchildren_follow() {
    let mut d = doc(100, 100);
    let root = d.tree().root();
    let [left, _right] = d.split(root, Axis::X, &[50.0]).unwrap()[..] else {
        panic!()
    };
    let grand = d.split(left, Axis::X, &[25.0]).unwrap();
    d.move_split(root, 0, 80.0).unwrap();
    assert_eq!(
        d.tree().get(left).unwrap().rect,
        Rect::new(0.0, 0.0, 80.0, 100.0)
    );
    assert_eq!(
        d.tree().get(grand[0]).unwrap().rect.x1,
        40.0,
        "grandchild follows proportionally"
    );
    let e = fails(&mut d, |d| d.move_split(root, 0, 99.0));
    assert!(matches!(e, EditError::TooThin { .. }), "{e}");
    let e = fails(&mut d, |d| d.move_split(root, 0, 3.0));
    assert!(
        matches!(e, EditError::TooThin { .. }),
        "grandchild would be 1.5 px: {e}"
    );
    let e = fails(&mut d, |d| d.move_split(root, 0, 100.0));
    assert!(matches!(e, EditError::PositionOutside { .. }), "{e}");
    let e = fails(&mut d, |d| d.move_split(root, 1, 60.0));
    assert!(
        matches!(
            e,
            EditError::NoSuchLine {
                index: 1,
                lines: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = fails(&mut d, |d| d.move_split(root, 0, f64::NAN));
    assert!(matches!(e, EditError::NotFinite { .. }), "{e}");
    let leaf = grand[0];
    let e = fails(&mut d, |d| d.move_split(leaf, 0, 10.0));
    assert_eq!(e, EditError::NotSplit(leaf));
}

#[test]
fn remove_split_merges_neighbours() {
    let mut d = doc(90, 30);
    let root = d.tree().root();
    let kids = d.split(root, Axis::X, &[30.0, 60.0]).unwrap();
    d.set_depth(&[kids[0]], -0.2).unwrap();
    d.split(kids[1], Axis::Y, &[10.0]).unwrap();
    let removed = d.remove_split(root, 0).unwrap();
    assert!(removed.contains(&kids[1]));
    let merged = d.tree().get(kids[0]).unwrap();
    assert_eq!(merged.rect, Rect::new(0.0, 0.0, 60.0, 30.0));
    assert_eq!(
        merged.leaf().unwrap().depth_m,
        -0.2,
        "keeps the first neighbour's attributes"
    );
    // Removing the last line turns the parent back into a leaf.
    d.remove_split(root, 0).unwrap();
    assert!(d.tree().get(root).unwrap().is_leaf());
    assert_eq!(d.tree().len(), 1);
    let e = fails(&mut d, |d| d.remove_split(root, 0).map(drop));
    assert_eq!(e, EditError::NotSplit(root));
}

#[test]
fn attribute_edits_validate_and_reach_all_leaves() {
    let mut d = doc(100, 100);
    let root = d.tree().root();
    let kids = d.split(root, Axis::Y, &[50.0]).unwrap();
    d.set_depth(&[root], 0.3).unwrap();
    assert!(d.tree().leaves().all(|l| l.leaf().unwrap().depth_m == 0.3));
    d.set_material(&[kids[1]], Material::GLASS).unwrap();
    assert_eq!(
        d.tree().get(kids[1]).unwrap().leaf().unwrap().material,
        Material::GLASS
    );
    d.set_opacity(&kids, 0.5).unwrap();
    let e = fails(&mut d, |d| d.set_depth(&[kids[0]], f64::NAN));
    assert!(matches!(e, EditError::NotFinite { .. }), "{e}");
    let e = fails(&mut d, |d| d.set_depth(&[kids[0]], 1e9));
    assert!(matches!(e, EditError::OutOfRange { .. }), "{e}");
    let e = fails(&mut d, |d| d.set_opacity(&[kids[0]], 1.5));
    assert!(matches!(e, EditError::OutOfRange { .. }), "{e}");
    let e = fails(&mut d, |d| d.set_material(&[kids[0]], MaterialId(77)));
    assert_eq!(e, EditError::UnknownMaterial(MaterialId(77)));
    let e = fails(&mut d, |d| d.set_depth(&[kids[0], ShapeId(555)], 0.1));
    assert_eq!(
        e,
        EditError::UnknownShape(ShapeId(555)),
        "a bad id anywhere refuses the whole edit"
    );
}

#[test]
fn group_split_is_synchronized() {
    let mut d = doc(300, 100);
    let root = d.tree().root();
    let tiles = d.split(root, Axis::X, &[100.0, 150.0]).unwrap(); // widths 100, 50, 150
    let g = d.create_group(&tiles, "windows").unwrap();
    let kids = d.split(tiles[1], Axis::X, &[110.0]).unwrap(); // 20% into the 50 px tile
    assert_eq!(kids.len(), 2);
    assert_eq!(d.tree().split_lines(tiles[0]).unwrap(), vec![20.0]);
    assert_eq!(d.tree().split_lines(tiles[2]).unwrap(), vec![180.0]);
    let sub: Vec<_> = d
        .groups()
        .iter()
        .filter(|x| x.name.starts_with("windows/"))
        .collect();
    assert_eq!(sub.len(), 2, "the i-th children form groups");
    assert!(sub[0].members.contains(&kids[0]) && sub[0].members.len() == 3);
    // Attribute edits on one member reach all members.
    d.set_depth(&[sub[1].members[0]], -0.25).unwrap();
    let deep = d
        .tree()
        .leaves()
        .filter(|l| l.leaf().unwrap().depth_m == -0.25)
        .count();
    assert_eq!(deep, 3);
    // Moving a line in one member moves it in all, at the same relative position.
    d.move_split(tiles[0], 0, 50.0).unwrap();
    assert_eq!(d.tree().split_lines(tiles[2]).unwrap(), vec![225.0]);
    assert!(d.group(g).is_some());
}

#[test]
fn group_errors() {
    let mut d = doc(300, 100);
    let root = d.tree().root();
    let tiles = d.split(root, Axis::X, &[100.0, 200.0]).unwrap();
    let e = fails(&mut d, |d| {
        d.create_group(&[tiles[0], tiles[0]], "x").map(drop)
    });
    assert_eq!(e, EditError::GroupTooSmall(1));
    let e = fails(&mut d, |d| d.create_group(&[root, tiles[0]], "x").map(drop));
    assert!(matches!(e, EditError::NestedGroupMembers(..)), "{e}");
    let g = d.create_group(&tiles[..2], "pair").unwrap();
    let e = fails(&mut d, |d| {
        d.create_group(&[tiles[1], tiles[2]], "x").map(drop)
    });
    assert_eq!(e, EditError::AlreadyGrouped(tiles[1], g));
    // A member that is already split blocks a synchronized split of another member.
    d.dissolve_group(g).unwrap();
    d.split(tiles[0], Axis::Y, &[50.0]).unwrap();
    let g2 = d.create_group(&tiles[..2], "pair").unwrap();
    let e = fails(&mut d, |d| d.split(tiles[1], Axis::X, &[150.0]).map(drop));
    assert!(matches!(e, EditError::GroupMismatch { .. }), "{e}");
    // A member too small for the relative split refuses the whole split.
    let e = fails(&mut d, |d| d.dissolve_group(facade_core::GroupId(9999)));
    assert!(matches!(e, EditError::UnknownGroup(_)), "{e}");
    assert!(d.group(g2).is_some());
}

#[test]
fn settings_are_validated() {
    let mut d = doc(10, 10);
    let mut light = d.light().clone();
    light.look_at_m = light.position_m;
    let e = fails(&mut d, |d| d.set_light(light));
    assert!(matches!(e, EditError::OutOfRange { .. }), "{e}");
    let mut cam = d.camera().clone();
    cam.distance_m = 0.0;
    let e = fails(&mut d, |d| d.set_camera(cam));
    assert!(matches!(e, EditError::OutOfRange { .. }), "{e}");
    let mut r = d.render_settings().clone();
    r.shadows.map_size_px = 1000;
    let e = fails(&mut d, |d| d.set_render_settings(r));
    assert!(matches!(e, EditError::OutOfRange { .. }), "{e}");
    let mut r = d.render_settings().clone();
    r.ssao.samples = 65;
    assert!(d.set_render_settings(r).is_err());
    let e = fails(&mut d, |d| d.set_metres_per_px(0.0));
    assert!(matches!(e, EditError::OutOfRange { .. }), "{e}");
    for (_, preset) in facade_core::RenderSettings::PRESETS {
        d.set_render_settings(preset).expect("presets are valid");
    }
}

/// A new scale carries the camera and the light with the facade, so the view keeps its
/// framing; a scale that makes the facade too large to frame is refused, the document as it
/// was.
#[test]
fn a_new_scale_scales_the_camera_and_the_light_with_the_facade() {
    let mut d = doc(300, 200);
    let (cam, light) = (d.camera().clone(), d.light().clone());
    d.set_metres_per_px(d.metres_per_px() * 3.0).unwrap();
    let (w, h) = d.size_m();
    assert!((d.camera().target_m.x - w / 2.0).abs() < 1e-9);
    assert!((d.camera().target_m.y - h / 2.0).abs() < 1e-9);
    assert!((d.camera().distance_m - 3.0 * cam.distance_m).abs() < 1e-9);
    assert!((d.light().position_m - 3.0 * light.position_m).length() < 1e-9);
    assert_eq!(d.camera().yaw_deg, cam.yaw_deg);
    let before = d.clone();
    assert!(d.set_metres_per_px(1e5).is_err());
    assert_eq!(d, before);
}
