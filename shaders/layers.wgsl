// Layers pass: data for export. `fs_main` writes two targets per pixel: the view-space normal
// and the view depth in metres (0 where no geometry was drawn), and the exposed linear HDR frame
// (sky included, before the tone curve) with the geometry's coverage in alpha (the sky matte). `vs_ids` / `fs_ids` draw the opaque geometry again, depth-tested for equality against
// the G-buffer depth, writing each face's shape id.

// The depth buffer bound as unfilterable float (GLSL cannot texelFetch a depth sampler).
@group(1) @binding(0) var depth: texture_2d<f32>;
@group(1) @binding(1) var normals: texture_2d<f32>;
// The composed HDR frame, glass included.
@group(2) @binding(0) var hdr: texture_2d<f32>;

struct LayersOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> LayersOut {
    return LayersOut(fullscreen_clip(index));
}

struct LayersTargets {
    @location(0) normal_depth: vec4<f32>,
    @location(1) color: vec4<f32>,
};

@fragment
fn fs_main(in: LayersOut) -> LayersTargets {
    let pixel = vec2<i32>(in.clip.xy);
    let d = textureLoad(depth, pixel, 0).r;
    let n = textureLoad(normals, pixel, 0);
    let depth_m = select(0.0, view_depth_of(max(d, 1e-30)), d > 0.0);
    let normal = select(vec3<f32>(0.0), n.xyz / max(n.w, 1e-6), n.w > 0.0);
    let c = textureLoad(hdr, pixel, 0).rgb;
    var out: LayersTargets;
    out.normal_depth = vec4<f32>(normal, depth_m);
    // Opaque geometry wrote depth: fully covered; elsewhere only see-through leaves cover it.
    let matte = select(clamp(n.w, 0.0, 1.0), 1.0, d > 0.0);
    out.color = vec4<f32>(c * frame.exposure.rgb, matte);
    return out;
}

@vertex
fn vs_ids(v: VertexIn) -> GeometryOut {
    return geometry_vertex(v);
}

@fragment
fn fs_ids(in: GeometryOut) -> @location(0) u32 {
    return u32(in.params.w + 0.5);
}
