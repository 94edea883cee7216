//! Interop: the EXR `facade render --exr` writes, read by the official OpenEXR Python bindings
//! (PyPI `openexr`, installed by scripts/setup, which the README's test command runs first):
//! part and channel names, unique across the file, depth and normals found by channel name, the
//! background depth a far sentinel, the sky matte in alpha, half-float colour, the sky layer and
//! the shape ids. A missing binding fails the test: it is never skipped.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn the_official_openexr_bindings_read_depth_and_normals_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let (doc, _photo) = facade_app::sample::build(dir.path()).unwrap();
    doc.save(dir.path().join("sample.facade")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_facade"))
        .args([
            "render",
            "sample.facade",
            "--out",
            "frame.png",
            "--exr",
            "frame.exr",
            "--size",
            "96x64",
        ])
        .current_dir(dir.path())
        .env(
            "XDG_RUNTIME_DIR",
            std::env::var_os("XDG_RUNTIME_DIR").unwrap_or_else(|| dir.path().into()),
        )
        .output()
        .expect("the facade binary runs");
    assert!(
        o.status.success(),
        "render failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let r = Command::new("python3")
        .arg(root().join("scripts/interop/exr_read.py"))
        .arg(dir.path().join("frame.exr"))
        .output()
        .expect("python3 runs");
    assert!(
        r.status.success(),
        "the OpenEXR bindings could not read the file (is `openexr` installed? run \
         scripts/setup): {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&r.stdout).expect("one JSON report");
    let parts: Vec<&str> = report["parts"]
        .as_array()
        .expect("parts")
        .iter()
        .map(|p| p["name"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(
        parts,
        ["color", "sky", "depth", "normal", "ao", "shape"],
        "{report:#}"
    );
    // Colour is half float (the renderer's linear HDR target); data layers are 32-bit.
    let dtype = |part: usize, channel: &str| {
        report["parts"][part]["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c[0] == channel)
            .map(|c| c[1].as_str().unwrap_or("").to_owned())
    };
    assert_eq!(dtype(0, "R").as_deref(), Some("float16"), "{report:#}");
    assert_eq!(
        dtype(2, "depth.Z").as_deref(),
        Some("float32"),
        "{report:#}"
    );
    // The sky matte: alpha 0 on the background, 1 on the facade and the ground.
    assert_eq!(report["alpha_on_background"], serde_json::json!([0.0]));
    assert_eq!(report["alpha_on_foreground_min"], serde_json::json!(1.0));
    // Colour premultiplied by the matte, the sky on its own layer.
    assert_eq!(report["color_on_background_max"], serde_json::json!(0.0));
    assert_eq!(report["sky_on_foreground_max"], serde_json::json!(0.0));
    assert!(report["sky_on_background_min"].as_f64().unwrap() > 0.0);
    // Shape ids are the document's leaves (and 0 for the ground), none on the sky.
    let leaves: Vec<u64> = doc.leaf_boxes().iter().map(|l| l.shape.0).collect();
    let ids: Vec<u64> = report["shape_ids"]
        .as_array()
        .expect("shape ids")
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert!(ids.len() > 10, "many leaves in view: {ids:?}");
    assert!(
        ids.iter().all(|id| *id == 0 || leaves.contains(id)),
        "ids {ids:?} are leaves {leaves:?} or the ground"
    );
    assert_eq!(report["shape_ids_on_background"], serde_json::json!([0.0]));
    let mut names: Vec<String> = report["parts"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| p["channels"].as_array().unwrap().iter())
        .map(|c| c[0].as_str().unwrap_or("").to_owned())
        .collect();
    let n = names.len();
    names.sort();
    names.dedup();
    assert_eq!(
        names.len(),
        n,
        "channel names repeat across parts: {report:#}"
    );
    for want in [
        "R", "G", "B", "A", "sky.R", "sky.G", "sky.B", "depth.Z", "normal.X", "normal.Y",
        "normal.Z", "ao.Y", "shape.id",
    ] {
        assert!(
            names.iter().any(|c| c == want),
            "no channel {want}: {report:#}"
        );
    }
    assert_eq!(
        report["background_depth"],
        serde_json::json!([1e10]),
        "background depth is the far sentinel, never 0: {report:#}"
    );
    let fg = report["foreground_depth"].as_array().expect("foreground");
    let (near, far) = (fg[0].as_f64().unwrap(), fg[1].as_f64().unwrap());
    assert!(near > 0.0 && far < 1e4 && near < far, "{report:#}");
    assert!(report["foreground_pixels"].as_u64().unwrap() > 0);
    assert!(
        report["normal_length_error"].as_f64().unwrap() < 0.01,
        "drawn normals are unit vectors: {report:#}"
    );
    // AO within 0..1, some of it occluded (the sample has recesses and a ground).
    let ao = report["ao_range"].as_array().expect("ao range");
    let (lo, hi) = (ao[0].as_f64().unwrap(), ao[1].as_f64().unwrap());
    assert!(
        (0.0..=1.0).contains(&lo) && hi <= 1.0 && lo < 0.99,
        "{report:#}"
    );
}
