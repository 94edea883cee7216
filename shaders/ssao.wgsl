// SSAO pass: ambient occlusion from the G-buffer depth (reverse-Z, bound as unfilterable float)
// and view normals. Per pixel, `samples` points of a hemisphere kernel around the normal,
// rotated by a tiled 4x4 noise texture and scaled to `radius_m`, are projected back to the
// screen; a point is occluded when the depth buffer there is in front of it, weighted down when
// the occluder is farther than the radius from the pixel (no halo behind silhouettes). Writes
// the AO and the view depth, so the blur reads one texture.

// Mirrors `SsaoUniforms` in crates/facade-render/src/passes/ssao.rs.
struct Ssao {
    // xyz: hemisphere sample in tangent space (z along the normal), |xyz| <= 1; w: 0.
    kernel: array<vec4<f32>, 64>,
    // x: sample count, y: radius in metres, z: strength (exponent), w: 0.
    params: vec4<f32>,
    // x, y: the view-to-clip scale of x and y (clip_from_view[0][0], [1][1]); z, w: 0.
    projection: vec4<f32>,
};

@group(1) @binding(0) var depth: texture_2d<f32>;
@group(1) @binding(1) var normals: texture_2d<f32>;
@group(2) @binding(0) var<uniform> ssao: Ssao;
@group(2) @binding(1) var noise: texture_2d<f32>;

struct SsaoOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> SsaoOut {
    return SsaoOut(fullscreen_clip(index));
}

// View depth in metres at a pixel; a huge value where nothing was drawn.
fn depth_m_at(pixel: vec2<i32>) -> f32 {
    let d = textureLoad(depth, pixel, 0).r;
    return select(1e30, frame.light.z / max(d, 1e-30), d > 0.0);
}

// A unit vector perpendicular to the unit vector `n`.
fn any_perpendicular(n: vec3<f32>) -> vec3<f32> {
    let helper = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), abs(n.x) < 0.9);
    return normalize(cross(n, helper));
}

@fragment
fn fs_main(in: SsaoOut) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let d = textureLoad(depth, pixel, 0).r;
    let nc = textureLoad(normals, pixel, 0);
    if d <= 0.0 || nc.w <= 0.0 {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    let n = normalize(nc.xyz / nc.w);
    let depth_m = frame.light.z / d;
    let ndc = vec2<f32>(in.clip.x * frame.viewport_px.z * 2.0 - 1.0, 1.0 - in.clip.y * frame.viewport_px.w * 2.0);
    let p = vec3<f32>(ndc.x * depth_m / ssao.projection.x, ndc.y * depth_m / ssao.projection.y, -depth_m);
    let rnd = textureLoad(noise, pixel % vec2<i32>(4), 0).xyz * 2.0 - 1.0;
    let t0 = rnd - n * dot(rnd, n);
    let t = select(any_perpendicular(n), normalize(t0), dot(t0, t0) > 1e-6);
    let b = cross(n, t);
    let radius_m = ssao.params.y;
    let bias_m = 0.025 * radius_m + 1e-4 * depth_m;
    let size = vec2<i32>(frame.viewport_px.xy);
    let count = min(u32(ssao.params.x), 64u);
    var occlusion = 0.0;
    for (var i = 0u; i < count; i++) {
        let k = ssao.kernel[i].xyz;
        let s = p + (t * k.x + b * k.y + n * k.z) * radius_m;
        let s_depth_m = -s.z;
        if s_depth_m <= frame.light.z {
            continue;
        }
        let s_ndc = vec2<f32>(ssao.projection.x * s.x, ssao.projection.y * s.y) / s_depth_m;
        let s_px = vec2<i32>(floor(vec2<f32>(s_ndc.x + 1.0, 1.0 - s_ndc.y) * 0.5 * frame.viewport_px.xy));
        if any(s_px < vec2<i32>(0)) || any(s_px >= size) {
            continue;
        }
        let scene_m = depth_m_at(s_px);
        let in_range = smoothstep(0.0, 1.0, radius_m / max(abs(depth_m - scene_m), 1e-6));
        occlusion += select(0.0, in_range, scene_m <= s_depth_m - bias_m);
    }
    let ao = pow(clamp(1.0 - occlusion / f32(max(count, 1u)), 0.0, 1.0), ssao.params.z);
    // r: AO, g: view depth in metres for the blur (0 where nothing was drawn).
    return vec4<f32>(ao, depth_m, 0.0, 1.0);
}
