//! Binary glTF 2.0 of a facade, written through the gltf crate's typed JSON (`gltf-json`).
//!
//! * **Nodes.** One root node `facade` (the document's frame: x right, y up, z out of the wall
//!   towards the viewer, metres, the origin at the photo's bottom-left corner on the wall plane)
//!   with one child per leaf, named after its shape id (`s12`). A leaf's node sits at the centre
//!   of the leaf's rectangle on the wall plane, and its mesh is relative to that point, so moving,
//!   rotating or scaling a window in Blender or three.js acts about the window itself.
//! * **Geometry.** What the scene holds (see [`crate::Faces`]): by default the facade is one
//!   closed slab (no face between two leaves of one depth, a step face where depths differ, the
//!   slab's rim and back), watertight and manifold, so it also looks solid from behind; with
//!   `--closed` every leaf is its own closed box. T-junctions are joined on every edge.
//! * **Materials.** The photo is embedded once as the base-colour texture of the `plain` and
//!   `glass` materials (see-through leaves get blended variants); the slab's back is the untextured
//!   `back`. Glass is a dielectric with the document's index of refraction (`KHR_materials_ior`)
//!   and roughness, that transmits what the document does not make opaque
//!   (`KHR_materials_transmission`, factor 1 - opacity: the photo already shows what is behind a
//!   window, so an opaque document window transmits nothing). Both extensions are optional
//!   (`extensionsUsed`, not required): a viewer without them shows the same smooth material,
//!   blended below opacity 1. The ground plane is not exported.

use std::collections::BTreeMap;
use std::path::Path;

use gltf_json as json;
use json::validation::{Checked::Valid, USize64};

use crate::scene::{Faces, Quad, Scene};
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

/// The document being built and its binary chunk.
#[derive(Default)]
struct Builder {
    root: json::Root,
    bin: Vec<u8>,
}

impl Builder {
    fn view(
        &mut self,
        data: &[u8],
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::buffer::View> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let view = json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(data.len()),
            byte_offset: Some(USize64::from(self.bin.len())),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        };
        self.bin.extend_from_slice(data);
        self.root.push(view)
    }

    fn accessor(
        &mut self,
        data: &[u8],
        component: json::accessor::ComponentType,
        count: usize,
        kind: json::accessor::Type,
        target: json::buffer::Target,
        bounds: Option<([f32; 3], [f32; 3])>,
    ) -> json::Index<json::Accessor> {
        let view = self.view(data, Some(target));
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(kind),
            min: bounds.map(|b| json::Value::from(b.0.to_vec())),
            max: bounds.map(|b| json::Value::from(b.1.to_vec())),
            name: None,
            normalized: false,
            sparse: None,
        })
    }
}

/// Material key: glass or not, opacity, index of refraction and roughness in thousandths, back
/// face or not.
type MaterialKey = (bool, u32, u32, u32, bool);

/// The glass extensions a material uses.
const GLASS_EXTENSIONS: [&str; 2] = ["KHR_materials_ior", "KHR_materials_transmission"];

/// Grey of the slab's untextured back (linear).
const BACK_GREY: f32 = 0.5;

fn material(key: MaterialKey) -> json::Material {
    let (glass, milli, ior_milli, rough_milli, back) = key;
    let opacity = milli as f32 / 1000.0;
    let ior = ior_milli as f32 / 1000.0;
    let name = match (back, glass, milli) {
        (true, _, 1000) => "back".to_owned(),
        (true, _, _) => format!("back (opacity {opacity:.3})"),
        (false, false, 1000) => "plain".to_owned(),
        (false, true, 1000) => "glass".to_owned(),
        (false, false, _) => format!("plain (opacity {opacity:.3})"),
        (false, true, _) => format!("glass (opacity {opacity:.3})"),
    };
    let roughness = if glass && !back {
        rough_milli as f32 / 1000.0
    } else {
        0.9
    };
    let (base, texture) = if back {
        ([BACK_GREY, BACK_GREY, BACK_GREY, opacity], None)
    } else {
        let info = json::texture::Info {
            index: json::Index::new(0),
            tex_coord: 0,
            extensions: None,
            extras: Default::default(),
        };
        ([1.0, 1.0, 1.0, opacity], Some(info))
    };
    let extensions = (glass && !back).then(|| {
        use json::extensions::material as ext;
        // Every field of the extension struct is named: enabling another gltf-json extension
        // feature is then a compile error here, not a silently empty field.
        ext::Material {
            ior: Some(ext::Ior {
                ior: ext::IndexOfRefraction(ior),
                extras: Default::default(),
            }),
            transmission: Some(ext::Transmission {
                transmission_factor: ext::TransmissionFactor(1.0 - opacity),
                transmission_texture: None,
                extras: Default::default(),
            }),
        }
    });
    json::Material {
        name: Some(name),
        alpha_mode: Valid(if milli < 1000 {
            json::material::AlphaMode::Blend
        } else {
            json::material::AlphaMode::Opaque
        }),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor(base),
            base_color_texture: texture,
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(roughness),
            ..Default::default()
        },
        extensions,
        ..Default::default()
    }
}

/// One primitive from a set of quads, its positions relative to `origin`, with the T-junction
/// points of every face on their edges so the model is watertight in other viewers too (see
/// [`crate::t_junctions`]).
fn primitive(
    b: &mut Builder,
    quads: &[&Quad],
    points: &EdgePoints,
    origin: glam::Vec3,
    material: json::Index<json::Material>,
    untextured: bool,
) -> json::mesh::Primitive {
    let (mut pos, mut nrm, mut uv, mut idx) = (
        Vec::<[f32; 3]>::new(),
        Vec::new(),
        Vec::new(),
        Vec::<u32>::new(),
    );
    for q in quads {
        let base = pos.len() as u32;
        let outline = points.outline(q);
        let (centre, triangles) = t_junctions::triangulate(q, &outline);
        for v in outline.iter().chain(&centre) {
            pos.push((glam::Vec3::from(v.position_m) - origin).to_array());
            nrm.push(v.normal);
            uv.push(v.uv);
        }
        idx.extend(triangles.into_iter().map(|i| base + i));
    }
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in &pos {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    use json::accessor::{ComponentType as C, Type as T};
    use json::buffer::Target::{ArrayBuffer, ElementArrayBuffer};
    let n = pos.len();
    let p = b.accessor(
        bytemuck::cast_slice(&pos),
        C::F32,
        n,
        T::Vec3,
        ArrayBuffer,
        Some((lo, hi)),
    );
    let nr = b.accessor(
        bytemuck::cast_slice(&nrm),
        C::F32,
        n,
        T::Vec3,
        ArrayBuffer,
        None,
    );
    // The untextured back needs no texture coordinates.
    let t = (!untextured).then(|| {
        b.accessor(
            bytemuck::cast_slice(&uv),
            C::F32,
            n,
            T::Vec2,
            ArrayBuffer,
            None,
        )
    });
    let i = b.accessor(
        bytemuck::cast_slice(&idx),
        C::U32,
        idx.len(),
        T::Scalar,
        ElementArrayBuffer,
        None,
    );
    use json::mesh::Semantic;
    json::mesh::Primitive {
        attributes: [
            (Valid(Semantic::Positions), Some(p)),
            (Valid(Semantic::Normals), Some(nr)),
            (Valid(Semantic::TexCoords(0)), t),
        ]
        .into_iter()
        .filter_map(|(k, v)| Some((k, v?)))
        .collect(),
        extensions: None,
        extras: Default::default(),
        indices: Some(i),
        material: Some(material),
        mode: Valid(json::mesh::Mode::Triangles),
        targets: None,
    }
}

/// Where a leaf's node sits: the centre of its rectangle on the wall plane.
pub fn node_origin(leaf: &facade_core::LeafBox) -> glam::Vec3 {
    let c = (leaf.min_m + leaf.max_m) / 2.0;
    glam::Vec3::new(c.x as f32, c.y as f32, 0.0)
}

/// The GLB file contents for `scene` with `photo` embedded.
pub fn glb_bytes(scene: &Scene, photo: &EmbeddedImage) -> Vec<u8> {
    let mut b = Builder::default();
    let mut materials: BTreeMap<MaterialKey, json::Index<json::Material>> = BTreeMap::new();
    // Closed boxes are closed each on its own: only their own corners join their edges; the
    // other modes join the corners of every face.
    let closed = matches!(scene.faces, Faces::Closed { .. });
    let shared = if closed {
        EdgePoints::default()
    } else {
        EdgePoints::new(scene.leaves.iter().flat_map(|l| &l.quads))
    };
    let milli_of = |v: f64, max: f64| (v.clamp(0.0, max) * 1000.0).round() as u32;
    let mut children = Vec::new();
    for leaf in &scene.leaves {
        let milli = milli_of(leaf.leaf.opacity, 1.0);
        let ior = milli_of(f64::from(leaf.ior), 3.0);
        let rough = milli_of(f64::from(leaf.roughness), 1.0);
        let origin = node_origin(&leaf.leaf);
        let own = closed.then(|| EdgePoints::new(&leaf.quads));
        let points = own.as_ref().unwrap_or(&shared);
        let mut primitives = Vec::new();
        for (glass, back) in [(false, false), (true, false), (false, true)] {
            let quads: Vec<&Quad> = leaf
                .quads
                .iter()
                .filter(|q| q.glass == glass && q.back == back)
                .collect();
            if quads.is_empty() {
                continue;
            }
            let key = if glass {
                (true, milli, ior, rough, back)
            } else {
                (false, milli, 0, 0, back)
            };
            let m = *materials
                .entry(key)
                .or_insert_with(|| b.root.push(material(key)));
            primitives.push(primitive(&mut b, &quads, points, origin, m, back));
        }
        let name = leaf.shape.to_string();
        let mesh = b.root.push(json::Mesh {
            name: Some(name.clone()),
            primitives,
            extensions: None,
            extras: Default::default(),
            weights: None,
        });
        children.push(b.root.push(json::Node {
            name: Some(name),
            mesh: Some(mesh),
            translation: Some(origin.to_array()),
            ..Default::default()
        }));
    }
    let facade = b.root.push(json::Node {
        name: Some("facade".into()),
        children: Some(children),
        ..Default::default()
    });
    let image_view = b.view(&photo.bytes, None);
    let image = b.root.push(json::Image {
        buffer_view: Some(image_view),
        mime_type: Some(json::image::MimeType(photo.mime.into())),
        name: Some("photo".into()),
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    let sampler = b.root.push(json::texture::Sampler {
        mag_filter: Some(Valid(json::texture::MagFilter::Linear)),
        min_filter: Some(Valid(json::texture::MinFilter::LinearMipmapLinear)),
        wrap_s: Valid(json::texture::WrappingMode::ClampToEdge),
        wrap_t: Valid(json::texture::WrappingMode::ClampToEdge),
        ..Default::default()
    });
    b.root.push(json::Texture {
        name: Some("photo".into()),
        sampler: Some(sampler),
        source: image,
        extensions: None,
        extras: Default::default(),
    });
    let scene_index = b.root.push(json::Scene {
        name: Some("facade".into()),
        nodes: vec![facade],
        extensions: None,
        extras: Default::default(),
    });
    b.root.scene = Some(scene_index);
    b.root.asset = json::Asset {
        generator: Some("facade-render".into()),
        version: "2.0".into(),
        copyright: None,
        extensions: None,
        extras: Default::default(),
        min_version: None,
    };
    if materials.keys().any(|k| k.0 && !k.4) {
        b.root.extensions_used = GLASS_EXTENSIONS.map(String::from).to_vec();
    }
    while !b.bin.len().is_multiple_of(4) {
        b.bin.push(0);
    }
    b.root.push(json::Buffer {
        byte_length: USize64::from(b.bin.len()),
        name: None,
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    let json_bytes = b.root.to_vec().expect("a glTF root always serializes");
    assemble(json_bytes, b.bin)
}

/// The GLB container: header, JSON chunk (space-padded), BIN chunk (zero-padded).
fn assemble(mut json_bytes: Vec<u8>, mut bin: Vec<u8>) -> Vec<u8> {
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
        kind: e.kind(),
    })
}
