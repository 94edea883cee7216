//! End-to-end: `facade build` on generated facades, its batch behaviour (resume, shards) and
//! the output and input policy it applies (never replace an input or a special file, refuse
//! special and oversized inputs before reading them).

#[path = "support/cli.rs"]
mod cli;
#[path = "support/photos.rs"]
mod photos;
#[path = "support/within.rs"]
mod within;

use cli::{facade, stderr};
use photos::write_facade_photo;
use within::facade_within;

use std::process::Command;
use std::time::Duration;

use facade_split::synth::{SynthSpec, generate};

#[test]
fn build_writes_a_modeled_document_that_checks_and_exports() {
    let dir = tempfile::tempdir().unwrap();
    write_facade_photo(&dir.path().join("front.png"), 1);
    let o = facade(&["build", "front.png", "--json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let line: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON line");
    for key in [
        "image", "width", "height", "splits_x", "splits_y", "windows", "doors", "build_ms",
    ] {
        assert!(line.get(key).is_some(), "missing {key} in {line}");
    }
    assert_eq!(line["image"], "front.png");
    let windows = line["windows"].as_array().expect("windows");
    assert!(windows.len() >= 10, "{} windows", windows.len());
    assert!(stderr(&o).contains("1 built, 0 skipped"), "{}", stderr(&o));
    let o = facade(&["check", "front.facade"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = facade(
        &["export", "front.facade", "--gltf", "front.glb"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("wrote front.glb"), "{}", stderr(&o));
    assert!(dir.path().join("front.glb").metadata().unwrap().len() > 1000);
    // Resumable: the document exists, so the photo is skipped; --force rebuilds it.
    let o = facade(&["build", "front.png", "--json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    assert!(stderr(&o).contains("0 built, 1 skipped"), "{}", stderr(&o));
    let o = facade(&["build", "front.png", "--force"], dir.path());
    assert!(
        o.status.success() && stderr(&o).contains("1 built"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn three_shards_give_exactly_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let photos = dir.path().join("photos");
    std::fs::create_dir(&photos).unwrap();
    for seed in 1..=5 {
        write_facade_photo(&photos.join(format!("f{seed}.png")), seed);
    }
    let photos_abs = photos.display().to_string();
    let o = facade(&["build", &photos_abs, "--out-dir", "single"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let mut counts = Vec::new();
    for k in 0..3 {
        let shard = format!("{k}/3");
        let o = facade(
            &[
                "build",
                &photos_abs,
                "--out-dir",
                "sharded",
                "--shard",
                &shard,
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        counts.push(stderr(&o));
    }
    let list = |d: &str| {
        let mut v: Vec<String> = std::fs::read_dir(dir.path().join(d))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(list("single").len(), 5);
    assert_eq!(list("single"), list("sharded"), "shard outputs: {counts:?}");
    for name in list("single") {
        let a = std::fs::read(dir.path().join("single").join(&name)).unwrap();
        let b = std::fs::read(dir.path().join("sharded").join(&name)).unwrap();
        assert!(
            a == b,
            "{name} differs between the single run and the shards"
        );
    }
    let o = facade(&["build", &photos_abs, "--shard", "3/3"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn outputs_never_replace_an_input_or_a_special_file() {
    let dir = tempfile::tempdir().unwrap();
    let photo = dir.path().join("front.png");
    write_facade_photo(&photo, 2);
    let before = std::fs::read(&photo).unwrap();
    let o = facade(
        &["build", "front.png", "--out", "front.png", "--force"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("front.png"), "{}", stderr(&o));
    assert!(stderr(&o).contains("it is the input"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(&photo).unwrap(),
        before,
        "the photo was replaced"
    );

    let fifo = dir.path().join("pipe.facade");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let o = facade_within(
        &["build", "front.png", "--out", "pipe.facade", "--force"],
        dir.path(),
        Duration::from_secs(20),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("FIFO"), "{}", stderr(&o));
    assert!(fifo.symlink_metadata().unwrap().file_type().is_fifo_like());

    std::os::unix::fs::symlink("elsewhere.facade", dir.path().join("link.facade")).unwrap();
    let o = facade(
        &["build", "front.png", "--out", "link.facade", "--force"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("symbolic link"), "{}", stderr(&o));
    assert!(!dir.path().join("elsewhere.facade").exists());

    let o = facade(
        &["build", "front.png", "--out", "no/such/folder/x.facade"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

trait FifoLike {
    fn is_fifo_like(&self) -> bool;
}

impl FifoLike for std::fs::FileType {
    fn is_fifo_like(&self) -> bool {
        use std::os::unix::fs::FileTypeExt as _;
        self.is_fifo()
    }
}

/// A PNG claiming `w` x `h` px, with valid CRCs and an empty image data chunk.
fn png_header(w: u32, h: u32) -> Vec<u8> {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = 0xffff_ffffu32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend_from_slice(&13u32.to_be_bytes());
    png.extend_from_slice(&ihdr);
    png.extend_from_slice(&crc32(&ihdr).to_be_bytes());
    for chunk in [&b"IDAT"[..], &b"IEND"[..]] {
        png.extend_from_slice(&0u32.to_be_bytes());
        png.extend_from_slice(chunk);
        png.extend_from_slice(&crc32(chunk).to_be_bytes());
    }
    png
}

#[test]
fn bad_inputs_are_refused_with_exit_2_and_never_hang() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("huge.png"), png_header(20_000, 20_000)).unwrap();
    let o = facade_within(&["build", "huge.png"], dir.path(), Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("huge.png") && stderr(&o).contains("too large"),
        "{}",
        stderr(&o)
    );

    write_facade_photo(&dir.path().join("cut.png"), 3);
    let bytes = std::fs::read(dir.path().join("cut.png")).unwrap();
    std::fs::write(dir.path().join("cut.png"), &bytes[..bytes.len() / 2]).unwrap();
    let o = facade(&["build", "cut.png"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("cut.png"), "{}", stderr(&o));
    assert!(!dir.path().join("cut.facade").exists());

    let fifo = dir.path().join("pipe.png");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let o = facade_within(
        &["build", "pipe.png", "--out", "p.facade"],
        dir.path(),
        Duration::from_secs(20),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
    // `split` reads its images the same way (it used to open a FIFO and wait on it).
    for args in [&["split", "pipe.png"][..], &["split", "pipe.png", "--json"]] {
        let o = facade_within(args, dir.path(), Duration::from_secs(20));
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
        assert!(stderr(&o).contains("pipe.png"), "{}", stderr(&o));
    }

    for bad in [
        ["--storey-m", "nan"],
        ["--window-recess-m", "-1"],
        ["--width-m", "0"],
    ] {
        write_facade_photo(&dir.path().join("ok.png"), 4);
        let o = facade(&["build", "ok.png", bad[0], bad[1]], dir.path());
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(&bad[0][2..]), "{bad:?}: {}", stderr(&o));
    }
    // A huge value is echoed as the user wrote it, not in 309 digits.
    let o = facade(&["build", "ok.png", "--width-m", "1e308"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("got 1e308"), "{}", stderr(&o));
    assert!(stderr(&o).len() < 200, "{}", stderr(&o));
}

/// The same output policy in `new`, `split --out`, `render` and `export`: inputs and special
/// files are never replaced, the extension names the format, every output is checked before
/// any work.
#[test]
fn every_command_that_writes_follows_the_output_policy() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_facade_photo(&d.join("wall.png"), 5);
    let photo = std::fs::read(d.join("wall.png")).unwrap();
    let ok = facade(&["new", "wall.png"], d);
    assert!(ok.status.success(), "{}", stderr(&ok));
    let doc = std::fs::read(d.join("wall.facade")).unwrap();
    let refused = |args: &[&str], what: &str| {
        let o = facade_within(args, d, Duration::from_secs(60));
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{args:?}: {}", stderr(&o));
    };
    refused(
        &["split", "wall.png", "--out", "wall.png", "--force"],
        "it is the input",
    );
    refused(
        &["new", "wall.png", "--out", "wall.png", "--force"],
        "it is the input",
    );
    refused(&["split", "wall.png", "--groups"], "--groups needs --out");
    // A document is written as .facade only: not as an image's or another format's name.
    refused(
        &["build", "wall.png", "--out", "b.png"],
        "must end in .facade",
    );
    refused(
        &["new", "wall.png", "--out", "n.json"],
        "must end in .facade",
    );
    refused(&["split", "wall.png", "--out", "s"], "must end in .facade");
    for name in ["b.png", "n.json", "s"] {
        assert!(!d.join(name).exists(), "{name} was written");
    }
    let upper = facade(&["new", "wall.png", "--out", "Upper.FACADE"], d);
    assert!(upper.status.success(), "{}", stderr(&upper));
    // A document under another extension, named as its own output.
    std::fs::copy(d.join("wall.facade"), d.join("scene.glb")).unwrap();
    refused(
        &["export", "scene.glb", "--gltf", "scene.glb", "--force"],
        "it is the input",
    );
    std::fs::copy(d.join("wall.facade"), d.join("doc.png")).unwrap();
    refused(
        &["render", "doc.png", "--out", "doc.png", "--force"],
        "it is the input",
    );
    refused(
        &["render", "wall.facade", "--out", "wall.jpg"],
        "must end in .png",
    );
    refused(
        &["render", "wall.facade", "--out", "a.png", "--exr", "a.png"],
        "must end in .exr",
    );
    refused(
        &["export", "wall.facade", "--gltf", "model.gltf"],
        "must end in .glb",
    );
    // Checked before the work: nothing is written when one output is refused.
    refused(
        &[
            "render",
            "wall.facade",
            "--out",
            "ok.png",
            "--exr",
            "nope/x.exr",
        ],
        "does not exist",
    );
    assert!(
        !d.join("ok.png").exists(),
        "render wrote ok.png before refusing nope/x.exr"
    );
    assert!(
        Command::new("mkfifo")
            .arg(d.join("pipe.png"))
            .status()
            .unwrap()
            .success()
    );
    refused(
        &["render", "wall.facade", "--out", "pipe.png", "--force"],
        "FIFO",
    );
    assert_eq!(
        std::fs::read(d.join("wall.png")).unwrap(),
        photo,
        "the photo changed"
    );
    assert_eq!(
        std::fs::read(d.join("wall.facade")).unwrap(),
        doc,
        "the document changed"
    );
    // An existing output needs --force, the same rule everywhere.
    std::fs::write(d.join("frame.png"), b"keep").unwrap();
    let render = [
        "render",
        "wall.facade",
        "--out",
        "frame.png",
        "--size",
        "64x36",
    ];
    refused(&render, "--force");
    assert_eq!(std::fs::read(d.join("frame.png")).unwrap(), b"keep");
    let o = facade(&[&render[..], &["--force"]].concat(), d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read(d.join("frame.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
}

/// A batch whose photos would give one document twice, or one that asks for --corners over
/// several photos, is refused before any work: the message names both photos, and no output
/// folder is left behind.
#[test]
fn a_refused_batch_names_the_clash_and_leaves_no_folder() {
    let dir = tempfile::tempdir().unwrap();
    for d in ["d1", "d2"] {
        std::fs::create_dir(dir.path().join(d)).unwrap();
        write_facade_photo(&dir.path().join(d).join("a.png"), 6);
    }
    let o = facade(&["build", "d1", "d2", "--out-dir", "coll"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("d1/a.png and d2/a.png would both be built as coll/a.facade"),
        "{e}"
    );
    assert!(!dir.path().join("coll").exists());
    let corners = "0,0,10,0,10,10,0,10";
    let o = facade(
        &["build", "d1", "d2", "--corners", corners, "--out-dir", "mc"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!dir.path().join("mc").exists());
}

/// `--verbose` prints the log's information lines (the scale and why) on stderr; without it
/// only the summary.
#[test]
fn verbose_says_how_the_scale_was_chosen() {
    let dir = tempfile::tempdir().unwrap();
    write_facade_photo(&dir.path().join("f.png"), 6);
    let o = facade(&["build", "f.png", "-v"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("INFO") && e.contains("m/px from the median storey pitch"),
        "{e}"
    );
    let o = facade(&["build", "f.png", "--force"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("INFO"), "{}", stderr(&o));
}

/// A --json line that cannot be written (standard output on a full disk) is a runtime
/// failure (exit 1) that stops the batch; the photo is counted as built, its document is
/// written, and a rerun skips it.
#[test]
fn a_full_standard_output_stops_the_batch_and_keeps_the_documents() {
    let dir = tempfile::tempdir().unwrap();
    write_facade_photo(&dir.path().join("f.png"), 6);
    write_facade_photo(&dir.path().join("g.png"), 5);
    let o = Command::new(env!("CARGO_BIN_EXE_facade"))
        .args(["build", "f.png", "g.png", "--json"])
        .current_dir(dir.path())
        .stdout(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("1 built, 0 skipped, 0 failed") && e.contains("No space left"),
        "{e}"
    );
    assert!(dir.path().join("f.facade").exists());
    assert!(!dir.path().join("g.facade").exists());
    let o = facade(&["build", "f.png", "g.png", "--json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 1);
    assert!(stderr(&o).contains("1 built, 1 skipped"), "{}", stderr(&o));
}

/// A FIFO named like a photo in a batch's folder fails with its reason and is counted; it
/// neither hangs the batch nor vanishes from it.
#[test]
fn a_fifo_in_a_folder_fails_alone_and_is_counted() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("in")).unwrap();
    write_facade_photo(&dir.path().join("in/good.png"), 6);
    let made = Command::new("mkfifo")
        .arg(dir.path().join("in/pipe.jpg"))
        .status()
        .unwrap();
    assert!(made.success());
    let o = facade_within(
        &["build", "in", "--out-dir", "out"],
        dir.path(),
        Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("pipe.jpg") && e.contains("FIFO"), "{e}");
    assert!(e.contains("1 built, 0 skipped, 1 failed"), "{e}");
    assert!(dir.path().join("out/good.facade").exists());
}

/// Documents store paths as text: a photo path that is not UTF-8 is refused with a message
/// (exit 2), never a panic, in every command that writes a document.
#[test]
fn non_utf8_photo_paths_are_refused_not_a_panic() {
    use std::os::unix::ffi::OsStrExt as _;
    let dir = tempfile::tempdir().unwrap();
    let name = std::ffi::OsStr::from_bytes(b"bad\xff.png");
    write_facade_photo(&dir.path().join(name), 6);
    for cmd in [&["new"][..], &["split"][..], &["build"][..]] {
        let o = Command::new(env!("CARGO_BIN_EXE_facade"))
            .args(cmd)
            .arg(name)
            .args(["--out", "x.facade"])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{cmd:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("not valid UTF-8"),
            "{cmd:?}: {}",
            stderr(&o)
        );
    }
    assert!(!dir.path().join("x.facade").exists());
    // In a folder, that photo fails and the batch goes on.
    write_facade_photo(&dir.path().join("good.png"), 6);
    let o = Command::new(env!("CARGO_BIN_EXE_facade"))
        .args(["build", ".", "--out-dir", "out"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("not valid UTF-8") && e.contains("1 built, 0 skipped, 1 failed"),
        "{e}"
    );
    assert!(dir.path().join("out/good.facade").exists());
    // An --out-dir that is a file is named as such (exit 2), and the file is kept.
    std::fs::write(dir.path().join("taken.facade"), b"mine").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_facade"))
        .args(["build", "good.png", "--out-dir", "taken.facade"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("taken.facade is not a folder"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read(dir.path().join("taken.facade")).unwrap(),
        b"mine"
    );
}

/// Special files never hang a read: a FIFO document, and documents whose photo is a FIFO or
/// `/dev/zero`; `check` decodes the photo, so a cut photo fails there.
#[test]
fn special_files_never_hang_and_check_decodes_the_photo() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_facade_photo(&d.join("wall.png"), 7);
    assert!(facade(&["new", "wall.png"], d).status.success());
    let text = std::fs::read_to_string(d.join("wall.facade")).unwrap();
    assert!(
        Command::new("mkfifo")
            .arg(d.join("fifo.facade"))
            .status()
            .unwrap()
            .success()
    );
    assert!(
        Command::new("mkfifo")
            .arg(d.join("fifo.png"))
            .status()
            .unwrap()
            .success()
    );
    let o = facade_within(&["check", "fifo.facade"], d, Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
    for photo in ["fifo.png", "/dev/zero"] {
        let bad = text.replace("\"wall.png\"", &format!("{photo:?}"));
        std::fs::write(d.join("special.facade"), bad).unwrap();
        for cmd in [
            &["check", "special.facade"][..],
            &["export", "special.facade", "--gltf", "s.glb"][..],
        ] {
            let o = facade_within(cmd, d, Duration::from_secs(20));
            assert_eq!(o.status.code(), Some(2), "{photo} {cmd:?}: {}", stderr(&o));
        }
    }
    // A photo cut after the document was made: check fails (allowing the changed hash).
    let bytes = std::fs::read(d.join("wall.png")).unwrap();
    std::fs::write(d.join("wall.png"), &bytes[..bytes.len() / 2]).unwrap();
    let o = facade(&["check", "wall.facade", "--allow-changed-photo"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("wall.png"), "{}", stderr(&o));
}

/// Camera flags are checked against the document's camera ranges; tiny photos never become
/// documents that `check` would then reject.
#[test]
fn camera_flags_and_tiny_photos_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_facade_photo(&d.join("wall.png"), 8);
    assert!(facade(&["new", "wall.png"], d).status.success());
    let cases: [&[&str]; 9] = [
        &["--fov", "0"],
        &["--fov", "nan"],
        &["--fov", "inf"],
        &["--pitch", "91"],
        &["--yaw", "nan"],
        &["--distance", "0"],
        &["--distance", "-5"],
        &["--distance", "1e30"],
        &["--target", "1e30,0,0"],
    ];
    for flags in cases {
        let mut args = vec!["render", "wall.facade", "--out", "f.png", "--size", "32x18"];
        args.extend_from_slice(flags);
        let o = facade(&args, d);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("camera"), "{flags:?}: {}", stderr(&o));
        assert!(!d.join("f.png").exists(), "{flags:?} wrote an image");
    }
    for (w, h) in [(1, 1), (1, 500), (500, 1)] {
        let name = format!("tiny{w}x{h}.png");
        image::GrayImage::from_pixel(w, h, image::Luma([128]))
            .save(d.join(&name))
            .unwrap();
        for cmd in ["new", "split"] {
            let o = facade(&[cmd, &name, "--out", "t.facade"], d);
            assert_eq!(o.status.code(), Some(2), "{cmd} {name}: {}", stderr(&o));
            assert!(
                stderr(&o).contains("at least 2 px"),
                "{cmd} {name}: {}",
                stderr(&o)
            );
        }
    }
    assert!(!d.join("t.facade").exists());
}

/// Truncated JPEGs are refused, not silently filled in by the decoder.
#[test]
fn truncated_jpegs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let rgb = generate(&SynthSpec {
        width_px: 320,
        height_px: 240,
        seed: 9,
        ..SynthSpec::default()
    })
    .rgb;
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90)
        .encode_image(&rgb)
        .unwrap();
    std::fs::write(d.join("whole.jpg"), &jpeg).unwrap();
    let o = facade(&["split", "whole.jpg", "--json"], d);
    assert!(o.status.success(), "a whole JPEG splits: {}", stderr(&o));
    for (name, len) in [("half.jpg", jpeg.len() / 2), ("prefix.jpg", 700)] {
        std::fs::write(d.join(name), &jpeg[..len]).unwrap();
        for cmd in [
            &["split", name, "--json"][..],
            &["build", name][..],
            &["new", name][..],
        ] {
            let o = facade(cmd, d);
            assert_eq!(o.status.code(), Some(2), "{cmd:?}: {}", stderr(&o));
            assert!(stderr(&o).contains(name), "{cmd:?}: {}", stderr(&o));
        }
    }
}

/// Issue 13, finding 9: half of a progressive JPEG (written by Pillow: this crate's encoder
/// writes baseline only) is refused like a baseline one.
#[test]
fn truncated_progressive_jpegs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_facade_photo(&d.join("src.png"), 3);
    let made = Command::new("python3")
        .args([
            "-c",
            "import sys; from PIL import Image; Image.open(sys.argv[1]).save(sys.argv[2], progressive=True, quality=90)",
            "src.png",
            "prog.jpg",
        ])
        .current_dir(d)
        .status()
        .expect("python3 with Pillow (scripts/setup installs it)");
    assert!(made.success(), "Pillow wrote the progressive JPEG");
    let jpeg = std::fs::read(d.join("prog.jpg")).unwrap();
    // Progressive: a SOF2 marker.
    assert!(
        jpeg.windows(2).any(|w| w == [0xFF, 0xC2]),
        "not progressive"
    );
    let o = facade(&["split", "prog.jpg", "--json"], d);
    assert!(o.status.success(), "the whole file splits: {}", stderr(&o));
    std::fs::write(d.join("half.jpg"), &jpeg[..jpeg.len() / 2]).unwrap();
    for cmd in [
        &["split", "half.jpg", "--json"][..],
        &["split", "half.jpg", "--out", "h.facade"][..],
        &["build", "half.jpg"][..],
        &["new", "half.jpg"][..],
    ] {
        let o = facade(cmd, d);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("half.jpg"), "{cmd:?}: {}", stderr(&o));
    }
}

/// Issue 13, finding 10e: an empty folder in a batch is reported and skipped like a bad file;
/// the rest of the batch still runs, and the exit code says something failed.
#[test]
fn an_empty_folder_is_skipped_like_a_bad_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("empty")).unwrap();
    std::fs::create_dir(d.join("photos")).unwrap();
    write_facade_photo(&d.join("photos/a.png"), 1);
    write_facade_photo(&d.join("photos/b.png"), 2);
    let o = facade(&["split", "empty", "photos", "--json"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("empty holds no PNG or JPEG files"),
        "{}",
        stderr(&o)
    );
    let lines = String::from_utf8_lossy(&o.stdout).lines().count();
    assert_eq!(lines, 2, "both photos were still split");
    let o = facade(&["build", "empty", "photos", "--out-dir", "docs"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(d.join("docs/a.facade").exists() && d.join("docs/b.facade").exists());
    // Nothing but an empty folder: the error itself.
    let o = facade(&["split", "empty", "--json"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
}

/// `facade demo PHOTO` replaces its own earlier outputs (the README's main command can be run
/// again), but never a file it did not write there or one changed since (an edited document),
/// unless --force; it used to replace them all silently, and said it wrote the user's photo.
#[test]
fn demo_replaces_only_its_own_unchanged_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_facade_photo(&d.join("p.png"), 3);
    let runtime = tempfile::tempdir().unwrap();
    let demo = |extra: &[&str]| {
        let mut args = vec!["demo", "p.png", "--out", ".", "--size", "64x36"];
        args.extend_from_slice(extra);
        Command::new(env!("CARGO_BIN_EXE_facade"))
            .args(&args)
            .env("XDG_RUNTIME_DIR", runtime.path())
            .current_dir(d)
            .output()
            .unwrap()
    };
    // An --out that is a file: exit 2, said so, the file kept.
    std::fs::write(d.join("afile"), b"mine").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_facade"))
        .args(["demo", "--out", "afile", "--size", "64x36"])
        .env("XDG_RUNTIME_DIR", runtime.path())
        .current_dir(d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("afile is not a folder"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(d.join("afile")).unwrap(), b"mine");
    // Into a folder not yet there (as the README's `facade demo` on a fresh clone).
    let o = Command::new(env!("CARGO_BIN_EXE_facade"))
        .args(["demo", "--out", "fresh/demo", "--size", "64x36"])
        .env("XDG_RUNTIME_DIR", runtime.path())
        .current_dir(d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("fresh/demo/sample.facade").is_file());
    let o = demo(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("wrote ./p.png"), "{}", stderr(&o));
    for f in ["p.facade", "frame.png", "frame.exr", "p.glb"] {
        assert!(d.join(f).is_file(), "{f}");
    }
    // Run again: its own outputs, unchanged, are replaced.
    let o = demo(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The document edited since: refused (exit 2), naming it, and kept.
    let mut edited = std::fs::read_to_string(d.join("p.facade")).unwrap();
    edited.push('\n');
    std::fs::write(d.join("p.facade"), &edited).unwrap();
    let o = demo(&[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("p.facade") && stderr(&o).contains("--force"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(d.join("p.facade")).unwrap(), edited);
    // A frame of the user's own that no demo wrote: refused too.
    std::fs::remove_file(d.join("p.facade")).unwrap();
    std::fs::write(d.join("frame.png"), b"mine").unwrap();
    let o = demo(&[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read(d.join("frame.png")).unwrap(), b"mine");
    // --force replaces it.
    let o = demo(&["--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(std::fs::read(d.join("frame.png")).unwrap(), b"mine");
    // A run that fails after writing the document (here its render) leaves outputs that are
    // its own: the rerun replaces them.
    std::fs::copy(d.join("p.png"), d.join("my.photo.png")).unwrap();
    let run = |backend: Option<&str>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_facade"));
        c.args(["demo", "my.photo.png", "--out", "again", "--size", "64x36"])
            .env("XDG_RUNTIME_DIR", runtime.path())
            .current_dir(d);
        if let Some(b) = backend {
            c.env("WGPU_BACKEND", b);
        }
        c.output().unwrap()
    };
    let o = run(Some("nonsense"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // Named as the checks named it (my.photo.facade, not my.facade).
    assert!(d.join("again/my.photo.facade").is_file(), "{}", stderr(&o));
    let o = run(None);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("again/my.photo.glb").is_file());
}

/// A photo with no windows is built (a flat document), but a batch's user is told, without
/// -v, that it has no windows and no storey pitch to scale it by; a facade with windows gets
/// neither warning.
#[test]
fn a_build_without_windows_or_storey_pitch_warns() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    image::GrayImage::from_fn(120, 160, |x, y| {
        image::Luma([120 + ((x * 7 + y * 13) % 5) as u8])
    })
    .save(d.join("wall.png"))
    .unwrap();
    write_facade_photo(&d.join("front.png"), 3);
    let o = facade(&["build", "wall.png", "front.png", "--out-dir", "out"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("warning: wall.png: no windows or doors found"),
        "{e}"
    );
    assert!(
        e.contains("warning: wall.png: fewer than two window rows"),
        "{e}"
    );
    assert!(!e.contains("front.png:"), "{e}");
    assert!(d.join("out/wall.facade").is_file());
}
