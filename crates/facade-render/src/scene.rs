//! The CPU scene of a facade document: one box per leaf (flat-shaded quads with photo UVs), the
//! ground plane and the real shape edges. Plain data, no GPU types; the GPU upload, the tests and
//! the glTF export all read it.

use facade_core::{Facade, LeafBox, ShapeId};

pub use crate::scene_faces::Faces;
use glam::{DVec3, Vec3};

/// A vertex as the G-buffer and glass passes read it (WGSL `VertexIn` in gbuffer.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position_m: [f32; 3],
    pub normal: [f32; 3],
    /// Photo texture coordinates, 0..1, v down.
    pub uv: [f32; 2],
    /// x: opacity 0..1; y: the glass's index of refraction on glass fronts (0 on other faces);
    /// z: the glass's roughness 0..1 on glass fronts; w: the leaf's shape id (exact below 2^24;
    /// 0 for the ground, which is how the shaders tell it apart).
    pub params: [f32; 4],
}
const _: () = assert!(size_of::<Vertex>() == 48);

/// A flat quad, corners counter-clockwise seen from the side its normal points to.
#[derive(Clone, Debug, PartialEq)]
pub struct Quad {
    pub corners: [Vertex; 4],
    /// Whether the glass pass shades this face (front faces of glass leaves).
    pub glass: bool,
    /// Whether this is the back of an exported slab or box (see [`crate::Faces`]).
    pub back: bool,
}

impl Quad {
    /// Triangle corner indices of a quad, counter-clockwise.
    pub const TRIANGLES: [usize; 6] = [0, 1, 2, 0, 2, 3];
}

/// The geometry of one leaf.
#[derive(Clone, Debug, PartialEq)]
pub struct LeafGeometry {
    pub shape: ShapeId,
    pub leaf: LeafBox,
    /// Whether the leaf's material is glass.
    pub glass: bool,
    /// The glass material's index of refraction (0 for plain leaves).
    pub ior: f32,
    /// The glass material's roughness (0 for plain leaves).
    pub roughness: f32,
    pub quads: Vec<Quad>,
}

/// Everything the renderer draws for a document.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub leaves: Vec<LeafGeometry>,
    /// The ground quad at y = 0 (normal +y), or none.
    pub ground: Option<Quad>,
    /// The real edges of the shapes, as line segments in world metres.
    pub edges_m: Vec<[Vec3; 2]>,
    /// Bounding box of the leaf boxes, world metres.
    pub bounds_m: (DVec3, DVec3),
    /// Photo size in pixels, for UVs.
    pub photo_px: (u32, u32),
    pub metres_per_px: f64,
    /// How the leaves' faces were made.
    pub faces: Faces,
}

impl Scene {
    /// Builds the scene of `doc` with its own render settings. Leaves with opacity 0 are left
    /// out.
    pub fn from_facade(doc: &Facade) -> Self {
        Self::from_facade_with(doc, doc.render_settings())
    }

    /// Builds the scene of `doc` with `settings` (which decide whether there is a ground).
    pub fn from_facade_with(doc: &Facade, settings: &facade_core::RenderSettings) -> Self {
        Self::from_facade_faces(doc, settings, Faces::Surface)
    }

    /// Builds the scene of `doc` with `settings`, its leaves written as `faces` says (the
    /// renderer draws [`Faces::Surface`]; the glTF export writes a closed solid).
    pub fn from_facade_faces(
        doc: &Facade,
        settings: &facade_core::RenderSettings,
        faces: Faces,
    ) -> Self {
        let photo = doc.photo();
        let photo_px = (photo.width_px, photo.height_px);
        let mapper = crate::scene_faces::UvMapper::new(photo_px, doc.metres_per_px());
        let boxes: Vec<LeafBox> = doc
            .leaf_boxes()
            .into_iter()
            .filter(|l| l.opacity > 0.0)
            .collect();
        let glass: Vec<Option<[f32; 2]>> = boxes
            .iter()
            .map(|leaf| {
                doc.material(leaf.material).and_then(|m| match m.kind {
                    facade_core::MaterialKind::Glass { ior, roughness } => {
                        Some([ior as f32, roughness as f32])
                    }
                    facade_core::MaterialKind::Plain => None,
                })
            })
            .collect();
        let quads = crate::scene_faces::leaves_quads(&boxes, &glass, &mapper, faces);
        let mut edges_m = Vec::new();
        let mut leaves = Vec::new();
        for ((leaf, glass), quads) in boxes.into_iter().zip(glass).zip(quads) {
            edges_m.extend(crate::scene_faces::leaf_edges(&leaf));
            leaves.push(LeafGeometry {
                shape: leaf.shape,
                leaf,
                glass: glass.is_some(),
                ior: glass.map_or(0.0, |g| g[0]),
                roughness: glass.map_or(0.0, |g| g[1]),
                quads,
            });
        }
        let bounds_m = doc.bounds_m();
        let ground = settings.ground.then(|| ground_quad(bounds_m));
        Self {
            leaves,
            ground,
            edges_m,
            bounds_m,
            photo_px,
            metres_per_px: doc.metres_per_px(),
            faces,
        }
    }

    /// The ground's x and z extent (at y = 0), when there is a ground.
    pub fn ground_xz(&self) -> Option<(glam::DVec2, glam::DVec2)> {
        self.ground.as_ref().map(|g| {
            let xz = g
                .corners
                .map(|c| glam::DVec2::new(f64::from(c.position_m[0]), f64::from(c.position_m[2])));
            let lo = xz.iter().fold(glam::DVec2::INFINITY, |a, b| a.min(*b));
            let hi = xz.iter().fold(glam::DVec2::NEG_INFINITY, |a, b| a.max(*b));
            (lo, hi)
        })
    }

    /// Whether any face is glass.
    pub fn has_glass(&self) -> bool {
        self.leaves.iter().any(|l| l.glass)
    }

    /// Whether any leaf is see-through (0 < opacity < 1).
    pub fn has_translucent(&self) -> bool {
        self.leaves.iter().any(|l| l.leaf.opacity < 1.0)
    }

    /// The leaf boxes, for [`crate::camera::focus`].
    pub fn leaf_boxes_m(&self) -> Vec<(DVec3, DVec3)> {
        self.leaves
            .iter()
            .map(|l| (l.leaf.min_m, l.leaf.max_m))
            .collect()
    }
}

/// Half-size of the ground quad relative to the facade size, and its smallest half-size.
const GROUND_SCALE: f64 = 20.0;
const GROUND_MIN_HALF_M: f64 = 50.0;

/// A square ground quad centred under the facade.
fn ground_quad(bounds_m: (DVec3, DVec3)) -> Quad {
    let (lo, hi) = bounds_m;
    let centre = (lo + hi) / 2.0;
    let half = ((hi - lo).max_element() * GROUND_SCALE).max(GROUND_MIN_HALF_M);
    let (x0, x1, z0, z1) = (
        centre.x - half,
        centre.x + half,
        centre.z - half,
        centre.z + half,
    );
    let corner = |x: f64, z: f64| Vertex {
        position_m: [x as f32, 0.0, z as f32],
        normal: [0.0, 1.0, 0.0],
        uv: [0.0, 0.0],
        params: [1.0, 0.0, 0.0, 0.0],
    };
    // Counter-clockwise seen from above (+y): x right, z towards the viewer.
    Quad {
        corners: [
            corner(x0, z1),
            corner(x1, z1),
            corner(x1, z0),
            corner(x0, z0),
        ],
        glass: false,
        back: false,
    }
}
