// Layers pass: data for export, one RGBA32F texel per pixel: xyz the view-space normal, w the
// view depth in metres (0 where no geometry was drawn).

// The depth buffer bound as unfilterable float (GLSL cannot texelFetch a depth sampler).
@group(1) @binding(0) var depth: texture_2d<f32>;
@group(1) @binding(1) var normals: texture_2d<f32>;

struct LayersOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> LayersOut {
    return LayersOut(fullscreen_clip(index));
}

@fragment
fn fs_main(in: LayersOut) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let d = textureLoad(depth, pixel, 0).r;
    let n = textureLoad(normals, pixel, 0);
    // Reverse-Z with an infinite far plane: d = near / depth.
    let depth_m = select(0.0, frame.light.z / max(d, 1e-30), d > 0.0);
    let normal = select(vec3<f32>(0.0), n.xyz / max(n.w, 1e-6), n.w > 0.0);
    return vec4<f32>(normal, depth_m);
}
