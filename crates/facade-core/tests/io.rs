//! Saving and loading: round trips, validation errors that name the file and the place, future
//! versions, photo checks, and atomic saves that survive failures and kills.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use common::doc;
use facade_core::{Axis, DocumentError, FORMAT_VERSION, Facade, PhotoError, write_atomic_with};
use serde_json::{Value, json};

fn sample() -> Facade {
    let mut d = doc(300, 200);
    let root = d.tree().root();
    let floors = d.split(root, Axis::Y, &[80.0]).unwrap();
    let tiles = d.split(floors[1], Axis::X, &[100.0, 200.0]).unwrap();
    d.create_group(&tiles, "windows").unwrap();
    d.split(tiles[0], Axis::Y, &[150.0]).unwrap();
    d.set_depth(&[tiles[1]], -0.2).unwrap();
    d
}

#[test]
fn save_load_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.facade");
    let d = sample();
    d.save(&path).unwrap();
    let back = Facade::load(&path).unwrap();
    assert_eq!(back, d);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.starts_with(&format!("{{\n  \"format_version\": {FORMAT_VERSION},")),
        "human-readable, version first:\n{text}"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "no temporary files left behind");
}

/// Loads `value` (a mutated sample document) from a file and returns the error text.
fn load_error(value: &Value) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.facade");
    std::fs::write(&path, serde_json::to_vec_pretty(value).unwrap()).unwrap();
    let err = Facade::load(&path).expect_err("must be refused");
    let msg = err.to_string();
    assert!(msg.contains("bad.facade"), "error names the file: {msg}");
    msg
}

fn sample_json() -> Value {
    serde_json::to_value(sample()).unwrap()
}

fn shape_index(v: &Value, id: u64) -> usize {
    v["tree"]["shapes"]
        .as_array()
        .unwrap()
        .iter()
        .position(|s| s["id"] == id)
        .unwrap()
}

/// A named way to break a document, and the text the error must contain.
type Case = (&'static str, Box<dyn Fn(&mut Value)>, &'static str);

#[test]
fn invalid_documents_are_refused_with_place() {
    let cases: Vec<Case> = vec![
        (
            "future version",
            Box::new(|v| v["format_version"] = json!(7)),
            "format version 7",
        ),
        (
            "no version",
            Box::new(|v| drop(v.as_object_mut().unwrap().remove("format_version"))),
            "format_version",
        ),
        (
            "zero width",
            Box::new(|v| v["photo"]["width_px"] = json!(0)),
            "photo",
        ),
        (
            "bad hash",
            Box::new(|v| v["photo"]["content_hash"] = json!("md5:00")),
            "photo.content_hash",
        ),
        (
            "negative scale",
            Box::new(|v| v["metres_per_px"] = json!(-1.0)),
            "metres_per_px",
        ),
        (
            "unknown field",
            Box::new(|v| v["colour"] = json!(1)),
            "unknown field",
        ),
        (
            "gap between children",
            Box::new(|v| {
                let i = shape_index(v, v["tree"]["root"].as_u64().unwrap());
                let kid = v["tree"]["shapes"][i]["node"]["split"]["children"][1]
                    .as_u64()
                    .unwrap();
                let k = shape_index(v, kid);
                v["tree"]["shapes"][k]["rect"][1] = json!(81.0);
            }),
            "does not tile its parent",
        ),
        (
            "duplicate id",
            Box::new(|v| {
                let s = v["tree"]["shapes"][1].clone();
                v["tree"]["shapes"].as_array_mut().unwrap().push(s);
            }),
            "duplicate shape id",
        ),
        (
            "orphan",
            Box::new(|v| {
                let mut s = v["tree"]["shapes"][0].clone();
                s["id"] = json!(500);
                v["tree"]["shapes"].as_array_mut().unwrap().push(s);
                v["next_id"] = json!(501);
            }),
            "not reachable",
        ),
        (
            "cycle",
            Box::new(|v| {
                let root = v["tree"]["root"].clone();
                let i = shape_index(v, root.as_u64().unwrap() + 2);
                v["tree"]["shapes"][i]["node"]["split"]["children"][0] = root;
            }),
            "appears twice",
        ),
        (
            "group of ghosts",
            Box::new(|v| v["groups"][0]["members"][0] = json!(999)),
            "groups[0].members[0]",
        ),
        (
            "nan depth",
            Box::new(|v| {
                let leaf = v["tree"]["shapes"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .position(|s| s["node"].get("leaf").is_some())
                    .unwrap();
                v["tree"]["shapes"][leaf]["node"]["leaf"]["depth_m"] = json!(1e300);
            }),
            "depth in metres",
        ),
        (
            "missing material",
            Box::new(|v| {
                let leaf = v["tree"]["shapes"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .position(|s| s["node"].get("leaf").is_some())
                    .unwrap();
                v["tree"]["shapes"][leaf]["node"]["leaf"]["material"] = json!(42);
            }),
            "material m42 does not exist",
        ),
        (
            "light at its target",
            Box::new(|v| v["light"]["position_m"] = v["light"]["look_at_m"].clone()),
            "light",
        ),
        (
            "camera fov",
            Box::new(|v| v["camera"]["fov_y_deg"] = json!(0.0)),
            "camera",
        ),
        (
            "odd shadow map",
            Box::new(|v| v["render"]["shadows"]["map_size_px"] = json!(1000)),
            "render",
        ),
        (
            "stale next_id",
            Box::new(|v| v["next_id"] = json!(3)),
            "next_id",
        ),
    ];
    for (name, mutate, expect) in cases {
        let mut v = sample_json();
        mutate(&mut v);
        let msg = load_error(&v);
        assert!(
            msg.contains(expect),
            "{name}: expected {expect:?} in {msg:?}"
        );
    }
}

#[test]
fn syntax_errors_give_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.facade");
    let text = sample().to_json_pretty();
    std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    let msg = Facade::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("broken.facade") && msg.contains("line"),
        "{msg}"
    );
    std::fs::write(&path, b"\xff\xfe garbage").unwrap();
    assert!(matches!(
        Facade::load(&path),
        Err(DocumentError::Syntax { .. })
    ));
    // A photo where a document belongs is named as one, with the way to make a document.
    for (magic, what, advice) in [
        (&b"\x89PNG\r\n"[..], "a PNG image", "facade new"),
        (b"\xff\xd8\xff\xe0", "a JPEG image", "facade new"),
        (
            b"\x76\x2f\x31\x01\x02",
            "an OpenEXR image",
            "the .facade document",
        ),
        (
            b"glTF\x02\x00\x00\x00",
            "a binary glTF model",
            "the .facade document",
        ),
    ] {
        std::fs::write(&path, magic).unwrap();
        let msg = Facade::load(&path).unwrap_err().to_string();
        assert!(msg.contains(what) && msg.contains(advice), "{msg}");
    }
    let err = Facade::load(dir.path().join("missing.facade")).unwrap_err();
    assert!(
        matches!(err, DocumentError::Read { .. }) && err.to_string().contains("missing.facade")
    );
}

#[test]
fn future_version_is_refused_before_anything_else() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("new.facade");
    let future = FORMAT_VERSION + 1;
    std::fs::write(
        &path,
        format!(r#"{{"format_version": {future}, "tree": "something new"}}"#),
    )
    .unwrap();
    let err = Facade::load(&path).unwrap_err();
    assert!(
        matches!(err, DocumentError::FutureVersion { found, .. } if found == u64::from(future)),
        "{err}"
    );
    assert!(err.to_string().contains("newer Facade"), "{err}");
}

#[test]
fn photo_missing_or_changed() {
    let dir = tempfile::tempdir().unwrap();
    let doc_path = dir.path().join("d.facade");
    let d = sample(); // refers to photo.png with the hash of b"not a real photo"
    assert!(matches!(
        d.verify_photo(&doc_path),
        Err(PhotoError::Missing { .. })
    ));
    std::fs::write(dir.path().join("photo.png"), b"not a real photo").unwrap();
    assert_eq!(
        d.verify_photo(&doc_path).unwrap(),
        dir.path().join("photo.png")
    );
    std::fs::write(dir.path().join("photo.png"), b"another photo").unwrap();
    let err = d.verify_photo(&doc_path).unwrap_err();
    assert!(
        matches!(err, PhotoError::Changed { .. }) && err.to_string().contains("photo.png"),
        "{err}"
    );
}

#[test]
fn failed_write_leaves_previous_file_intact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("keep.facade");
    let d = sample();
    d.save(&path).unwrap();
    let before = std::fs::read(&path).unwrap();
    let err = write_atomic_with(&path, |f| {
        use std::io::Write;
        f.write_all(b"{\"format_version\": 1, \"half")?;
        Err(std::io::Error::other("disk full"))
    })
    .unwrap_err();
    assert_eq!(err.to_string(), "disk full");
    assert_eq!(std::fs::read(&path).unwrap(), before);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "temporary file removed"
    );
}

const CHILD_ENV: &str = "FACADE_SAVE_LOOP_DIR";

/// In the child process: save ever larger documents into the folder until killed.
fn save_forever(dir: &Path) -> ! {
    let mut d = sample();
    let path = dir.join("loop.facade");
    let mut i = 0u64;
    loop {
        let leaf = d.tree().leaves().map(|l| l.id).next().unwrap();
        d.set_opacity(&[leaf], (i % 100) as f64 / 100.0).unwrap();
        d.save(&path).unwrap();
        i += 1;
    }
}

#[test]
fn killed_during_save_loop_leaves_a_valid_file() {
    if let Ok(dir) = std::env::var(CHILD_ENV) {
        save_forever(Path::new(&dir));
    }
    let dir = tempfile::tempdir().unwrap();
    for round in 0..5 {
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args([
                "killed_during_save_loop_leaves_a_valid_file",
                "--exact",
                "--nocapture",
                "--test-threads=1",
            ])
            .env(CHILD_ENV, dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let path = dir.path().join("loop.facade");
        let start = std::time::Instant::now();
        while !path.exists() && start.elapsed() < Duration::from_secs(30) {
            std::thread::sleep(Duration::from_millis(5));
        }
        std::thread::sleep(Duration::from_millis(20 + 13 * round));
        child.kill().unwrap();
        child.wait().unwrap();
        let d = Facade::load(&path).unwrap_or_else(|e| panic!("round {round}: {e}"));
        assert_eq!(d.tree().len(), sample().tree().len());
    }
}

#[test]
fn format_1_glass_with_a_reflectivity_becomes_fresnel_glass() {
    // A document as format 1 wrote it: glass mixed a share of the sky in at every angle.
    let mut v: Value = serde_json::from_str(&sample().to_json_pretty()).unwrap();
    v["format_version"] = 1.into();
    for m in v["materials"].as_array_mut().unwrap() {
        if m["kind"].get("glass").is_some() {
            m["kind"] = serde_json::json!({ "glass": { "reflectivity": 0.6 } });
        }
    }
    let old = serde_json::to_vec(&v).unwrap();
    let doc = Facade::from_json(&old).expect("a format 1 document still loads");
    assert_eq!(
        doc.format_version(),
        FORMAT_VERSION,
        "migrated to the current format"
    );
    let glass = doc.material(facade_core::Material::GLASS).expect("glass");
    assert_eq!(glass.kind, facade_core::MaterialKind::GLASS);
    assert_eq!(doc.tree(), sample().tree(), "the rest is unchanged");
    // Format 2 glass with a reflectivity is not accepted: the migration is only for format 1.
    v["format_version"] = FORMAT_VERSION.into();
    let err = Facade::from_json(&serde_json::to_vec(&v).unwrap()).unwrap_err();
    assert!(err.to_string().contains("reflectivity"), "{err}");
}

/// A scale that makes the facade too large for the document's camera is refused when the
/// document is made, naming the facade's size; the largest accepted one is valid to load. A
/// document `facade new --metres-per-px 1e5` wrote used to fail every later command.
#[test]
fn a_facade_too_large_to_frame_is_refused_when_made() {
    let photo = |w, h| facade_core::PhotoRef {
        path: "p.png".into(),
        width_px: w,
        height_px: h,
        content_hash: format!("sha256:{}", "0".repeat(64)),
    };
    let e = Facade::new(photo(682, 1024), 1e5).unwrap_err().to_string();
    assert!(
        e.contains("facade size in metres") && e.contains("got 102400000"),
        "{e}"
    );
    let max = facade_core::ranges::CAMERA_DISTANCE_M.max / 1.6;
    let largest = Facade::new(photo(1000, 10), max / 1000.0).expect("the largest facade");
    let dir = tempfile::tempdir().unwrap();
    largest.save(dir.path().join("d.facade")).unwrap();
    let back = Facade::load(dir.path().join("d.facade")).expect("loads back");
    assert_eq!(back, largest);
    assert!(Facade::new(photo(1000, 10), max / 1000.0 * 1.001).is_err());
}
