// Wireframe pass: the real edges of the shapes as lines over the composed image, depth-tested
// against the G-buffer depth with a small bias towards the eye so edges lying on faces win.

struct LineOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_main(@location(0) position_m: vec3<f32>) -> LineOut {
    var clip = frame.clip_from_world * vec4<f32>(position_m, 1.0);
    // Reverse-Z: a larger z is nearer. Scaling z moves the point nearer by a relative amount.
    clip.z = clip.z * (1.0 + frame.light.w);
    return LineOut(clip);
}

@fragment
fn fs_main(in: LineOut) -> @location(0) vec4<f32> {
    return vec4<f32>(srgb_encode(vec3<f32>(0.02, 0.02, 0.03)), 1.0);
}
