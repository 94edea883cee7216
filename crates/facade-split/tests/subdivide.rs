//! Automatic subdivision into a facade-core tree, and group proposals.

use facade_core::{Axis, PhotoRef};
use facade_split::subdivide::spaced;
use facade_split::synth::{SynthSpec, generate};
use facade_split::{SubdivideOptions, subdivide};

fn photo(w: u32, h: u32) -> PhotoRef {
    PhotoRef {
        path: "synthetic.png".into(),
        width_px: w,
        height_px: h,
        content_hash: facade_core::content_hash_of(b"synthetic"),
    }
}

#[test]
fn subdivides_floors_then_tiles_and_groups_similar_windows() {
    let spec = SynthSpec {
        width_px: 400,
        height_px: 320,
        floors: 3,
        columns: 4,
        ..Default::default()
    };
    let f = generate(&spec);
    let luma = f.luma();
    let doc = subdivide(
        luma.view(),
        photo(400, 320),
        0.01,
        &SubdivideOptions::default(),
    )
    .expect("builds");
    let tree = doc.tree();
    let root = tree.get(tree.root()).expect("root");
    assert_eq!(root.split_axis(), Some(Axis::Y));
    // Every window-row top and bottom is a floor line.
    let floors = tree.split_lines(tree.root()).expect("lines");
    for t in &f.truth_y {
        assert!(
            floors.iter().any(|y| (y - t).abs() <= 2.0),
            "{t} not in {floors:?}"
        );
    }
    // The strip of the first window row is split into tiles at every window column edge.
    let first_row = root
        .children()
        .iter()
        .copied()
        .find(|&c| {
            tree.get(c)
                .is_some_and(|s| (s.rect.y0 - f.truth_y[0]).abs() <= 2.0)
        })
        .expect("a strip starts at the first window top");
    let xs = tree.split_lines(first_row).expect("split along x");
    for t in &f.truth_x {
        assert!(xs.iter().any(|x| (x - t).abs() <= 2.0), "{t} not in {xs:?}");
    }
    // Windows of the same size and look are proposed as groups; members are leaves.
    assert!(!doc.groups().is_empty(), "no groups proposed");
    let biggest = doc
        .groups()
        .iter()
        .map(|g| g.members.len())
        .max()
        .unwrap_or(0);
    assert!(biggest >= 4, "largest group has {biggest} members");
    for g in doc.groups() {
        assert!(
            g.members
                .iter()
                .all(|&m| tree.get(m).is_some_and(|s| s.is_leaf()))
        );
    }
}

#[test]
fn flat_photo_stays_one_leaf() {
    let luma = facade_split::Luma::from_u8(50, 40, vec![90; 2000]).expect("sizes");
    let doc = subdivide(
        luma.view(),
        photo(50, 40),
        0.01,
        &SubdivideOptions::default(),
    )
    .expect("builds");
    assert_eq!(doc.tree().len(), 1);
    assert!(doc.groups().is_empty());
}

#[test]
fn spaced_drops_positions_that_leave_small_parts() {
    let kept = spaced(&[5.0, 1.0, 5.5, f64::NAN, 9.5, 3.0], 0.0, 10.0, 2.0);
    assert_eq!(kept, vec![3.0, 5.0]);
}
