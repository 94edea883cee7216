//! Writing rendered frames and the facade model to files.

pub mod exr;
pub mod glb;
pub mod png;
