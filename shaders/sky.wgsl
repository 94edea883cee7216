// Sky pass: the cubemap seen along each pixel's view ray, blended under what the G-buffer holds
// (`dst + src * (1 - dst.a)`), so see-through leaves show the sky behind them.

@group(1) @binding(0) var sky: texture_cube<f32>;
@group(1) @binding(1) var sky_sampler: sampler;

struct SkyOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> SkyOut {
    return SkyOut(fullscreen_clip(index));
}

@fragment
fn fs_main(in: SkyOut) -> @location(0) vec4<f32> {
    let dir = view_ray_world(in.clip.xy);
    return vec4<f32>(textureSample(sky, sky_sampler, dir).rgb, 1.0);
}
