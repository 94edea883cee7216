//! End-to-end: `facade rectify` and `build --rectify` / `new --corners` on generated facades seen
//! by turned cameras: the JSON contract, the written photo, the document's record of its
//! source, and the errors (exit 2) for photos without lines and bad corners.

#[path = "support/cli.rs"]
mod cli;

use cli::{facade, stderr};

use std::path::Path;

use facade_split::rectify::{
    self, Homography, Image8, camera_turn, similarity_residual, valid_area,
};
use facade_split::synth::{SynthSpec, generate};

const W: u32 = 560;
const H: u32 = 420;

/// Writes a generated facade seen by a turned camera (cropped to its valid area) and returns
/// the known map from the facade photo to the written one.
fn write_turned(path: &Path, yaw: f64, pitch: f64) -> Homography {
    let f = generate(&SynthSpec {
        width_px: W,
        height_px: H,
        seed: 4,
        floors: 5,
        columns: 6,
        ..SynthSpec::default()
    });
    let turn = camera_turn(W, H, f64::from(W), yaw, pitch, 2.0);
    let (out, map) = rectify::warp_to_crop(
        &Image8::from(f.rgb),
        &turn,
        valid_area(&turn, W, H).unwrap(),
    );
    image::RgbImage::from_raw(out.width_px, out.height_px, out.data)
        .unwrap()
        .save(path)
        .unwrap();
    map
}

fn corners() -> [(f64, f64); 4] {
    let (w, h) = (f64::from(W), f64::from(H));
    [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
}

#[test]
fn rectify_prints_the_json_contract_and_writes_a_rectified_png() {
    let dir = tempfile::tempdir().unwrap();
    let known = write_turned(&dir.path().join("street.png"), 22.0, 12.0);
    let o = facade(
        &["rectify", "street.png", "--out", "rect.png", "--json"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON line");
    for key in [
        "image",
        "width",
        "height",
        "out_width",
        "out_height",
        "homography",
        "ms",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    assert_eq!(v["image"], "street.png");
    assert_eq!(v["unchanged"], false);
    let h: Vec<f64> = v["homography"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(h.len(), 9);
    let map = Homography(h.try_into().unwrap());
    let diag = f64::from(W).hypot(f64::from(H));
    let err = similarity_residual(&known.then(&map), &corners()).unwrap() / diag;
    assert!(
        err <= 0.01,
        "composed map {:.2} % from a similarity",
        100.0 * err
    );
    let png = image::open(dir.path().join("rect.png")).expect("a PNG");
    assert_eq!(
        (png.width(), png.height()),
        (
            v["out_width"].as_u64().unwrap() as u32,
            v["out_height"].as_u64().unwrap() as u32
        )
    );
    // The output policy: an existing output needs --force; the input is never replaced.
    let again = facade(&["rectify", "street.png", "--out", "rect.png"], dir.path());
    assert_eq!(again.status.code(), Some(2), "{}", stderr(&again));
    let onto_input = facade(
        &["rectify", "street.png", "--out", "street.png", "--force"],
        dir.path(),
    );
    assert_eq!(onto_input.status.code(), Some(2), "{}", stderr(&onto_input));
    assert!(image::open(dir.path().join("street.png")).is_ok());
}

#[test]
fn a_photo_without_lines_and_bad_corners_exit_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    image::GrayImage::from_pixel(200, 150, image::Luma([128]))
        .save(dir.path().join("flat.png"))
        .unwrap();
    let o = facade(&["rectify", "flat.png", "--out", "r.png"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("flat.png") && e.contains("--corners"), "{e}");
    assert!(
        !dir.path().join("r.png").exists(),
        "nothing is written on failure"
    );
    let with_corners = |corners: &str| {
        facade(
            &[
                "rectify",
                "flat.png",
                "--out",
                "r.png",
                "--corners",
                corners,
            ],
            dir.path(),
        )
    };
    let o = with_corners("0,0,10,10,20,20,30,30");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("convex"), "{}", stderr(&o));
    // A convex quadrilateral of 5 px sides on a 200 x 150 photo is no facade: said so, not
    // called non-convex.
    let o = with_corners("100,100,105,100,105,105,100,105");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("too small"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("convex"), "{}", stderr(&o));
    let o = with_corners("1,2,3");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn build_rectify_and_new_corners_record_the_source_photo() {
    let dir = tempfile::tempdir().unwrap();
    let known = write_turned(&dir.path().join("street.png"), -25.0, 8.0);
    let o = facade(&["build", "street.png", "--rectify", "--json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let line: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON line");
    assert!(line["homography"].is_array(), "{line}");
    assert!(
        line["windows"].as_array().is_some_and(|w| !w.is_empty()),
        "{line}"
    );
    // The boxes and lines are in the rectified photo's pixels, and the line says so.
    assert_eq!(line["image"], "street.rectified.png", "{line}");
    assert_eq!(line["source_image"], "street.png", "{line}");
    let rect = image::image_dimensions(dir.path().join("street.rectified.png")).unwrap();
    assert_eq!(
        (line["width"].as_u64(), line["height"].as_u64()),
        (Some(u64::from(rect.0)), Some(u64::from(rect.1))),
        "{line}"
    );
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("street.facade")).unwrap()).unwrap();
    assert_eq!(doc["photo"]["path"], "street.rectified.png");
    assert_eq!(doc["rectified_from"]["path"], "street.png");
    assert!(dir.path().join("street.rectified.png").exists());
    let check = facade(&["check", "street.facade"], dir.path());
    assert!(check.status.success(), "{}", stderr(&check));

    // Corners: the facade's corners in the street photo, in a scrambled order.
    let c = corners().map(|(x, y)| known.apply(x, y).unwrap());
    let arg = [c[1], c[3], c[0], c[2]]
        .iter()
        .map(|(x, y)| format!("{x:.2},{y:.2}"))
        .collect::<Vec<_>>()
        .join(",");
    let o = facade(
        &["new", "street.png", "--out", "m.facade", "--corners", &arg],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("m.facade")).unwrap()).unwrap();
    let (w, h) = (
        doc["photo"]["width_px"].as_f64().unwrap(),
        doc["photo"]["height_px"].as_f64().unwrap(),
    );
    assert!(
        (w / h / (f64::from(W) / f64::from(H)) - 1.0).abs() < 0.02,
        "{w} x {h}"
    );
    assert!(doc["rectified_from"]["corners"].is_array());
    let check = facade(&["check", "m.facade"], dir.path());
    assert!(check.status.success(), "{}", stderr(&check));
}

#[test]
fn a_batch_with_a_leftover_rectified_copy_builds_the_others() {
    // A batch build cut off between a photo's rectified copy and its document leaves the
    // copy alone: the rerun refuses that photo (it does not replace the file), builds the new
    // one, keeps the built one, and says so in its summary.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("in")).unwrap();
    write_turned(&dir.path().join("in/a.png"), -25.0, 8.0);
    write_turned(&dir.path().join("in/b.png"), 20.0, -6.0);
    let build = ["build", "in", "--rectify", "--out-dir", "out"];
    let o = facade(&build, dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_file(dir.path().join("out/a.facade")).unwrap();
    let copy = std::fs::read(dir.path().join("out/a.rectified.png")).unwrap();
    write_turned(&dir.path().join("in/c.png"), 10.0, 12.0);
    let o = facade(&build, dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("a.rectified.png") && e.contains("--force"),
        "{e}"
    );
    assert!(
        e.contains("1 built, 1 skipped") && e.contains(", 1 failed"),
        "{e}"
    );
    assert!(dir.path().join("out/c.facade").exists());
    assert!(!dir.path().join("out/a.facade").exists());
    assert_eq!(
        std::fs::read(dir.path().join("out/a.rectified.png")).unwrap(),
        copy
    );
    // With --force the leftover is replaced and the photo built.
    let o = facade(&[&build[..], &["--force"]].concat(), dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("out/a.facade").exists());
}

#[test]
fn rectification_options_without_rectify_are_refused() {
    // --focal-px and --crop only mean something to a rectification: without --rectify they
    // would be ignored silently, so they are refused (exit 2) and nothing is written.
    let dir = tempfile::tempdir().unwrap();
    write_turned(&dir.path().join("street.png"), -25.0, 8.0);
    for (flag, value) in [("--focal-px", "900"), ("--crop", "inscribed")] {
        for cmd in ["build", "new"] {
            let o = facade(&[cmd, "street.png", flag, value], dir.path());
            assert_eq!(o.status.code(), Some(2), "{cmd} {flag}: {}", stderr(&o));
            assert!(
                stderr(&o).contains(&format!("{flag} needs --rectify")),
                "{}",
                stderr(&o)
            );
            assert!(!dir.path().join("street.facade").exists());
        }
    }
    let o = facade(
        &["build", "street.png", "--rectify", "--crop", "inscribed"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_rebuild_in_place_leaves_its_own_copies_out_of_the_list() {
    // The rectified copies go beside the photos; a rerun over the same folder must not take
    // them for photos (its list, and so its shards, stay the same), and --force rebuilds.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("p")).unwrap();
    write_turned(&dir.path().join("p/a.png"), -25.0, 8.0);
    write_turned(&dir.path().join("p/b.png"), 20.0, -6.0);
    let o = facade(&["build", "p", "--rectify"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("p/a.rectified.png").exists());
    let o = facade(&["build", "p", "--rectify"], dir.path());
    assert!(stderr(&o).contains("0 built, 2 skipped"), "{}", stderr(&o));
    let o = facade(
        &["build", "p", "--rectify", "--force", "--json"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 built, 0 skipped, 0 failed"),
        "{}",
        stderr(&o)
    );
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 2);
    assert!(!dir.path().join("p/a.rectified.rectified.png").exists());
    // A document whose copy was deleted is not skipped as done: that photo fails, naming both.
    std::fs::remove_file(dir.path().join("p/a.rectified.png")).unwrap();
    let o = facade(&["build", "p", "--rectify"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("a.facade exists but its rectified photo"), "{e}");
    assert!(
        e.contains("0 built, 1 skipped") && e.contains("1 failed"),
        "{e}"
    );
    let o = facade(&["build", "p", "--rectify", "--force"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("p/a.rectified.png").exists());
    // Without a document recording it, a file of that name is a photo like any other, and
    // b.png's copy may not replace it.
    std::fs::remove_file(dir.path().join("p/b.facade")).unwrap();
    let copy = std::fs::read(dir.path().join("p/b.rectified.png")).unwrap();
    let o = facade(&["build", "p", "--rectify", "--force"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("it is the input p/b.rectified.png"), "{e}");
    assert!(e.contains("2 built, 0 skipped, 1 failed"), "{e}");
    assert_eq!(
        std::fs::read(dir.path().join("p/b.rectified.png")).unwrap(),
        copy
    );
}

#[test]
fn no_output_replaces_another_photo_of_the_command_or_the_original() {
    // A rectified copy is named STEM.rectified.png beside the document: with --force it
    // must still not replace a photo of the same batch that carries that name.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("d")).unwrap();
    write_turned(&dir.path().join("d/a.png"), -25.0, 8.0);
    write_turned(&dir.path().join("d/a.rectified.png"), 20.0, -6.0);
    let other = std::fs::read(dir.path().join("d/a.rectified.png")).unwrap();
    for args in [
        &[
            "build",
            "d/a.png",
            "d/a.rectified.png",
            "--rectify",
            "--force",
        ][..],
        &["build", "d", "--rectify", "--force"][..],
    ] {
        let o = facade(args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("a.rectified.png") && e.contains("input"), "{e}");
        assert_eq!(
            std::fs::read(dir.path().join("d/a.rectified.png")).unwrap(),
            other,
            "{args:?}"
        );
        assert!(!dir.path().join("d/a.facade").exists(), "{args:?}");
    }
    // A document of a rectified photo stands on the original too: render refuses to write
    // over it, even with --force (export's .glb name cannot be a photo's).
    std::fs::remove_file(dir.path().join("d/a.rectified.png")).unwrap();
    let o = facade(&["build", "d/a.png", "--rectify"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let original = std::fs::read(dir.path().join("d/a.png")).unwrap();
    let render = [
        "render",
        "d/a.facade",
        "--out",
        "d/a.png",
        "--force",
        "--size",
        "64x48",
    ];
    let o = facade(&render, dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read(dir.path().join("d/a.png")).unwrap(), original);
    let e = stderr(&o);
    assert!(e.contains("it is the input") && e.contains("a.png"), "{e}");
    // Nor does resize, whose photo goes beside its output document as OUT.png.
    let o = facade(
        &["build", "d/a.png", "--rectify", "--out", "d/b.facade"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let resize = [
        "resize",
        "d/b.facade",
        "--width-m",
        "30",
        "--out",
        "d/a.facade",
        "--force",
    ];
    let o = facade(&resize, dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("it is the input"), "{}", stderr(&o));
    assert_eq!(std::fs::read(dir.path().join("d/a.png")).unwrap(), original);
}

/// `jpeg` with an APP1 EXIF segment saying FocalLengthIn35mmFilm = `mm` (big-endian TIFF).
fn with_exif_focal(jpeg: &[u8], mm: u16) -> Vec<u8> {
    let mut tiff = b"MM\x00\x2a\x00\x00\x00\x08".to_vec();
    // IFD0: one entry, the EXIF IFD pointer (LONG) to offset 26.
    tiff.extend_from_slice(&[0, 1, 0x87, 0x69, 0, 4, 0, 0, 0, 1, 0, 0, 0, 26, 0, 0, 0, 0]);
    // EXIF IFD: one entry, FocalLengthIn35mmFilm (SHORT).
    tiff.extend_from_slice(&[0, 1, 0xA4, 0x05, 0, 3, 0, 0, 0, 1]);
    tiff.extend_from_slice(&mm.to_be_bytes());
    tiff.extend_from_slice(&[0, 0, 0, 0, 0, 0]);
    let mut app1 = b"Exif\x00\x00".to_vec();
    app1.extend_from_slice(&tiff);
    let len = u16::try_from(app1.len() + 2).unwrap();
    let mut out = jpeg[..2].to_vec(); // SOI
    out.extend_from_slice(&[0xFF, 0xE1]);
    out.extend_from_slice(&len.to_be_bytes());
    out.extend_from_slice(&app1);
    out.extend_from_slice(&jpeg[2..]);
    out
}

#[test]
fn the_focal_length_comes_from_exif_when_the_photo_has_it() {
    let dir = tempfile::tempdir().unwrap();
    write_turned(&dir.path().join("street.png"), 18.0, 1.0);
    let img = image::open(dir.path().join("street.png")).unwrap();
    let (w, h) = (img.width(), img.height());
    let mut jpeg = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut jpeg),
        image::ImageFormat::Jpeg,
    )
    .unwrap();
    // The camera's focal length is W = 560 px; in 35 mm terms over this photo's diagonal:
    let mm = (f64::from(W) * 43.267 / f64::from(w).hypot(f64::from(h))).round() as u16;
    std::fs::write(dir.path().join("street.jpg"), with_exif_focal(&jpeg, mm)).unwrap();
    let o = facade(
        &["rectify", "street.jpg", "--out", "r.png", "--json"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["focal_source"], "exif", "{v}");
    let f = v["focal_px"].as_f64().unwrap();
    assert!((f / f64::from(W) - 1.0).abs() < 0.05, "focal {f} px");
    // --focal-px wins over EXIF.
    let o = facade(
        &[
            "rectify",
            "street.jpg",
            "--out",
            "r2.png",
            "--json",
            "--focal-px",
            "700",
        ],
        dir.path(),
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["focal_source"], "given", "{v}");
    // Without EXIF (the PNG) the focal length is estimated or assumed, and says which.
    let o = facade(
        &["rectify", "street.png", "--out", "r3.png", "--json"],
        dir.path(),
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        v["focal_source"] == "estimated" || v["focal_source"] == "assumed",
        "{v}"
    );
}
