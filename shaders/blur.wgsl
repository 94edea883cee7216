// Blur: depth- and normal-aware (bilateral) average of the AO over 2x2 AO texels, one of each
// residue of the SSAO's 2x2 noise tile, so the tiled rotation pattern averages out exactly over
// the smallest footprint that does: four loads a pixel where the former 3x3 kernel (the outer
// ring at half weight) took nine. The footprint runs from the pixel right and down, so the AO
// moves by half a pixel; a footprint aligned to the tile's 2x2 blocks would not move it but
// makes pairs of rows alike, which shows as steps in the gradient over the wall's foot. A
// neighbour's weight falls off with its distance from the pixel's tangent plane (Gaussian,
// sigma 5 % of the AO radius, at least 0.1 % of the depth) and with the angle between the
// normals (cosine to the 8th), so the AO does not bleed across steps in depth
// (the wall in front of a recessed window, silhouettes against the ground) nor around creases
// (the glass and the reveals of a recess, the wall and the ground), while a plane keeps its full
// weight however steeply it recedes from the view. The centre is each frame pixel's own surface,
// so at half resolution the same filter brings the AO to full size without bleeding across edges
// (a joint bilateral upsample).
//
// These are functions, not a draw: the compose pass evaluates them as it reads the AO
// (compose.wgsl), which saves writing a full-size AO target and reading it back.

// r: AO; g: view depth in metres, 0 where nothing was drawn; b, a: octahedral view normal
// (written by ssao.wgsl). At 1 / frame.projection.w of the frame's size.
@group(1) @binding(1) var ao_depth: texture_2d<f32>;
// The full-size centres at half resolution: the G-buffer's depth (reverse-Z) and view normal.
@group(1) @binding(2) var gbuffer_depth: texture_2d<f32>;
@group(1) @binding(3) var gbuffer_normal: texture_2d<f32>;

// The plane-distance tolerance: a share of the AO radius, and no less than the depth's own
// precision (the AO target holds half floats: about 5e-4 of the depth).
const SIGMA_SHARE_OF_RADIUS: f32 = 0.05;
const SIGMA_SHARE_OF_DEPTH: f32 = 1e-3;

// The 2x2 AO texels from `texel` to `texel + (1, 1)` (one of each residue of the SSAO's 2x2
// noise tile) averaged with weights relative to a centre surface at view position `p` with unit
// view normal `n` (depth `depth_m`); the AO of `texel` itself when no tap lies on that surface.
fn blurred_ao(texel: vec2<i32>, p: vec3<f32>, n: vec3<f32>, depth_m: f32) -> f32 {
    let last = vec2<i32>(textureDimensions(ao_depth)) - 1;
    let scale = i32(frame.projection.w);
    let sigma_m = max(SIGMA_SHARE_OF_RADIUS * frame.projection.z, SIGMA_SHARE_OF_DEPTH * depth_m);
    let inv_sigma_m = 1.0 / sigma_m;
    // A neighbour's view position is its depth times the ray through its pixel, and that ray's
    // component along n is linear in the pixel: so its distance from the centre's tangent plane
    // is depth * (along + dx * per_x + dy * per_y) - dot(p, n).
    let along = dot(view_position_at(texel * scale, 1.0), n);
    let per_x = dot(view_position_at(texel * scale + vec2<i32>(1, 0), 1.0), n) - along;
    let per_y = dot(view_position_at(texel * scale + vec2<i32>(0, 1), 1.0), n) - along;
    let plane = dot(p, n);
    var taps: array<vec4<f32>, 4>;
    var darkest = 1.0;
    for (var k = 0; k < 4; k++) {
        taps[k] = textureLoad(ao_depth, neighbour(texel, k, last), 0);
        darkest = min(darkest, taps[k].r);
    }
    // Open everywhere around: any weighted mean of open texels is open (exact, and most of a
    // wall is).
    if darkest >= 1.0 {
        return 1.0;
    }
    var sum = 0.0;
    var weights = 0.0;
    for (var k = 0; k < 4; k++) {
        let q = taps[k];
        let offset = vec2<f32>(neighbour(texel, k, last) - texel) * f32(scale);
        // The neighbour's distance from the centre's tangent plane: 0 along a surface however
        // steeply it recedes, the recess's depth between a wall and its recess floor.
        let rel = (q.g * (along + offset.x * per_x + offset.y * per_y) - plane) * inv_sigma_m;
        // Background neighbours (depth 0) lie off the plane or face no way: weight 0.
        let facing = max(dot(n, oct_decode(q.ba)), 0.0);
        let facing2 = facing * facing;
        let facing4 = facing2 * facing2;
        let w = select(exp(-rel * rel) * facing4 * facing4, 0.0, q.g <= 0.0);
        sum += q.r * w;
        weights += w;
    }
    return select(taps[0].r, sum / weights, weights > 1e-6);
}

// Tap `k` (0..4, row by row) of the 2x2 texels from `texel`, clamped into the AO target.
fn neighbour(texel: vec2<i32>, k: i32, last: vec2<i32>) -> vec2<i32> {
    return clamp(texel + vec2<i32>(k % 2, k / 2), vec2<i32>(0), last);
}

// The blurred AO at frame pixel `pixel` with the AO at the frame's size, where the AO target
// holds the pixel's own depth and normal; 1 where nothing was drawn.
fn blurred_ao_full(pixel: vec2<i32>) -> f32 {
    let q = textureLoad(ao_depth, pixel, 0);
    if q.g <= 0.0 {
        return 1.0;
    }
    return blurred_ao(pixel, view_position_at(pixel, q.g), oct_decode(q.ba), q.g);
}

// The same with the AO at half size: the centre from the G-buffer.
fn blurred_ao_half(pixel: vec2<i32>) -> f32 {
    let d = textureLoad(gbuffer_depth, pixel, 0).r;
    let nc = textureLoad(gbuffer_normal, pixel, 0);
    if d <= 0.0 || nc.w <= 0.0 {
        return 1.0;
    }
    let depth_m = view_depth_of(d);
    let n = gbuffer_view_normal(nc);
    return blurred_ao(pixel / 2, view_position_at(pixel, depth_m), n, depth_m);
}
