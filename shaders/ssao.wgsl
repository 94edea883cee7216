// SSAO pass: bounded-radius ambient occlusion from the G-buffer depth (reverse-Z, bound as
// unfilterable float) and view normals, estimating the same quantity as the CPU reference
// (crates/facade-render/src/reference.rs): the share of cosine-weighted rays from the surface
// that travel `radius_m` without meeting geometry.
//
// Per pixel, `samples` cosine-weighted directions of a stratified kernel (a Fibonacci spiral on
// the unit disk lifted to the hemisphere), rotated about the normal by a tiled 4x4 noise
// texture, are each marched in STEPS screen-space steps out to the radius (step offsets jittered
// by the same texture). A ray is blocked at a step when the surface seen at that step's pixel
//   * is in front of the step point (depth test, with a bias),
//   * lies above the pixel's tangent plane (so a flat surface never occludes itself, however
//     grazing the view: the classic SSAO acne on the ground), and
//   * hides at most `radius_m` of depth behind it (a foreground object far in front of the ray
//     does not block it: no dark halo behind silhouettes).
// The ground plane is known exactly, so each ray is also tested against it analytically: it
// occludes even where it is off screen or too close for the steps to find (a facade smaller than
// the radius, the contact line at the facade's foot). Otherwise rays leaving the screen or
// passing behind the camera count as open. Writes the AO, the view depth and the normal, so the
// blur reads one texture.

// Mirrors `SsaoUniforms` in crates/facade-render/src/passes/ssao.rs.
struct Ssao {
    // xyz: unit cosine-weighted direction in tangent space (z along the normal); w: 0.
    kernel: array<vec4<f32>, SSAO_MAX_SAMPLES>,
    // x: sample count, y: radius in metres, z: strength (exponent), w: 0.
    params: vec4<f32>,
    // x, y: the view-to-clip scale of x and y (clip_from_view[0][0], [1][1]); z, w: 0.
    projection: vec4<f32>,
    // The ground plane in view space: height of p above it is dot(xyz, p) + w; zero: no ground.
    ground: vec4<f32>,
};

@group(1) @binding(0) var depth: texture_2d<f32>;
@group(1) @binding(1) var normals: texture_2d<f32>;
@group(2) @binding(0) var<uniform> ssao: Ssao;
@group(2) @binding(1) var noise: texture_2d<f32>;

// Steps per ray: the pass reads `samples * STEPS` depth texels per pixel.
const STEPS: u32 = 4u;

struct SsaoOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> SsaoOut {
    return SsaoOut(fullscreen_clip(index));
}

// View-space position seen at the centre of `pixel`, from the depth buffer; w is 0 where nothing
// was drawn.
fn view_position(pixel: vec2<i32>) -> vec4<f32> {
    let d = textureLoad(depth, pixel, 0).r;
    if d <= 0.0 {
        return vec4<f32>(0.0);
    }
    let depth_m = frame.light.z / d;
    let centre = vec2<f32>(pixel) + 0.5;
    let ndc = vec2<f32>(centre.x * frame.viewport_px.z * 2.0 - 1.0, 1.0 - centre.y * frame.viewport_px.w * 2.0);
    return vec4<f32>(ndc.x * depth_m / ssao.projection.x, ndc.y * depth_m / ssao.projection.y, -depth_m, 1.0);
}

// A unit vector perpendicular to the unit vector `n`.
fn any_perpendicular(n: vec3<f32>) -> vec3<f32> {
    let helper = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), abs(n.x) < 0.9);
    return normalize(cross(n, helper));
}

@fragment
fn fs_main(in: SsaoOut) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let nc = textureLoad(normals, pixel, 0);
    let p4 = view_position(pixel);
    if p4.w <= 0.0 || nc.w <= 0.0 {
        return vec4<f32>(1.0, 0.0, 0.0, 0.0);
    }
    let p = p4.xyz;
    let depth_m = -p.z;
    let n = normalize(nc.xyz / nc.w);
    let rnd = textureLoad(noise, pixel % vec2<i32>(4), 0);
    // The pixel's rotation about the normal, applied to a fixed tangent frame (a rotation vector
    // projected onto the tangent plane would collapse for normals near the view plane).
    let rotation = rnd.xy * 2.0 - 1.0;
    let t_fixed = any_perpendicular(n);
    let b_fixed = cross(n, t_fixed);
    let t = t_fixed * rotation.x + b_fixed * rotation.y;
    let b = cross(n, t);
    let jitter = rnd.w;
    let radius_m = ssao.params.y;
    // Float error of the reconstruction, growing with depth, and a small share of the radius.
    // No more is needed: the tangent-plane test, not the bias, keeps flat surfaces from
    // occluding themselves, and a larger share of the radius hides occluders in scenes smaller
    // than the radius.
    let bias_m = 2e-5 * depth_m + 1e-3 * radius_m;
    let size = vec2<i32>(frame.viewport_px.xy);
    let count = min(u32(ssao.params.x), SSAO_MAX_SAMPLES);
    let has_ground = any(ssao.ground != vec4<f32>(0.0));
    let height_m = dot(ssao.ground.xyz, p) + ssao.ground.w;
    var blocked = 0.0;
    for (var i = 0u; i < count; i++) {
        let k = ssao.kernel[i].xyz;
        let dir = t * k.x + b * k.y + n * k.z;
        let descent = dot(ssao.ground.xyz, dir);
        if has_ground && height_m > bias_m && descent < 0.0 && height_m < -descent * radius_m {
            blocked += 1.0;
            continue;
        }
        for (var j = 0u; j < STEPS; j++) {
            let s = p + dir * (radius_m * (f32(j) + jitter) / f32(STEPS));
            let s_depth_m = -s.z;
            if s_depth_m <= frame.light.z {
                break;
            }
            let s_ndc = vec2<f32>(ssao.projection.x * s.x, ssao.projection.y * s.y) / s_depth_m;
            let s_px = vec2<i32>(floor(vec2<f32>(s_ndc.x + 1.0, 1.0 - s_ndc.y) * 0.5 * frame.viewport_px.xy));
            if any(s_px < vec2<i32>(0)) || any(s_px >= size) {
                break;
            }
            let q = view_position(s_px);
            let in_front = -q.z < s_depth_m - bias_m && s_depth_m + q.z < radius_m;
            let above = dot(q.xyz - p, n) > bias_m;
            if q.w > 0.0 && in_front && above {
                blocked += 1.0;
                break;
            }
        }
    }
    let ao = pow(clamp(1.0 - blocked / f32(max(count, 1u)), 0.0, 1.0), ssao.params.z);
    // r: AO; g: view depth in metres (0 where nothing was drawn); b, a: the normal, for the blur.
    return vec4<f32>(ao, depth_m, oct_encode(n));
}
