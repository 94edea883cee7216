//! Undo and redo through the edit session: snapshots, coalescing, selection, memory bound.

mod common;

use common::doc;
use facade_core::{Axis, Edit, EditSession, History};

#[test]
fn undo_redo_every_edit() {
    let mut s = EditSession::new(doc(100, 100));
    let root = s.doc().tree().root();
    let initial = s.doc().clone();
    s.apply(&Edit::Split {
        shape: root,
        axis: Axis::X,
        positions: vec![40.0],
    })
    .unwrap();
    let after_split = s.doc().clone();
    let kid = s.doc().tree().get(root).unwrap().children()[0];
    s.apply(&Edit::SetDepth {
        shapes: vec![kid],
        depth_m: -0.3,
    })
    .unwrap();
    let after_depth = s.doc().clone();
    assert!(s.undo());
    assert_eq!(*s.doc(), after_split);
    assert!(s.undo());
    assert_eq!(*s.doc(), initial);
    assert!(!s.undo(), "nothing left to undo");
    assert!(s.redo());
    assert_eq!(*s.doc(), after_split);
    assert!(s.redo());
    assert_eq!(*s.doc(), after_depth);
    assert!(!s.redo());
    assert_eq!(
        s.doc().tree().get(kid).unwrap().parent,
        Some(root),
        "parents rebuilt after redo"
    );
}

#[test]
fn new_edit_clears_redo_and_failed_edit_records_nothing() {
    let mut s = EditSession::new(doc(100, 100));
    let root = s.doc().tree().root();
    s.apply(&Edit::Split {
        shape: root,
        axis: Axis::X,
        positions: vec![40.0],
    })
    .unwrap();
    s.undo();
    assert!(s.history().can_redo());
    assert!(
        s.apply(&Edit::Split {
            shape: root,
            axis: Axis::X,
            positions: vec![400.0]
        })
        .is_err()
    );
    assert!(s.history().can_redo(), "a failed edit must not clear redo");
    assert_eq!(s.history().undo_len(), 0);
    s.apply(&Edit::Split {
        shape: root,
        axis: Axis::Y,
        positions: vec![40.0],
    })
    .unwrap();
    assert!(!s.history().can_redo());
    assert_eq!(s.history().undo_len(), 1);
}

#[test]
fn drags_of_one_line_coalesce() {
    let mut s = EditSession::new(doc(100, 100));
    let root = s.doc().tree().root();
    s.apply(&Edit::Split {
        shape: root,
        axis: Axis::X,
        positions: vec![50.0, 75.0],
    })
    .unwrap();
    let before_drag = s.doc().clone();
    for p in [51.0, 52.0, 55.0, 60.0] {
        s.apply(&Edit::MoveSplit {
            shape: root,
            line: 0,
            position: p,
        })
        .unwrap();
    }
    assert_eq!(
        s.history().undo_len(),
        2,
        "one step for the split, one for the whole drag"
    );
    s.apply(&Edit::MoveSplit {
        shape: root,
        line: 1,
        position: 80.0,
    })
    .unwrap();
    assert_eq!(s.history().undo_len(), 3, "another line is another step");
    s.undo();
    s.undo();
    assert_eq!(*s.doc(), before_drag);
    // A slider drag of one attribute on the same shapes is one step as well.
    s.apply(&Edit::SetDepth {
        shapes: vec![root],
        depth_m: 0.1,
    })
    .unwrap();
    s.apply(&Edit::SetDepth {
        shapes: vec![root],
        depth_m: 0.2,
    })
    .unwrap();
    assert_eq!(
        s.history().undo_len(),
        2,
        "the split, and one step for both depth edits"
    );
    s.undo();
    assert_eq!(*s.doc(), before_drag);
    // end_gesture separates two drags of the same line.
    s.apply(&Edit::MoveSplit {
        shape: root,
        line: 0,
        position: 52.0,
    })
    .unwrap();
    s.end_gesture();
    s.apply(&Edit::MoveSplit {
        shape: root,
        line: 0,
        position: 53.0,
    })
    .unwrap();
    assert_eq!(s.history().undo_len(), 3);
}

#[test]
fn selection_is_restored_on_undo() {
    let mut s = EditSession::new(doc(100, 100));
    let root = s.doc().tree().root();
    s.apply(&Edit::Split {
        shape: root,
        axis: Axis::X,
        positions: vec![50.0],
    })
    .unwrap();
    let kids = s.doc().tree().get(root).unwrap().children().to_vec();
    s.selection.select_only(kids[1]);
    s.apply(&Edit::RemoveSplit {
        shape: root,
        line: 0,
    })
    .unwrap();
    assert!(
        s.selection.selected.is_empty(),
        "removed shapes leave the selection"
    );
    s.undo();
    assert!(
        s.selection.selected.contains(&kids[1]),
        "undo brings back the selection of that time"
    );
    s.undo();
    assert!(
        s.selection.selected.is_empty(),
        "shapes that no longer exist are dropped"
    );
}

#[test]
fn memory_budget_bounds_the_stack() {
    let d = doc(100, 100);
    let one = serde_json::to_vec(&d).unwrap().len();
    let budget = one * 5 + one / 2;
    let mut s = EditSession::with_history(d, History::new(budget, 1000));
    let root = s.doc().tree().root();
    for i in 0..40 {
        s.apply(&Edit::SetOpacity {
            shapes: vec![root],
            opacity: f64::from(i) / 40.0,
        })
        .unwrap();
        s.end_gesture(); // separate steps, not one coalesced slider drag
        assert!(
            s.history().memory_bytes() <= budget,
            "{} > {budget}",
            s.history().memory_bytes()
        );
    }
    assert!(
        (3..=5).contains(&s.history().undo_len()),
        "{}",
        s.history().undo_len()
    );
    let mut undone = 0;
    while s.undo() {
        undone += 1;
    }
    assert!(undone >= 3);
    // And the count bound.
    let mut s = EditSession::with_history(doc(100, 100), History::new(usize::MAX, 7));
    for i in 0..20 {
        s.apply(&Edit::SetOpacity {
            shapes: vec![root],
            opacity: f64::from(i) / 20.0,
        })
        .unwrap();
        s.end_gesture();
    }
    assert_eq!(s.history().undo_len(), 7);
}

#[test]
fn revisions_move_for_the_parts_an_edit_changes_and_only_those() {
    let mut s = EditSession::new(doc(100, 100));
    let root = s.doc().tree().root();
    let r0 = s.revisions();
    assert_ne!(
        EditSession::new(doc(100, 100)).revisions(),
        r0,
        "a new session never reuses revisions"
    );
    s.apply(&Edit::SetDepth {
        shapes: vec![root],
        depth_m: 0.3,
    })
    .unwrap();
    let r1 = s.revisions();
    assert_ne!(r1.geometry, r0.geometry);
    assert_eq!(
        (r1.materials, r1.photo, r1.light, r1.render, r1.camera),
        (r0.materials, r0.photo, r0.light, r0.render, r0.camera),
        "a depth edit moves only the geometry"
    );
    let mut light = s.doc().light().clone();
    light.intensity *= 0.5;
    s.apply(&Edit::SetLight(light)).unwrap();
    let r2 = s.revisions();
    assert_ne!(r2.light, r1.light);
    assert_eq!((r2.geometry, r2.render), (r1.geometry, r1.render));
    let mut settings = s.doc().render_settings().clone();
    settings.ssao.radius_m = 0.7;
    s.apply(&Edit::SetRenderSettings(settings)).unwrap();
    let r3 = s.revisions();
    assert_ne!(r3.render, r2.render);
    assert_eq!((r3.geometry, r3.light), (r2.geometry, r2.light));
    // A failed edit moves nothing.
    assert!(
        s.apply(&Edit::SetDepth {
            shapes: vec![root],
            depth_m: f64::NAN,
        })
        .is_err()
    );
    assert_eq!(s.revisions(), r3);
    // Undo restores the light's value under a new revision (a viewer must re-upload it).
    assert!(s.undo());
    let r4 = s.revisions();
    assert_ne!(r4.render, r3.render);
    assert_eq!(r4.light, r3.light);
    assert!(s.undo());
    let r5 = s.revisions();
    assert!(r5.light != r4.light && r5.light != r1.light);
    assert_eq!(r5.geometry, r4.geometry);
}

#[test]
fn undo_after_a_save_elsewhere_keeps_the_photo_path_of_the_new_place() {
    let mut s = EditSession::new(doc(100, 100));
    let root = s.doc().tree().root();
    s.apply(&Edit::SetDepth {
        shapes: vec![root],
        depth_m: 0.2,
    })
    .unwrap();
    let mut moved = s.doc().clone();
    let mut photo = moved.photo().clone();
    photo.path = std::path::PathBuf::from("../elsewhere/photo.png");
    moved.set_photo(photo.clone()).unwrap();
    s.rebase(moved);
    assert!(s.undo());
    assert_eq!(
        s.doc().photo(),
        &photo,
        "the same photo keeps the path that finds it now"
    );
    assert_eq!(
        s.doc().tree().get(root).unwrap().leaf().unwrap().depth_m,
        0.0
    );
    // Another photo (another hash) is restored as it was.
    let mut other = s.doc().clone();
    let mut p2 = other.photo().clone();
    p2.content_hash = format!("sha256:{}", "1".repeat(64));
    other.set_photo(p2).unwrap();
    s.replace_document(other, "relink").unwrap();
    assert!(s.undo());
    assert_eq!(s.doc().photo(), &photo);
}

/// Undo back to the saved document leaves nothing to save; a redo past it, or a recovered
/// document, has changes again.
#[test]
fn undo_back_to_the_saved_document_is_not_a_change() {
    let mut s = EditSession::new(doc(300, 200));
    let root = s.doc().tree().root();
    assert!(!s.is_dirty());
    s.apply(&Edit::Split {
        shape: root,
        axis: Axis::Y,
        positions: vec![100.0],
    })
    .unwrap();
    assert!(s.is_dirty());
    assert!(s.undo());
    assert!(!s.is_dirty(), "back at the loaded document");
    assert!(s.redo());
    assert!(s.is_dirty());
    s.mark_saved();
    assert!(s.undo());
    assert!(s.is_dirty(), "the saved document has the split");
    assert!(s.redo());
    assert!(!s.is_dirty(), "back at the saved document");
    s.mark_dirty();
    assert!(s.undo() && s.redo());
    assert!(s.is_dirty(), "a recovered document is not the file");
}
