// G-buffer pass: the leaves and the ground, lit by the directional light and the ambient term.
// Writes premultiplied colour with coverage alpha, and view-space normals. Depth is reverse-Z.

@group(1) @binding(0) var photo: texture_2d<f32>;
@group(1) @binding(1) var photo_sampler: sampler;
@group(2) @binding(0) var<uniform> shadow: Shadow;
@group(2) @binding(1) var shadow_map: texture_depth_2d;
@group(2) @binding(2) var shadow_sampler: sampler_comparison;

// How the light clip depth of the receiver's plane (world normal `n`) changes per unit of light
// clip x and y: the plane's two tangents taken to light clip space give a 2x2 system. Zero for a
// plane seen edge-on by the light (it receives no direct light anyway).
fn receiver_depth_slope(n: vec3<f32>) -> vec2<f32> {
    let helper = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), abs(n.x) < 0.9);
    let t1 = normalize(cross(n, helper));
    let t2 = cross(n, t1);
    let c1 = (shadow.clip_from_world * vec4<f32>(t1, 0.0)).xyz;
    let c2 = (shadow.clip_from_world * vec4<f32>(t2, 0.0)).xyz;
    let det = c1.x * c2.y - c2.x * c1.y;
    if abs(det) < 1e-20 {
        return vec2<f32>(0.0);
    }
    return vec2<f32>(c2.y * c1.z - c1.y * c2.z, c1.x * c2.z - c2.x * c1.z) / det;
}

// Share of the light reaching `p_world` (normal `n`): PCF over a (2r+1)^2 texel square of the
// shadow map, each tap a bilinear comparison (the four texels' results weighed by the point's
// place between them, so an edge falls between texels instead of on one: grazing test scene
// from yaw 50, 640x360, shadow IoU 0.939 with nearest taps, 0.952 with bilinear), summed from
// gathers.
// Receivers are biased toward the light by `texel * (1/2 + slope bias * tan(angle to the
// light))` so lit faces show no acne, and not offset along the normal: an offset of one texel
// moves every shadow edge by a texel times that tangent, which at a low sun took a quarter of
// the thin shadows in shallow recesses (the same scene: shadow IoU 0.71 with the offset, 0.94
// without, and no acne either way). Each tap's compare depth also follows the receiver's plane
// (receiver-plane depth bias), so wide kernels on faces slanted to the light do not shadow
// themselves. Points outside the map are lit: every caster lies inside it.
fn shadow_factor(p_world: vec3<f32>, n: vec3<f32>) -> f32 {
    if shadow.params.x < 0.5 {
        return 1.0;
    }
    let cos_l = clamp(dot(n, -frame.light_dir_world.xyz), 0.0, 1.0);
    let texel_m = shadow.bias.x;
    let c = shadow.clip_from_world * vec4<f32>(p_world, 1.0);
    let uv = vec2<f32>(c.x * 0.5 + 0.5, 0.5 - c.y * 0.5);
    if any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) {
        return 1.0;
    }
    let tan_l = min(sqrt(max(1.0 - cos_l * cos_l, 0.0)) / max(cos_l, 1e-3), 8.0);
    let bias_m = texel_m * (0.5 + shadow.bias.y * tan_l);
    let z = clamp(c.z - bias_m / shadow.bias.z, 0.0, 1.0);
    let r = i32(shadow.params.y);
    // Per texel of offset in uv: clip x is 2 uv, clip y is -2 uv. Capped at the steepest slope
    // the constant bias allows for (8 texels of depth per texel), like `tan_l`.
    let slope_clip = receiver_depth_slope(n);
    let per_texel = vec2<f32>(2.0, -2.0) * shadow.params.z * slope_clip;
    let cap = 8.0 * texel_m / shadow.bias.z;
    let step = clamp(per_texel, vec2<f32>(-cap), vec2<f32>(cap));
    // The (2r+1)^2 bilinear taps read the (2r+2)^2 texels around the point, texel i of a row
    // weighed (1 - f), 1, ..., 1, f, so the sum is taken over 2x2 quads of texels, one gather
    // of four comparisons each: (r+1)^2 reads instead of (2r+1)^2 filtered taps. Each quad is
    // compared at the receiver plane's depth at its centre, as each tap was at its own.
    let size = 1.0 / shadow.params.z;
    let at = uv * size - 0.5;
    let base = floor(at);
    let f = at - base;
    let first = base - f32(r);
    let last = base + f32(r) + 1.0;
    var lit = 0.0;
    for (var gy = 0; gy <= r; gy++) {
        for (var gx = 0; gx <= r; gx++) {
            let low = first + 2.0 * vec2<f32>(f32(gx), f32(gy));
            let texels = low + 0.5 - at;
            let tap_z = clamp(z + dot(texels, step), 0.0, 1.0);
            let g = textureGatherCompare(shadow_map, shadow_sampler, (low + 1.0) / size, tap_z);
            // Weights of the quad's low and high texel along u (x) and v (y).
            let w_low = select(vec2<f32>(1.0), 1.0 - f, low == first);
            let w_high = select(vec2<f32>(1.0), f, low + 1.0 == last);
            // Gather order: x (u low, v high), y (u high, v high), z (u high, v low), w (u low,
            // v low).
            lit += w_low.y * (g.w * w_low.x + g.z * w_high.x)
                + w_high.y * (g.x * w_low.x + g.y * w_high.x);
        }
    }
    let taps = f32((2 * r + 1) * (2 * r + 1));
    return lit / taps;
}

@vertex
fn vs_main(v: VertexIn) -> GeometryOut {
    return geometry_vertex(v);
}

struct GBufferOut {
    // Premultiplied linear colour, alpha = coverage (the leaf's opacity).
    @location(0) color: vec4<f32>,
    // View-space unit normal times coverage, alpha = coverage.
    @location(1) normal_view: vec4<f32>,
};

@fragment
fn fs_main(in: GeometryOut) -> GBufferOut {
    let n = normalize(in.normal_world);
    let texel = textureSample(photo, photo_sampler, in.uv).rgb;
    // The photo is what the tone curve made of the lit scene: taken back through the curve,
    // it comes out again as itself on a sunlit wall (the exposure calibrates that light to 1).
    let albedo = select(inverse_tone_map(texel), frame.ground_albedo.rgb, in.params.w < 0.5);
    let shadowed = shadow_factor(in.position_world, n);
    let diffuse = max(dot(n, -frame.light_dir_world.xyz), 0.0) * shadowed;
    let lit = albedo * (frame.ambient_rgb.rgb + frame.sun_rgb.rgb * diffuse);
    let coverage = in.params.x;
    let n_view = normalize((frame.view_from_world * vec4<f32>(n, 0.0)).xyz);
    var out: GBufferOut;
    out.color = vec4<f32>(lit * coverage, coverage);
    out.normal_view = vec4<f32>(n_view * coverage, coverage);
    return out;
}
