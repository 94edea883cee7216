//! CPU geometry tests: boxes, normals, UVs, the fitted near plane, focus and frame plans.

use std::collections::HashMap;

use facade_core::{Axis, Facade, OrbitCamera, RenderSettings};
use facade_render::camera::{ViewProjection, focus};
use facade_render::{Faces, FramePlan, PassKind, PlanInputs, Quad, Scene};
use glam::{DVec3, Vec3};

use crate::common::{self, window_grid};

/// Documents with every kind of leaf: flat, protruding, recessed, mixed, and neighbours of one
/// depth side by side (a window cut into panes).
fn documents() -> Vec<Facade> {
    let (mut mixed, windows) = window_grid(-0.3);
    let root = mixed.tree().root();
    let rows = mixed.tree().get(root).expect("root").children().to_vec();
    mixed.set_depth(&[rows[0]], 0.25).expect("cornice");
    mixed.set_depth(&[windows[1]], -1.2).expect("deep window");
    let (mut panes, windows) = window_grid(-0.4);
    let split = panes.split(windows[0], Axis::X, &[16.0]).expect("panes");
    let sills = panes.split(windows[1], Axis::Y, &[30.0]).expect("sill");
    panes
        .set_depth(&[sills[1]], -0.1)
        .expect("shallow lower pane");
    assert_eq!(split.len(), 2);
    vec![
        common::flat_doc(),
        common::single_box(),
        window_grid(-0.4).0,
        window_grid(0.2).0,
        mixed,
        panes,
    ]
}

type Key = [u32; 3];
fn key(p: [f32; 3]) -> Key {
    p.map(|c| (c + 0.0).to_bits())
}

/// Directed edges of the triangles of a set of quads, T-junctions joined as the renderer and
/// the glTF export join them.
fn directed_edges<'q>(
    quads: impl IntoIterator<Item = &'q Quad> + Clone,
) -> HashMap<(Key, Key), usize> {
    let points = facade_render::EdgePoints::new(quads.clone());
    let mut edges = HashMap::new();
    for q in quads {
        let outline = points.outline(q);
        let (centre, triangles) = facade_render::triangulate(q, &outline);
        let at = |i: u32| {
            outline
                .get(i as usize)
                .or(centre.as_ref())
                .expect("the fan's centre")
                .position_m
        };
        for tri in triangles.chunks(3) {
            for i in 0..3 {
                let (a, b) = (key(at(tri[i])), key(at(tri[(i + 1) % 3])));
                *edges.entry((a, b)).or_insert(0) += 1;
            }
        }
    }
    edges
}

/// Every directed edge used once, and its reverse once: a closed, consistently wound manifold.
fn assert_closed_manifold(edges: &HashMap<(Key, Key), usize>, what: &str) {
    assert!(!edges.is_empty(), "{what}: no faces");
    for (&(a, b), &n) in edges {
        assert_eq!(n, 1, "{what}: edge used {n} times in one direction");
        assert_eq!(
            edges.get(&(b, a)),
            Some(&1),
            "{what}: edge {a:?}-{b:?} has no opposite twin"
        );
    }
}

fn solid(doc: &Facade, faces: Faces) -> Scene {
    Scene::from_facade_faces(doc, doc.render_settings(), faces)
}

#[test]
fn the_exported_slab_is_one_closed_manifold_and_closed_boxes_are_each_closed() {
    for doc in documents() {
        let back_z = facade_render::slab_back_z(&doc.leaf_boxes());
        let scene = solid(&doc, Faces::Solid { back_z });
        let all: Vec<&Quad> = scene.leaves.iter().flat_map(|l| &l.quads).collect();
        assert_closed_manifold(&directed_edges(all.iter().copied()), "the slab");
        assert_eq!(
            all.iter().filter(|q| q.back).count(),
            scene.leaves.len(),
            "one back face per leaf"
        );
        for leaf in solid(&doc, Faces::Closed { back_z }).leaves {
            assert_eq!(leaf.quads.len(), 6, "a closed box has six faces");
            assert_closed_manifold(&directed_edges(&leaf.quads), &leaf.shape.to_string());
        }
    }
}

/// The corner positions of a face, in a canonical order.
fn face_key(q: &Quad) -> Vec<Key> {
    let mut k: Vec<Key> = q.corners.iter().map(|v| key(v.position_m)).collect();
    k.sort_unstable();
    k
}

#[test]
fn no_faces_between_neighbours_of_one_depth_and_steps_only_where_depths_differ() {
    for doc in documents() {
        let back_z = facade_render::slab_back_z(&doc.leaf_boxes());
        for (faces, scene) in [
            ("surface", Scene::from_facade(&doc)),
            ("solid", solid(&doc, Faces::Solid { back_z })),
        ] {
            let mut seen = HashMap::new();
            for q in scene.leaves.iter().flat_map(|l| &l.quads) {
                let n = seen.entry(face_key(q)).or_insert(0);
                *n += 1;
                assert_eq!(*n, 1, "{faces}: two faces in one place (a fin)");
                let (lo, hi) = q.corners.iter().fold(
                    (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                    |(lo, hi), v| (lo.min(v.position_m.into()), hi.max(v.position_m.into())),
                );
                assert_eq!(
                    (hi - lo).min_element(),
                    0.0,
                    "{faces}: a face is flat and axis-aligned"
                );
                assert!((hi - lo).max_element() > 0.0, "{faces}: no zero-area faces");
            }
        }
    }
    // The panes of one window at one depth share an edge and no face: the window keeps the
    // four reveals of its outline, split where the panes meet, and nothing in between.
    let (mut doc, windows) = window_grid(-0.4);
    let panes = doc.split(windows[0], Axis::X, &[16.0]).expect("panes");
    let scene = Scene::from_facade(&doc);
    let x_mid = 1.6_f32;
    for pane in &panes {
        let leaf = scene
            .leaves
            .iter()
            .find(|l| l.shape == *pane)
            .expect("pane");
        assert!(
            leaf.quads.iter().all(|q| !q
                .corners
                .iter()
                .all(|v| v.position_m[0] == x_mid && v.normal[0] != 0.0)),
            "no side face where the panes meet"
        );
        assert_eq!(leaf.quads.len(), 4, "front and three reveals");
    }
}

#[test]
fn normals_match_winding_and_point_out_of_the_solid() {
    for doc in documents() {
        for leaf in Scene::from_facade(&doc).leaves {
            let centre = ((leaf.leaf.min_m + leaf.leaf.max_m) / 2.0).as_vec3();
            for q in &leaf.quads {
                let p: Vec<Vec3> = q.corners.iter().map(|v| Vec3::from(v.position_m)).collect();
                let n = Vec3::from(q.corners[0].normal);
                assert!((n.length() - 1.0).abs() < 1e-6, "unit normal");
                assert!(
                    q.corners.iter().all(|v| v.normal == q.corners[0].normal),
                    "flat face"
                );
                let winding = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
                assert!(
                    winding.dot(n) > 0.999,
                    "leaf {}: winding disagrees with normal {n}",
                    leaf.shape
                );
                let face_centre = (p[0] + p[1] + p[2] + p[3]) / 4.0;
                let out = (face_centre - centre).dot(n);
                match leaf.leaf.depth_m {
                    d if d > 0.0 => assert!(out > 0.0, "protrusion normals point out of the box"),
                    d if d < 0.0 => assert!(out < 0.0, "cavity normals point into the cavity"),
                    _ => assert_eq!(n, Vec3::Z),
                }
            }
        }
    }
}

#[test]
fn uvs_lie_inside_the_photo_and_cavity_sides_take_neighbour_pixels() {
    for doc in documents() {
        for leaf in Scene::from_facade(&doc).leaves {
            for q in &leaf.quads {
                for v in &q.corners {
                    assert!(
                        v.uv.iter().all(|c| (0.0..=1.0).contains(c)),
                        "uv {:?} outside the photo",
                        v.uv
                    );
                }
            }
        }
    }
    let (doc, windows) = window_grid(-0.4);
    let scene = Scene::from_facade(&doc);
    let leaf = scene
        .leaves
        .iter()
        .find(|l| l.shape == windows[0])
        .expect("window");
    let x0_u = leaf.leaf.rect_px.x0 as f32 / common::PHOTO_W as f32;
    // The left reveal (normal +x, into the cavity) reads the wall left of the window.
    let left = leaf
        .quads
        .iter()
        .find(|q| q.corners[0].normal == [1.0, 0.0, 0.0])
        .expect("left side");
    let min_u = left
        .corners
        .iter()
        .map(|v| v.uv[0])
        .fold(f32::INFINITY, f32::min);
    assert!(
        left.corners.iter().all(|v| v.uv[0] <= x0_u + 1e-6),
        "reveal reads outside the window"
    );
    assert!(
        (x0_u - min_u - 4.0 / common::PHOTO_W as f32).abs() < 1e-5,
        "strip as wide as the depth (4 px)"
    );
    // The front face sits at the depth and maps to the window's own pixels.
    let front = &leaf.quads[0];
    assert!(
        front
            .corners
            .iter()
            .all(|v| (v.position_m[2] + 0.4).abs() < 1e-6)
    );
    for l in scene.leaves.iter().filter(|l| l.leaf.depth_m < 0.0) {
        let at_wall = |q: &&Quad| q.corners.iter().all(|v| v.position_m[2] == 0.0);
        assert_eq!(
            l.quads.iter().filter(at_wall).count(),
            0,
            "a recessed leaf has no face at the wall plane"
        );
        assert_eq!(l.quads.len(), 5, "front face and four sides");
    }
}

/// A small deterministic random generator.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn corners(lo: DVec3, hi: DVec3) -> Vec<DVec3> {
    (0..8)
        .map(|i| {
            DVec3::new(
                [lo.x, hi.x][i & 1],
                [lo.y, hi.y][(i >> 1) & 1],
                [lo.z, hi.z][(i >> 2) & 1],
            )
        })
        .collect()
}

#[test]
fn fitted_near_plane_contains_the_facade_and_ground_at_random_poses() {
    let (doc, _) = window_grid(-0.4);
    let bounds = doc.bounds_m();
    let centre = (bounds.0 + bounds.1) / 2.0;
    let mut rng = Lcg(7);
    let mut poses: Vec<OrbitCamera> = Vec::new();
    // Straight down, straight up, along the wall from both sides, grazing the ground.
    for (yaw, pitch) in [
        (0.0, 90.0),
        (37.0, 90.0),
        (0.0, -90.0),
        (90.0, 0.0),
        (-90.0, 0.0),
        (90.0, 0.5),
        (0.0, 0.0),
    ] {
        poses.push(OrbitCamera {
            target_m: centre,
            yaw_deg: yaw,
            pitch_deg: pitch,
            distance_m: 12.0,
            fov_y_deg: 45.0,
        });
    }
    for _ in 0..500 {
        poses.push(OrbitCamera {
            target_m: centre
                + DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 6.0,
            yaw_deg: rng.next() * 360.0,
            pitch_deg: rng.next() * 180.0 - 90.0,
            distance_m: 0.5 + rng.next() * 60.0,
            fov_y_deg: 10.0 + rng.next() * 110.0,
        });
    }
    let (w, h) = (1280, 720);
    for cam in &poses {
        let view = ViewProjection::new(cam, w, h, bounds, true);
        assert!(
            view.clip_from_world.is_finite() && view.world_from_clip.is_finite(),
            "finite matrices at {cam:?}"
        );
        assert!(view.near_m > 0.0 && view.near_m.is_finite());
        let inside = (0..3).all(|a| view.eye_m[a] >= bounds.0[a] && view.eye_m[a] <= bounds.1[a]);
        if inside {
            continue;
        }
        for c in corners(bounds.0, bounds.1) {
            let depth = view.view_depth_m(c);
            if depth > 0.0 {
                assert!(
                    depth >= view.near_m,
                    "corner {c} at depth {depth} is clipped by near {} at {cam:?}",
                    view.near_m
                );
                let z = view.ndc(c).z;
                assert!(z > 0.0 && z <= 1.0, "ndc z {z} outside (0, 1]");
            }
        }
        // Ground points on screen are never in front of the near plane.
        for _ in 0..50 {
            let (sx, sy) = (rng.next() * 2.0 - 1.0, rng.next() * 2.0 - 1.0);
            let far = view
                .world_from_clip
                .project_point3(DVec3::new(sx, sy, 1e-6));
            let dir = far - view.eye_m;
            if dir.y.abs() < 1e-12 || (-view.eye_m.y / dir.y) <= 0.0 {
                continue;
            }
            let p = view.eye_m + dir * (-view.eye_m.y / dir.y);
            assert!(
                view.view_depth_m(p) >= view.near_m * (1.0 - 1e-9),
                "ground clipped at {cam:?}"
            );
        }
    }
}

#[test]
fn focus_fits_the_boxes_on_screen_with_a_margin() {
    let scene = Scene::from_facade(&window_grid(-0.4).0);
    let boxes = scene.leaf_boxes_m();
    for (yaw, pitch) in [
        (0.0, 0.0),
        (45.0, 30.0),
        (90.0, 0.0),
        (200.0, -60.0),
        (10.0, 90.0),
    ] {
        let mut cam = OrbitCamera {
            yaw_deg: yaw,
            pitch_deg: pitch,
            distance_m: 500.0,
            ..Default::default()
        };
        focus(&mut cam, &boxes, 16.0 / 9.0, 0.1);
        let view = ViewProjection::new(&cam, 1600, 900, scene.bounds_m, true);
        for (lo, hi) in &boxes {
            for c in corners(*lo, *hi) {
                let p = view.ndc(c);
                assert!(
                    p.x.abs() < 0.98 && p.y.abs() < 0.98,
                    "corner {c} at ndc {p} off screen (yaw {yaw}, pitch {pitch})"
                );
                assert!(view.view_depth_m(c) > view.near_m);
            }
        }
    }
}

#[test]
fn the_frame_plan_runs_only_what_the_scene_needs() {
    let mut settings = RenderSettings::default();
    let plan = |s: &RenderSettings, glass, layers| {
        FramePlan::new(PlanInputs::new(s, glass, layers)).passes
    };
    assert_eq!(
        plan(&settings, false, false),
        [
            PassKind::SHADOW,
            PassKind::GBUFFER,
            PassKind::SSAO,
            PassKind::BLUR,
            PassKind::SKY,
            PassKind::COMPOSE,
            PassKind::TONEMAP
        ]
    );
    assert_eq!(
        plan(&settings, true, false),
        [
            PassKind::SHADOW,
            PassKind::GBUFFER,
            PassKind::SSAO,
            PassKind::BLUR,
            PassKind::SKY,
            PassKind::COMPOSE,
            PassKind::GLASS,
            PassKind::TONEMAP
        ]
    );
    settings.reflections = false;
    settings.sky = false;
    settings.wireframe = true;
    assert_eq!(
        plan(&settings, true, true),
        [
            PassKind::SHADOW,
            PassKind::GBUFFER,
            PassKind::SSAO,
            PassKind::BLUR,
            PassKind::COMPOSE,
            PassKind::TONEMAP,
            PassKind::WIREFRAME,
            PassKind::LAYERS
        ]
    );
}

#[test]
fn orbit_pan_and_zoom_move_the_camera_as_dragged() {
    use facade_render::camera::{orbit, pan, zoom};
    let mut cam = OrbitCamera {
        target_m: DVec3::new(3.0, 2.0, 0.0),
        distance_m: 10.0,
        fov_y_deg: 90.0,
        ..Default::default()
    };
    // 90° fov, 10 m away: the viewport is 20 m tall, so 100 px of a 1000 px viewport is 2 m.
    let before = ViewProjection::new(&cam, 1000, 1000, (DVec3::ZERO, DVec3::ONE), false);
    pan(&mut cam, 100.0, 0.0, 1000.0);
    let right = before.world_from_view.x_axis.truncate();
    assert!(
        (cam.target_m - (DVec3::new(3.0, 2.0, 0.0) - right * 2.0)).length() < 1e-9,
        "target {}",
        cam.target_m
    );
    zoom(&mut cam, 0.5);
    assert_eq!(cam.distance_m, 5.0);
    zoom(&mut cam, f64::NAN);
    assert_eq!(cam.distance_m, 5.0, "non-finite factors are ignored");
    orbit(&mut cam, 370.0, 200.0);
    assert!(
        (cam.yaw_deg - 10.0).abs() < 1e-9 && cam.pitch_deg < 90.0,
        "yaw wraps, pitch stops short of the pole"
    );
}

#[test]
fn the_plan_drops_a_current_shadow_map_and_ao_when_off() {
    let mut settings = RenderSettings::default();
    fn inputs(s: &RenderSettings) -> PlanInputs<'_> {
        PlanInputs::new(s, false, false)
    }
    let reused = FramePlan::new(inputs(&settings).with_shadow_map_stale(false));
    assert!(
        !reused.contains(PassKind::SHADOW),
        "a current map is reused"
    );
    assert!(FramePlan::new(inputs(&settings)).contains(PassKind::SHADOW));
    settings.ssao.blur = false;
    let plan = FramePlan::new(inputs(&settings));
    assert!(plan.contains(PassKind::SSAO) && !plan.contains(PassKind::BLUR));
    settings.ssao.enabled = false;
    settings.ssao.blur = true;
    settings.shadows.enabled = false;
    assert_eq!(
        FramePlan::new(inputs(&settings)).passes,
        [
            PassKind::GBUFFER,
            PassKind::SKY,
            PassKind::COMPOSE,
            PassKind::TONEMAP
        ],
        "no shadow, SSAO or blur work when they are off, even with a stale map"
    );
    // Passes run in the order of `PassKind::all()`.
    let all = FramePlan::new(PlanInputs::new(&RenderSettings::default(), true, true));
    let mut sorted = all.passes.clone();
    sorted.sort();
    assert_eq!(all.passes, sorted);
}

#[test]
fn a_flat_facade_without_ground_plans_no_shadow_or_ao_and_says_why() {
    let settings = RenderSettings::default();
    let plan = |relief, ground| {
        FramePlan::new(PlanInputs::new(&settings, false, false).with_scene(relief, ground, true))
    };
    let flat = plan(false, false);
    assert_eq!(
        flat.passes,
        [
            PassKind::GBUFFER,
            PassKind::SKY,
            PassKind::COMPOSE,
            PassKind::TONEMAP
        ]
    );
    for pass in [PassKind::SHADOW, PassKind::SSAO, PassKind::BLUR] {
        assert!(
            flat.skipped
                .contains(&(pass, facade_render::plan::FLAT_REASON)),
            "{pass:?}: {:?}",
            flat.skipped
        );
    }
    // The wall shadows the ground, and the wall-ground crease is occluded: both run.
    for (relief, ground) in [(false, true), (true, false), (true, true)] {
        let p = plan(relief, ground);
        for pass in [PassKind::SHADOW, PassKind::SSAO, PassKind::BLUR] {
            assert!(p.contains(pass), "{relief} {ground}: {pass:?}");
        }
    }
    // Every pass is either run or skipped with a reason, never both.
    for p in [flat, plan(true, true)] {
        assert_eq!(p.passes.len() + p.skipped.len(), PassKind::all().count());
        assert!(
            p.skipped
                .iter()
                .all(|(s, why)| !p.contains(*s) && !why.is_empty())
        );
    }
    let off = {
        let mut s = settings.clone();
        s.shadows.enabled = false;
        FramePlan::new(PlanInputs::new(&s, false, false))
    };
    assert!(off.skipped.contains(&(PassKind::SHADOW, "shadows off")));
}

#[test]
fn a_flat_facades_ground_shadow_counts_only_when_it_can_be_seen() {
    use facade_render::plan::{HIDDEN_SHADOW_REASON, wall_shadow_visible};
    // A 10 m x 8 m wall at z = 0; the camera 30 m in front, at mid height.
    let wall = (DVec3::new(0.0, 0.0, 0.0), DVec3::new(10.0, 8.0, 0.0));
    let eye = DVec3::new(5.0, 4.0, 30.0);
    // The light behind the camera, a little above it: the shadow falls straight behind the
    // wall, hidden by it.
    let behind_camera = DVec3::new(0.0, -0.3, -1.0);
    assert!(!wall_shadow_visible(wall, behind_camera, eye));
    // From the side and low: the shadow reaches out beside the wall.
    assert!(wall_shadow_visible(wall, DVec3::new(1.0, -0.3, -0.4), eye));
    // From behind the wall: the shadow falls towards the camera.
    assert!(wall_shadow_visible(wall, DVec3::new(0.0, -0.5, 1.0), eye));
    // Seen from high above, the ground behind the wall is in sight.
    assert!(wall_shadow_visible(
        wall,
        behind_camera,
        DVec3::new(5.0, 60.0, 10.0)
    ));
    // Light from below or along the wall casts no shadow on the ground; a zero light, none.
    for d in [
        DVec3::new(0.0, 0.5, -1.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::ZERO,
    ] {
        assert!(!wall_shadow_visible(wall, d, eye), "{d}");
    }
    let settings = RenderSettings::default();
    let hidden =
        FramePlan::new(PlanInputs::new(&settings, false, false).with_scene(false, true, false));
    assert!(
        hidden
            .skipped
            .contains(&(PassKind::SHADOW, HIDDEN_SHADOW_REASON))
    );
    assert!(
        hidden.contains(PassKind::SSAO),
        "the wall-ground crease still needs AO"
    );
    let relief =
        FramePlan::new(PlanInputs::new(&settings, false, false).with_scene(true, true, false));
    assert!(
        relief.contains(PassKind::SHADOW),
        "relief shadows itself wherever the ground's shadow is"
    );
}

/// The view of `camera` at 320x180 over `doc` with its ground.
fn view_of(doc: &Facade, camera: &OrbitCamera) -> ViewProjection {
    ViewProjection::new(camera, 320, 180, doc.bounds_m(), true)
}

#[test]
fn glass_and_sky_passes_run_only_when_glass_or_sky_can_be_seen() {
    use facade_render::plan::{NO_GLASS_IN_VIEW_REASON, NO_SKY_IN_VIEW_REASON};
    use facade_render::plan::{any_box_in_view, sky_visible};
    let doc = common::glass_grid();
    let scene = Scene::from_facade(&doc);
    let glass: Vec<(DVec3, DVec3)> = scene
        .leaves
        .iter()
        .filter(|l| l.glass)
        .map(|l| (l.leaf.min_m, l.leaf.max_m))
        .collect();
    assert_eq!(glass.len(), 2);
    let ground = scene.ground_xz();
    assert!(ground.is_some(), "a ground");
    let (lo, hi) = doc.bounds_m();
    let centre = (lo + hi) / 2.0;
    // Looking at the facade: glass on screen and sky above it.
    let front = OrbitCamera {
        target_m: centre,
        yaw_deg: 0.0,
        pitch_deg: 10.0,
        distance_m: 12.0,
        fov_y_deg: 45.0,
    };
    assert!(any_box_in_view(&view_of(&doc, &front), &glass));
    assert!(sky_visible(&view_of(&doc, &front), ground));
    // Turned away from the facade, looking down at the ground in front of it: neither.
    let down = OrbitCamera {
        target_m: DVec3::new(centre.x, 0.0, 15.0),
        yaw_deg: 180.0,
        pitch_deg: 60.0,
        distance_m: 5.0,
        fov_y_deg: 40.0,
    };
    let v = view_of(&doc, &down);
    assert!(
        !any_box_in_view(&v, &glass),
        "the glass is behind the camera"
    );
    assert!(!sky_visible(&v, ground), "the ground fills the frame");
    // The same view without a ground shows the sky below it.
    assert!(sky_visible(&v, None));
    // Looking just past the glass to the side: out of view; a box straddling the frame: in.
    let side = OrbitCamera {
        target_m: DVec3::new(hi.x + 30.0, centre.y, 0.0),
        yaw_deg: 0.0,
        pitch_deg: 0.0,
        distance_m: 10.0,
        fov_y_deg: 30.0,
    };
    assert!(!any_box_in_view(&view_of(&doc, &side), &glass));
    let wide = (
        DVec3::new(lo.x - 1e3, lo.y, -1.0),
        DVec3::new(hi.x + 1e3, hi.y, 0.0),
    );
    assert!(any_box_in_view(&view_of(&doc, &front), &[wide]));
    // The plan says why it left them out.
    let plan = FramePlan::new(
        PlanInputs::new(&RenderSettings::default(), true, false).with_view(false, false),
    );
    assert!(!plan.contains(PassKind::GLASS) && !plan.contains(PassKind::SKY));
    assert!(
        plan.skipped
            .contains(&(PassKind::GLASS, NO_GLASS_IN_VIEW_REASON))
    );
    assert!(
        plan.skipped
            .contains(&(PassKind::SKY, NO_SKY_IN_VIEW_REASON))
    );
}
