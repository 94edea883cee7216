//! facade-core: the facade document every other part edits, renders and saves.
//!
//! A [`Facade`] holds the source photo reference, the scale, a [`ShapeTree`] of rectangles in
//! photo space, [`Group`]s, [`Material`]s, a [`DirectionalLight`], an [`OrbitCamera`] and
//! [`RenderSettings`]. Edits are methods on [`Facade`] (or [`Edit`] values applied through an
//! [`EditSession`], which records them in a [`History`] of serialized snapshots); every edit either
//! succeeds or leaves the document exactly as it was, with a typed [`EditError`].

mod document;
mod edit;
mod error;
mod files;
mod geometry;
mod history;
mod ids;
mod io;
mod material;
mod rect;
pub mod rules;
mod selection;
mod settings;
mod tree;
pub mod validate;

pub mod ranges;
pub use document::{FORMAT_VERSION, Facade, Group, PhotoRef, RectifiedFrom, SizingOverride};
pub use edit::{Edit, EditSession, Revisions};
pub use error::{EditError, EditResult, Num};
pub use files::{
    InputError, InputSet, JPEG_TAIL_BYTES, MAX_PHOTO_DECODED_BYTES, MAX_PHOTO_FILE_BYTES,
    MAX_PHOTO_SIDE_PX, OutputError, OutputState, check_distinct, check_output, check_output_in,
    check_outputs, jpeg_bytes_truncated, jpeg_is_truncated, open_input, read_input,
};
pub use geometry::{LeafBox, PickHit, Ray, ray_box};
pub use history::{CoalesceKey, History};
pub use ids::{GroupId, MaterialId, ShapeId};
pub use io::{
    DOCUMENT_EXTENSION, DocumentError, MAX_DOCUMENT_BYTES, ParseError, PhotoError, content_hash,
    content_hash_of, file_error_is_users, write_atomic, write_atomic_with,
};
pub use material::{LeafAttrs, Material, MaterialKind};
pub use rect::{Axis, Rect};
pub use selection::{Selection, ShapeState};
pub use settings::{
    DirectionalLight, EffectValue, OrbitCamera, RenderSettings, ShadowSettings, SsaoSettings,
    ToneMap,
};
pub use tree::{Node, Shape, ShapeTree};
