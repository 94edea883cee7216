//! End-to-end: the real `facade` binary makes, checks and refuses documents, with the contracted
//! exit codes (0 ok, 2 bad input) and messages that name the file.

#[path = "support/cli.rs"]
mod cli;
#[path = "support/within.rs"]
mod within;

use cli::{facade, stderr};
use within::facade_within;

use std::path::{Path, PathBuf};

/// Writes a small gradient PNG.
fn write_photo(path: &Path, w: u32, h: u32) {
    let img = image::RgbImage::from_fn(w, h, |x, y| {
        image::Rgb([(x * 255 / w) as u8, (y * 255 / h) as u8, 128])
    });
    img.save(path).unwrap();
}

fn setup() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    write_photo(&dir.path().join("wall.png"), 64, 48);
    let doc = dir.path().join("wall.facade");
    (dir, doc)
}

#[test]
fn new_then_check() {
    let (dir, doc) = setup();
    let o = facade(&["new", "wall.png"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(doc.exists());
    let o = facade(&["check", "wall.facade"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (
            v["width_px"].as_u64(),
            v["height_px"].as_u64(),
            v["leaves"].as_u64()
        ),
        (Some(64), Some(48), Some(1))
    );
    assert_eq!(
        v["photo"], "wall.png",
        "photo path is relative to the document"
    );
    // Refuses to overwrite without --force.
    let o = facade(&["new", "wall.png"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"));
    // A name that is not a document's is refused as such, not first as existing (--force
    // would only have led to that refusal).
    std::fs::write(dir.path().join("notes.txt"), b"mine").unwrap();
    let o = facade(&["new", "wall.png", "-o", "notes.txt"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("must end in .facade"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("--force"), "{}", stderr(&o));
}

#[test]
fn bad_documents_exit_2_and_name_the_file() {
    let (dir, doc) = setup();
    assert!(facade(&["new", "wall.png"], dir.path()).status.success());
    let good = std::fs::read_to_string(&doc).unwrap();
    let cases = [
        ("truncated", good[..good.len() / 3].to_owned(), "line"),
        (
            "future",
            good.replace(
                &format!("\"format_version\": {}", facade_core::FORMAT_VERSION),
                "\"format_version\": 99",
            ),
            "newer Facade",
        ),
        (
            "negative scale",
            good.replace("\"metres_per_px\": 0.01", "\"metres_per_px\": -0.01"),
            "metres_per_px",
        ),
    ];
    for (name, text, expect) in cases {
        let path = dir
            .path()
            .join(format!("{}.facade", name.replace(' ', "_")));
        std::fs::write(&path, text).unwrap();
        let o = facade(&["check", path.to_str().unwrap()], dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(path.file_name().unwrap().to_str().unwrap()) && err.contains(expect),
            "{name}: {err}"
        );
        assert_eq!(
            err.lines().filter(|l| l.starts_with("error")).count(),
            1,
            "reported once: {err}"
        );
    }
}

#[test]
fn changed_or_missing_photo_exits_2() {
    let (dir, _doc) = setup();
    assert!(facade(&["new", "wall.png"], dir.path()).status.success());
    write_photo(&dir.path().join("wall.png"), 64, 47);
    let o = facade(&["check", "wall.facade"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("changed") && stderr(&o).contains("wall.png"),
        "{}",
        stderr(&o)
    );
    let o = facade(
        &["check", "wall.facade", "--allow-changed-photo"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // Allowed, the change is reported without the advice to allow it.
    assert!(stderr(&o).contains("using it anyway"), "{}", stderr(&o));
    assert!(
        !stderr(&o).contains("--allow-changed-photo"),
        "{}",
        stderr(&o)
    );
    // Its new size is one sentence, said by check and render alike (they used to word it
    // differently).
    let size = "wall.png is 64 x 47 px, but the document records 64 x 48 px; it is stretched \
                over the facade";
    assert!(stderr(&o).contains(size), "{}", stderr(&o));
    let o = facade(
        &[
            "render",
            "wall.facade",
            "--allow-changed-photo",
            "--size",
            "32x18",
            "-o",
            "f.png",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains(size), "{}", stderr(&o));
    std::fs::remove_file(dir.path().join("wall.png")).unwrap();
    let o = facade(&["check", "wall.facade"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("wall.png"), "{}", stderr(&o));
}

#[test]
fn bad_photos_and_usage_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("junk.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    let o = facade(&["new", "junk.png"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("junk.png"), "{}", stderr(&o));
    let o = facade(&["new", "absent.png"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let o = facade(&["frobnicate"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    write_photo(&dir.path().join("ok.png"), 8, 8);
    let o = facade(&["new", "ok.png", "--metres-per-px", "0"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(facade(&["--help"], dir.path()).status.success());
}

#[test]
fn render_refuses_impossible_sizes_with_exit_2() {
    let (dir, _doc) = setup();
    assert!(facade(&["new", "wall.png"], dir.path()).status.success());
    for size in ["0x10", "40000x10"] {
        let o = facade(
            &["render", "wall.facade", "--out", "f.png", "--size", size],
            dir.path(),
        );
        assert_eq!(o.status.code(), Some(2), "{size}: {}", stderr(&o));
    }
    let o = facade(
        &[
            "render",
            "wall.facade",
            "--out",
            "f.png",
            "--backend",
            "nonsense",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // A size the frame takes but whose EXR layers one buffer of the device cannot hold
    // (16 bytes a pixel, 4 GiB here) is refused before rendering, not a panic.
    let o = facade(
        &[
            "render",
            "wall.facade",
            "--out",
            "f.png",
            "--exr",
            "f.exr",
            "--size",
            "16384x16384",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("EXR layers"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert!(!dir.path().join("f.png").exists() && !dir.path().join("f.exr").exists());
}

/// A JPEG of `w x h`, a gradient.
fn write_jpeg(path: &Path, w: u32, h: u32) {
    let img = image::RgbImage::from_fn(w, h, |x, y| {
        image::Rgb([(x * 255 / w) as u8, (y * 255 / h) as u8, 200])
    });
    img.save(path).unwrap();
}

#[test]
fn skies_and_changed_photos_are_read_like_photos() {
    // The sky and a changed photo (--allow-changed-photo) are read as every photo is: a JPEG
    // cut short, a FIFO are refused with exit 2 naming the file (a cut sky used to render
    // with its missing part filled, a FIFO sky to hang).
    let dir = tempfile::tempdir().unwrap();
    write_jpeg(&dir.path().join("wall.jpg"), 64, 48);
    assert!(facade(&["new", "wall.jpg"], dir.path()).status.success());
    write_jpeg(&dir.path().join("sky.jpg"), 256, 128);
    let sky = std::fs::read(dir.path().join("sky.jpg")).unwrap();
    std::fs::write(dir.path().join("cut.jpg"), &sky[..sky.len() / 2]).unwrap();
    assert!(
        std::process::Command::new("mkfifo")
            .arg(dir.path().join("pipe.jpg"))
            .status()
            .unwrap()
            .success()
    );
    let render = |sky: &str| {
        facade_within(
            &[
                "render",
                "wall.facade",
                "--out",
                "f.png",
                "--size",
                "32x24",
                "--sky",
                sky,
            ],
            dir.path(),
            std::time::Duration::from_secs(120),
        )
    };
    for (bad, want) in [
        ("cut.jpg", "truncated"),
        ("pipe.jpg", "not a regular file"),
        ("none.jpg", "No such file"),
    ] {
        let o = render(bad);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(bad) && e.contains(want), "{e}");
        // The file is named once, by the message that says it is the sky.
        assert_eq!(e.matches(bad).count(), 1, "{e}");
        assert!(!dir.path().join("f.png").exists());
    }
    let o = render("sky.jpg");
    assert!(o.status.success(), "the whole sky renders: {}", stderr(&o));
    assert!(stderr(&o).contains("wrote f.png"), "{}", stderr(&o));
    assert!(dir.path().join("f.png").exists());

    // The document's photo cut short, used with --allow-changed-photo.
    let photo = std::fs::read(dir.path().join("wall.jpg")).unwrap();
    std::fs::write(dir.path().join("wall.jpg"), &photo[..photo.len() / 2]).unwrap();
    for args in [
        vec![
            "render",
            "wall.facade",
            "--out",
            "g.png",
            "--size",
            "32x24",
            "--allow-changed-photo",
        ],
        vec![
            "export",
            "wall.facade",
            "--gltf",
            "g.glb",
            "--allow-changed-photo",
        ],
    ] {
        let o = facade(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("wall.jpg") && e.contains("truncated"),
            "{args:?}: {e}"
        );
    }
    assert!(!dir.path().join("g.png").exists() && !dir.path().join("g.glb").exists());
}

#[test]
fn bench_accuracy_writes_its_four_files_and_refuses_bad_flags() {
    let (dir, _doc) = setup();
    assert!(facade(&["new", "wall.png"], dir.path()).status.success());
    let quick = [
        "bench",
        "accuracy",
        "wall.facade",
        "--size",
        "32x18",
        "--rays",
        "4",
        "--frames",
        "1",
        "--out",
        "b",
    ];
    let o = facade(&quick, dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    for name in [
        "accuracy.md",
        "accuracy.csv",
        "accuracy.svg",
        "accuracy_ao.png",
    ] {
        let path = dir.path().join("b").join(name);
        assert!(path.metadata().is_ok_and(|m| m.len() > 0), "{name} missing");
    }
    let md = std::fs::read_to_string(dir.path().join("b/accuracy.md")).unwrap();
    assert!(
        md.contains("Adapter: ") && md.contains("| ssao_samples | 4 |"),
        "{md}"
    );
    for (flag, value) in [("--frames", "0"), ("--rays", "0"), ("--size", "0x9")] {
        let mut args = quick.to_vec();
        let i = args.iter().position(|a| *a == flag).unwrap();
        args[i + 1] = value;
        let o = facade(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(flag.trim_start_matches('-')),
            "{}",
            stderr(&o)
        );
    }
    // The output policy, checked before any work: existing results need --force, and --out
    // must be a folder (a document there is refused and left as it was).
    let md_before = std::fs::read(dir.path().join("b/accuracy.md")).unwrap();
    let o = facade(&quick, dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("b/accuracy.md")).unwrap(),
        md_before,
        "a refused run leaves the results"
    );
    let mut forced = quick.to_vec();
    forced.push("--force");
    let o = facade(&forced, dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let doc_before = std::fs::read(dir.path().join("wall.facade")).unwrap();
    let mut onto_file = quick.to_vec();
    let i = onto_file.iter().position(|a| *a == "--out").unwrap();
    onto_file[i + 1] = "wall.facade";
    let o = facade(&onto_file, dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a folder"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("wall.facade")).unwrap(),
        doc_before
    );
}

#[test]
fn every_command_shares_one_photo_size_limit() {
    // 20000 px wide is over the shared limit of 16384 px a side: new, split and build refuse it
    // from its header, and render refuses it before decoding when it replaces a document's
    // photo (it used to decode photos without any limit).
    let (dir, _doc) = setup();
    assert!(facade(&["new", "wall.png"], dir.path()).status.success());
    write_photo(&dir.path().join("wide.png"), 20_000, 2);
    for args in [
        vec!["new", "wide.png", "--out", "wide.facade"],
        vec!["split", "wide.png", "--json"],
        vec!["build", "wide.png", "--out", "wide.facade"],
    ] {
        let o = facade(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("wide.png"), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("16384"), "{args:?}: {}", stderr(&o));
    }
    std::fs::copy(dir.path().join("wide.png"), dir.path().join("wall.png")).unwrap();
    let o = facade(
        &[
            "render",
            "wall.facade",
            "--out",
            "f.png",
            "--allow-changed-photo",
            "--size",
            "32x18",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("wall.png"), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("16384"),
        "the same limit, named: {}",
        stderr(&o)
    );
    assert!(!dir.path().join("f.png").exists());
    for args in [
        vec![
            "export",
            "wall.facade",
            "--gltf",
            "w.glb",
            "--allow-changed-photo",
        ],
        vec!["check", "wall.facade", "--allow-changed-photo"],
    ] {
        let o = facade(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("16384"), "{args:?}: {}", stderr(&o));
    }
}

/// Issue 13, finding 10 (a, b, h): documents that are not objects, rectangles with the wrong
/// count and an out-of-range `next_id` are refused with messages that say what is wrong.
#[test]
fn malformed_documents_say_what_is_wrong() {
    let (dir, doc) = setup();
    assert!(facade(&["new", "wall.png"], dir.path()).status.success());
    let good = std::fs::read_to_string(&doc).unwrap();
    let cases: Vec<(String, &str)> = vec![
        ("null".into(), "found null"),
        ("[]".into(), "found an array"),
        ("1".into(), "found a number"),
        (
            good.replacen(
                "\"rect\": [0.0, 0.0, 64.0, 48.0]",
                "\"rect\": [0.0, 0.0, 64.0, 48.0, 1.0]",
                1,
            ),
            "a rectangle is 4 numbers [x0, y0, x1, y1], found 5",
        ),
        (
            {
                let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
                v["next_id"] = serde_json::json!(u64::MAX);
                v.to_string()
            },
            "next_id",
        ),
    ];
    for (text, want) in cases {
        assert_ne!(text, good, "the case must change the document");
        std::fs::write(dir.path().join("bad.facade"), &text).unwrap();
        let o = facade(&["check", "bad.facade"], dir.path());
        assert_eq!(o.status.code(), Some(2), "{text:.60}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("bad.facade") && e.contains(want), "{e}");
        assert!(!e.contains("Probe"), "{e}");
    }
}

/// Issue 13, findings 2, 3 and 4, the sub-cases the other tests leave out: `export` onto the
/// photo, `split --out` over an existing document, `render` of a document whose photo is a
/// device, and `check` of a document whose photo is text even with --allow-changed-photo.
#[test]
fn more_inputs_are_never_replaced_or_read_as_photos() {
    let (dir, doc) = setup();
    assert!(facade(&["new", "wall.png"], dir.path()).status.success());
    let photo = std::fs::read(dir.path().join("wall.png")).unwrap();
    // export onto the photo (renamed .glb so only the input rule can refuse it).
    std::fs::copy(dir.path().join("wall.png"), dir.path().join("photo.glb")).unwrap();
    let o = facade(&["new", "photo.glb", "--out", "pg.facade"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = facade(
        &["export", "pg.facade", "--gltf", "photo.glb", "--force"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("input"), "{}", stderr(&o));
    assert_eq!(std::fs::read(dir.path().join("photo.glb")).unwrap(), photo);
    assert_eq!(std::fs::read(dir.path().join("wall.png")).unwrap(), photo);
    // split --out over an existing document needs --force.
    let o = facade(&["split", "wall.png", "--out", "wall.facade"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    // A document whose photo is /dev/urandom: refused at once by check and render.
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&doc).unwrap()).unwrap();
    v["photo"]["path"] = serde_json::json!("/dev/urandom");
    std::fs::write(dir.path().join("dev.facade"), v.to_string()).unwrap();
    for args in [
        vec!["check", "dev.facade", "--allow-changed-photo"],
        vec!["render", "dev.facade", "--out", "dev.png"],
    ] {
        let start = std::time::Instant::now();
        let o = facade(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("/dev/urandom"), "{}", stderr(&o));
        assert!(start.elapsed() < std::time::Duration::from_secs(60));
    }
    // A text file in place of the photo, even with --allow-changed-photo.
    std::fs::write(dir.path().join("wall.png"), "not a photo at all").unwrap();
    let o = facade(
        &["check", "wall.facade", "--allow-changed-photo"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot decode"), "{}", stderr(&o));
}

/// Issue 13, item 4: the ranges the render flags' help states are the document's own (one
/// definition in facade_core::ranges).
#[test]
fn render_help_states_the_document_ranges() {
    let dir = tempfile::tempdir().unwrap();
    let o = facade(&["render", "--help"], dir.path());
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout).into_owned();
    for b in [
        facade_core::ranges::CAMERA_PITCH_DEG,
        facade_core::ranges::CAMERA_FOV_DEG,
    ] {
        assert!(
            help.contains(&b.text()),
            "help lacks {} {}: {help}",
            b.what,
            b.text()
        );
    }
}

#[test]
fn pass_settings_in_a_document_are_checked_and_run_the_pass() {
    let (dir, doc_path) = setup();
    assert!(facade(&["new", "wall.png"], dir.path()).status.success());
    let with_effect = |name: &str, pass: &str, key: &str, value: facade_core::EffectValue| {
        let mut doc = facade_core::Facade::load(&doc_path).unwrap();
        let mut r = doc.render_settings().clone();
        r.set_effect(pass, key, value);
        doc.set_render_settings(r).unwrap();
        let path = dir.path().join(format!("{name}.facade"));
        doc.save(&path).unwrap();
        path
    };
    use facade_core::EffectValue::{Number, Switch};
    let on = with_effect("fxaa", "fxaa", "enabled", Switch(true));
    let o = facade(
        &[
            "render",
            on.to_str().unwrap(),
            "--out",
            "f.png",
            "--size",
            "64x48",
            "--stats",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let stats: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ran: Vec<&str> = stats["passes"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p["pass"].as_str())
        .collect();
    assert!(ran.contains(&"fxaa"), "{ran:?}");
    for (name, pass, key, value, expect) in [
        (
            "unknown_pass",
            "bloom",
            "enabled",
            Switch(true),
            "no pass is named",
        ),
        (
            "unknown_key",
            "fxaa",
            "strength",
            Number(1.0),
            "no such setting",
        ),
        (
            "out_of_range",
            "fxaa",
            "edge_threshold",
            Number(0.9),
            "edge threshold",
        ),
        (
            "wrong_kind",
            "fxaa",
            "enabled",
            Number(1.0),
            "true or false",
        ),
    ] {
        let path = with_effect(name, pass, key, value);
        for command in ["check", "render"] {
            let o = facade(
                &[command, path.to_str().unwrap(), "--out", "x.png"]
                    [..if command == "check" { 2 } else { 4 }],
                dir.path(),
            );
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{command} {name}: {err}");
            assert!(
                err.contains(&format!("{name}.facade")) && err.contains(expect),
                "{command} {name}: {err}"
            );
        }
    }
}

#[test]
fn a_wgpu_backend_that_names_no_backend_is_refused_clearly() {
    // WGPU_BACKEND=foo used to select no backend at all, and the message then said no driver
    // was installed; it is the variable's value that is wrong (exit 2), and it says so.
    let dir = tempfile::tempdir().unwrap();
    write_jpeg(&dir.path().join("wall.jpg"), 64, 48);
    assert!(facade(&["new", "wall.jpg"], dir.path()).status.success());
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_facade"))
        .args(["render", "wall.facade", "--out", "f.png", "--size", "32x24"])
        .env("WGPU_BACKEND", "foo")
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("WGPU_BACKEND=\"foo\" names no backend"), "{e}");
    assert!(!e.contains("Install a driver"), "{e}");
    assert!(!dir.path().join("f.png").exists());
}

#[test]
fn check_reports_the_files_own_format() {
    // A format-1 document reads as the current format; check says which format the file is.
    let (dir, doc) = setup();
    assert!(facade(&["new", "wall.png"], dir.path()).status.success());
    let current = facade(&["check", "wall.facade"], dir.path());
    assert!(current.status.success(), "{}", stderr(&current));
    let v: serde_json::Value = serde_json::from_slice(&current.stdout).unwrap();
    assert_eq!(v["format_version"], facade_core::FORMAT_VERSION);
    assert!(v.get("reads_as_format_version").is_none(), "{v}");
    let good = std::fs::read_to_string(&doc).unwrap();
    let old = good.replace(
        &format!("\"format_version\": {}", facade_core::FORMAT_VERSION),
        "\"format_version\": 1",
    );
    assert_ne!(old, good);
    std::fs::write(&doc, old).unwrap();
    let o = facade(&["check", "wall.facade"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["format_version"], 1, "{v}");
    assert_eq!(
        v["reads_as_format_version"],
        facade_core::FORMAT_VERSION,
        "{v}"
    );
    assert!(stderr(&o).contains("is format 1"), "{}", stderr(&o));
}

#[test]
fn the_editor_refuses_a_cut_photo_before_opening_a_window() {
    // `facade edit cut.jpg` used to open a half-grey photo as a new document; the photo is
    // decoded first, as `new` does, so it exits 2 naming the file (no display is needed).
    let dir = tempfile::tempdir().unwrap();
    write_jpeg(&dir.path().join("whole.jpg"), 256, 128);
    let bytes = std::fs::read(dir.path().join("whole.jpg")).unwrap();
    std::fs::write(dir.path().join("cut.jpg"), &bytes[..bytes.len() / 2]).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_facade"))
        .args(["edit", "cut.jpg"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("cut.jpg") && e.contains("truncated"), "{e}");
}

/// An output in a place nobody may create files (procfs, sysfs: refused even to root) is the
/// user's to fix, exit 2 naming the path, from every command that writes one file; rectify and
/// new used to exit 1 there while build's `--out-dir` exited 2.
#[test]
fn an_output_where_no_file_can_be_made_exits_2_from_every_command() {
    let (dir, _doc) = setup();
    assert!(facade(&["new", "wall.png"], dir.path()).status.success());
    for args in [
        &["new", "wall.png", "-o", "/proc/facade-test.facade"][..],
        &[
            "rectify",
            "wall.png",
            "--corners",
            "2,2,60,2,60,44,2,44",
            "-o",
            "/proc/facade-test.png",
        ],
        &["rules", "wall.facade", "-o", "/proc/facade-test.cga"],
        &["export", "wall.facade", "-o", "/sys/facade-test.glb"],
    ] {
        let o = facade(args, dir.path());
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains("facade-test"), "{args:?}: {e}");
    }
    // With two outputs, the second's folder is tried before the first is written: the PNG is
    // not left behind by a render whose EXR cannot be written.
    let o = facade(
        &[
            "render",
            "wall.facade",
            "--size",
            "32x18",
            "-o",
            "f.png",
            "--exr",
            "/sys/facade-test.exr",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("/sys/facade-test.exr"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("f.png").exists());
}

/// A scale that makes the facade too large to frame is refused by `new` (which used to write
/// a document every other command refused) and by `build`, saying it once (the core's error
/// used to be printed twice, as the build error's message and again as its cause).
#[test]
fn a_facade_too_large_to_frame_is_refused_once_and_nothing_is_written() {
    let (dir, _doc) = setup();
    let o = facade(&["new", "wall.png", "--metres-per-px", "1e5"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("facade size in metres"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("wall.facade").exists());
    write_photo(&dir.path().join("needle.png"), 2, 8000);
    let o = facade(&["build", "needle.png", "--width-m", "10000"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(
        stderr(&o).matches("facade size in metres").count(),
        1,
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("needle.facade").exists());
}

/// `split --out` refuses a scale its document cannot have before it finds and prints lines,
/// saying it once; and its working size has a bound, as build's has.
#[test]
fn split_refuses_an_impossible_scale_before_its_work() {
    let (dir, _doc) = setup();
    for mpp in ["1e5", "1e7"] {
        let o = facade(
            &[
                "split",
                "wall.png",
                "--out",
                "s.facade",
                "--metres-per-px",
                mpp,
            ],
            dir.path(),
        );
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(o.stdout.is_empty(), "nothing printed as if it worked");
        assert_eq!(
            stderr(&o).matches("must lie in").count(),
            1,
            "{}",
            stderr(&o)
        );
        assert!(!dir.path().join("s.facade").exists());
    }
    // A document that cannot be written is refused before the lines are printed too.
    let o = facade(
        &["split", "wall.png", "--out", "/proc/facade-test.facade"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "nothing printed as if it worked");
    let o = facade(
        &["split", "wall.png", "--json", "--work-px", "100000"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
