//! The live scene: each part is uploaded again only when its revision moves, nothing changed
//! means no frame, and a frame after a partial upload is the frame of a fresh upload (GPU).

use facade_core::{Edit, EditSession, OrbitCamera};
use facade_render::{
    LiveFrame, LiveRequest, LiveScene, OffscreenRequest, PassKind, Renderer, Scene, SkySource,
    Upload, render_offscreen,
};

use crate::common;

fn frame(
    live: &mut LiveScene,
    renderer: &mut Renderer,
    s: &EditSession,
    camera: &OrbitCamera,
) -> LiveFrame {
    let backend = common::test_backends()[0];
    let doc = s.doc();
    live.frame(
        common::context(backend),
        renderer,
        &LiveRequest {
            revisions: s.revisions(),
            shown: 0,
            light: doc.light(),
            settings: doc.render_settings(),
            camera,
            width_px: 96,
            height_px: 72,
            scene: &|| Scene::from_facade_with(doc, doc.render_settings()),
            photo: &|| Ok(common::photo_image()),
        },
    )
    .expect("frame")
}

fn ran(f: &LiveFrame) -> Vec<PassKind> {
    f.stats.as_ref().map(|s| s.ran()).unwrap_or_default()
}

#[test]
fn each_part_is_uploaded_only_when_it_changed_and_nothing_changed_is_no_frame() {
    let backend = common::test_backends()[0];
    let ctx = common::context(backend);
    let mut renderer = Renderer::new(ctx).expect("renderer");
    let (doc, windows) = common::window_grid(-0.3);
    let mut s = EditSession::new(doc);
    let mut camera = s.doc().camera().clone();
    let mut live = LiveScene::default();

    let first = frame(&mut live, &mut renderer, &s, &camera);
    assert_eq!(
        first.uploaded,
        [Upload::Geometry, Upload::Photo, Upload::Sky]
    );
    assert!(ran(&first).contains(&PassKind::SHADOW));

    let same = frame(&mut live, &mut renderer, &s, &camera);
    assert!(
        same.uploaded.is_empty() && same.stats.is_none(),
        "nothing changed: no GPU work"
    );

    camera.yaw_deg += 5.0;
    let moved = frame(&mut live, &mut renderer, &s, &camera);
    assert!(moved.uploaded.is_empty());
    assert!(
        !ran(&moved).contains(&PassKind::SHADOW) && ran(&moved).contains(&PassKind::GBUFFER),
        "a camera move renders, reusing the shadow map: {:?}",
        ran(&moved)
    );

    s.apply(&Edit::SetDepth {
        shapes: windows.to_vec(),
        depth_m: -0.5,
    })
    .expect("depth");
    let deeper = frame(&mut live, &mut renderer, &s, &camera);
    assert_eq!(
        deeper.uploaded,
        [Upload::Geometry],
        "a depth step uploads the geometry only"
    );
    assert!(
        ran(&deeper).contains(&PassKind::SHADOW),
        "and the shadow map follows it"
    );

    let mut settings = s.doc().render_settings().clone();
    settings.ssao.radius_m = 0.8;
    s.apply(&Edit::SetRenderSettings(settings.clone()))
        .expect("settings");
    let ao = frame(&mut live, &mut renderer, &s, &camera);
    assert!(ao.uploaded.is_empty(), "an AO radius step uploads nothing");
    assert!(ran(&ao).contains(&PassKind::SSAO) && !ran(&ao).contains(&PassKind::SHADOW));

    let mut light = s.doc().light().clone();
    light.intensity *= 0.8;
    s.apply(&Edit::SetLight(light.clone())).expect("light");
    let dimmer = frame(&mut live, &mut renderer, &s, &camera);
    assert!(
        dimmer.uploaded.is_empty(),
        "the sky follows the light's direction, not its strength"
    );
    assert!(dimmer.stats.is_some());

    let (az, el) = light.sun_angles_deg();
    s.apply(&Edit::SetLight(light.with_sun_angles_deg((az + 20.0, el))))
        .expect("light");
    let turned = frame(&mut live, &mut renderer, &s, &camera);
    assert_eq!(turned.uploaded, [Upload::Sky]);
    assert!(ran(&turned).contains(&PassKind::SHADOW));

    settings.ground = false;
    s.apply(&Edit::SetRenderSettings(settings))
        .expect("settings");
    let no_ground = frame(&mut live, &mut renderer, &s, &camera);
    assert_eq!(
        no_ground.uploaded,
        [Upload::Geometry],
        "the ground is geometry"
    );

    // After all those partial uploads the frame is the frame of a fresh upload.
    let image = renderer.read_output(ctx).expect("read");
    let fresh = render_offscreen(
        ctx,
        &OffscreenRequest {
            doc: s.doc(),
            photo: &common::photo_image(),
            camera: &camera,
            settings: s.doc().render_settings(),
            sky: &SkySource::Procedural,
            width_px: 96,
            height_px: 72,
            layers: false,
        },
    )
    .expect("render");
    let (share, worst) = common::differing_share(&image, &fresh.color, 2);
    assert!(
        share == 0.0,
        "{share} of the pixels differ, by up to {worst}"
    );
}
