// Compose pass: the G-buffer colour over the background, into the linear HDR frame. `fs_main`
// when AO is off; `fs_ao_raw` multiplies the colour by the SSAO's output as it is (the blur
// off), `fs_ao_full` and `fs_ao_half` by its bilateral blur from a full- or half-size AO
// (blur.wgsl, whose bindings 1-3 this shares), and their `_layer` forms also write that AO to a
// second target for the EXR's `ao` layer.

@group(1) @binding(0) var scene_color: texture_2d<f32>;

struct ComposeOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> ComposeOut {
    return ComposeOut(fullscreen_clip(index));
}

fn composed(pixel: vec2<i32>, ao: f32) -> vec4<f32> {
    let c = textureLoad(scene_color, pixel, 0);
    return vec4<f32>(max(composed_rgb(c, ao), vec3<f32>(0.0)), 1.0);
}

@fragment
fn fs_main(in: ComposeOut) -> @location(0) vec4<f32> {
    return composed(vec2<i32>(in.clip.xy), 1.0);
}

@fragment
fn fs_ao_raw(in: ComposeOut) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    // At half resolution each AO texel covers 2x2 pixels: nearest.
    let ao = textureLoad(ao_depth, pixel / i32(frame.projection.w), 0).r;
    return composed(pixel, ao);
}

@fragment
fn fs_ao_full(in: ComposeOut) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    return composed(pixel, blurred_ao_full(pixel));
}

@fragment
fn fs_ao_half(in: ComposeOut) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    return composed(pixel, blurred_ao_half(pixel));
}

struct WithAo {
    @location(0) color: vec4<f32>,
    @location(1) ao: vec4<f32>,
};

@fragment
fn fs_ao_full_layer(in: ComposeOut) -> WithAo {
    let pixel = vec2<i32>(in.clip.xy);
    let ao = blurred_ao_full(pixel);
    return WithAo(composed(pixel, ao), vec4<f32>(ao, ao, ao, 1.0));
}

@fragment
fn fs_ao_half_layer(in: ComposeOut) -> WithAo {
    let pixel = vec2<i32>(in.clip.xy);
    let ao = blurred_ao_half(pixel);
    return WithAo(composed(pixel, ao), vec4<f32>(ao, ao, ao, 1.0));
}
