//! Exports read back by independent readers, and photo checks on files.

use facade_core::{Facade, PhotoRef, content_hash_of};
use facade_render::export::glb::{EmbeddedImage, glb_bytes};
use facade_render::{Faces, PhotoImage, RenderError, Scene};

use crate::common;

#[test]
fn glb_reads_back_with_counts_bounds_names_and_texture() {
    let doc = common::glass_grid();
    let back_z = facade_render::slab_back_z(&doc.leaf_boxes());
    let scene = Scene::from_facade_faces(&doc, doc.render_settings(), Faces::Solid { back_z });
    let photo = EmbeddedImage::png(&common::test_photo()).expect("png");
    let bytes = glb_bytes(&scene, &photo);
    let (gltf, buffers, images) =
        gltf::import_slice(&bytes).expect("a conforming glTF reader loads it");
    let roots: Vec<_> = gltf
        .default_scene()
        .expect("a default scene")
        .nodes()
        .collect();
    assert_eq!(roots.len(), 1, "one root node");
    assert_eq!(roots[0].name(), Some("facade"));
    let leaves: Vec<_> = roots[0].children().collect();
    assert_eq!(leaves.len(), scene.leaves.len(), "one node per leaf");
    assert_eq!(gltf.nodes().count(), scene.leaves.len() + 1);
    for (node, leaf) in leaves.into_iter().zip(&scene.leaves) {
        assert_eq!(node.name(), Some(leaf.shape.to_string().as_str()));
        // The node sits at the centre of the leaf's rectangle on the wall plane.
        let (t, _, _) = node.transform().decomposed();
        let c = (leaf.leaf.min_m + leaf.leaf.max_m).as_vec3() / 2.0;
        assert_eq!(glam::Vec3::from(t), glam::Vec3::new(c.x, c.y, 0.0));
        let origin = glam::Vec3::from(t);
        let mesh = node.mesh().expect("mesh");
        // The triangles cover the leaf's quads exactly: their areas add up to the quads' areas
        // (faces with T-junction points on their edges are fans, the others two triangles).
        let quad_area: f32 = leaf
            .quads
            .iter()
            .map(|q| {
                let c = q.corners.map(|v| glam::Vec3::from(v.position_m));
                (c[1] - c[0]).cross(c[3] - c[0]).length()
            })
            .sum();
        let triangle_area: f32 = mesh
            .primitives()
            .map(|p| {
                let reader = p.reader(|buf| Some(&buffers[buf.index()]));
                let pos: Vec<glam::Vec3> = reader
                    .read_positions()
                    .expect("positions")
                    .map(glam::Vec3::from)
                    .collect();
                let idx: Vec<u32> = reader.read_indices().expect("indices").into_u32().collect();
                idx.chunks(3)
                    .map(|t| {
                        let [a, b, c] = [0, 1, 2].map(|k| pos[t[k] as usize]);
                        (b - a).cross(c - a).length() / 2.0
                    })
                    .sum::<f32>()
            })
            .sum();
        assert!(
            (triangle_area - quad_area).abs() <= 1e-4 * quad_area.max(1.0),
            "{}: triangles {triangle_area} against quads {quad_area}",
            leaf.shape
        );
        for p in mesh.primitives() {
            let b = p.bounding_box();
            // Inside the leaf's column of the slab: its rectangle, from the back to its front.
            let (mut lo, hi) = (leaf.leaf.min_m.as_vec3(), leaf.leaf.max_m.as_vec3());
            lo.z = back_z as f32;
            for a in 0..3 {
                assert!(
                    b.min[a] + origin[a] >= lo[a] - 1e-5 && b.max[a] + origin[a] <= hi[a] + 1e-5,
                    "primitive inside its leaf's column"
                );
            }
            let reader = p.reader(|buf| Some(&buffers[buf.index()]));
            let textured = p
                .material()
                .pbr_metallic_roughness()
                .base_color_texture()
                .is_some();
            // Textured faces have a UV per vertex; the untextured back has none.
            assert_eq!(
                reader.read_tex_coords(0).map(|t| t.into_f32().count()),
                textured.then(|| reader.read_positions().expect("positions").count())
            );
        }
    }
    let names: Vec<_> = gltf
        .materials()
        .filter_map(|m| m.name().map(str::to_owned))
        .collect();
    let used: Vec<&str> = gltf.extensions_used().collect();
    assert!(
        used.contains(&"KHR_materials_transmission") && used.contains(&"KHR_materials_ior"),
        "glass declares its extensions: {used:?}"
    );
    assert!(
        gltf.extensions_required().next().is_none(),
        "none is required"
    );
    assert!(
        ["glass", "plain", "back"]
            .iter()
            .all(|n| names.contains(&(*n).to_owned())),
        "materials {names:?}"
    );
    assert_eq!(images.len(), 1);
    assert_eq!(
        (images[0].width, images[0].height),
        (common::PHOTO_W, common::PHOTO_H)
    );
    assert_eq!(gltf.textures().count(), 1);
}

/// A document saved next to its photo in a temporary folder.
fn saved_doc(dir: &std::path::Path) -> (Facade, std::path::PathBuf) {
    let png = dir.join("photo.png");
    common::test_photo().save(&png).expect("save photo");
    let bytes = std::fs::read(&png).expect("read photo");
    let photo = PhotoRef {
        path: "photo.png".into(),
        width_px: common::PHOTO_W,
        height_px: common::PHOTO_H,
        content_hash: content_hash_of(&bytes),
    };
    let doc = Facade::new(photo, 0.1).expect("doc");
    let path = dir.join("doc.facade");
    doc.save(&path).expect("save doc");
    (doc, path)
}

#[test]
fn photo_missing_or_changed_is_bad_input_unless_allowed() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (doc, path) = saved_doc(dir.path());
    let ok = PhotoImage::load(&doc, &path, false).expect("photo loads");
    assert!(ok.warnings.is_empty());
    // Changed: refused, or used with a warning when allowed.
    let mut changed = common::test_photo();
    changed.put_pixel(0, 0, image::Rgba([0, 255, 0, 255]));
    changed
        .save(dir.path().join("photo.png"))
        .expect("overwrite");
    let err = PhotoImage::load(&doc, &path, false).expect_err("changed photo");
    assert!(
        matches!(
            err,
            RenderError::Photo(facade_core::PhotoError::Changed { .. })
        ) && err.is_bad_input(),
        "{err}"
    );
    let allowed = PhotoImage::load(&doc, &path, true).expect("allowed");
    assert_eq!(allowed.warnings.len(), 1);
    // Missing.
    std::fs::remove_file(dir.path().join("photo.png")).expect("remove");
    let err = PhotoImage::load(&doc, &path, true).expect_err("missing photo");
    assert!(
        matches!(
            err,
            RenderError::Photo(facade_core::PhotoError::Missing { .. })
        ) && err.is_bad_input(),
        "{err}"
    );
}

#[test]
fn photos_beyond_the_texture_limit_are_downscaled_with_a_warning() {
    let photo = common::photo_image();
    let (same, none) = photo.fitted(64);
    assert_eq!((same.dimensions(), none), ((64, 48), None));
    let (small, warning) = photo.fitted(32);
    assert_eq!(small.dimensions(), (32, 24));
    assert!(warning.expect("a warning").contains("downscaled"));
}

#[test]
fn exr_has_color_depth_and_normal_layers() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("frame.exr");
    let layers = facade_render::Layers {
        width_px: 4,
        height_px: 3,
        // The last pixel is background: nothing drawn.
        normal_depth: (0..12)
            .map(|i| {
                if i == 11 {
                    [0.0; 4]
                } else {
                    [0.0, 0.0, 1.0, 7.5]
                }
            })
            .collect(),
        full_precision: true,
        ao: (0..12).map(|i| i as f32 / 11.0).collect(),
        // HDR values above 1 survive; the last pixel is sky (matte 0).
        color: (0..12)
            .map(|i| {
                if i == 11 {
                    [0.25, 0.5, 0.75, 0.0]
                } else {
                    [3.5, 0.5, 0.0, 1.0]
                }
            })
            .collect(),
        shape_id: (0..12).map(|i| if i == 11 { 0 } else { 40 + i }).collect(),
    };
    facade_render::export::exr::write_exr(&path, &layers).expect("write");
    let image = exr::prelude::read_all_flat_layers_from_file(&path).expect("read back");
    let names: Vec<String> = image
        .layer_data
        .iter()
        .map(|l| {
            l.attributes
                .layer_name
                .as_ref()
                .map(|n| n.to_string())
                .unwrap_or_default()
        })
        .collect();
    assert_eq!(names, ["color", "sky", "depth", "normal", "ao", "shape"]);
    let channel = |layer: usize, name: &str| {
        image.layer_data[layer]
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .unwrap_or_else(|| panic!("channel {name}"))
    };
    let at = |layer: usize, name: &str, i: usize| {
        channel(layer, name)
            .sample_data
            .value_by_flat_index(i)
            .to_f32()
    };
    assert_eq!(at(0, "R", 0), 3.5, "HDR colour is kept above 1");
    assert_eq!((at(0, "A", 0), at(0, "A", 11)), (1.0, 0.0), "sky matte");
    assert_eq!(at(0, "B", 11), 0.0, "colour premultiplied by the matte");
    assert_eq!((at(1, "sky.B", 11), at(1, "sky.R", 0)), (0.75, 0.0));
    assert!(matches!(
        channel(0, "R").sample_data,
        exr::prelude::FlatSamples::F16(_)
    ));
    assert_eq!((at(5, "shape.id", 3), at(5, "shape.id", 11)), (43.0, 0.0));
    let ao = &image.layer_data[4].channel_data.list[0];
    assert_eq!(ao.name.to_string(), "ao.Y");
    assert_eq!(ao.sample_data.value_by_flat_index(11).to_f32(), 1.0);
    assert_eq!(ao.sample_data.value_by_flat_index(0).to_f32(), 0.0);
    let depth = &image.layer_data[2].channel_data.list[0];
    assert_eq!(depth.name.to_string(), "depth.Z");
    assert_eq!(depth.sample_data.value_by_flat_index(0).to_f32(), 7.5);
    assert_eq!(
        depth.sample_data.value_by_flat_index(11).to_f32(),
        facade_render::export::exr::BACKGROUND_DEPTH,
        "background depth is the far sentinel, never 0"
    );
    // Channel names are unique across the file (readers that merge parts keep every value).
    let mut all: Vec<String> = image
        .layer_data
        .iter()
        .flat_map(|l| l.channel_data.list.iter().map(|c| c.name.to_string()))
        .collect();
    let n = all.len();
    all.sort();
    all.dedup();
    assert_eq!(all.len(), n, "duplicate channel names: {all:?}");
}

#[test]
fn skies_load_from_six_images_and_from_an_equirectangular_exr() {
    use facade_render::{SkyCube, SkySource};
    let dir = tempfile::tempdir().expect("tempdir");
    // Six faces, each a flat grey of its own level.
    let paths: [std::path::PathBuf; 6] = std::array::from_fn(|i| {
        let p = dir.path().join(format!("face{i}.png"));
        image::RgbaImage::from_pixel(8, 8, image::Rgba([40 * i as u8, 0, 0, 255]))
            .save(&p)
            .expect("face");
        p
    });
    let cube =
        SkyCube::load(&SkySource::SixImages(paths.clone()), glam::Vec3::Y).expect("six faces");
    assert_eq!(cube.face_px, 8);
    assert!(
        cube.faces[0][0][0] < cube.faces[5][0][0],
        "faces keep their order"
    );
    // A wrongly sized face is refused as bad input.
    image::RgbaImage::new(4, 8)
        .save(&paths[2])
        .expect("bad face");
    let err =
        SkyCube::load(&SkySource::SixImages(paths), glam::Vec3::Y).expect_err("non-square face");
    assert!(err.is_bad_input(), "{err}");
    // Equirect EXR: bright upper half, dark lower half.
    let exr_path = dir.path().join("sky.exr");
    let pano = image::Rgba32FImage::from_fn(64, 32, |_, y| {
        image::Rgba(if y < 16 {
            [4.0, 4.0, 4.0, 1.0]
        } else {
            [0.1, 0.1, 0.1, 1.0]
        })
    });
    image::DynamicImage::ImageRgba32F(pano)
        .save(&exr_path)
        .expect("exr");
    let cube = SkyCube::load(&SkySource::Equirect(exr_path), glam::Vec3::Y).expect("equirect");
    let up = &cube.faces[2][(cube.face_px * cube.face_px / 2) as usize];
    let down = &cube.faces[3][(cube.face_px * cube.face_px / 2) as usize];
    assert!(
        up[0] > 3.9 && down[0] < 0.2,
        "HDR values kept: up {up:?}, down {down:?}"
    );
}

#[test]
fn cube_directions_follow_the_cubemap_convention() {
    use facade_render::cube_direction;
    let centre = |f| cube_direction(f, 0.5, 0.5);
    assert_eq!(
        [
            centre(0),
            centre(1),
            centre(2),
            centre(3),
            centre(4),
            centre(5)
        ],
        [
            glam::Vec3::X,
            -glam::Vec3::X,
            glam::Vec3::Y,
            -glam::Vec3::Y,
            glam::Vec3::Z,
            -glam::Vec3::Z
        ]
    );
    // Row 0 of a side face is towards +y.
    assert!(cube_direction(4, 0.5, 0.0).y > 0.5);
}
