//! Interop: the GLB files `facade export` writes, checked by the Khronos glTF-Validator itself
//! (npm package gltf-validator, pinned and installed into .interop/ by scripts/setup, which the
//! README's test command runs first). A missing validator fails the test: it is never skipped.

#[path = "support/photos.rs"]
mod photos;

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn facade(args: &[&str], cwd: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_facade"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the facade binary runs");
    assert!(
        o.status.success(),
        "facade {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The validator's report of `glb`: errors, warnings and the first messages.
fn validate(glb: &Path) -> serde_json::Value {
    let modules = root().join(".interop/node_modules");
    assert!(
        modules.join("gltf-validator/package.json").is_file(),
        "the Khronos glTF-Validator is not installed in {}: run scripts/setup",
        modules.display()
    );
    let o = Command::new("node")
        .arg(root().join("scripts/interop/gltf_validate.js"))
        .arg(glb)
        .env("NODE_PATH", &modules)
        .output()
        .expect("node runs (scripts/setup installs it)");
    assert!(
        o.status.success(),
        "the validator failed on {}: {}",
        glb.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("the validator prints one JSON report")
}

fn assert_clean(report: &serde_json::Value, what: &str) {
    assert_eq!(report["errors"], 0, "{what}: {report:#}");
    assert_eq!(report["warnings"], 0, "{what}: {report:#}");
    // Glass is a transmissive dielectric: the validator sees the extensions in use.
    let used = report["extensions"].as_array().cloned().unwrap_or_default();
    for ext in ["KHR_materials_transmission", "KHR_materials_ior"] {
        assert!(
            used.iter().any(|e| e == ext),
            "{what}: {ext} not used: {report:#}"
        );
    }
}

#[test]
fn a_built_photo_exports_a_glb_the_khronos_validator_accepts() {
    let dir = tempfile::tempdir().unwrap();
    photos::write_facade_photo(&dir.path().join("photo.png"), 4);
    facade(&["build", "photo.png", "--out", "photo.facade"], dir.path());
    facade(
        &["export", "photo.facade", "--gltf", "photo.glb"],
        dir.path(),
    );
    let report = validate(&dir.path().join("photo.glb"));
    assert_clean(&report, "the built photo's GLB");
}

#[test]
fn the_sample_exports_a_glb_the_khronos_validator_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let (doc, _photo) = facade_app::sample::build(dir.path()).unwrap();
    doc.save(dir.path().join("sample.facade")).unwrap();
    facade(
        &["export", "sample.facade", "--gltf", "sample.glb"],
        dir.path(),
    );
    let report = validate(&dir.path().join("sample.glb"));
    assert_clean(&report, "the sample's GLB");
}
