//! Typed errors of the renderer. Variants that mean "the input is bad" (the CLI maps them to exit
//! code 2) are listed by [`RenderError::is_bad_input`].

use std::path::PathBuf;

/// Why a frame, a scene or an export could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no graphics adapter found for backends {backends}: {detail}. Install a driver: on Debian or \
         Ubuntu `apt-get install mesa-vulkan-drivers` (lavapipe, Vulkan) or `libegl-mesa0 libgl1-mesa-dri` \
         (llvmpipe, GL), or choose another backend with --backend / WGPU_BACKEND"
    )]
    NoAdapter { backends: String, detail: String },
    #[error("the graphics adapter {adapter} refused to create a device: {detail}")]
    Device { adapter: String, detail: String },
    #[error(
        "image size {width}x{height} is not allowed: each side must be 1..={max} pixels on this device"
    )]
    InvalidSize { width: u32, height: u32, max: u32 },
    #[error(
        "a {width}x{height} frame with EXR layers needs {bytes} bytes per layer, over the {max} \
         bytes one buffer of this device holds; render the EXR smaller (--size)"
    )]
    LayersTooLarge {
        width: u32,
        height: u32,
        bytes: u64,
        max: u64,
    },
    #[error("nothing to write: give --out PNG and/or --exr PATH")]
    NoOutput,
    #[error("the last frame did not keep its blurred AO: render it with layers to read it")]
    AoNotKept,
    #[error("unknown backend {0:?}: use auto, vulkan, gl, metal or dx12")]
    UnknownBackend(String),
    #[error(
        "WGPU_BACKEND={0:?} names no backend: use a comma-separated list of vulkan, gl, metal or \
         dx12, or unset it"
    )]
    UnknownBackendEnv(String),
    #[error(transparent)]
    Photo(#[from] facade_core::PhotoError),
    #[error("cannot decode the photo {}: {detail}", path.display())]
    PhotoDecode { path: PathBuf, detail: String },
    #[error(
        "{}; {}",
        facade_core::PhotoError::size_differs(path, (*found_w, *found_h), (*want_w, *want_h)),
        facade_core::PhotoError::SIZE_ADVICE
    )]
    PhotoSize {
        path: PathBuf,
        found_w: u32,
        found_h: u32,
        want_w: u32,
        want_h: u32,
    },
    #[error("cannot read the sky image {}: {detail}", path.display())]
    SkyImage { path: PathBuf, detail: String },
    #[error("the GPU reported an error while {during}: {detail}")]
    Gpu {
        during: &'static str,
        detail: String,
    },
    #[error("cannot encode {what}: {detail}")]
    Encode { what: &'static str, detail: String },
    /// `kind` says whose the failure is ([`facade_core::file_error_is_users`]).
    #[error("cannot write {}: {detail}", path.display())]
    Write {
        path: PathBuf,
        detail: String,
        kind: std::io::ErrorKind,
    },
    #[error(
        "the frame made no {0} although its settings ask for it; this is a bug in facade-render, please report it"
    )]
    Missing(&'static str),
}

impl RenderError {
    /// Whether the error comes from bad input (a file, a size, an option) rather than from the
    /// machine: the CLI exits with code 2 for these.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Self::InvalidSize { .. }
                | Self::LayersTooLarge { .. }
                | Self::NoOutput
                | Self::UnknownBackend(_)
                | Self::UnknownBackendEnv(_)
                | Self::Photo(_)
                | Self::PhotoDecode { .. }
                | Self::PhotoSize { .. }
                | Self::SkyImage { .. }
        ) || matches!(self, Self::Write { kind, .. } if facade_core::file_error_is_users(*kind))
    }
}

pub type RenderResult<T> = Result<T, RenderError>;
