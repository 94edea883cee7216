// Shared declarations, prepended to every pass module by facade-render's src/shaders.rs (and by
// the naga validation test). Declares nothing that needs a binding other than the frame.

// Mirrors `FrameUniforms` in crates/facade-render/src/uniforms.rs.
struct Frame {
    clip_from_world: mat4x4<f32>,
    view_from_world: mat4x4<f32>,
    world_from_clip: mat4x4<f32>,
    // xyz: eye position, world metres.
    eye_m: vec4<f32>,
    // xyz: unit direction the light travels in, world frame.
    light_dir_world: vec4<f32>,
    // x: direct intensity, y: ambient, z: near plane in metres, w: wireframe depth bias.
    light: vec4<f32>,
    // rgb: linear background colour where no sky is drawn.
    background: vec4<f32>,
    // rgb: linear albedo of the ground; a: 1 when the scene has a ground.
    ground_albedo: vec4<f32>,
    // x, y: size in pixels; z, w: their reciprocals.
    viewport_px: vec4<f32>,
    // rgb: the sun's light, linear.
    sun_rgb: vec4<f32>,
    // rgb: the sky's (ambient) light, linear.
    ambient_rgb: vec4<f32>,
    // rgb: exposure per channel; w: tone curve, 0 shoulder, 1 ACES, 2 clamp.
    exposure: vec4<f32>,
    // x, y: the view-to-clip scale of x and y (clip_from_view[0][0], [1][1]); z: the AO radius in
    // metres; w: how many frame pixels one SSAO texel spans along each axis (1 or 2).
    projection: vec4<f32>,
};

// The view depth in metres of a G-buffer depth value `d` > 0: reverse-Z with an infinite far
// plane, d = near / depth.
fn view_depth_of(d: f32) -> f32 {
    return frame.light.z / d;
}

// The unit view normal of a G-buffer normal texel (the normal times coverage, coverage in w > 0).
fn gbuffer_view_normal(nc: vec4<f32>) -> vec3<f32> {
    return normalize(nc.xyz / nc.w);
}

// The view-space position seen at the centre of `pixel` at view depth `depth_m`.
fn view_position_at(pixel: vec2<i32>, depth_m: f32) -> vec3<f32> {
    let centre = vec2<f32>(pixel) + 0.5;
    let ndc = vec2<f32>(centre.x * frame.viewport_px.z * 2.0 - 1.0, 1.0 - centre.y * frame.viewport_px.w * 2.0);
    return vec3<f32>(ndc.x * depth_m / frame.projection.x, ndc.y * depth_m / frame.projection.y, -depth_m);
}

@group(0) @binding(0) var<uniform> frame: Frame;

// Mirrors `ShadowUniforms` in crates/facade-render/src/passes/shadow.rs. Bound by the shadow pass
// (to render the map) and the G-buffer pass (to sample it).
struct Shadow {
    // World to light clip space: x, y in -1..1 over the map, z in 0..1 from near to far.
    clip_from_world: mat4x4<f32>,
    // x: 1 when shadows are on, y: PCF radius in texels, z: one texel in uv, w: 0.
    params: vec4<f32>,
    // x: one texel in metres, y: slope bias in texels, z: near-to-far range in metres, w: 0.
    bias: vec4<f32>,
};

// Mirrors `Vertex` in crates/facade-render/src/scene.rs.
struct VertexIn {
    @location(0) position_m: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    // x: opacity, y: glass index of refraction (0 off glass), z: glass roughness, w: the leaf's
    // shape id (0 on the ground).
    @location(3) params: vec4<f32>,
};

struct GeometryOut {
    // Invariant so the glass pass reproduces the G-buffer depth exactly.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) position_world: vec3<f32>,
    @location(1) normal_world: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) params: vec4<f32>,
};

fn geometry_vertex(v: VertexIn) -> GeometryOut {
    var out: GeometryOut;
    out.clip = frame.clip_from_world * vec4<f32>(v.position_m, 1.0);
    out.position_world = v.position_m;
    out.normal_world = v.normal;
    out.uv = v.uv;
    out.params = v.params;
    return out;
}

// The linear colour of a pixel as the compose pass makes it: the G-buffer's premultiplied
// colour `c` (glass and sky drawn over it) darkened by the ambient occlusion `ao`, over the
// background colour where nothing covers it.
fn composed_rgb(c: vec4<f32>, ao: f32) -> vec3<f32> {
    return c.rgb * ao + frame.background.rgb * (1.0 - c.a);
}

// The tone curves, as facade-render's `optics` module (which the tests check) writes them; its
// SHOULDER_KNEE and INVERSE_MAX are prepended to every module. The shoulder: linear up to
// SHOULDER_KNEE, then an exponential approach to 1 with slope 1 at the knee. ACES: Narkowicz's
// fit. Clamp: 0..1.

fn tone_map_channel(x: f32, curve: f32) -> f32 {
    let v = max(x, 0.0);
    if curve < 0.5 {
        let k = SHOULDER_KNEE;
        return select(v, k + (1.0 - k) * (1.0 - exp(-(v - k) / (1.0 - k))), v > k);
    }
    if curve < 1.5 {
        return clamp(v * (2.51 * v + 0.03) / (v * (2.43 * v + 0.59) + 0.14), 0.0, 1.0);
    }
    return min(v, 1.0);
}

fn tone_map(c: vec3<f32>) -> vec3<f32> {
    let curve = frame.exposure.w;
    return vec3<f32>(
        tone_map_channel(c.r, curve),
        tone_map_channel(c.g, curve),
        tone_map_channel(c.b, curve),
    );
}

// The inverse of the tone curve on 0..INVERSE_MAX (larger values are taken as INVERSE_MAX):
// the photo's colours are what the curve made of the scene, so the scene is taken back through
// it, and a sunlit wall comes out of the curve as the photo itself.
fn inverse_tone_map_channel(y: f32, curve: f32) -> f32 {
    let v = clamp(y, 0.0, INVERSE_MAX);
    if curve < 0.5 {
        let k = SHOULDER_KNEE;
        return select(v, k - (1.0 - k) * log(1.0 - (v - k) / (1.0 - k)), v > k);
    }
    if curve < 1.5 {
        // v = x (a x + b) / (x (c x + d) + e), solved for x >= 0.
        let qa = v * 2.43 - 2.51;
        let qb = v * 0.59 - 0.03;
        let qc = v * 0.14;
        return max((-qb - sqrt(max(qb * qb - 4.0 * qa * qc, 0.0))) / (2.0 * qa), 0.0);
    }
    return v;
}

fn inverse_tone_map(c: vec3<f32>) -> vec3<f32> {
    let curve = frame.exposure.w;
    return vec3<f32>(
        inverse_tone_map_channel(c.r, curve),
        inverse_tone_map_channel(c.g, curve),
        inverse_tone_map_channel(c.b, curve),
    );
}

// The sRGB transfer function (IEC 61966-2-1), for the 8-bit output image.
fn srgb_encode(c: vec3<f32>) -> vec3<f32> {
    let v = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let low = v * 12.92;
    let high = 1.055 * pow(v, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(high, low, v <= vec3<f32>(0.0031308));
}

// A triangle covering the screen from vertex indices 0, 1, 2.
fn fullscreen_clip(index: u32) -> vec4<f32> {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

// World direction through a pixel centre given in framebuffer coordinates (y down).
fn view_ray_world(pixel: vec2<f32>) -> vec3<f32> {
    let ndc = vec2<f32>(pixel.x * frame.viewport_px.z * 2.0 - 1.0, 1.0 - pixel.y * frame.viewport_px.w * 2.0);
    let p = frame.world_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    return normalize(p.xyz / p.w - frame.eye_m.xyz);
}

// Octahedral encoding of a unit vector into -1..1 squared (Cigolle et al., JCGT 2014): the
// projection onto the octahedron |x| + |y| + |z| = 1, lower half folded over the diagonals.
fn oct_encode(n: vec3<f32>) -> vec2<f32> {
    let p = n.xy / max(abs(n.x) + abs(n.y) + abs(n.z), 1e-20);
    let sign_not_zero = select(vec2<f32>(-1.0), vec2<f32>(1.0), p >= vec2<f32>(0.0));
    return select((1.0 - abs(p.yx)) * sign_not_zero, p, n.z >= 0.0);
}

// Inverse of `oct_encode`, a unit vector.
fn oct_decode(e: vec2<f32>) -> vec3<f32> {
    var v = vec3<f32>(e, 1.0 - abs(e.x) - abs(e.y));
    let t = max(-v.z, 0.0);
    v.x += select(t, -t, v.x >= 0.0);
    v.y += select(t, -t, v.y >= 0.0);
    return normalize(v);
}
