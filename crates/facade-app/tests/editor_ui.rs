//! The editor driven through its accessibility labels with egui_kittest, rendered with the wgpu
//! harness on the software adapter for snapshots.

use std::path::{Path, PathBuf};

use egui::{Key, Modifiers, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use facade_app::editor::{EditorApp, VIEW_LABEL, screen_of_photo};
use facade_core::{Axis, Facade, PhotoRef};

const SIZE: Vec2 = Vec2::new(1280.0, 800.0);

/// A 240 x 160 photo with a 3 x 2 window grid, and a document with floors and tiles split.
fn fixture(dir: &Path) -> (Facade, PathBuf, PathBuf) {
    let photo = dir.join("wall.png");
    let img = image::RgbImage::from_fn(240, 160, |x, y| {
        let window = (x % 80) > 20 && (x % 80) < 60 && (y % 80) > 20 && (y % 80) < 60;
        if window {
            image::Rgb([40, 60, 90])
        } else {
            image::Rgb([200, 180, 150])
        }
    });
    img.save(&photo).unwrap();
    let doc_path = dir.join("wall.facade");
    let photo_ref = PhotoRef {
        path: "wall.png".into(),
        width_px: 240,
        height_px: 160,
        content_hash: facade_core::content_hash(&photo).unwrap(),
    };
    let mut doc = Facade::new(photo_ref, 0.05).unwrap();
    let floors = doc.split(doc.tree().root(), Axis::Y, &[80.0]).unwrap();
    for f in floors {
        doc.split(f, Axis::X, &[80.0, 160.0]).unwrap();
    }
    doc.save(&doc_path).unwrap();
    (doc, doc_path, photo)
}

/// A harness running `app` at the test size on the wgpu renderer, after its first frame.
fn harness_of(app: EditorApp) -> Harness<'static, EditorApp> {
    let mut h = Harness::builder()
        .with_size(SIZE)
        .wgpu()
        .build_eframe(|_cc| app);
    h.run();
    h
}

fn harness(dir: &Path) -> Harness<'static, EditorApp> {
    let (doc, doc_path, photo) = fixture(dir);
    let mut app = EditorApp::new(doc, Some(doc_path), photo);
    app.state_dir = dir.join("state"); // recent files and autosaves stay in the test folder
    harness_of(app)
}

/// A snapshot compared under egui_kittest's default threshold (no pixel may differ by more than
/// a YIQ distance of 0.6). The status line is masked: it shows measured frame times.
fn snapshot(h: &mut Harness<'_, EditorApp>, name: &str) {
    h.mask(egui::Rect::from_min_max(
        egui::pos2(0.0, SIZE.y - 26.0),
        egui::pos2(SIZE.x, SIZE.y),
    ));
    h.snapshot(name);
}

/// Saves under `path` through Save as (Ctrl+Shift+S, the path typed, Save).
fn save_as(h: &mut Harness<'_, EditorApp>, path: &Path) {
    h.key_press_modifiers(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::S);
    h.run();
    h.get_by_label("Path")
        .set_text_value_accesskit(path.to_str().unwrap());
    h.run();
    h.get_by_label("Save").click();
    h.run();
}

/// The leaf whose rectangle contains photo point (x, y).
fn leaf_at(h: &Harness<'_, EditorApp>, x: f64, y: f64) -> facade_core::ShapeId {
    h.state()
        .session
        .doc()
        .tree()
        .leaf_at(x, y)
        .expect("a leaf there")
}

/// Where photo point (x, y) is on screen in the 2D view.
fn photo_on_screen(h: &Harness<'_, EditorApp>, x: f64, y: f64) -> egui::Pos2 {
    let view = h.get_by_label(VIEW_LABEL).rect();
    let st = h.state();
    let px = Vec2::new(
        st.session.doc().photo().width_px as f32,
        st.session.doc().photo().height_px as f32,
    );
    screen_of_photo(view, px, &st.view2d, x, y)
}

/// The ids of the document's leaves.
fn leaf_ids(h: &Harness<'_, EditorApp>) -> Vec<facade_core::ShapeId> {
    h.state()
        .session
        .doc()
        .tree()
        .leaves()
        .map(|l| l.id)
        .collect()
}

/// Clicks photo point (x, y) in the 2D view.
fn click_photo(h: &mut Harness<'_, EditorApp>, x: f64, y: f64, modifiers: Modifiers) {
    let pos = photo_on_screen(h, x, y);
    h.hover_at(pos);
    h.run();
    h.event_modifiers(
        egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed: true,
            modifiers,
        },
        modifiers,
    );
    h.event_modifiers(
        egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed: false,
            modifiers,
        },
        modifiers,
    );
    h.run();
}

#[test]
fn select_change_depth_undo_redo() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let tile = leaf_at(&h, 120.0, 40.0);
    click_photo(&mut h, 120.0, 40.0, Modifiers::NONE);
    assert!(
        h.state().session.selection.selected.contains(&tile),
        "click selects the tile"
    );
    h.get_by_label("Depth").set_value_accesskit(-0.3);
    h.run();
    let depth = |h: &Harness<'_, EditorApp>| {
        h.state()
            .session
            .doc()
            .tree()
            .get(tile)
            .unwrap()
            .leaf()
            .unwrap()
            .depth_m
    };
    assert_eq!(depth(&h), -0.3);
    assert!(
        h.state().title().contains('\u{2022}'),
        "title shows unsaved changes: {}",
        h.state().title()
    );
    // What the editor logs on this thread (the log panel's global buffer stays as it was, so
    // the snapshots of other tests do not change).
    #[derive(Clone, Default)]
    struct Lines(std::sync::Arc<std::sync::Mutex<Vec<u8>>>);
    impl std::io::Write for Lines {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let lines = Lines::default();
    let writer = lines.clone();
    let subscriber = tracing_subscriber::fmt()
        .with_writer(move || writer.clone())
        .with_ansi(false)
        .finish();
    tracing::subscriber::with_default(subscriber, || {
        h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
        h.run();
        assert_eq!(depth(&h), 0.0, "Ctrl+Z undoes");
        h.key_press_modifiers(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::Z);
        h.run();
        assert_eq!(depth(&h), -0.3, "Ctrl+Shift+Z redoes");
    });
    // Both are in the log's history, not only in the status line.
    let log = String::from_utf8_lossy(&lines.0.lock().unwrap()).into_owned();
    assert!(
        log.contains("undid set depth") && log.contains("redid set depth"),
        "{log}"
    );
    snapshot(&mut h, "editor_tile_selected");
}

#[test]
fn group_and_split_in_sync() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let a = leaf_at(&h, 40.0, 40.0);
    let b = leaf_at(&h, 200.0, 120.0);
    click_photo(&mut h, 40.0, 40.0, Modifiers::NONE);
    click_photo(&mut h, 200.0, 120.0, Modifiers::SHIFT);
    assert_eq!(h.state().session.selection.selected.len(), 2);
    h.get_by_label("Make group").click();
    h.run();
    assert!(
        h.state()
            .session
            .doc()
            .group_of(a)
            .is_some_and(|g| g.members.contains(&b))
    );
    h.get_by_label("Split X").click();
    h.run();
    click_photo(&mut h, 20.0, 40.0, Modifiers::NONE); // a quarter into tile a
    let doc = &h.state().session.doc();
    assert_eq!(doc.tree().split_lines(a).unwrap(), vec![20.0]);
    assert_eq!(
        doc.tree().split_lines(b).unwrap(),
        vec![180.0],
        "the twin split at the same relative place"
    );
    snapshot(&mut h, "editor_group_split");
}

#[test]
fn save_and_reopen_and_toggle_ao() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    h.get_by_label("Ambient occlusion").click();
    h.run();
    assert!(!h.state().session.doc().render_settings().ssao.enabled);
    // A document is saved as .facade only: under an image's name it is refused, said so in
    // the status line, and nothing is written.
    let wrong = dir.path().join("copy.png");
    save_as(&mut h, &wrong);
    assert!(!wrong.exists(), "a document was written as copy.png");
    assert!(h.state().session.is_dirty());
    assert!(
        h.state().status.contains("must end in .facade"),
        "{}",
        h.state().status
    );
    let other = dir.path().join("copy.facade");
    h.key_press_modifiers(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::S);
    h.run();
    let field = h.get_by_label("Path");
    assert!(
        field.value().is_some_and(|v| v.ends_with("wall.facade")),
        "Save as starts from the current path"
    );
    field.set_text_value_accesskit(other.to_str().unwrap());
    h.run();
    h.get_by_label("Save").click();
    h.run();
    assert!(!h.state().session.is_dirty(), "saved: {}", h.state().status);
    let saved = Facade::load(&other).unwrap();
    assert_eq!(saved, *h.state().session.doc());
    assert!(!saved.render_settings().ssao.enabled);
    // Reopen the original through the prompt: AO is back on there.
    h.key_press_modifiers(Modifiers::COMMAND, Key::O);
    h.run();
    let field = h.get_by_label("Path");
    assert!(
        field
            .value()
            .is_some_and(|v| v.ends_with(std::path::MAIN_SEPARATOR)),
        "Open starts in the document's folder"
    );
    // The browser lists the documents there (not the photo); a click puts one in the field.
    assert!(h.query_by_label("copy.facade").is_some());
    assert!(
        h.query_by_label("wall.png").is_none(),
        "Open lists documents only"
    );
    h.get_by_label("wall.facade").click();
    h.run();
    assert!(
        h.get_by_label("Path")
            .value()
            .is_some_and(|v| v == dir.path().join("wall.facade").display().to_string())
    );
    h.get_by_label("Open").click();
    h.run();
    assert!(
        h.state().session.doc().render_settings().ssao.enabled,
        "{}",
        h.state().status
    );
    assert_eq!(
        h.state().doc_path.as_deref(),
        Some(dir.path().join("wall.facade").as_path())
    );
}

#[test]
fn open_the_sample_and_auto_subdivide_in_the_background() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = bare_sample(dir.path());
    let before = h.state().session.doc().clone();
    h.get_by_label("Auto-subdivide").click();
    wait_for_job(&mut h);
    let doc = &h.state().session.doc();
    assert!(
        doc.tree().leaves().count() >= 20,
        "floors and tiles were found: {}",
        h.state().status
    );
    let suggested = h.state().suggested_groups.clone();
    assert!(
        !suggested.is_empty(),
        "similar tiles were proposed: {}",
        h.state().status
    );
    h.get_all_by_label("Accept")
        .next()
        .expect("an Accept button")
        .click();
    h.run();
    let g = h
        .state()
        .session
        .doc()
        .group_of(suggested[0][0])
        .expect("accepted into a group");
    assert_eq!(g.members, suggested[0]);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(
        *h.state().session.doc(),
        before,
        "two undo steps restore the old tree"
    );
}

/// The editor on the built-in sample's bare photo: one leaf, as a user who just opened it.
fn bare_sample(dir: &Path) -> Harness<'static, EditorApp> {
    let (mut doc, photo) = facade_app::sample::build(dir).unwrap();
    let root = doc.tree().root();
    let lines = doc.tree().split_lines(root).unwrap().len();
    for _ in 0..lines {
        doc.remove_split(root, 0).unwrap();
    }
    assert_eq!(doc.tree().len(), 1);
    let mut app = EditorApp::new(doc, None, photo);
    app.state_dir = dir.join("state");
    harness_of(app)
}

/// Steps the harness until the background job finishes (at most a minute).
fn wait_for_job(h: &mut Harness<'_, EditorApp>) {
    let start = std::time::Instant::now();
    h.step();
    while h.state().splitter.job.is_some() && start.elapsed() < std::time::Duration::from_secs(60) {
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.step();
    }
    h.run();
    assert!(h.state().splitter.job.is_none(), "the job finished");
}

#[test]
fn auto_model_models_only_the_selection_as_one_undo_step() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    // An edit outside the selection that auto model must keep.
    let edited = leaf_at(&h, 200.0, 120.0);
    click_photo(&mut h, 200.0, 120.0, Modifiers::NONE);
    h.get_by_label("Depth").set_value_accesskit(0.4);
    h.run();
    let tile = leaf_at(&h, 40.0, 40.0);
    click_photo(&mut h, 40.0, 40.0, Modifiers::NONE);
    let before = h.state().session.doc().clone();
    h.get_by_label("Auto model").click();
    wait_for_job(&mut h);
    let doc = h.state().session.doc().clone();
    let glass = Facade::glass_leaves(&doc);
    assert_eq!(
        glass.len(),
        1,
        "one window in the selected tile: {}",
        h.state().status
    );
    assert!(
        doc.tree().is_ancestor_or_self(tile, glass[0]),
        "the window is inside the selected tile"
    );
    let w = doc.tree().get(glass[0]).unwrap();
    assert!(
        w.rect.x0 > 15.0 && w.rect.x1 < 65.0 && w.rect.y0 > 15.0 && w.rect.y1 < 65.0,
        "{:?}",
        w.rect
    );
    assert!(w.leaf().unwrap().depth_m < 0.0, "the window is recessed");
    let depth = doc.tree().get(edited).unwrap().leaf().unwrap().depth_m;
    assert_eq!(depth, 0.4, "the edit outside the selection is kept");
    assert_eq!(
        doc.tree().leaves().count(),
        before.tree().leaves().count() + 4,
        "only the tile was cut"
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(
        *h.state().session.doc(),
        before,
        "one Ctrl+Z undoes the whole auto model"
    );
}

/// `target` lies within `share` of the facade's size from its centre.
fn assert_near_the_centre(
    doc: &Facade,
    target: facade_render::glam::DVec3,
    share: f64,
    what: &str,
) {
    let (w, h) = doc.size_m();
    assert!(
        (target.x - w / 2.0).abs() < share * w && (target.y - h / 2.0).abs() < share * h,
        "{what} looks at {target:?} on a {w} x {h} m facade"
    );
}

/// The 3D view's own camera looks at about the facade's centre.
fn assert_view_on_the_centre(h: &Harness<'_, EditorApp>) {
    let view = h
        .state()
        .view3d
        .camera
        .clone()
        .expect("the 3D view's camera");
    assert_near_the_centre(h.state().session.doc(), view.target_m, 0.1, "the 3D view");
}

#[test]
fn auto_model_with_nothing_selected_models_the_whole_facade() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = bare_sample(dir.path());
    let own_scale = h.state().session.doc().metres_per_px();
    assert_ne!(own_scale, Facade::DEFAULT_METRES_PER_PX);
    h.get_by_label("Auto model").click();
    wait_for_job(&mut h);
    let n = Facade::glass_leaves(h.state().session.doc()).len();
    assert!(n >= 18, "{n} windows modeled: {}", h.state().status);
    assert!(
        h.state().status.contains("1 door(s)"),
        "{}",
        h.state().status
    );
    assert!(h.state().status.contains("window"), "{}", h.state().status);
    // A scale the document has is kept; one still at the default gets build's, from the
    // storey pitch.
    assert_eq!(h.state().session.doc().metres_per_px(), own_scale);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    h.state_mut()
        .session
        .apply(&facade_core::Edit::SetMetresPerPx(
            Facade::DEFAULT_METRES_PER_PX,
        ))
        .unwrap();
    h.run();
    // The view's camera follows a scale typed in too: it stays on the facade's centre.
    assert_view_on_the_centre(&h);
    h.get_by_label("Auto model").click();
    wait_for_job(&mut h);
    let scale = h.state().session.doc().metres_per_px();
    assert!(
        h.state().status.contains("from the median storey pitch"),
        "{}",
        h.state().status
    );
    assert!(
        (scale - own_scale).abs() < 0.25 * own_scale,
        "the storey pitch gives {scale} m/px, the sample was made at {own_scale}"
    );
    // The camera scaled with the facade: it still looks at the facade's centre (it stayed on
    // the old, smaller facade's centre, a corner of the new one).
    let doc = h.state().session.doc();
    assert_near_the_centre(doc, doc.camera().target_m, 0.05, "the document's camera");
    // And so did the view's own camera, the one the user sees and the editor's exports use.
    assert_view_on_the_centre(&h);
    // With the root selected (a first click on a new document's photo selects it), Auto model
    // is of the whole facade too, and sets the scale.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(
        h.state().session.doc().metres_per_px(),
        Facade::DEFAULT_METRES_PER_PX
    );
    let root = h.state().session.doc().tree().root();
    h.state_mut().session.selection.select_only(root);
    h.run();
    h.get_by_label("Auto model").click();
    wait_for_job(&mut h);
    assert!(
        h.state().status.contains("from the median storey pitch"),
        "{}",
        h.state().status
    );
}

#[test]
fn auto_subdivide_with_a_selection_splits_only_the_selection() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let tile = leaf_at(&h, 120.0, 120.0);
    click_photo(&mut h, 120.0, 120.0, Modifiers::NONE);
    let before = h.state().session.doc().clone();
    h.get_by_label("Auto-subdivide").click();
    wait_for_job(&mut h);
    let doc = h.state().session.doc().clone();
    let new_leaves: Vec<_> = doc
        .tree()
        .leaves()
        .filter(|l| before.tree().get(l.id).is_none())
        .collect();
    assert!(
        new_leaves.len() >= 2,
        "the tile was split: {}",
        h.state().status
    );
    for l in &new_leaves {
        assert!(
            doc.tree().is_ancestor_or_self(tile, l.id),
            "{} is outside the tile",
            l.id
        );
    }
    for l in before.tree().leaves().filter(|l| l.id != tile) {
        assert!(
            doc.tree().get(l.id).is_some_and(|s| s.is_leaf()),
            "{} changed",
            l.id
        );
    }
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(*h.state().session.doc(), before, "one Ctrl+Z undoes it");
}

#[test]
fn auto_subdivide_of_an_edited_selection_asks_first() {
    // A selected leaf with a depth edit: subdividing it replaces the edit, so the editor asks,
    // and runs only on "Subdivide them".
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let tile = leaf_at(&h, 120.0, 120.0);
    h.state_mut()
        .session
        .apply(&facade_core::Edit::SetDepth {
            shapes: vec![tile],
            depth_m: -0.6,
        })
        .unwrap();
    click_photo(&mut h, 120.0, 120.0, Modifiers::NONE);
    let before = h.state().session.doc().clone();
    h.get_by_label("Auto-subdivide").click();
    h.run();
    let warning = h
        .state()
        .confirm_replace
        .clone()
        .expect("a confirmation is asked");
    assert!(warning.contains("1 of them have edits"), "{warning}");
    assert!(
        h.state().splitter.job.is_none(),
        "nothing runs before the answer"
    );
    h.get_by_label("Subdivide them").click();
    wait_for_job(&mut h);
    let doc = h.state().session.doc().clone();
    assert!(
        doc.tree().get(tile).is_some_and(|s| !s.is_leaf()),
        "the tile was split: {}",
        h.state().status
    );
    assert!(h.state().confirm_replace.is_none());
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(*h.state().session.doc(), before, "one Ctrl+Z undoes it");
}

#[test]
fn auto_subdivide_of_the_whole_facade_asks_before_replacing_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let before = h.state().session.doc().clone();
    assert!(before.tree().len() > 1, "the fixture has splits to lose");
    // Nothing selected: the whole document would be replaced, so the editor asks first.
    h.get_by_label("Auto-subdivide").click();
    h.run();
    assert!(
        h.state().confirm_replace.is_some(),
        "a confirmation is asked"
    );
    assert!(
        h.state().splitter.job.is_none(),
        "nothing runs before the answer"
    );
    h.get_by_label("Cancel").click();
    h.run();
    assert!(h.state().confirm_replace.is_none());
    assert!(h.state().splitter.job.is_none(), "Cancel starts nothing");
    assert_eq!(
        *h.state().session.doc(),
        before,
        "Cancel keeps the document"
    );
    // Asked again and confirmed: the document is replaced, as one undo step.
    h.get_by_label("Auto-subdivide").click();
    h.run();
    h.get_by_label("Replace the document").click();
    wait_for_job(&mut h);
    assert!(h.state().confirm_replace.is_none());
    assert_ne!(
        *h.state().session.doc(),
        before,
        "the document was replaced"
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(
        *h.state().session.doc(),
        before,
        "one Ctrl+Z brings it back"
    );
}

/// A generated facade seen by a turned camera, and a plain document over it.
fn street_fixture(dir: &Path) -> (Facade, PathBuf, PathBuf) {
    use facade_split::rectify::{self, Image8, camera_turn, valid_area};
    let f = facade_split::synth::generate(&facade_split::synth::SynthSpec {
        width_px: 480,
        height_px: 360,
        seed: 6,
        floors: 5,
        columns: 6,
        ..facade_split::synth::SynthSpec::default()
    });
    let turn = camera_turn(480, 360, 480.0, 24.0, 10.0, 2.0);
    let crop = valid_area(&turn, 480, 360).unwrap();
    let (out, _) = rectify::warp_to_crop(&Image8::from(f.rgb), &turn, crop);
    let (cw, ch) = (out.width_px, out.height_px);
    let photo = dir.join("street.png");
    image::RgbImage::from_raw(cw, ch, out.data)
        .unwrap()
        .save(&photo)
        .unwrap();
    let doc_path = dir.join("street.facade");
    let photo_ref = PhotoRef {
        path: "street.png".into(),
        width_px: cw,
        height_px: ch,
        content_hash: facade_core::content_hash(&photo).unwrap(),
    };
    let doc = Facade::new(photo_ref, 0.02).unwrap();
    doc.save(&doc_path).unwrap();
    (doc, doc_path, photo)
}

/// An untitled document's rectified photo is written beside its photo, as `facade rectify`
/// writes it, where the user finds it; it used to go to the editor's state folder.
#[test]
fn an_untitled_documents_rectified_photo_lies_beside_its_photo_and_is_split() {
    let dir = tempfile::tempdir().unwrap();
    let (doc, _doc_path, photo) = street_fixture(dir.path());
    let mut app = EditorApp::new(doc, None, photo.clone());
    app.state_dir = dir.path().join("state");
    let mut h = harness_of(app);
    // An automatic step on the old photo first: its luminance is cached.
    h.get_by_label("Auto-subdivide").click();
    wait_for_job(&mut h);
    assert!(
        h.state().session.doc().tree().leaves().count() > 1,
        "{}",
        h.state().status
    );
    h.get_by_label("Edit").click();
    h.run();
    h.get_by_label("Rectify photo\u{2026}").click();
    h.run();
    h.get_by_label("Automatic corners").click();
    h.run();
    h.get_by_label("Apply rectification").click();
    h.run();
    h.run();
    assert!(h.state().rectify.is_none(), "{}", h.state().status);
    let written = h.state().photo_path.clone();
    assert_eq!(
        std::path::absolute(&written).unwrap(),
        std::path::absolute(dir.path().join("street.rectified.png")).unwrap(),
        "{}",
        h.state().status
    );
    assert!(written.is_file());
    assert!(!dir.path().join("state/untitled.rectified.png").exists());
    // Automatic steps work on the new photo, not on the old one's cached luminance (they all
    // failed after a rectification, on the old photo's size). Asked first: there is history.
    h.get_by_label("Auto-subdivide").click();
    h.run();
    if h.state().confirm_replace.is_some() {
        h.get_by_label("Replace the document").click();
    }
    wait_for_job(&mut h);
    assert!(
        h.state().session.doc().tree().leaves().count() > 1,
        "{}",
        h.state().status
    );
    assert!(!h.state().status.contains("failed"), "{}", h.state().status);
}

#[test]
fn the_rectify_tool_drags_corners_previews_and_applies_as_one_undo_step() {
    let dir = tempfile::tempdir().unwrap();
    let (doc, doc_path, photo) = street_fixture(dir.path());
    let mut app = EditorApp::new(doc, Some(doc_path), photo.clone());
    app.state_dir = dir.path().join("state");
    let mut h = harness_of(app);
    // Some work on the old photo, which applying replaces: the tool says so beside Apply.
    let root = h.state().session.doc().tree().root();
    h.state_mut()
        .session
        .apply(&facade_core::Edit::Split {
            shape: root,
            axis: Axis::Y,
            positions: vec![100.0],
        })
        .unwrap();
    let before = h.state().session.doc().clone();
    h.get_by_label("Edit").click();
    h.run();
    h.get_by_label("Rectify photo\u{2026}").click();
    h.run();
    assert!(
        h.query_by_label_contains(
            "Applying replaces the document made for the old photo: its 3 shape(s)"
        )
        .is_some()
    );
    let tool = h.state().rectify.as_ref().expect("the tool is open");
    let auto = tool
        .automatic
        .expect("the photo's lines give a quadrilateral");
    assert_eq!(tool.corners, facade_split::rectify::sort_corners(auto));
    // Drag corner 1 by 20 screen pixels to the right: the corner moves in photo pixels.
    let handle = h.get_by_label("Corner 1").rect().center();
    drag(&mut h, handle, handle + Vec2::new(20.0, 0.0), 4);
    let moved = h.state().rectify.as_ref().unwrap().corners[0];
    assert!(moved.0 > auto[0].0 + 5.0, "{moved:?} vs {:?}", auto[0]);
    assert!(
        (moved.1 - auto[0].1).abs() < 3.0,
        "{moved:?} vs {:?}",
        auto[0]
    );
    assert!(h.state().rectify.as_ref().unwrap().problem.is_none());
    // A fast drag (the whole move in one frame after the press, as on a slow software
    // renderer): the corner ends under the pointer, not thrown elsewhere.
    let handle = h.get_by_label("Corner 3").rect().center();
    let target = handle + Vec2::new(-40.0, -25.0);
    drag(&mut h, handle, target, 1);
    let now = h.get_by_label("Corner 3").rect().center();
    assert!(
        (now - target).length() < 2.0,
        "the handle is at {now:?}, the pointer at {target:?}"
    );
    // Back to the automatic corners, then apply.
    h.get_by_label("Automatic corners").click();
    h.run();
    h.get_by_label("Apply rectification").click();
    h.step();
    // An autosave written right after (before the view catches up) names the new photo, whose
    // size and hash it records: recovered, it is the document Save would write. It used to
    // name the old photo with the new one's size and hash.
    facade_app::editor::write_autosave(h.state());
    let autosave =
        facade_app::editor::autosave_path(h.state().doc_path.as_deref(), &h.state().state_dir);
    let saved = Facade::load(&autosave).expect("the autosave");
    assert!(
        saved
            .photo()
            .path
            .to_string_lossy()
            .ends_with(".rectified.png"),
        "{}",
        saved.photo().path.display()
    );
    saved
        .verify_photo(&autosave)
        .expect("its photo is the one it records");
    h.run();
    h.run();
    assert!(h.state().rectify.is_none(), "{}", h.state().status);
    let doc = h.state().session.doc().clone();
    let from = doc.rectified_from().expect("the source is recorded");
    assert!(from.path.ends_with("street.png"));
    assert!(
        doc.photo()
            .path
            .to_string_lossy()
            .ends_with(".rectified.png")
    );
    assert!(
        h.state()
            .photo_path
            .to_string_lossy()
            .ends_with(".rectified.png")
    );
    // The photo file exists and decodes at the recorded size.
    let img = image::open(&h.state().photo_path).expect("the rectified photo");
    assert_eq!(
        (img.width(), img.height()),
        (doc.photo().width_px, doc.photo().height_px)
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    h.run();
    assert_eq!(
        *h.state().session.doc(),
        before,
        "one Ctrl+Z undoes the rectification"
    );
    assert_eq!(
        h.state().photo_path,
        photo,
        "and shows the original photo again"
    );
}

#[test]
fn the_rules_tool_shows_the_grammar_edits_fixed_or_floating_and_applies_a_previewed_resize() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    // Glaze the left tile of each floor: the floors are alike and repeat.
    let left = [leaf_at(&h, 40.0, 40.0), leaf_at(&h, 40.0, 120.0)];
    h.state_mut()
        .session
        .apply(&facade_core::Edit::SetMaterial {
            shapes: left.to_vec(),
            material: facade_core::Material::GLASS,
        })
        .unwrap();
    h.get_by_label("Edit").click();
    h.run();
    h.get_by_label("Rules and resize\u{2026}").click();
    h.run();
    {
        let tool = h.state().rules.as_ref().expect("the tool is open");
        assert!(
            tool.text.contains("split(y) { { ~4 : Floor }* }"),
            "{}",
            tool.text
        );
        // The floors, and the two plain tiles beside the window in each floor.
        assert_eq!(tool.extraction.grammar.repeats(), 2);
        assert!(tool.preview.is_some(), "{:?}", tool.problem);
    }
    assert!(
        h.state().view3d.has_preview(),
        "the 3D view shows the preview"
    );
    // The two floors are alike: they repeat. Mark the top-left tile fixed (one undo step).
    // (The tool's window covers the 2D view: select as the tree panel would.)
    let tile = leaf_at(&h, 40.0, 40.0);
    h.state_mut().session.selection.select_only(tile);
    h.run();
    h.get_by_label("Fixed").click();
    h.run();
    h.run();
    assert_eq!(
        h.state().session.doc().sizing_override(tile),
        Some(facade_core::rules::Sizing::Fixed)
    );
    assert_eq!(
        h.state().session.history().undo_label(),
        Some("set fixed or floating")
    );
    let decided = h
        .state()
        .rules
        .as_ref()
        .unwrap()
        .extraction
        .sizing_of
        .get(&tile)
        .copied();
    assert_eq!(
        decided,
        Some((
            facade_core::rules::Sizing::Fixed,
            facade_core::rules::SizingReason::Override
        )),
        "the rules follow the edit"
    );
    // Twice the width: the preview is 480 px wide; Apply replaces the document in one step.
    let before = h.state().session.doc().clone();
    h.state_mut().rules.as_mut().unwrap().set_size(24.0, 8.0);
    h.run();
    let preview_w = h
        .state()
        .rules
        .as_ref()
        .and_then(|t| t.preview.as_ref())
        .map(|p| p.resized.doc.photo().width_px);
    assert_eq!(preview_w, Some(480));
    h.get_by_label("Save as new document").click();
    h.run();
    let saved = dir.path().join("wall-resized.facade");
    let loaded = Facade::load(&saved).expect("the saved resized document loads");
    loaded.verify_photo(&saved).expect("with its photo");
    assert_eq!(loaded.photo().width_px, 480);
    assert_eq!(
        *h.state().session.doc(),
        before,
        "Save as leaves the document as it was"
    );
    h.get_by_label("Apply resize").click();
    h.run();
    h.run();
    assert!(h.state().rules.is_none(), "{}", h.state().status);
    assert!(!h.state().view3d.has_preview());
    let doc = h.state().session.doc().clone();
    assert_eq!(doc.photo().width_px, 480);
    let img = image::open(doc.photo_path(h.state().doc_path.as_deref().unwrap())).expect("photo");
    assert_eq!(img.width(), 480);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    h.run();
    assert_eq!(
        *h.state().session.doc(),
        before,
        "one Ctrl+Z undoes the resize"
    );
}

/// The unsaved-changes question, as closing the window asks it.
fn ask_to_close(h: &mut Harness<'_, EditorApp>) {
    h.state_mut().confirm_close = true;
    h.run();
}

#[test]
fn discard_changes_removes_the_autosave_so_the_next_start_offers_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    h.get_by_label("Ambient occlusion").click();
    h.run();
    assert!(h.state().session.is_dirty());
    facade_app::editor::write_autosave(h.state());
    let doc_path = dir.path().join("wall.facade");
    let autosave = facade_app::editor::autosave_path(Some(&doc_path), &dir.path().join("state"));
    assert!(autosave.is_file(), "autosaved to {}", autosave.display());
    ask_to_close(&mut h);
    h.get_by_label("Discard changes").click();
    h.run();
    assert!(h.state().is_closing());
    assert!(!autosave.exists(), "the discarded work's autosave is gone");
    // A new editor on the document finds nothing to recover.
    let doc = Facade::load(&doc_path).unwrap();
    let app = EditorApp::new(doc, Some(doc_path), dir.path().join("wall.png"));
    assert_eq!(app.recover_from, None);
}

/// An untitled editor on the fixture with an unsaved change, after "Save and close".
fn untitled_asked_to_save_and_close(dir: &Path) -> Harness<'static, EditorApp> {
    let (doc, _doc_path, photo) = fixture(dir);
    let mut app = EditorApp::new(doc, None, photo);
    app.state_dir = dir.join("state");
    let mut h = harness_of(app);
    h.get_by_label("Ambient occlusion").click();
    h.run();
    ask_to_close(&mut h);
    h.get_by_label("Save and close").click();
    h.run();
    h
}

#[test]
fn save_and_close_on_an_untitled_document_asks_for_a_path_then_closes() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = untitled_asked_to_save_and_close(dir.path());
    assert!(!h.state().is_closing(), "no path yet: the prompt is open");
    let field = h.get_by_label("Path");
    assert!(
        field.value().is_some_and(|v| v.ends_with("wall.facade")),
        "an untitled document is proposed a name after its photo: {:?}",
        field.value()
    );
    assert!(field.is_focused(), "the path field has the keyboard focus");
    let target = dir.path().join("named.facade");
    field.set_text_value_accesskit(target.to_str().unwrap());
    h.run();
    h.get_by_label("Save").click();
    h.run();
    assert!(target.is_file(), "saved: {}", h.state().status);
    assert!(h.state().is_closing(), "closed once saved");
    // Cancelling the prompt instead keeps the editor open.
    let mut h = untitled_asked_to_save_and_close(dir.path());
    h.get_by_label("Cancel").click();
    h.run();
    assert!(!h.state().is_closing() && h.state().prompt.is_none());
}

#[test]
fn the_light_scale_and_slope_bias_have_controls() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let before = h.state().session.doc().light().clone();
    let elevation = |l: &facade_core::DirectionalLight| {
        let d = l.position_m - l.look_at_m;
        (d.y / d.length()).asin().to_degrees()
    };
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "Sun elevation (deg)");
    slider.focus();
    h.run();
    h.key_press(Key::ArrowRight);
    h.run();
    h.key_press(Key::ArrowRight);
    h.run();
    let after = h.state().session.doc().light().clone();
    assert!(
        elevation(&after) > elevation(&before) + 0.5,
        "the sun rose: {} -> {}",
        elevation(&before),
        elevation(&after)
    );
    assert!(
        ((after.position_m - after.look_at_m).length()
            - (before.position_m - before.look_at_m).length())
        .abs()
            < 1e-6,
        "at the same distance"
    );
    assert_eq!(h.state().session.history().undo_len(), 1, "one undo step");
    // Undo works while the slider still has the keyboard.
    assert!(
        h.ctx.egui_wants_keyboard_input(),
        "the slider has the keyboard"
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(
        *h.state().session.doc().light(),
        before,
        "undone in one step"
    );
    h.key_press(Key::Escape); // the slider gives up the keyboard
    h.run();
    let mpp = h.state().session.doc().metres_per_px();
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "Metres per pixel");
    slider.focus();
    h.run();
    h.key_press(Key::ArrowRight);
    h.run();
    assert!(
        h.state().session.doc().metres_per_px() > mpp,
        "the scale grew"
    );
    let bias = h
        .state()
        .session
        .doc()
        .render_settings()
        .shadows
        .slope_bias_texels;
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "Slope bias (texels)");
    slider.focus();
    h.run();
    h.key_press(Key::ArrowLeft);
    h.run();
    assert!(
        h.state()
            .session
            .doc()
            .render_settings()
            .shadows
            .slope_bias_texels
            < bias
    );
}

/// Presses at photo point `from`, moves to `to` in `steps` frames and releases there.
fn drag_on_photo(h: &mut Harness<'_, EditorApp>, from: (f64, f64), to: (f64, f64), steps: u32) {
    let (start, end) = (
        photo_on_screen(h, from.0, from.1),
        photo_on_screen(h, to.0, to.1),
    );
    drag(h, start, end, steps);
}

/// Presses at screen point `start` (a frame after the pointer got there), moves to `end` in
/// `steps` frames after the press's and releases there.
fn drag(h: &mut Harness<'_, EditorApp>, start: egui::Pos2, end: egui::Pos2, steps: u32) {
    h.hover_at(start);
    h.run();
    h.event(egui::Event::PointerButton {
        pos: start,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: Modifiers::NONE,
    });
    h.run();
    for step in 1..=steps {
        h.hover_at(start + (end - start) * (step as f32 / steps as f32));
        h.run();
    }
    h.event(egui::Event::PointerButton {
        pos: end,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::NONE,
    });
    h.run();
}

#[test]
fn delete_right_after_dragging_a_split_line_removes_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let root = h.state().session.doc().tree().root();
    let line_y = h.state().session.doc().tree().split_lines(root).unwrap()[0];
    assert_eq!(line_y, 80.0);
    // Drag the floor line from y = 80 down to about y = 90, without clicking it first.
    drag_on_photo(&mut h, (40.0, 80.0), (40.0, 90.0), 5);
    let moved = h.state().session.doc().tree().split_lines(root).unwrap()[0];
    assert!(moved > 84.0, "the line was dragged: {moved}");
    h.key_press(Key::Delete);
    h.run();
    let root_after = h.state().session.doc().tree().root();
    assert!(
        h.state()
            .session
            .doc()
            .tree()
            .split_lines(root_after)
            .map_or(true, |l| l.is_empty()),
        "the dragged line is gone: {}",
        h.state().status
    );
}

/// Opening another document with unsaved changes asks first (Keep editing keeps them), and
/// Save as onto another existing document asks before replacing it; both used to go ahead.
#[test]
fn opening_over_unsaved_changes_and_saving_over_a_file_ask_first() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    // Another document over the same photo, told apart by a recessed leaf.
    let other = dir.path().join("other.facade");
    let mut theirs_doc = Facade::load(dir.path().join("wall.facade")).unwrap();
    let first = theirs_doc.tree().leaves().next().unwrap().id;
    theirs_doc.set_depth(&[first], -0.7).unwrap();
    theirs_doc.save(&other).unwrap();
    let theirs = std::fs::read(&other).unwrap();
    let tile = leaf_at(&h, 120.0, 40.0);
    click_photo(&mut h, 120.0, 40.0, Modifiers::NONE);
    h.get_by_label("Depth").set_value_accesskit(-0.3);
    h.run();
    assert!(h.state().session.is_dirty());
    let edited = h.state().session.doc().clone();
    let open = |h: &mut Harness<'_, EditorApp>| {
        h.key_press_modifiers(Modifiers::COMMAND, Key::O);
        h.run();
        h.get_by_label("Path")
            .set_text_value_accesskit(other.to_str().unwrap());
        h.run();
        h.get_by_label("Open").click();
        h.run();
    };
    open(&mut h);
    assert!(
        h.query_by_label_contains("There are unsaved changes to wall.facade")
            .is_some(),
        "{}",
        h.state().status
    );
    h.get_by_label("Keep editing").click();
    h.run();
    assert_eq!(*h.state().session.doc(), edited, "the edits are kept");
    assert!(h.state().confirm_file.is_none());
    // Save as onto the other document: asked, Cancel leaves it as it was.
    save_as(&mut h, &other);
    assert!(h.query_by_label_contains("other.facade exists").is_some());
    h.get_by_label("Cancel").click();
    h.run();
    assert_eq!(std::fs::read(&other).unwrap(), theirs);
    // Asked again and confirmed: the edits are discarded and the other document opens, without
    // the group suggestions made for this one (they name its shapes).
    h.state_mut().suggested_groups = vec![vec![tile]];
    open(&mut h);
    h.get_by_label("Discard changes").click();
    h.run();
    assert_eq!(h.state().doc_path.as_deref(), Some(other.as_path()));
    assert!(h.state().suggested_groups.is_empty());
    assert_eq!(
        *h.state().session.doc(),
        theirs_doc,
        "the other document is open"
    );
    assert!(!h.state().session.is_dirty());
}

/// The editor says which passes the last frame ran and which it left out, and why, as
/// `render --stats` does (the status line listed only the passes that ran).
#[test]
fn the_panel_lists_the_passes_run_and_the_ones_skipped_with_why() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    h.run();
    // The panel shows the frame before the one it is drawn in.
    let st = h.state().view3d.last_stats.clone().expect("a frame");
    h.step();
    assert!(!st.skipped.is_empty(), "the wireframe is off by default");
    for (pass, reason) in &st.skipped {
        let line = format!("{}: skipped: {reason}", pass.label());
        assert!(h.query_by_label(&line).is_some(), "{line}: shown");
    }
    let ran: Vec<&str> = st.passes.iter().map(|p| p.pass.label()).collect();
    let line = format!("ran: {}", ran.join(", "));
    assert!(h.query_by_label(&line).is_some(), "{line}: shown");
}

/// On a small window (800 x 600) both views and the whole toolbar lie inside the central
/// area, clear of the properties panel: the toolbar's row used to widen it, so the 3D view
/// was drawn under the panel (a 16 px sliver showed) and Split X, Split Y and Fit were cut off.
#[test]
fn a_small_window_keeps_both_views_and_the_toolbar_in_sight() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    h.set_size(egui::vec2(800.0, 600.0));
    h.run();
    let panel_left = h.get_by_label("Render settings").rect().left();
    let v2 = h.get_by_label(VIEW_LABEL).rect();
    let v3 = h.get_by_label(facade_app::editor::VIEW_3D_LABEL).rect();
    assert!(v2.width() > 60.0 && v3.width() > 60.0, "{v2:?} {v3:?}");
    assert!(
        v3.right() <= panel_left + 1.0,
        "3D view {v3:?}, panel at {panel_left}"
    );
    for tool in ["Split X", "Split Y", "Fit", "Profiles"] {
        let r = h.get_by_label(tool).rect();
        assert!(
            r.right() <= panel_left + 1.0,
            "{tool} at {r:?}, panel at {panel_left}"
        );
    }
    // The status message comes before the frame's statistics, so it is seen first; a long
    // one is cut to the bar, not beyond it.
    h.state_mut().status = "auto model: 20 window(s) and 1 door(s) modeled; scale 0.0340 m/px \
                            from the median storey pitch 94.0 px = 3.2 m"
        .into();
    h.run();
    let message = h.get_by_label_contains("auto model: 20 window(s)").rect();
    let frame = h.get_by_label_contains("; skipped ").rect();
    assert!(message.left() < frame.left(), "{message:?} {frame:?}");
    assert!(message.right() <= 801.0, "{message:?}");
}

/// A split line dragged at a normal hand's speed moves: the whole move in one frame after the
/// press (the pointer is off the line by when egui reports the drag). It used to move only
/// when the drag crept a few pixels at a time.
#[test]
fn a_fast_drag_moves_the_split_line_under_the_press() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let root = h.state().session.doc().tree().root();
    assert_eq!(
        h.state().session.doc().tree().split_lines(root).unwrap()[0],
        80.0
    );
    // The whole move in the first frame after the press.
    drag_on_photo(&mut h, (40.0, 80.0), (40.0, 100.0), 1);
    let moved = h.state().session.doc().tree().split_lines(root).unwrap()[0];
    assert!(moved > 95.0, "the line followed the drag: {moved}");
}

#[test]
fn many_suggestions_leave_the_groups_in_reach_and_pointing_at_one_outlines_its_tiles() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let leaves = leaf_ids(&h);
    h.state_mut()
        .session
        .apply(&facade_core::Edit::CreateGroup {
            members: vec![leaves[0], leaves[1]],
            name: "kept".into(),
        })
        .unwrap();
    h.state_mut().suggested_groups = (0..25)
        .map(|i| vec![leaves[i % leaves.len()], leaves[(i + 3) % leaves.len()]])
        .collect();
    h.run();
    // The accepted group is listed first and on screen, above the suggestions.
    let group = h.get_by_label("kept (2)").rect();
    assert!(group.bottom() < SIZE.y, "the group is in view: {group:?}");
    let first = h
        .get_all_by_label("Suggested: 2 similar tiles")
        .next()
        .expect("a suggestion")
        .rect();
    assert!(group.top() < first.top(), "groups before suggestions");
    // Pointing at a suggestion outlines its tiles in the 2D view.
    assert!(h.state().view2d.highlighted.is_empty());
    h.hover_at(first.center());
    h.run();
    h.run();
    assert_eq!(
        h.state().view2d.highlighted,
        h.state().suggested_groups[0],
        "the first suggestion's tiles"
    );
}

#[test]
fn the_selection_is_outlined_in_the_3d_view() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    assert!(
        h.state().view3d.selection_outline.is_empty(),
        "nothing selected"
    );
    click_photo(&mut h, 120.0, 40.0, Modifiers::NONE);
    h.run();
    let view = h.get_by_label(facade_app::editor::VIEW_3D_LABEL).rect();
    let flat = h.state().view3d.selection_outline.clone();
    assert_eq!(flat.len(), 4, "a flat tile: its front face");
    h.get_by_label("Depth").set_value_accesskit(-0.3);
    h.run();
    h.run();
    let outline = h.state().view3d.selection_outline.clone();
    assert_eq!(
        outline.len(),
        12,
        "a recessed tile: front, wall outline and the edges between"
    );
    for [a, b] in &outline {
        assert!(
            view.expand(1.0).contains(*a) && view.expand(1.0).contains(*b),
            "{a:?}-{b:?} inside the 3D view {view:?}"
        );
    }
    h.state_mut().session.selection.selected.clear();
    h.run();
    assert!(h.state().view3d.selection_outline.is_empty());
}

#[test]
fn the_views_keep_their_place_whatever_the_side_panels_show() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let views = |h: &Harness<'_, EditorApp>| {
        (
            h.get_by_label(VIEW_LABEL).rect(),
            h.get_by_label(facade_app::editor::VIEW_3D_LABEL).rect(),
        )
    };
    let start = views(&h);
    // A tile, then two tiles grouped, then a long list of suggestions.
    click_photo(&mut h, 120.0, 40.0, Modifiers::NONE);
    h.run();
    assert_eq!(views(&h), start, "selecting a tile");
    click_photo(&mut h, 40.0, 40.0, Modifiers::SHIFT);
    h.get_by_label("Make group").click();
    h.run();
    h.run();
    assert!(!h.state().session.doc().groups().is_empty());
    assert_eq!(views(&h), start, "a group in the panels");
    let leaves = leaf_ids(&h);
    h.state_mut().suggested_groups = vec![leaves.clone(); 25];
    h.run();
    h.run();
    assert_eq!(views(&h), start, "25 suggestions");
}

#[test]
fn a_pass_added_through_the_registry_gets_its_widgets_and_edits_as_one_undo_step() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let fxaa = facade_render::PassKind::named("fxaa");
    let spec = |key| {
        facade_render::descriptor_of(fxaa)
            .and_then(|d| d.setting(key))
            .expect("declared")
    };
    let threshold = |h: &Harness<'_, EditorApp>| {
        spec("edge_threshold").get(fxaa, h.state().session.doc().render_settings())
    };
    assert!(
        h.get_by_role_and_label(egui::accesskit::Role::Slider, "FXAA threshold")
            .accesskit_node()
            .is_disabled(),
        "greyed out while FXAA is off"
    );
    h.get_by_label("FXAA").click();
    h.run();
    assert!(spec("enabled").is_on(fxaa, h.state().session.doc().render_settings()));
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "FXAA threshold")
        .set_value_accesskit(0.3);
    h.run();
    assert!((threshold(&h) - 0.3).abs() < 1e-9, "{}", threshold(&h));
    // The slider's value goes back first, then the switch: each was its own step.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(threshold(&h), 0.125);
    assert!(spec("enabled").is_on(fxaa, h.state().session.doc().render_settings()));
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert!(h.state().session.doc().render_settings().effects.is_empty());
}

#[test]
fn the_file_browser_opens_folders_and_save_as_keeps_the_name() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let mut h = harness(dir.path());
    h.key_press_modifiers(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::S);
    h.run();
    let sub = format!("sub{}", std::path::MAIN_SEPARATOR);
    h.get_by_label(&sub).click();
    h.run();
    let want = dir.path().join("sub").join("wall.facade");
    assert_eq!(
        h.get_by_label("Path").value().as_deref(),
        Some(want.display().to_string().as_str()),
        "the folder is opened and the typed name kept"
    );
    assert!(
        h.query_by_label("wall.facade").is_none(),
        "sub holds no documents yet"
    );
    h.get_by_label("Save").click();
    h.run();
    assert!(want.is_file(), "{}", h.state().status);
    assert_eq!(h.state().doc_path.as_deref(), Some(want.as_path()));
}

/// The recovery offer can delete the autosave, so it is not offered at every open ("Ignore"
/// keeps it for later).
#[test]
fn the_recovery_offer_can_delete_the_autosave() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    h.get_by_label("Ambient occlusion").click();
    h.run();
    facade_app::editor::write_autosave(h.state());
    drop(h);
    let doc_path = dir.path().join("wall.facade");
    let autosave = facade_app::editor::autosave_path(Some(&doc_path), &dir.path().join("state"));
    assert!(autosave.is_file());
    let open = |offer: &Path| {
        let doc = Facade::load(&doc_path).unwrap();
        let mut app = EditorApp::new(doc, Some(doc_path.clone()), dir.path().join("wall.png"));
        app.state_dir = dir.path().join("state");
        app.recover_from = Some(offer.to_owned());
        harness_of(app)
    };
    let mut h = open(&autosave);
    h.get_by_label("Ignore").click();
    h.run();
    assert!(autosave.is_file(), "Ignore keeps it");
    drop(h);
    let mut h = open(&autosave);
    h.get_by_label("Delete the autosave").click();
    h.run();
    assert!(!autosave.exists(), "{}", h.state().status);
    assert!(h.state().recover_from.is_none());
}

#[test]
fn recovered_work_saved_elsewhere_still_finds_its_photo() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    h.get_by_label("Ambient occlusion").click();
    h.run();
    facade_app::editor::write_autosave(h.state());
    let doc_path = dir.path().join("wall.facade");
    let autosave = facade_app::editor::autosave_path(Some(&doc_path), &dir.path().join("state"));
    // The autosave lives in the state folder, not beside the photo: its photo path must not
    // depend on where it or the working folder are.
    let saved = Facade::load(&autosave).unwrap();
    assert!(
        saved.photo().path.is_absolute(),
        "{}",
        saved.photo().path.display()
    );
    drop(h);
    let doc = Facade::load(&doc_path).unwrap();
    let mut app = EditorApp::new(doc, Some(doc_path.clone()), dir.path().join("wall.png"));
    app.state_dir = dir.path().join("state");
    app.recover_from = Some(autosave);
    let mut h = harness_of(app);
    h.get_by_label("Recover").click();
    h.run();
    assert!(
        !h.state().session.doc().render_settings().ssao.enabled,
        "the change is back"
    );
    let other = dir.path().join("elsewhere");
    std::fs::create_dir(&other).unwrap();
    let copy = other.join("copy.facade");
    save_as(&mut h, &copy);
    let reopened = Facade::load(&copy).unwrap();
    assert!(
        reopened.verify_photo(&copy).is_ok(),
        "the saved copy finds its photo: {}",
        reopened.photo().path.display()
    );
    // Saved beside the photo, it stores the photo's path relative to itself again.
    let beside = dir.path().join("beside.facade");
    save_as(&mut h, &beside);
    let reopened = Facade::load(&beside).unwrap();
    assert_eq!(reopened.photo().path, Path::new("wall.png"));
    assert!(reopened.verify_photo(&beside).is_ok());
}

#[test]
fn an_export_proposes_its_own_name_and_never_writes_over_the_photo() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    // A model is named after the document, as `facade export` and `demo` name it.
    assert_eq!(
        h.state()
            .prompt_default(facade_app::editor::PathAction::ExportGltf),
        dir.path().join("wall.glb").display().to_string()
    );
    let photo = dir.path().join("wall.png");
    let before = std::fs::read(&photo).unwrap();
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Export").click();
    h.run();
    h.get_by_label("PNG frame\u{2026}").click();
    h.run();
    let field = h.get_by_label("Path");
    assert_eq!(
        field.value().as_deref(),
        Some(
            dir.path()
                .join("wall-render.png")
                .display()
                .to_string()
                .as_str()
        ),
        "not wall.png, the photo"
    );
    field.set_text_value_accesskit(photo.to_str().unwrap());
    h.run();
    h.get_by_label("Export").click();
    h.run();
    assert!(
        h.state().status.contains("wall.png"),
        "{}",
        h.state().status
    );
    assert!(!h.state().status.starts_with("started"), "nothing started");
    assert_eq!(
        std::fs::read(&photo).unwrap(),
        before,
        "the photo is untouched"
    );
}

#[test]
fn a_split_shape_is_selected_from_the_shapes_tree() {
    // Clicking a split node's label selects it (so a whole floor can be auto-subdivided or
    // modeled); only its triangle folds it.
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path());
    let doc = h.state().session.doc().clone();
    let root = doc.tree().root();
    let floor = doc.tree().get(root).unwrap().children()[1];
    let label = format!("{floor} split {} (3)", Axis::X);
    h.get_by_label(&label).click();
    h.run();
    let selected = &h.state().session.selection.selected;
    assert!(
        selected.contains(&floor) && selected.len() == 1,
        "{selected:?}"
    );
    // The click did not unfold it (a floor starts folded): its tiles are still not listed.
    let tile = doc.tree().get(floor).unwrap().children()[2];
    assert!(h.query_by_label_contains(&format!("{tile} ")).is_none());
}
