// Glass pass: the front faces of glass leaves again, at the G-buffer's depth (test
// greater-or-equal, no writes), mixing the sky seen along the view vector reflected about the
// normal into the colour by the material's reflectivity.

@group(1) @binding(0) var sky: texture_cube<f32>;
@group(1) @binding(1) var sky_sampler: sampler;

@vertex
fn vs_main(v: VertexIn) -> GeometryOut {
    return geometry_vertex(v);
}

// Blended as `src + dst * (1 - src.a)` on colour, alpha kept: colour becomes
// `mix(dst, opacity * sky, reflectivity)`.
@fragment
fn fs_main(in: GeometryOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal_world);
    let view_dir = normalize(in.position_world - frame.eye_m.xyz);
    let reflected = reflect(view_dir, n);
    let sky_rgb = textureSample(sky, sky_sampler, reflected).rgb;
    let reflectivity = in.params.y;
    return vec4<f32>(sky_rgb * reflectivity * in.params.x, reflectivity);
}
