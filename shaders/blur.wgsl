// Blur pass: depth- and normal-aware (bilateral) blur of the AO over 5x5 pixels with the outer
// ring at half weight, as two passes of 5 taps (along x into an intermediate target, then along
// y). The weights per axis, 1/2 1 1 1 1/2, are centred and give every residue of the SSAO's 4x4
// noise tile the same weight (offsets -2 and 2 share one), so the tiled rotation pattern
// averages out exactly. A neighbour's weight falls off with its distance from the centre's
// tangent plane (Gaussian, sigma 5 % of the AO radius, at least 0.1 % of the depth) and with the
// angle between the normals (cosine to the 8th), so the AO does not bleed across steps in depth
// (the wall in front of a recessed window, silhouettes against the ground) nor around creases
// (the glass and the reveals of a recess, the wall and the ground), while a plane keeps its
// full weight however steeply it recedes from the view. Splitting the bilateral blur into two
// passes is the usual approximation: the second pass weighs the first pass's results by the
// same centre-relative plane and normal.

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

// The plane-distance tolerance: a share of the AO radius, and no less than the depth's own
// precision (the AO target holds half floats: about 5e-4 of the depth).
const SIGMA_SHARE_OF_RADIUS: f32 = 0.05;
const SIGMA_SHARE_OF_DEPTH: f32 = 1e-3;

// The AO at `pixel` blurred over five pixels along `axis`, with the centre's depth and normal.
fn blur_along(pixel: vec2<i32>, axis: vec2<i32>) -> vec4<f32> {
    let centre = textureLoad(ao_depth, pixel, 0);
    if centre.g <= 0.0 {
        return vec4<f32>(1.0, 0.0, 0.0, 0.0);
    }
    let last = vec2<i32>(frame.viewport_px.xy) - 1;
    let sigma_m = max(SIGMA_SHARE_OF_RADIUS * frame.projection.z, SIGMA_SHARE_OF_DEPTH * centre.g);
    let inv_sigma_m = 1.0 / sigma_m;
    let n = oct_decode(centre.ba);
    let p = view_position_at(pixel, centre.g);
    var sum = 0.0;
    var weights = 0.0;
    for (var k = -2; k <= 2; k++) {
        let q_px = clamp(pixel + axis * k, vec2<i32>(0), last);
        let q = textureLoad(ao_depth, q_px, 0);
        // The neighbour's distance from the centre's tangent plane: 0 along a surface however
        // steeply it recedes, the recess's depth between a wall and its recess floor.
        let rel = dot(view_position_at(q_px, q.g) - p, n) * inv_sigma_m;
        // Background neighbours (depth 0) lie off the plane or face no way: weight 0.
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
