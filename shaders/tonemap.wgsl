// Tone-map pass: the linear HDR frame times the exposure, through the tone curve, sRGB-encoded
// into the 8-bit output image.

@group(1) @binding(0) var hdr: texture_2d<f32>;

struct ToneMapOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> ToneMapOut {
    return ToneMapOut(fullscreen_clip(index));
}

@fragment
fn fs_main(in: ToneMapOut) -> @location(0) vec4<f32> {
    let c = textureLoad(hdr, vec2<i32>(in.clip.xy), 0).rgb;
    return vec4<f32>(srgb_encode(tone_map(c * frame.exposure.rgb)), 1.0);
}
