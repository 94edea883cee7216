// FXAA pass: edge anti-aliasing of the final image, after Lottes' FXAA 3.11 ("quality"), on
// whole-pixel steps (textureLoad) instead of bilinear half-steps. A pixel whose 4-neighbour
// luma contrast is below the threshold is kept as it is. Otherwise: which way the edge runs
// (the larger of the two weighted second differences), which side is the steeper one, how far
// the edge runs each way along itself (until the luma of the pixel pair straddling it leaves
// the local mean by a quarter of the gradient), and from that the pixel's place on the
// staircase step: the blend towards the neighbour across the edge is 0.5 at a step's end and
// 0 in its middle. A subpixel term (a lone bright or dark pixel) raises the blend.

struct Fxaa {
    // x: relative edge threshold (of the brightest neighbour's luma), y: absolute minimum
    // contrast, z: subpixel strength, w: steps searched each way along an edge.
    params: vec4<f32>,
};

@group(1) @binding(0) var image: texture_2d<f32>;
@group(2) @binding(0) var<uniform> fxaa: Fxaa;

struct FxaaOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> FxaaOut {
    return FxaaOut(fullscreen_clip(index));
}

fn fxaa_luma(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.299, 0.587, 0.114));
}

fn luma_at(p: vec2<i32>) -> f32 {
    let last = vec2<i32>(textureDimensions(image)) - vec2<i32>(1);
    return fxaa_luma(textureLoad(image, clamp(p, vec2<i32>(0), last), 0).rgb);
}

@fragment
fn fs_main(in: FxaaOut) -> @location(0) vec4<f32> {
    let p = vec2<i32>(in.clip.xy);
    let last = vec2<i32>(textureDimensions(image)) - vec2<i32>(1);
    let centre = textureLoad(image, p, 0);
    let m = fxaa_luma(centre.rgb);
    let n = luma_at(p + vec2<i32>(0, -1));
    let s = luma_at(p + vec2<i32>(0, 1));
    let e = luma_at(p + vec2<i32>(1, 0));
    let w = luma_at(p + vec2<i32>(-1, 0));
    let hi = max(m, max(max(n, s), max(e, w)));
    let lo = min(m, min(min(n, s), min(e, w)));
    let range = hi - lo;
    if (range < max(fxaa.params.y, hi * fxaa.params.x)) {
        return centre;
    }
    let nw = luma_at(p + vec2<i32>(-1, -1));
    let ne = luma_at(p + vec2<i32>(1, -1));
    let sw = luma_at(p + vec2<i32>(-1, 1));
    let se = luma_at(p + vec2<i32>(1, 1));
    // An edge that runs along x changes luma along y.
    let along_x = abs(-2.0 * w + nw + sw) + 2.0 * abs(-2.0 * m + n + s) + abs(-2.0 * e + ne + se);
    let along_y = abs(-2.0 * n + nw + ne) + 2.0 * abs(-2.0 * m + w + e) + abs(-2.0 * s + sw + se);
    let horizontal = along_x >= along_y;
    let l_neg = select(w, n, horizontal);
    let l_pos = select(e, s, horizontal);
    let steeper_neg = abs(l_neg - m) >= abs(l_pos - m);
    let gradient = 0.25 * max(abs(l_neg - m), abs(l_pos - m));
    let across = select(vec2<i32>(1, 0), vec2<i32>(0, 1), horizontal);
    let along = select(vec2<i32>(0, 1), vec2<i32>(1, 0), horizontal);
    let side = select(across, -across, steeper_neg);
    let local_mean = 0.5 * (m + select(l_pos, l_neg, steeper_neg));

    // Walk along the edge each way until the pair straddling it leaves the local mean.
    let steps = i32(fxaa.params.w);
    var dist_neg = f32(steps) + 0.5;
    var dist_pos = f32(steps) + 0.5;
    var end_neg = 0.0;
    var end_pos = 0.0;
    var done_neg = false;
    var done_pos = false;
    for (var k = 1; k <= steps; k = k + 1) {
        if (!done_neg) {
            let q = clamp(p - along * k, vec2<i32>(0), last);
            end_neg = 0.5 * (luma_at(q) + luma_at(q + side)) - local_mean;
            if (abs(end_neg) >= gradient) {
                done_neg = true;
                dist_neg = f32(k) - 0.5;
            }
        }
        if (!done_pos) {
            let q = clamp(p + along * k, vec2<i32>(0), last);
            end_pos = 0.5 * (luma_at(q) + luma_at(q + side)) - local_mean;
            if (abs(end_pos) >= gradient) {
                done_pos = true;
                dist_pos = f32(k) - 0.5;
            }
        }
        if (done_neg && done_pos) {
            break;
        }
    }
    // The nearer end decides: the blend is towards the step only where the luma there falls
    // on the other side of the mean from the centre's.
    let nearer_neg = dist_neg < dist_pos;
    let end = select(end_pos, end_neg, nearer_neg);
    let good = (end < 0.0) != (m - local_mean < 0.0);
    let offset = select(0.0, 0.5 - min(dist_neg, dist_pos) / (dist_neg + dist_pos), good);

    // A lone pixel brighter or darker than its neighbourhood.
    let lowpass = (2.0 * (n + s + e + w) + nw + ne + sw + se) / 12.0;
    let lone = smoothstep(0.0, 1.0, clamp(abs(lowpass - m) / range, 0.0, 1.0));
    let subpixel = lone * lone * fxaa.params.z;

    let blend = max(offset, subpixel);
    let other = textureLoad(image, clamp(p + side, vec2<i32>(0), last), 0);
    return mix(centre, other, blend);
}
