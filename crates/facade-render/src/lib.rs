//! facade-render: the wgpu renderer of facade documents, headless (CLI, tests) or in the editor.
//!
//! * [`RenderContext`] picks an adapter (honouring `WGPU_BACKEND` or a [`Backend`]) and makes the
//!   device.
//! * [`Scene`] is the CPU geometry of a document: one box per leaf with photo UVs, the ground, the
//!   shape edges. [`Renderer::upload`] puts it on the GPU with the [`PhotoImage`] and a
//!   [`SkyCube`].
//! * [`Renderer::render`] runs the [`FramePlan`] of the frame ([`PassKind`] lists the passes in
//!   order) and returns [`FrameStats`]. [`render_offscreen`] does all of it in one call.
//! * [`camera`] holds the orbit camera's matrices (reverse-Z, infinite far plane, fitted near).
//! * [`export`] writes multilayer OpenEXR and binary glTF.
//! * [`accuracy`] sweeps the lighting quality knobs against the CPU [`reference`] (error
//!   against cost).

pub mod camera;
mod context;
mod error;
pub mod export;
mod gpu_scene;
mod layouts;
pub mod light_view;
pub mod live;
mod offscreen;
pub mod optics;
mod passes;
mod photo;
pub mod plan;
mod readback;
pub mod reference;
pub mod relief;
mod renderer;
mod scene;
mod scene_faces;
pub mod shaders;
mod sky_image;
mod stats;
mod t_junctions;
mod targets;
mod timing;
mod uniforms;

pub use glam;

pub use context::{Backend, ContextOptions, RenderContext};
pub use error::{RenderError, RenderResult};
pub use gpu_scene::GpuScene;
pub use live::{LiveFrame, LiveRequest, LiveScene, Upload};
pub use offscreen::{Layers, OffscreenFrame, OffscreenRequest, render_offscreen};
pub use passes::descriptor::{check_settings, switch_on};
pub use passes::shadow::{
    SCREEN_MAP_PX, SIZE_FROM_SCREEN as SHADOW_SIZE_FROM_SCREEN, screen_map_size,
};
pub use passes::ssao::face_is_open as ao_face_is_open;
pub use passes::{
    PassDescriptor, REGISTRY, Resource, SettingError, SettingKind, SettingSpec, Storage,
    descriptor_of,
};
pub use photo::PhotoImage;
pub use plan::{ComposedAo, FramePlan, PassKind, PlanInputs};
pub use renderer::{FrameInput, Renderer};
pub use scene::{Faces, LeafGeometry, Quad, Scene, Vertex};
pub use scene_faces::{SLAB_BACK_M, slab_back_z};
pub use sky_image::{SkyCube, SkySource, cube_direction, luminance, srgb_to_linear, sun_tint};
pub use stats::{FrameStats, PassTime, TimingSource};
pub use t_junctions::{EdgePoints, triangulate};
