// Blur pass: depth-aware (bilateral) 4x4 box blur of the AO, the size of the SSAO noise tile so
// the tiled rotation pattern averages out. A neighbour's weight falls off with its depth
// difference relative to the centre's depth (Gaussian, sigma 3 % of the depth), so the AO does
// not bleed across depth discontinuities (window reveals, silhouettes against the ground).

// r: AO, g: view depth in metres, 0 where nothing was drawn (written by ssao.wgsl).
@group(1) @binding(0) var ao_depth: texture_2d<f32>;

struct BlurOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> BlurOut {
    return BlurOut(fullscreen_clip(index));
}

// Depth tolerance relative to the centre's view depth.
const SIGMA_REL: f32 = 0.03;

@fragment
fn fs_main(in: BlurOut) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let centre = textureLoad(ao_depth, pixel, 0);
    if centre.g <= 0.0 {
        return vec4<f32>(1.0);
    }
    let last = vec2<i32>(frame.viewport_px.xy) - 1;
    let inv_sigma_m = 1.0 / (SIGMA_REL * centre.g);
    var sum = 0.0;
    var weights = 0.0;
    for (var y = -2; y <= 1; y++) {
        for (var x = -2; x <= 1; x++) {
            let q = textureLoad(ao_depth, clamp(pixel + vec2<i32>(x, y), vec2<i32>(0), last), 0);
            let rel = (q.g - centre.g) * inv_sigma_m;
            // Background neighbours (depth 0) are many sigmas away: weight 0.
            let w = exp(-rel * rel);
            sum += q.r * w;
            weights += w;
        }
    }
    let blurred = select(centre.r, sum / weights, weights > 1e-6);
    return vec4<f32>(blurred, blurred, blurred, 1.0);
}
