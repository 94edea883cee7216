// Blur pass: depth- and normal-aware (bilateral) blur of the AO over 5x5 pixels with the outer
// ring at half weight, as two passes of 5 taps (along x into an intermediate target, then along
// y). The weights per axis, 1/2 1 1 1 1/2, are centred and give every residue of the SSAO's 4x4
// noise tile the same weight (offsets -2 and 2 share one), so the tiled rotation pattern
// averages out exactly. A neighbour's weight falls off with its depth difference relative to the
// centre's depth (Gaussian, sigma 1 % of the depth) and with the angle between the normals
// (cosine to the 8th), so the AO does not bleed across depth discontinuities (the wall in front
// of a recessed window, silhouettes against the ground) nor around creases (the glass and the
// reveals of a recess, the wall and the ground). Splitting the bilateral blur into two passes
// is the usual approximation: the second pass weighs the first pass's results by the same
// centre-relative depth and normal.

// r: AO; g: view depth in metres, 0 where nothing was drawn; b, a: octahedral view normal
// (written by ssao.wgsl, and passed through by the first pass).
@group(1) @binding(0) var ao_depth: texture_2d<f32>;

struct BlurOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> BlurOut {
    return BlurOut(fullscreen_clip(index));
}

// Depth tolerance relative to the centre's view depth.
const SIGMA_REL: f32 = 0.01;

// The AO at `pixel` blurred over five pixels along `axis`, with the centre's depth and normal.
fn blur_along(pixel: vec2<i32>, axis: vec2<i32>) -> vec4<f32> {
    let centre = textureLoad(ao_depth, pixel, 0);
    if centre.g <= 0.0 {
        return vec4<f32>(1.0, 0.0, 0.0, 0.0);
    }
    let last = vec2<i32>(frame.viewport_px.xy) - 1;
    let inv_sigma_m = 1.0 / (SIGMA_REL * centre.g);
    let n = oct_decode(centre.ba);
    var sum = 0.0;
    var weights = 0.0;
    for (var k = -2; k <= 2; k++) {
        let q = textureLoad(ao_depth, clamp(pixel + axis * k, vec2<i32>(0), last), 0);
        let rel = (q.g - centre.g) * inv_sigma_m;
        // Background neighbours (depth 0) are many sigmas away: weight 0.
        let facing = max(dot(n, oct_decode(q.ba)), 0.0);
        let facing2 = facing * facing;
        let facing4 = facing2 * facing2;
        let ring = select(1.0, 0.5, abs(k) == 2);
        let w = ring * exp(-rel * rel) * facing4 * facing4;
        sum += q.r * w;
        weights += w;
    }
    return vec4<f32>(select(centre.r, sum / weights, weights > 1e-6), centre.gba);
}

@fragment
fn fs_along_x(in: BlurOut) -> @location(0) vec4<f32> {
    return blur_along(vec2<i32>(in.clip.xy), vec2<i32>(1, 0));
}

@fragment
fn fs_along_y(in: BlurOut) -> @location(0) vec4<f32> {
    let ao = blur_along(vec2<i32>(in.clip.xy), vec2<i32>(0, 1)).r;
    return vec4<f32>(ao, ao, ao, 1.0);
}
