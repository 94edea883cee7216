//! Named test scenes built on the sample facade, each a case the lighting can get wrong
//! (`facade demo --scene NAME`, the accuracy bench and the lighting tests):
//!
//! * `balconies`: a 1.5 m slab under every window, protruding, its underside hidden from a
//!   camera above it;
//! * `loggias`: the windows 1.5 m deep;
//! * `cornice`: a 0.8 m overhang under the top floor;
//! * `grazing`: shallow relief (5 cm windows) under a low sun, 25 degrees high and 60 degrees off
//!   the wall normal.
//!
//! Each comes with two cameras: from the front and above, and from the side and below.

use std::path::{Path, PathBuf};

use facade_core::{Axis, DirectionalLight, Facade, OrbitCamera, ShapeId};

/// The named scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SceneName {
    Balconies,
    Loggias,
    Cornice,
    Grazing,
}

impl SceneName {
    pub const ALL: [Self; 4] = [Self::Balconies, Self::Loggias, Self::Cornice, Self::Grazing];

    pub fn name(self) -> &'static str {
        match self {
            Self::Balconies => "balconies",
            Self::Loggias => "loggias",
            Self::Cornice => "cornice",
            Self::Grazing => "grazing",
        }
    }
}

/// How far balconies protrude, loggias sit back and the cornice overhangs, metres.
pub const BALCONY_M: f64 = 1.5;
pub const LOGGIA_M: f64 = -1.5;
pub const CORNICE_M: f64 = 0.8;
/// The grazing scene's shallow window recess, metres.
pub const SHALLOW_M: f64 = -0.05;

/// A light shining at the facade's centre from `elevation_deg` above the horizon and
/// `azimuth_deg` off the wall normal (towards +x), 60 m away.
fn light_from(doc: &Facade, azimuth_deg: f64, elevation_deg: f64) -> DirectionalLight {
    let (lo, hi) = doc.bounds_m();
    let centre = (lo + hi) / 2.0;
    DirectionalLight {
        position_m: centre + facade_render::glam::DVec3::Z * 60.0,
        look_at_m: centre,
        ..doc.light().clone()
    }
    .with_sun_angles_deg((azimuth_deg, elevation_deg))
}

/// The scene's document over the sample photo written into `dir`, and the photo's path.
pub fn build(name: SceneName, dir: &Path) -> anyhow::Result<(Facade, PathBuf)> {
    let (mut doc, photo) = crate::sample::build(dir)?;
    let px = |m: f64| m / doc.metres_per_px();
    match name {
        SceneName::Balconies => {
            // A slab across the bottom of each window, 0.2 m thick.
            // (A split of a grouped window splits its twins too: each is split once.)
            let slab_px = px(0.2).round().max(1.0);
            let originals = doc.glass_leaves();
            for &w in &originals {
                let shape = doc.tree().get(w).expect("a window");
                let r = shape.rect;
                if shape.is_leaf() && r.height() > 2.0 * slab_px {
                    doc.split(w, Axis::Y, &[r.y1 - slab_px])?;
                }
            }
            let slabs: Vec<ShapeId> = originals
                .iter()
                .filter_map(|&w| doc.tree().get(w)?.children().get(1).copied())
                .collect();
            doc.set_material(&slabs, facade_core::Material::PLAIN)?;
            doc.set_depth(&slabs, BALCONY_M)?;
        }
        SceneName::Loggias => {
            let w = doc.glass_leaves();
            doc.set_depth(&w, LOGGIA_M)?;
        }
        SceneName::Cornice => {
            // The bottom 0.3 m of the top strip (the parapet above the top floor) juts out:
            // each of its leaves is cut there.
            let root = doc.tree().root();
            let top = doc.tree().get(root).expect("root").children()[0];
            let r = doc.tree().get(top).expect("the top strip").rect;
            let band = px(0.3)
                .round()
                .clamp(1.0, (r.height() / 2.0).floor().max(1.0));
            let cut = r.y1 - band;
            let leaves: Vec<ShapeId> = doc.tree().leaves_under(top);
            for &l in &leaves {
                let shape = doc.tree().get(l).expect("a leaf");
                if shape.is_leaf() && shape.rect.y0 < cut && shape.rect.y1 > cut {
                    doc.split(l, Axis::Y, &[cut])?;
                }
            }
            let cornice: Vec<ShapeId> = doc
                .tree()
                .leaves_under(top)
                .into_iter()
                .filter(|&l| doc.tree().get(l).is_some_and(|s| s.rect.y0 >= cut))
                .collect();
            doc.set_depth(&cornice, CORNICE_M)?;
        }
        SceneName::Grazing => {
            let w = doc.glass_leaves();
            doc.set_depth(&w, SHALLOW_M)?;
            let light = light_from(&doc, 60.0, 25.0);
            doc.set_light(light)?;
        }
    }
    Ok((doc, photo))
}

/// The scene's two cameras, fitted to the facade at `aspect`: from the front and above, and
/// from the side and below.
pub fn cameras(doc: &Facade, aspect: f64) -> [OrbitCamera; 2] {
    let boxes: Vec<_> = doc
        .leaf_boxes()
        .iter()
        .map(|l| (l.min_m, l.max_m))
        .collect();
    [(-28.0, 12.0), (50.0, -8.0)].map(|(yaw_deg, pitch_deg)| {
        let mut cam = OrbitCamera {
            yaw_deg,
            pitch_deg,
            ..doc.camera().clone()
        };
        facade_render::camera::focus(&mut cam, &boxes, aspect, 0.08);
        cam
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn depths(doc: &Facade) -> Vec<f64> {
        doc.leaf_boxes().iter().map(|l| l.depth_m).collect()
    }

    /// The grazing scene from the side (yaw 50) at 640x360, the default preset, against the
    /// reference:
    /// * its shadows in the 5 cm recesses are one pixel wide, and the GPU keeps them (shadowed
    ///   pixels, no edge band: recall at least 0.95 and IoU at least 0.94; measured 0.995 and
    ///   0.952 on lavapipe; 0.981 and 0.939 with nearest instead of bilinear comparisons; with
    ///   the receivers offset a texel along the normal, as before, the recall was 0.712);
    /// * its AO over the occluded pixels meets the targets (RMSE at most 0.08, bias
    ///   within 0.03, at least 85 % of the occlusion recovered; measured 0.061 / +0.023 / 88 %
    ///   against 64 reference rays, 0.058 / +0.021 / 88 % against 128; with the 4x4 noise tile
    ///   under a 5x5 blur, 0.075 / +0.030 / 84 % against 128).
    #[test]
    fn the_grazing_scene_keeps_its_thin_shadows_and_its_shallow_occlusion() {
        let dir = tempfile::tempdir().unwrap();
        let (doc, _photo) = build(SceneName::Grazing, dir.path()).unwrap();
        let photo = facade_render::PhotoImage::load(&doc, Path::new("/"), false).unwrap();
        let opts = crate::accuracy::AccuracyOptions {
            size: (640, 360),
            rays: 64,
            frames: 1,
            yaw_deg: Some(50.0),
            backend: facade_render::Backend::Auto,
        };
        let report = crate::accuracy::sweep(&doc, &photo, &opts, &mut |_, _| {}).unwrap();
        // The default: the map's size picked from the screen (2048 px here).
        let row = report
            .rows
            .iter()
            .find(|r| r.knob == "shadow_map_px" && r.setting == "screen")
            .expect("the default map size's row");
        let o = row.overlap.expect("shadow overlap");
        assert!(o.shadowed > 200, "{o:?}");
        assert!(o.recall >= 0.95 && o.iou >= 0.94, "{o:?}");
        let ao = report
            .rows
            .iter()
            .find(|r| r.knob == "ssao_blur" && r.setting == "on")
            .and_then(|r| r.occluded)
            .expect("the default preset's occluded-pixel AO");
        assert!(
            ao.rmse <= 0.08 && ao.bias.abs() <= 0.03 && ao.recovered >= 0.85,
            "{ao:?}"
        );
    }

    #[test]
    fn every_scene_is_what_it_says_and_its_lighting_is_measured_from_both_cameras() {
        for name in SceneName::ALL {
            let dir = tempfile::tempdir().unwrap();
            let (doc, _photo) = build(name, dir.path()).unwrap();
            // A valid document (it round-trips through the file format's checks).
            let back = Facade::from_json(doc.to_json_pretty().as_bytes()).unwrap();
            assert_eq!(back, doc, "{name:?}");
            let d = depths(&doc);
            match name {
                SceneName::Balconies => {
                    assert!(d.iter().filter(|&&v| (v - BALCONY_M).abs() < 1e-12).count() >= 10)
                }
                SceneName::Loggias => {
                    assert!(d.iter().filter(|&&v| (v - LOGGIA_M).abs() < 1e-12).count() >= 10)
                }
                SceneName::Cornice => assert!(d.iter().any(|&v| (v - CORNICE_M).abs() < 1e-12)),
                SceneName::Grazing => {
                    assert!(d.iter().all(|&v| v >= SHALLOW_M));
                    let l = doc.light();
                    let to = (l.position_m - l.look_at_m).normalize();
                    assert!((to.y.asin().to_degrees() - 25.0).abs() < 1e-6);
                    assert!((to.x.atan2(to.z).to_degrees() - 60.0).abs() < 1e-6);
                }
            }
            let photo = facade_render::PhotoImage::load(&doc, Path::new("/"), false).unwrap();
            for camera in cameras(&doc, 16.0 / 9.0) {
                let opts = crate::accuracy::AccuracyOptions {
                    size: (64, 36),
                    rays: 32,
                    frames: 1,
                    yaw_deg: Some(camera.yaw_deg),
                    backend: facade_render::Backend::Auto,
                };
                let report = crate::accuracy::sweep(&doc, &photo, &opts, &mut |_, _| {}).unwrap();
                assert!(!report.rows.is_empty());
                for row in &report.rows {
                    assert!(
                        row.error.is_finite() && (0.0..=1.0).contains(&row.error),
                        "{name:?} at yaw {}: {} {} = {}",
                        camera.yaw_deg,
                        row.knob,
                        row.setting,
                        row.error
                    );
                }
            }
        }
    }
}
