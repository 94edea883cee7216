// Blur pass: depth- and normal-aware (bilateral) 4x4 box blur of the AO, the size of the SSAO
// noise tile so the tiled rotation pattern averages out. A neighbour's weight falls off with its
// depth difference relative to the centre's depth (Gaussian, sigma 1 % of the depth) and with
// the angle between the normals (cosine to the 8th), so the AO does not bleed across depth
// discontinuities (the wall in front of a recessed window, silhouettes against the ground) nor
// around creases (the glass and the reveals of a recess, the wall and the ground).

// r: AO; g: view depth in metres, 0 where nothing was drawn; b, a: octahedral view normal
// (written by ssao.wgsl).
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

@fragment
fn fs_main(in: BlurOut) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let centre = textureLoad(ao_depth, pixel, 0);
    if centre.g <= 0.0 {
        return vec4<f32>(1.0);
    }
    let last = vec2<i32>(frame.viewport_px.xy) - 1;
    let inv_sigma_m = 1.0 / (SIGMA_REL * centre.g);
    let n = oct_decode(centre.ba);
    var sum = 0.0;
    var weights = 0.0;
    for (var y = -2; y <= 2; y++) {
        for (var x = -2; x <= 2; x++) {
            let q = textureLoad(ao_depth, clamp(pixel + vec2<i32>(x, y), vec2<i32>(0), last), 0);
            let rel = (q.g - centre.g) * inv_sigma_m;
            // Background neighbours (depth 0) are many sigmas away: weight 0.
            let facing = max(dot(n, oct_decode(q.ba)), 0.0);
            let facing2 = facing * facing;
            let facing4 = facing2 * facing2;
            // The outer ring at half weight: centred, and every residue of the 4x4 noise tile
            // weighs the same (offsets -2 and 2 share one), so the pattern averages out exactly.
            let ring = select(1.0, 0.5, abs(x) == 2) * select(1.0, 0.5, abs(y) == 2);
            let w = ring * exp(-rel * rel) * facing4 * facing4;
            sum += q.r * w;
            weights += w;
        }
    }
    let blurred = select(centre.r, sum / weights, weights > 1e-6);
    return vec4<f32>(blurred, blurred, blurred, 1.0);
}
