//! Reading photo headers with limits, so a hostile header never allocates.

use std::path::{Path, PathBuf};

use facade_core::MAX_PHOTO_SIDE_PX;

/// Why a photo could not be used.
#[derive(Debug, thiserror::Error)]
pub enum PhotoReadError {
    #[error("cannot open the photo {}", path.display())]
    Open {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{} is not a readable image: {message}", path.display())]
    Decode { path: PathBuf, message: String },
    #[error("{} is {width}x{height} px; photos up to {MAX_PHOTO_SIDE_PX} px per side are supported", path.display())]
    TooLarge {
        path: PathBuf,
        width: u32,
        height: u32,
    },
}

impl PhotoReadError {
    /// Every variant is caused by the file the user named.
    pub fn is_bad_input(&self) -> bool {
        true
    }
}

/// Width and height of an image file, from its header only.
pub fn dimensions(path: &Path) -> Result<(u32, u32), PhotoReadError> {
    let reader = image::ImageReader::open(path)
        .map_err(|source| PhotoReadError::Open {
            path: path.to_owned(),
            source,
        })?
        .with_guessed_format()
        .map_err(|source| PhotoReadError::Open {
            path: path.to_owned(),
            source,
        })?;
    let (width, height) = reader
        .into_dimensions()
        .map_err(|e| PhotoReadError::Decode {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
    if width == 0 || height == 0 {
        return Err(PhotoReadError::Decode {
            path: path.to_owned(),
            message: "the image has no pixels".into(),
        });
    }
    if width > MAX_PHOTO_SIDE_PX || height > MAX_PHOTO_SIDE_PX {
        return Err(PhotoReadError::TooLarge {
            path: path.to_owned(),
            width,
            height,
        });
    }
    Ok((width, height))
}
