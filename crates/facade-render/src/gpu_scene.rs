//! A [`Scene`] uploaded to the GPU: geometry buffers, the photo texture (with mips) and the sky
//! cubemap, with their bind groups. Rebuilt when the document's geometry or photo changes; a
//! camera move reuses it.

use std::ops::Range;

use wgpu::util::DeviceExt;

use crate::RenderContext;
use crate::layouts::Layouts;
use crate::photo::{PhotoImage, mip_chain};
use crate::scene::{Quad, Scene, Vertex};
use crate::sky_image::SkyCube;
use crate::t_junctions::{self, EdgePoints};

/// Scene buffers and textures on the GPU.
pub struct GpuScene {
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) indices: wgpu::Buffer,
    /// Index ranges: opaque faces and the ground; see-through faces; glass front faces.
    pub(crate) opaque: Range<u32>,
    pub(crate) translucent: Range<u32>,
    /// Each see-through leaf's centre and its indices, re-sorted far to near every frame.
    translucent_leaves: Vec<(glam::Vec3, Vec<u32>)>,
    pub(crate) glass: Range<u32>,
    pub(crate) lines: wgpu::Buffer,
    pub(crate) line_vertices: u32,
    pub(crate) photo_bind: wgpu::BindGroup,
    pub(crate) sky_bind: wgpu::BindGroup,
    /// The sky's sun and ambient tints (see [`SkyCube`]).
    pub(crate) sun_tint: [f32; 3],
    pub(crate) ambient_tint: [f32; 3],
    pub bounds_m: (glam::DVec3, glam::DVec3),
    pub ground: bool,
    /// The ground's x and z extent (at y = 0), when there is a ground.
    pub ground_xz: Option<(glam::DVec2, glam::DVec2)>,
    /// The boxes of the glass leaves, for the plan's "glass on screen".
    pub glass_boxes_m: Vec<(glam::DVec3, glam::DVec3)>,
    /// Some leaf sits off the wall (recessed or protruding): the facade has relief.
    pub has_relief: bool,
    /// The facade's height field, for the AO's rays, and its texture.
    pub relief: crate::relief::Relief,
    pub(crate) relief_view: wgpu::TextureView,
    /// The opaque faces the AO pass may have to shade (see [`AoFace`]).
    pub(crate) ao_faces: Vec<AoFace>,
    /// Unique per upload: the shadow map is re-rendered when the geometry changes.
    pub generation: u64,
    /// What the upload noticed (a photo downscaled to the texture limit).
    pub warnings: Vec<String>,
}

/// The generation of the next upload.
static NEXT_GENERATION: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

/// Appends `q`'s vertices and triangles, with the wall's T-junction points on its edges (see
/// [`crate::t_junctions`]); returns the triangles' indices.
fn push_quad(
    q: &Quad,
    wall: &EdgePoints,
    vertices: &mut Vec<Vertex>,
    indices: &mut Vec<u32>,
) -> Vec<u32> {
    let base = vertices.len() as u32;
    let outline = wall.outline(q);
    let (centre, triangles) = t_junctions::triangulate(q, &outline);
    vertices.extend_from_slice(&outline);
    vertices.extend(centre);
    let tri: Vec<u32> = triangles.into_iter().map(|i| base + i).collect();
    indices.extend_from_slice(&tri);
    tri
}

/// The geometry part of a [`GpuScene`]: buffers, relief and what the plan reads of the scene.
struct Geometry {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    opaque: Range<u32>,
    translucent: Range<u32>,
    translucent_leaves: Vec<(glam::Vec3, Vec<u32>)>,
    glass: Range<u32>,
    lines: wgpu::Buffer,
    line_vertices: u32,
    bounds_m: (glam::DVec3, glam::DVec3),
    ground: bool,
    ground_xz: Option<(glam::DVec2, glam::DVec2)>,
    glass_boxes_m: Vec<(glam::DVec3, glam::DVec3)>,
    has_relief: bool,
    relief: crate::relief::Relief,
    relief_view: wgpu::TextureView,
    ao_faces: Vec<AoFace>,
}

/// An opaque face of the scene's leaves, for the AO pass, which draws only the faces on which
/// some point can be occluded (see `ssao::ao_triangles`): its triangles in the scene's index
/// buffer, its box and its normal.
#[derive(Clone, Debug)]
pub(crate) struct AoFace {
    pub triangles: Vec<u32>,
    pub min_m: glam::Vec3,
    pub max_m: glam::Vec3,
    pub normal: glam::Vec3,
}

impl Geometry {
    fn new(ctx: &RenderContext, scene: &Scene) -> Self {
        let device = &ctx.device;
        let (mut vertices, mut opaque, mut translucent, mut glass) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let wall = EdgePoints::new(scene.leaves.iter().flat_map(|l| &l.quads));
        if let Some(g) = &scene.ground {
            push_quad(g, &EdgePoints::default(), &mut vertices, &mut opaque);
        }
        let mut translucent_leaves = Vec::new();
        let mut ao_faces = Vec::new();
        for leaf in &scene.leaves {
            let see_through = leaf.leaf.opacity < 1.0;
            let mut own = Vec::new();
            for q in &leaf.quads {
                let tri = push_quad(
                    q,
                    &wall,
                    &mut vertices,
                    if see_through { &mut own } else { &mut opaque },
                );
                if !see_through {
                    let corners = q.corners.map(|c| glam::Vec3::from(c.position_m));
                    ao_faces.push(AoFace {
                        triangles: tri.clone(),
                        min_m: corners
                            .into_iter()
                            .reduce(glam::Vec3::min)
                            .unwrap_or_default(),
                        max_m: corners
                            .into_iter()
                            .reduce(glam::Vec3::max)
                            .unwrap_or_default(),
                        normal: glam::Vec3::from(q.corners[0].normal),
                    });
                }
                if q.glass {
                    glass.extend_from_slice(&tri);
                }
            }
            if see_through {
                translucent.extend_from_slice(&own);
                let centre = ((leaf.leaf.min_m + leaf.leaf.max_m) / 2.0).as_vec3();
                translucent_leaves.push((centre, own));
            }
        }
        let n_opaque = opaque.len() as u32;
        let n_translucent = translucent.len() as u32;
        let n_glass = glass.len() as u32;
        let mut indices = opaque;
        indices.extend(translucent);
        indices.extend(glass);
        let lines: Vec<[f32; 3]> = scene
            .edges_m
            .iter()
            .flat_map(|e| [e[0].to_array(), e[1].to_array()])
            .collect();
        let buffer = |label: &str, bytes: &[u8], usage| {
            let mut contents = bytes.to_vec();
            contents.resize(contents.len().max(16), 0);
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: &contents,
                usage,
            })
        };
        let relief = crate::relief::Relief::new(scene);
        let relief_view = upload_relief(ctx, &relief);
        Self {
            vertices: buffer(
                "scene vertices",
                bytemuck::cast_slice(&vertices),
                wgpu::BufferUsages::VERTEX,
            ),
            indices: buffer(
                "scene indices",
                bytemuck::cast_slice(&indices),
                wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_DST,
            ),
            opaque: 0..n_opaque,
            translucent: n_opaque..n_opaque + n_translucent,
            translucent_leaves,
            glass: n_opaque + n_translucent..n_opaque + n_translucent + n_glass,
            lines: buffer(
                "scene edges",
                bytemuck::cast_slice(&lines),
                wgpu::BufferUsages::VERTEX,
            ),
            line_vertices: lines.len() as u32,
            bounds_m: scene.bounds_m,
            ground: scene.ground.is_some(),
            ground_xz: scene.ground_xz(),
            glass_boxes_m: scene
                .leaves
                .iter()
                .filter(|l| l.glass)
                .map(|l| (l.leaf.min_m, l.leaf.max_m))
                .collect(),
            relief_view,
            relief,
            ao_faces,
            has_relief: scene.leaves.iter().any(|l| l.leaf.depth_m != 0.0),
        }
    }
}

impl GpuScene {
    pub fn new(
        ctx: &RenderContext,
        layouts: &Layouts,
        scene: &Scene,
        photo: &PhotoImage,
        sky: &SkyCube,
    ) -> Self {
        let (photo_rgba, warning) = photo.fitted(ctx.max_texture_side_px());
        let warnings = warning.into_iter().collect();
        let photo_bind = upload_photo(ctx, layouts, photo_rgba);
        let sky_bind = upload_sky(ctx, layouts, sky);
        Self::assemble(
            Geometry::new(ctx, scene),
            photo_bind,
            sky_bind,
            (sky.sun_tint, sky.ambient_tint),
            warnings,
        )
    }

    /// The scene of `g` with the photo and the sky's bind groups, under a new generation.
    fn assemble(
        g: Geometry,
        photo_bind: wgpu::BindGroup,
        sky_bind: wgpu::BindGroup,
        (sun_tint, ambient_tint): ([f32; 3], [f32; 3]),
        warnings: Vec<String>,
    ) -> Self {
        Self {
            vertices: g.vertices,
            indices: g.indices,
            opaque: g.opaque,
            translucent: g.translucent,
            translucent_leaves: g.translucent_leaves,
            glass: g.glass,
            lines: g.lines,
            line_vertices: g.line_vertices,
            photo_bind,
            sky_bind,
            sun_tint,
            ambient_tint,
            bounds_m: g.bounds_m,
            ground: g.ground,
            ground_xz: g.ground_xz,
            glass_boxes_m: g.glass_boxes_m,
            relief_view: g.relief_view,
            ao_faces: g.ao_faces,
            relief: g.relief,
            has_relief: g.has_relief,
            generation: NEXT_GENERATION.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            warnings,
        }
    }

    /// Replaces the geometry (buffers, relief, what the plan reads), keeping the photo and the
    /// sky; the shadow map is then stale (a new generation).
    pub(crate) fn set_geometry(&mut self, ctx: &RenderContext, scene: &Scene) {
        let warnings = std::mem::take(&mut self.warnings);
        *self = Self::assemble(
            Geometry::new(ctx, scene),
            self.photo_bind.clone(),
            self.sky_bind.clone(),
            (self.sun_tint, self.ambient_tint),
            warnings,
        );
    }

    /// Replaces the photo texture (and its mips).
    pub(crate) fn set_photo(&mut self, ctx: &RenderContext, layouts: &Layouts, photo: &PhotoImage) {
        let (photo_rgba, warning) = photo.fitted(ctx.max_texture_side_px());
        self.warnings = warning.into_iter().collect();
        self.photo_bind = upload_photo(ctx, layouts, photo_rgba);
    }

    /// Replaces the sky cubemap and its tints.
    pub(crate) fn set_sky(&mut self, ctx: &RenderContext, layouts: &Layouts, sky: &SkyCube) {
        self.sky_bind = upload_sky(ctx, layouts, sky);
        self.sun_tint = sky.sun_tint;
        self.ambient_tint = sky.ambient_tint;
    }

    /// Whether any face is glass.
    pub fn has_glass(&self) -> bool {
        !self.glass.is_empty()
    }

    /// Orders the see-through leaves far to near as seen from `eye_m`, so blending composes
    /// them correctly (leaves do not interpenetrate, so per-leaf order suffices).
    pub(crate) fn sort_translucent(&self, queue: &wgpu::Queue, eye_m: glam::Vec3) {
        if self.translucent_leaves.len() < 2 {
            return;
        }
        let mut order: Vec<&(glam::Vec3, Vec<u32>)> = self.translucent_leaves.iter().collect();
        order.sort_by(|a, b| {
            b.0.distance_squared(eye_m)
                .total_cmp(&a.0.distance_squared(eye_m))
        });
        let indices: Vec<u32> = order.iter().flat_map(|(_, i)| i.iter().copied()).collect();
        queue.write_buffer(
            &self.indices,
            u64::from(self.translucent.start) * 4,
            bytemuck::cast_slice(&indices),
        );
    }
}

fn linear_sampler(device: &wgpu::Device, label: &str) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some(label),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
}

fn upload_photo(ctx: &RenderContext, layouts: &Layouts, rgba: image::RgbaImage) -> wgpu::BindGroup {
    let levels = mip_chain(rgba);
    let (w, h) = levels[0].dimensions();
    let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("photo"),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (level, img) in levels.iter().enumerate() {
        let (lw, lh) = img.dimensions();
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: level as u32,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            img.as_raw(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * lw),
                rows_per_image: Some(lh),
            },
            wgpu::Extent3d {
                width: lw,
                height: lh,
                depth_or_array_layers: 1,
            },
        );
    }
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let sampler = linear_sampler(&ctx.device, "photo sampler");
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("photo bind group"),
        layout: &layouts.photo,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::Sampler(&sampler),
            },
        ],
    })
}

fn upload_relief(ctx: &RenderContext, relief: &crate::relief::Relief) -> wgpu::TextureView {
    ctx.device
        .create_texture_with_data(
            &ctx.queue,
            &wgpu::TextureDescriptor {
                label: Some("relief"),
                size: wgpu::Extent3d {
                    width: relief.width,
                    height: relief.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::R32Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&relief.heights),
        )
        .create_view(&wgpu::TextureViewDescriptor::default())
}

fn upload_sky(ctx: &RenderContext, layouts: &Layouts, sky: &SkyCube) -> wgpu::BindGroup {
    let size = sky.face_px;
    let mips = sky.mips();
    let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("sky cubemap"),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: 6,
        },
        mip_level_count: mips.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba16Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (level, (n, faces)) in mips.iter().enumerate() {
        for (layer, face) in faces.iter().enumerate() {
            let halves: Vec<u16> = face
                .iter()
                .flatten()
                .map(|&c| half::f16::from_f32(c).to_bits())
                .collect();
            ctx.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: level as u32,
                    origin: wgpu::Origin3d {
                        x: 0,
                        y: 0,
                        z: layer as u32,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                bytemuck::cast_slice(&halves),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(8 * n),
                    rows_per_image: Some(*n),
                },
                wgpu::Extent3d {
                    width: *n,
                    height: *n,
                    depth_or_array_layers: 1,
                },
            );
        }
    }
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some("sky cube view"),
        dimension: Some(wgpu::TextureViewDimension::Cube),
        ..Default::default()
    });
    let sampler = linear_sampler(&ctx.device, "sky sampler");
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("sky bind group"),
        layout: &layouts.sky,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::Sampler(&sampler),
            },
        ],
    })
}
