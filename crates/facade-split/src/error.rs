//! Errors of split detection and image loading.

use std::path::PathBuf;

/// Why an image could not be loaded or a detection could not run.
#[derive(Debug, thiserror::Error)]
pub enum SplitError {
    /// The file could not be opened or read.
    #[error("cannot read {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not an image this build decodes, or its data is corrupt or truncated.
    #[error(
        "cannot decode {} as an image ({message}); check that it is a complete PNG or JPEG file",
        path.display()
    )]
    Decode { path: PathBuf, message: String },
    /// The image header claims a size over the limits; nothing was allocated for it.
    #[error(
        "{} is too large: its header claims {width_px} x {height_px} px, over the limit of \
         {max_side_px} px per side or {max_alloc_bytes} bytes decoded; downscale it first",
        path.display()
    )]
    TooLarge {
        path: PathBuf,
        width_px: u32,
        height_px: u32,
        max_side_px: u32,
        max_alloc_bytes: u64,
    },
    /// A raw luminance buffer does not hold `width * height` samples.
    #[error("a {width_px} x {height_px} luminance buffer needs {expected} samples, got {found}")]
    BufferSize {
        width_px: u32,
        height_px: u32,
        expected: usize,
        found: usize,
    },
    /// The region is empty or reaches outside the image.
    #[error(
        "region x {x0}..{x1}, y {y0}..{y1} is empty or outside the {width_px} x {height_px} px image"
    )]
    BadRegion {
        x0: u32,
        y0: u32,
        x1: u32,
        y1: u32,
        width_px: u32,
        height_px: u32,
    },
    /// An element network given in place of the embedded one cannot be used.
    #[error("cannot use {} as the element network: {message}", path.display())]
    Network { path: PathBuf, message: String },
    /// The image is too small to hold a facade.
    #[error(
        "a {width_px} x {height_px} px image is too small to build a facade from; it needs at least 2 px on each side"
    )]
    TooSmall { width_px: u32, height_px: u32 },
    /// Rectification found too few line segments to tell the facade's directions.
    #[error(
        "no usable lines to rectify from ({segments} line segments found, too few of them \
         vertical or horizontal on one plane); give the facade's corners with \
         --corners x1,y1,x2,y2,x3,y3,x4,y4"
    )]
    NoLines { segments: usize },
    /// Rectification could not decide a map.
    #[error("cannot rectify: {reason}; give the facade's corners with --corners")]
    Rectify { reason: &'static str },
    /// The corners given for a manual rectification are unusable.
    #[error("bad --corners: {reason}")]
    BadCorners { reason: String },
    /// The rectified image would be over the size limits; nothing was allocated for it.
    #[error(
        "the rectified image would be {width_px:.0} x {height_px:.0} px, over the limit of \
         {max_side_px} px per side (or of the decoded-image size); check the corners, or \
         downscale the photo first"
    )]
    RectifyTooLarge {
        width_px: f64,
        height_px: f64,
        max_side_px: u32,
    },
    /// Building the facade document failed (a split the core refused). The core's error is
    /// part of this message, not a cause of its own, so a chain of causes says it once.
    #[error("cannot build the facade document: {0}")]
    Edit(facade_core::EditError),
}

impl From<facade_core::EditError> for SplitError {
    fn from(e: facade_core::EditError) -> Self {
        Self::Edit(e)
    }
}

impl SplitError {
    /// True for errors caused by the input (missing, corrupt or oversized file, bad buffer or
    /// region, a scale that makes the facade too large): the CLI maps these to exit code 2. A
    /// split the core refused for any other reason is a runtime failure.
    pub fn is_bad_input(&self) -> bool {
        match self {
            Self::Edit(e) => matches!(e, facade_core::EditError::OutOfRange { .. }),
            _ => true,
        }
    }
}
