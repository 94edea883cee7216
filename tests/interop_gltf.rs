//! Interop: the GLB files `facade export` writes, checked by the Khronos glTF-Validator itself
//! (npm package gltf-validator, pinned and installed into .interop/ by scripts/setup, which the
//! README's test command runs first). A missing validator fails the test: it is never skipped.

#[path = "support/photos.rs"]
mod photos;

use std::path::{Path, PathBuf};

use facade_render::glam;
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

/// World-space triangles of every leaf node under the root, by node name.
fn leaf_triangles(glb: &Path) -> Vec<(String, Vec<[glam::Vec3; 3]>)> {
    let (gltf, buffers, _) = gltf::import(glb).expect("the gltf crate reads the GLB");
    let root = gltf
        .default_scene()
        .expect("a default scene")
        .nodes()
        .next()
        .expect("a root node");
    assert_eq!(root.name(), Some("facade"));
    root.children()
        .map(|node| {
            let m = glam::Mat4::from_cols_array_2d(&node.transform().matrix());
            let mut tris = Vec::new();
            for p in node.mesh().expect("a leaf node has a mesh").primitives() {
                let r = p.reader(|b| Some(&buffers[b.index()]));
                let pos: Vec<glam::Vec3> = r
                    .read_positions()
                    .expect("positions")
                    .map(|p| m.transform_point3(p.into()))
                    .collect();
                let idx: Vec<u32> = r.read_indices().expect("indices").into_u32().collect();
                tris.extend(idx.chunks(3).map(|t| [0, 1, 2].map(|k| pos[t[k] as usize])));
            }
            (node.name().expect("named").to_owned(), tris)
        })
        .collect()
}

/// Welds points closer than 10 µm to one id: each node's positions are stored relative to the
/// node, so a corner two nodes share comes back from the two translations a rounding apart.
#[derive(Default)]
struct Weld {
    cells: std::collections::HashMap<[i64; 3], Vec<(glam::Vec3, usize)>>,
    count: usize,
}

impl Weld {
    const TOLERANCE_M: f32 = 1e-5;

    fn id(&mut self, p: glam::Vec3) -> usize {
        let cell = (p / (4.0 * Self::TOLERANCE_M))
            .floor()
            .as_i64vec3()
            .to_array();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let c = [cell[0] + dx, cell[1] + dy, cell[2] + dz];
                    if let Some(found) = self
                        .cells
                        .get(&c)
                        .and_then(|v| v.iter().find(|(q, _)| q.distance(p) < Self::TOLERANCE_M))
                    {
                        return found.1;
                    }
                }
            }
        }
        self.count += 1;
        self.cells.entry(cell).or_default().push((p, self.count));
        self.count
    }
}

/// Every directed edge of `tris` used once and its reverse once, corners welded.
fn is_closed_manifold(tris: &[[glam::Vec3; 3]]) -> bool {
    let mut weld = Weld::default();
    let mut edges = std::collections::HashMap::new();
    for t in tris {
        let ids = t.map(|p| weld.id(p));
        for i in 0..3 {
            *edges.entry((ids[i], ids[(i + 1) % 3])).or_insert(0) += 1;
        }
    }
    !edges.is_empty()
        && edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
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
    let glb = dir.path().join("photo.glb");
    let report = validate(&glb);
    assert_clean(&report, "the built photo's GLB");

    // The GLB holds the document: one node per leaf, named after it, and the document's extent
    // (the slab's back 0.3 m behind the deepest recess), as one closed manifold.
    let doc = facade_core::Facade::load(dir.path().join("photo.facade")).unwrap();
    let leaves = doc.leaf_boxes();
    let nodes = leaf_triangles(&glb);
    let names: Vec<String> = leaves.iter().map(|l| l.shape.to_string()).collect();
    let node_names: Vec<String> = nodes.iter().map(|n| n.0.clone()).collect();
    assert_eq!(node_names, names, "one node per leaf, in order");
    let all: Vec<[glam::Vec3; 3]> = nodes.iter().flat_map(|n| n.1.clone()).collect();
    let (lo, hi) = all.iter().flatten().fold(
        (glam::Vec3::INFINITY, glam::Vec3::NEG_INFINITY),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let (dlo, dhi) = doc.bounds_m();
    let back = facade_render::slab_back_z(&leaves);
    let want_lo = glam::Vec3::new(dlo.x as f32, dlo.y as f32, back as f32);
    let want_hi = dhi.as_vec3().max(glam::Vec3::new(f32::MIN, f32::MIN, 0.0));
    assert!(
        (lo - want_lo).abs().max_element() < 1e-4 && (hi - want_hi).abs().max_element() < 1e-4,
        "GLB extent {lo}..{hi}, document {want_lo}..{want_hi}"
    );
    assert!(
        leaves.iter().any(|l| l.depth_m < 0.0),
        "the built document has recesses"
    );
    assert!(is_closed_manifold(&all), "the slab is one closed manifold");

    // --closed: every node a closed box of its own.
    facade(
        &["export", "photo.facade", "--gltf", "closed.glb", "--closed"],
        dir.path(),
    );
    let closed = dir.path().join("closed.glb");
    assert_clean(&validate(&closed), "the closed boxes' GLB");
    for (name, tris) in leaf_triangles(&closed) {
        assert_eq!(tris.len(), 12, "{name}: a box is twelve triangles");
        assert!(is_closed_manifold(&tris), "{name}: a closed box");
    }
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
