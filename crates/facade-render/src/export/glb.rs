//! Binary glTF 2.0 of a facade: one node and mesh per leaf, named after its shape id; the photo
//! embedded once as the base-colour texture; plain and glass faces in separate materials
//! (see-through leaves get blended variants). The ground plane is not exported.
//!
//! Glass is a dielectric of index 1.5 (`KHR_materials_ior`) that transmits what the document
//! does not make opaque (`KHR_materials_transmission`, factor 1 - opacity: the photo already
//! shows what is behind a window, so an opaque document window transmits nothing), smooth
//! (roughness 0.05, lower for a more reflective glass). Both extensions are optional
//! (`extensionsUsed`, not required): a viewer without them shows the same smooth material,
//! blended below opacity 1.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::{Value, json};

use crate::scene::{Quad, Scene};
use crate::t_junctions::{self, EdgePoints};
use crate::{RenderError, RenderResult};

/// An image to embed, as encoded bytes with their MIME type.
#[derive(Clone, Debug)]
pub struct EmbeddedImage {
    pub bytes: Vec<u8>,
    pub mime: &'static str,
}

impl EmbeddedImage {
    /// Encodes an RGBA image as PNG.
    pub fn png(rgba: &image::RgbaImage) -> RenderResult<Self> {
        let mut bytes = Vec::new();
        rgba.write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| RenderError::Encode {
            what: "the photo as PNG",
            detail: e.to_string(),
        })?;
        Ok(Self {
            bytes,
            mime: "image/png",
        })
    }

    /// The bytes of a PNG or JPEG file as they are, or `None` for another format.
    pub fn from_encoded(bytes: Vec<u8>) -> Option<Self> {
        let mime = if bytes.starts_with(b"\x89PNG") {
            "image/png"
        } else if bytes.starts_with(&[0xFF, 0xD8]) {
            "image/jpeg"
        } else {
            return None;
        };
        Some(Self { bytes, mime })
    }
}

/// Accumulates the binary chunk and the buffer views and accessors that describe it.
#[derive(Default)]
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn view(&mut self, data: &[u8], target: Option<u32>) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        let mut view =
            json!({ "buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len() });
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.bytes.extend_from_slice(data);
        self.views.push(view);
        self.views.len() - 1
    }

    fn vec_accessor(&mut self, data: &[[f32; 3]], kind: &str, bounds: bool) -> usize {
        let view = self.view(bytemuck::cast_slice(data), Some(34962));
        let mut a =
            json!({ "bufferView": view, "componentType": 5126, "count": data.len(), "type": kind });
        if bounds {
            let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
            for p in data {
                for i in 0..3 {
                    lo[i] = lo[i].min(p[i]);
                    hi[i] = hi[i].max(p[i]);
                }
            }
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    fn accessor(
        &mut self,
        data: &[u8],
        component: u32,
        count: usize,
        kind: &str,
        target: u32,
    ) -> usize {
        let view = self.view(data, Some(target));
        self.accessors.push(
            json!({ "bufferView": view, "componentType": component, "count": count, "type": kind }),
        );
        self.accessors.len() - 1
    }
}

/// Material key: glass or not, opacity and reflectivity in thousandths.
type MaterialKey = (bool, u32, u32);

/// The glass extensions a material uses.
const GLASS_EXTENSIONS: [&str; 2] = ["KHR_materials_ior", "KHR_materials_transmission"];

fn material_json(key: MaterialKey) -> Value {
    let (glass, milli, reflect_milli) = key;
    let opacity = f64::from(milli) / 1000.0;
    let reflectivity = f64::from(reflect_milli) / 1000.0;
    let name = match (glass, milli) {
        (false, 1000) => "plain".to_owned(),
        (true, 1000) => "glass".to_owned(),
        (false, _) => format!("plain (opacity {opacity:.3})"),
        (true, _) => format!("glass (opacity {opacity:.3})"),
    };
    let (metallic, roughness) = if glass {
        (0.0, 0.1 - 0.08 * reflectivity)
    } else {
        (0.0, 0.9)
    };
    let mut m = json!({
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorTexture": { "index": 0 },
            "baseColorFactor": [1.0, 1.0, 1.0, opacity],
            "metallicFactor": metallic,
            "roughnessFactor": roughness,
        },
    });
    if milli < 1000 {
        m["alphaMode"] = json!("BLEND");
    }
    if glass {
        m["extensions"] = json!({
            "KHR_materials_ior": { "ior": 1.5 },
            "KHR_materials_transmission": { "transmissionFactor": 1.0 - opacity },
        });
    }
    m
}

/// One primitive's data from a set of quads, with the wall's T-junction points on their edges
/// so the model is watertight in other viewers too (see [`crate::t_junctions`]).
fn primitive(bin: &mut Bin, quads: &[&Quad], wall: &EdgePoints, material: usize) -> Value {
    let (mut pos, mut nrm, mut uv, mut idx) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::<u32>::new());
    for q in quads {
        let base = pos.len() as u32;
        let outline = wall.outline(q);
        let (centre, triangles) = t_junctions::triangulate(q, &outline);
        for v in outline.iter().chain(&centre) {
            pos.push(v.position_m);
            nrm.push(v.normal);
            uv.push(v.uv);
        }
        idx.extend(triangles.into_iter().map(|i| base + i));
    }
    let p = bin.vec_accessor(&pos, "VEC3", true);
    let n = bin.vec_accessor(&nrm, "VEC3", false);
    let t = bin.accessor(bytemuck::cast_slice(&uv), 5126, uv.len(), "VEC2", 34962);
    let i = bin.accessor(bytemuck::cast_slice(&idx), 5125, idx.len(), "SCALAR", 34963);
    json!({ "attributes": { "POSITION": p, "NORMAL": n, "TEXCOORD_0": t }, "indices": i, "material": material })
}

/// The GLB file contents for `scene` with `photo` embedded.
pub fn glb_bytes(scene: &Scene, photo: &EmbeddedImage) -> Vec<u8> {
    let mut bin = Bin::default();
    let mut materials: BTreeMap<MaterialKey, usize> = BTreeMap::new();
    let mut material_list = Vec::new();
    let (mut nodes, mut meshes) = (Vec::new(), Vec::new());
    let wall = EdgePoints::new(scene.leaves.iter().flat_map(|l| &l.quads));
    for leaf in &scene.leaves {
        let milli = (leaf.leaf.opacity.clamp(0.0, 1.0) * 1000.0).round() as u32;
        let mut primitives = Vec::new();
        for glass in [false, true] {
            let quads: Vec<&Quad> = leaf.quads.iter().filter(|q| q.glass == glass).collect();
            if quads.is_empty() {
                continue;
            }
            let reflect = if glass {
                (leaf.reflectivity.clamp(0.0, 1.0) * 1000.0).round() as u32
            } else {
                0
            };
            let key = (glass, milli, reflect);
            let m = *materials.entry(key).or_insert_with(|| {
                material_list.push(material_json(key));
                material_list.len() - 1
            });
            primitives.push(primitive(&mut bin, &quads, &wall, m));
        }
        let name = leaf.shape.to_string();
        meshes.push(json!({ "name": name, "primitives": primitives }));
        nodes.push(json!({ "name": name, "mesh": meshes.len() - 1 }));
    }
    let image_view = bin.view(&photo.bytes, None);
    let any_glass = materials.keys().any(|k| k.0);
    let mut doc = json!({
        "asset": { "version": "2.0", "generator": "facade-render" },
        "scene": 0,
        "scenes": [{ "name": "facade", "nodes": (0..nodes.len()).collect::<Vec<_>>() }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": material_list,
        "textures": [{ "sampler": 0, "source": 0 }],
        "samplers": [{ "magFilter": 9729, "minFilter": 9987, "wrapS": 33071, "wrapT": 33071 }],
        "images": [{ "name": "photo", "bufferView": image_view, "mimeType": photo.mime }],
        "accessors": bin.accessors,
        "bufferViews": bin.views,
        "buffers": [{ "byteLength": bin.bytes.len() }],
    });
    if any_glass {
        doc["extensionsUsed"] = json!(GLASS_EXTENSIONS);
    }
    assemble(&doc, bin.bytes)
}

/// The GLB container: header, JSON chunk (space-padded), BIN chunk (zero-padded).
fn assemble(doc: &Value, mut bin: Vec<u8>) -> Vec<u8> {
    let mut json_bytes = serde_json::to_vec(doc).expect("JSON values always serialize");
    while !json_bytes.len().is_multiple_of(4) {
        json_bytes.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json_bytes.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json_bytes);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// Writes the GLB of `scene` to `path` (atomically: a temporary file renamed into place).
pub fn write_glb(path: &Path, scene: &Scene, photo: &EmbeddedImage) -> RenderResult<()> {
    let bytes = glb_bytes(scene, photo);
    facade_core::write_atomic(path, &bytes).map_err(|e| RenderError::Write {
        path: path.to_owned(),
        detail: e.to_string(),
    })
}
