// Shadow pass: depth of the leaves as seen from the directional light, orthographic, fitted to
// the facade's bounding box (see crates/facade-render/src/light_view.rs). Depth only; the bias is
// applied by the receivers in gbuffer.wgsl, scaled by the slope.

@group(1) @binding(0) var<uniform> shadow: Shadow;

@vertex
fn vs_main(v: VertexIn) -> @builtin(position) vec4<f32> {
    return shadow.clip_from_world * vec4<f32>(v.position_m, 1.0);
}
