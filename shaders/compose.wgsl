// Compose pass: the G-buffer colour over the background, into the linear HDR frame. `fs_main`
// when AO is off; `fs_ao` multiplies the colour by the (blurred) ambient occlusion when it ran.

@group(1) @binding(0) var scene_color: texture_2d<f32>;
@group(1) @binding(1) var ambient_occlusion: texture_2d<f32>;

struct ComposeOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> ComposeOut {
    return ComposeOut(fullscreen_clip(index));
}

@fragment
fn fs_main(in: ComposeOut) -> @location(0) vec4<f32> {
    let c = textureLoad(scene_color, vec2<i32>(in.clip.xy), 0);
    return vec4<f32>(max(composed_rgb(c, 1.0), vec3<f32>(0.0)), 1.0);
}

@fragment
fn fs_ao(in: ComposeOut) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let c = textureLoad(scene_color, pixel, 0);
    // The blurred AO is full size; the raw SSAO output (blur off) may be half size: nearest.
    let small = textureDimensions(ambient_occlusion).x < textureDimensions(scene_color).x;
    let ao_px = pixel / select(1, i32(frame.projection.w), small);
    let ao = textureLoad(ambient_occlusion, ao_px, 0).r;
    return vec4<f32>(max(composed_rgb(c, ao), vec3<f32>(0.0)), 1.0);
}
