//! A document's scene kept on the GPU across frames, for viewers that redraw as the user edits
//! (the editor's 3D view, `frame_times`): each part is uploaded again only when it changed (the
//! geometry when its revision, the materials', the shown set's or the ground switch moved; the
//! photo and its mips when the photo's revision moved; the sky when the light's direction
//! moved), and a frame is rendered only when something it shows changed. Nothing changed means
//! no GPU work at all. The revisions come from the edit session
//! ([`facade_core::EditSession::revisions`]), so no copy of the document is kept or compared.

use facade_core::{DirectionalLight, OrbitCamera, RenderSettings, Revisions};

use crate::{FrameInput, FrameStats, GpuScene, PhotoImage, RenderContext, RenderResult, Renderer};
use crate::{Scene, SkyCube};

/// What one frame shows, and the revisions it was made from.
pub struct LiveRequest<'a> {
    pub revisions: Revisions,
    /// Whatever else changes the shown geometry (the editor's focus fade), as a number that
    /// moves when it changes.
    pub shown: u64,
    pub light: &'a DirectionalLight,
    pub settings: &'a RenderSettings,
    pub camera: &'a OrbitCamera,
    pub width_px: u32,
    pub height_px: u32,
    /// Builds the scene; called only when the geometry is uploaded again.
    pub scene: &'a dyn Fn() -> Scene,
    /// Loads the photo; called only when the photo is uploaded again.
    pub photo: &'a dyn Fn() -> RenderResult<PhotoImage>,
}

/// A part of the scene that a frame uploaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Upload {
    Geometry,
    Photo,
    Sky,
}

impl Upload {
    pub fn label(self) -> &'static str {
        match self {
            Self::Geometry => "geometry",
            Self::Photo => "photo",
            Self::Sky => "sky",
        }
    }
}

/// What [`LiveScene::frame`] did.
#[derive(Clone, Debug, Default)]
pub struct LiveFrame {
    /// The parts uploaded again, in order.
    pub uploaded: Vec<Upload>,
    /// The frame's stats; none when nothing changed and no frame was rendered.
    pub stats: Option<FrameStats>,
    /// What the photo upload noticed (a photo downscaled to the texture limit).
    pub warnings: Vec<String>,
}

#[derive(Clone, Copy, PartialEq)]
struct GeometryKey {
    geometry: u64,
    materials: u64,
    shown: u64,
    ground: bool,
}

#[derive(Clone, PartialEq)]
struct FrameKey {
    geometry: GeometryKey,
    photo: u64,
    light: u64,
    render: u64,
    camera: OrbitCamera,
    size: (u32, u32),
}

/// The uploaded scene and what it and the last frame were made from.
#[derive(Default)]
pub struct LiveScene {
    gpu: Option<GpuScene>,
    geometry: Option<GeometryKey>,
    photo: Option<u64>,
    sky: Option<Option<glam::DVec3>>,
    frame: Option<FrameKey>,
}

impl LiveScene {
    /// The uploaded scene, if any.
    pub fn gpu(&self) -> Option<&GpuScene> {
        self.gpu.as_ref()
    }

    /// Forgets everything uploaded (a new document or a lost device).
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Uploads what changed and renders a frame if anything it shows changed.
    pub fn frame(
        &mut self,
        ctx: &RenderContext,
        renderer: &mut Renderer,
        req: &LiveRequest<'_>,
    ) -> RenderResult<LiveFrame> {
        let revs = req.revisions;
        let geometry = GeometryKey {
            geometry: revs.geometry,
            materials: revs.materials,
            shown: req.shown,
            ground: req.settings.ground,
        };
        let direction = req.light.direction();
        let key = FrameKey {
            geometry,
            photo: revs.photo,
            light: revs.light,
            render: revs.render,
            camera: req.camera.clone(),
            size: (req.width_px, req.height_px),
        };
        let mut out = LiveFrame::default();
        if self.frame.as_ref() == Some(&key) && self.gpu.is_some() {
            return Ok(out);
        }
        let sky = || SkyCube::procedural(direction.map_or(glam::Vec3::Y, |d| -d.as_vec3()));
        match &mut self.gpu {
            None => {
                let photo = (req.photo)()?;
                out.warnings.extend(photo.warnings.iter().cloned());
                let gpu = renderer.upload(ctx, &(req.scene)(), &photo, &sky())?;
                out.warnings.extend(gpu.warnings.iter().cloned());
                self.gpu = Some(gpu);
                (self.geometry, self.photo, self.sky) =
                    (Some(geometry), Some(revs.photo), Some(direction));
                out.uploaded = vec![Upload::Geometry, Upload::Photo, Upload::Sky];
            }
            Some(gpu) => {
                // Each key moves as soon as its part is up, so a later part failing (a photo
                // gone from disk) does not upload the earlier ones again on every retry.
                if self.geometry != Some(geometry) {
                    renderer.upload_geometry(ctx, gpu, &(req.scene)())?;
                    self.geometry = Some(geometry);
                    out.uploaded.push(Upload::Geometry);
                }
                if self.photo != Some(revs.photo) {
                    let photo = (req.photo)()?;
                    out.warnings.extend(photo.warnings.iter().cloned());
                    renderer.upload_photo(ctx, gpu, &photo)?;
                    self.photo = Some(revs.photo);
                    out.warnings.extend(gpu.warnings.iter().cloned());
                    out.uploaded.push(Upload::Photo);
                }
                if self.sky != Some(direction) {
                    renderer.upload_sky(ctx, gpu, &sky())?;
                    self.sky = Some(direction);
                    out.uploaded.push(Upload::Sky);
                }
            }
        }
        let gpu = self.gpu.as_ref().expect("uploaded above");
        let stats = renderer.render(
            ctx,
            gpu,
            &FrameInput {
                camera: req.camera,
                light: req.light,
                settings: req.settings,
                width_px: req.width_px,
                height_px: req.height_px,
                layers: false,
            },
        )?;
        self.frame = Some(key);
        out.stats = Some(stats);
        Ok(out)
    }
}
