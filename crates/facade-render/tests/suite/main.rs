//! The facade-render test suite, one binary (one link, shared GPU contexts):
//!
//! * `shaders`: every WGSL file under shaders/ parses and validates with naga (no GPU).
//! * `geometry`: watertight boxes, normals, UVs, near plane fitting, focus, frame plans (no GPU).
//! * `images`: offscreen renders on software adapters compared with reference PNGs (GPU).
//! * `lighting`: shadow-map reuse over frames, AO passes on and off, finite light projections
//!   and frames at extreme lights, sizes and cameras (GPU; the plan tests on the first backend).
//! * `export`: glTF read back with the gltf crate, EXR read back with the exr crate.
//! * `cracks`: no background shows through T-junctions of the wall (GPU).
//! * `optics`: the photo kept head-on, glass by Fresnel, the sky and the tone curves (GPU).
//! * `relief`: the AO's height field of the facade (no GPU).
//! * `live`: the live scene uploads only what changed and renders only when needed (GPU).
//! * `passes`: the pass registry and the pass settings check (no GPU), FXAA against a
//!   supersampled frame (GPU).

mod common;
mod cracks;
mod export;
mod geometry;
mod images;
mod lighting;
mod live;
mod optics;
mod passes;
mod relief;
mod shaders;
