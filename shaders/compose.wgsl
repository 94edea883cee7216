// Compose pass: the G-buffer colour over the background, into the sRGB output. (Ambient
// occlusion will multiply in here; see the frame plan in crates/facade-render/src/plan.rs.)

@group(1) @binding(0) var scene_color: texture_2d<f32>;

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
    let rgb = c.rgb + frame.background.rgb * (1.0 - c.a);
    return vec4<f32>(clamp(rgb, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
