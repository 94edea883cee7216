// SSAO pass: bounded-radius ambient occlusion, estimating the same quantity as the CPU reference
// (crates/facade-render/src/reference.rs): the share of cosine-weighted rays from the surface
// that travel `radius_m` without meeting geometry.
//
// The surface points come from the G-buffer (depth, reverse-Z, bound as unfilterable float, and
// view normals); the occluders do not. A facade is a height field over its wall plane (see
// crates/facade-render/src/relief.rs): a point is inside the solid when it lies behind the
// front face of the leaf it is in front of. So each ray is marched in world space through that
// height field, and finds what a depth buffer does not hold: the underside of a balcony slab
// seen from above, the near side of a loggia, occluders off screen or hidden behind others.
// The ground plane is tested analytically. Rays start a little off the surface along the normal
// (more than the half texel by which the field may place an edge), so no surface occludes
// itself.
//
// Per pixel, `samples` cosine-weighted directions of a stratified kernel (a Fibonacci spiral on
// the unit disk lifted to the hemisphere), rotated about the normal by a tiled noise texture
// (SSAO_NOISE_SIDE texels square), are each marched in STEPS steps (offsets jittered by the same
// texture) spread over the part of the ray, out to the radius, that crosses the solid's
// bounding box; a pixel with nothing in reach (no ground within the radius, and nothing of the
// facade within it that rises above where its rays go) skips its rays. Writes the AO, the view
// depth and the normal, so the blur reads one texture. At half resolution (frame.projection.w = 2) each
// output texel is the frame pixel at the corner of its 2x2 block, and the noise tiles the output.

// Mirrors `SsaoUniforms` in crates/facade-render/src/passes/ssao.rs.
struct Ssao {
    // xyz: unit cosine-weighted direction in tangent space (z along the normal); w: 0.
    kernel: array<vec4<f32>, SSAO_MAX_SAMPLES>,
    // x: sample count, y: radius in metres, z: strength (exponent), w: z of the relief's highest
    // front face, metres.
    params: vec4<f32>,
    world_from_view: mat4x4<f32>,
    // x, y: the relief's lower-left corner, world metres; z: texels per metre; w: the rays'
    // start off the surface, metres.
    relief: vec4<f32>,
    // x, y: the relief's size in texels; z: 1 when the scene has the ground plane y = 0; w: z of
    // the solid's back (the deepest recess less the radius), metres.
    relief_size: vec4<f32>,
    // x: the side of a reach cell, relief texels (see `Reach` in relief.rs); y, z, w: 0.
    reach: vec4<f32>,
};

@group(1) @binding(0) var depth: texture_2d<f32>;
@group(1) @binding(1) var normals: texture_2d<f32>;
// z of the facade's front face over the wall plane, world metres (see relief.rs).
@group(1) @binding(2) var relief: texture_2d<f32>;
@group(2) @binding(0) var<uniform> ssao: Ssao;
@group(2) @binding(1) var noise: texture_2d<f32>;
// The highest front face within the radius of each cell of the wall plane, world metres.
@group(2) @binding(2) var reach: texture_2d<f32>;

// Steps per ray: the pass reads `samples * STEPS` relief texels per pixel.
const STEPS: u32 = 8u;

struct SsaoOut {
    @builtin(position) clip: vec4<f32>,
};

// The pass draws the faces that can be occluded (ao_triangles in ssao.rs), not the whole
// screen. At half resolution each AO texel stands for the frame pixel at its 2x2 block's
// corner, so the faces are moved by half a frame pixel right and down: a texel is drawn when
// that pixel's centre, not the texel's, lies on a face.
@vertex
fn vs_main(v: VertexIn) -> SsaoOut {
    var clip = frame.clip_from_world * vec4<f32>(v.position_m, 1.0);
    let shift_px = 0.5 * (frame.projection.w - 1.0);
    clip.x += shift_px * 2.0 * frame.viewport_px.z * clip.w;
    clip.y -= shift_px * 2.0 * frame.viewport_px.w * clip.w;
    return SsaoOut(clip);
}

// View-space position seen at the centre of `pixel`, from the depth buffer; w is 0 where nothing
// was drawn.
fn view_position(pixel: vec2<i32>) -> vec4<f32> {
    let d = textureLoad(depth, pixel, 0).r;
    if d <= 0.0 {
        return vec4<f32>(0.0);
    }
    return vec4<f32>(view_position_at(pixel, view_depth_of(d)), 1.0);
}

const PI: f32 = 3.14159265;

// A unit vector perpendicular to the unit vector `n`.
fn any_perpendicular(n: vec3<f32>) -> vec3<f32> {
    let helper = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), abs(n.x) < 0.9);
    return normalize(cross(n, helper));
}

// The relief's texel coordinates of the world point `s`, and whether they lie in the field (over
// the facade's rectangle).
fn relief_uv(s: vec3<f32>) -> vec2<f32> {
    return (s.xy - ssao.relief.xy) * ssao.relief.z;
}

// The highest front face any ray of length radius from the world point `s` can pass over: its
// reach cell's, the nearest cell for a point beside the field (conservative: a cell's maximum
// covers more than the radius on every side).
fn reach_at(s: vec3<f32>) -> f32 {
    let last = vec2<i32>(textureDimensions(reach)) - 1;
    let uv = clamp(relief_uv(s), vec2<f32>(0.0), ssao.relief_size.xy - 1.0);
    let cell = min(vec2<i32>(uv) / i32(ssao.reach.x), last);
    return textureLoad(reach, cell, 0).r;
}

fn over_relief(uv: vec2<f32>) -> bool {
    return all(uv >= vec2<f32>(0.0)) && all(uv < ssao.relief_size.xy);
}

// Whether the world point `s` lies inside the facade's solid: behind its front face, and not
// more than the radius behind the deepest recess (`Relief::solid` in relief.rs).
fn in_relief(s: vec3<f32>) -> bool {
    let uv = relief_uv(s);
    if !over_relief(uv) {
        return false;
    }
    return s.z >= ssao.relief_size.w && s.z < textureLoad(relief, vec2<i32>(uv), 0).r;
}

// Where the segment from `o` along the unit `d` to `length_m` lies inside the box `lo..hi` (the
// solid's bounding box: the relief's rectangle, from the slab's back to the highest front
// face): x..y in metres along the ray, x > y when it misses.
fn box_span(o: vec3<f32>, d: vec3<f32>, length_m: f32, lo: vec3<f32>, hi: vec3<f32>) -> vec2<f32> {
    let safe = select(vec3<f32>(1e-12), d, abs(d) > vec3<f32>(1e-12));
    let inv = 1.0 / safe;
    let a = (lo - o) * inv;
    let c = (hi - o) * inv;
    let near = min(a, c);
    let far = max(a, c);
    let t0 = max(max(near.x, near.y), max(near.z, 0.0));
    let t1 = min(min(far.x, far.y), min(far.z, length_m));
    return vec2<f32>(t0, t1);
}

@fragment
fn fs_main(in: SsaoOut) -> @location(0) vec4<f32> {
    // At half resolution each AO texel stands for the frame pixel at its 2x2 block's corner.
    let texel = vec2<i32>(in.clip.xy);
    let scale = i32(frame.projection.w);
    let pixel = min(texel * scale, vec2<i32>(frame.viewport_px.xy) - 1);
    let nc = textureLoad(normals, pixel, 0);
    let p4 = view_position(pixel);
    if p4.w <= 0.0 || nc.w <= 0.0 {
        return vec4<f32>(1.0, 0.0, 0.0, 0.0);
    }
    let depth_m = -p4.z;
    let n_view = gbuffer_view_normal(nc);
    let n = normalize((ssao.world_from_view * vec4<f32>(n_view, 0.0)).xyz);
    let radius_m = ssao.params.y;
    // Float error of the reconstruction, growing with depth, and the relief's placement error.
    let lift_m = ssao.relief.w + 2e-5 * depth_m + 1e-3 * radius_m;
    let start = (ssao.world_from_view * vec4<f32>(p4.xyz, 1.0)).xyz + n * lift_m;
    let has_ground = ssao.relief_size.z > 0.5;
    let height_m = start.y;
    // Nothing in reach at all, decided once for the pixel, cheapest test first: no ray of the
    // hemisphere can reach the ground within the radius, and the solid's bounding box is
    // farther than the radius or wholly behind the pixel's tangent plane (a wall with nothing
    // standing out of it), or nothing within the radius rises above the lowest z a ray can
    // reach (the wall between windows, away from sills and cornices).
    let box_lo = vec3<f32>(ssao.relief.xy, ssao.relief_size.w);
    let box_hi = vec3<f32>(ssao.relief.xy + ssao.relief_size.xy / ssao.relief.z, ssao.params.w);
    let ahead = dot((box_lo + box_hi) * 0.5 - start, n) + dot((box_hi - box_lo) * 0.5, abs(n));
    let box_m = length(max(box_lo - start, vec3<f32>(0.0)) + max(start - box_hi, vec3<f32>(0.0)));
    // The steepest descent a ray of the hemisphere about n can take, in y and in z.
    let descent = select(sqrt(max(1.0 - n.y * n.y, 0.0)), 1.0, n.y <= 0.0);
    let sink = select(sqrt(max(1.0 - n.z * n.z, 0.0)), 1.0, n.z <= 0.0);
    let ground_far = !has_ground || height_m >= radius_m * descent;
    var marches = ahead > 0.0 && box_m < radius_m;
    if marches {
        marches = start.z - radius_m * sink < reach_at(start);
    }
    // A surface in view cannot lie inside the solid; where one seems to (the ground just behind
    // the wall, inside the slab the field assumes there), or lies behind the slab (more than the
    // radius behind the deepest recess, so nothing of the facade is in reach) or beside the
    // facade behind its wall (where the slab's sides would be, but the wall ends), the field
    // says nothing about it.
    if marches {
        marches = !in_relief(start) && start.z >= ssao.relief_size.w
            && (over_relief(relief_uv(start)) || start.z >= 0.0);
    }
    if ground_far && !marches {
        return vec4<f32>(1.0, depth_m, oct_encode(n_view));
    }
    let rnd = textureLoad(noise, texel % vec2<i32>(SSAO_NOISE_SIDE), 0);
    // The pixel's rotation about the normal, applied to a fixed tangent frame.
    let turn = rnd.x * 2.0 * PI;
    let t_fixed = any_perpendicular(n);
    let b_fixed = cross(n, t_fixed);
    let t = t_fixed * cos(turn) + b_fixed * sin(turn);
    let b = cross(n, t);
    let jitter = rnd.w;
    let count = min(u32(ssao.params.x), SSAO_MAX_SAMPLES);
    var blocked = 0.0;
    for (var i = 0u; i < count; i++) {
        let k = ssao.kernel[i].xyz;
        let dir = t * k.x + b * k.y + n * k.z;
        if has_ground && height_m > 0.0 && dir.y < 0.0 && height_m < -dir.y * radius_m {
            blocked += 1.0;
            continue;
        }
        // Only the part of the ray inside the solid's bounding box can be blocked: a ray from a
        // wall with nothing standing out of it leaves the box at once and reads nothing.
        let span = box_span(start, dir, radius_m, box_lo, box_hi);
        // The steps spread over that span, not over the whole radius: a ray over a shallow
        // recess crosses the box for a few centimetres, and all its steps fall there.
        for (var j = 0u; j < select(0u, STEPS, marches && span.x <= span.y); j++) {
            let t_m = span.x + (span.y - span.x) * (f32(j) + jitter) / f32(STEPS);
            if in_relief(start + dir * t_m) {
                blocked += 1.0;
                break;
            }
        }
    }
    let ao = pow(clamp(1.0 - blocked / f32(max(count, 1u)), 0.0, 1.0), ssao.params.z);
    // r: AO; g: view depth in metres (0 where nothing was drawn); b, a: the view normal, for the
    // blur.
    return vec4<f32>(ao, depth_m, oct_encode(n_view));
}
