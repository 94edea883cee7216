// G-buffer pass: the leaves and the ground, lit by the directional light and the ambient term.
// Writes premultiplied colour with coverage alpha, and view-space normals. Depth is reverse-Z.

@group(1) @binding(0) var photo: texture_2d<f32>;
@group(1) @binding(1) var photo_sampler: sampler;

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
    let albedo = select(texel, frame.ground_albedo.rgb, in.params.z > 0.5);
    let diffuse = max(dot(n, -frame.light_dir_world.xyz), 0.0) * frame.light.x;
    let lit = albedo * (frame.light.y + diffuse);
    let coverage = in.params.x;
    let n_view = normalize((frame.view_from_world * vec4<f32>(n, 0.0)).xyz);
    var out: GBufferOut;
    out.color = vec4<f32>(lit * coverage, coverage);
    out.normal_view = vec4<f32>(n_view * coverage, coverage);
    return out;
}
