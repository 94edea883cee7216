// Glass pass: the front faces of glass leaves again, at the G-buffer's depth (test
// greater-or-equal, no writes), adding what the glass reflects by its Fresnel reflectance: the
// sky seen along the view vector reflected about the normal (blurred by the roughness through
// the sky's mips), the ground plane below the horizon when the scene has one, and the sun's
// specular highlight. Head-on window glass reflects about 4 % and the photo shows through; at
// grazing angles the reflection takes over.

@group(1) @binding(0) var sky: texture_cube<f32>;
@group(1) @binding(1) var sky_sampler: sampler;

const PI: f32 = 3.14159265;

@vertex
fn vs_main(v: VertexIn) -> GeometryOut {
    return geometry_vertex(v);
}

// Unpolarised Fresnel reflectance of a dielectric of index `ior` seen from air at `cos_i`
// (exact, the mean of the s and p terms; mirrored by facade-render's `optics::fresnel`).
fn fresnel_dielectric(cos_i: f32, ior: f32) -> f32 {
    let c = clamp(cos_i, 0.0, 1.0);
    let g2 = ior * ior - 1.0 + c * c;
    if g2 <= 0.0 {
        return 1.0;
    }
    let g = sqrt(g2);
    let a = (g - c) / (g + c);
    let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    return clamp(0.5 * a * a * (1.0 + b * b), 0.0, 1.0);
}

// What a reflected ray sees: the ground (lit by the sun and the sky) below the horizon when the
// scene has one, else the sky, blurred by the roughness.
fn environment(dir: vec3<f32>, roughness: f32) -> vec3<f32> {
    let levels = f32(textureNumLevels(sky));
    let lod = clamp(roughness, 0.0, 1.0) * (levels - 1.0);
    let sky_rgb = textureSampleLevel(sky, sky_sampler, dir, lod).rgb;
    if frame.ground_albedo.w < 0.5 {
        return sky_rgb;
    }
    let sun_on_ground = max(-frame.light_dir_world.y, 0.0);
    let ground = frame.ground_albedo.rgb * (frame.ambient_rgb.rgb + frame.sun_rgb.rgb * sun_on_ground);
    // A soft horizon over the roughness's spread rather than a hard line.
    let t = smoothstep(-0.02 - 0.2 * roughness, 0.02 + 0.2 * roughness, dir.y);
    return mix(ground, sky_rgb, t);
}

// Blended as `src + dst * (1 - src.a)` on colour, alpha kept: colour becomes
// `(1 - F) * photo + F * environment + highlight`, times the opacity.
@fragment
fn fs_main(in: GeometryOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal_world);
    let to_eye = normalize(frame.eye_m.xyz - in.position_world);
    let reflected = reflect(-to_eye, n);
    let ior = max(in.params.y, 1.0);
    let roughness = clamp(in.params.z, 0.0, 1.0);
    let f = fresnel_dielectric(dot(n, to_eye), ior);
    let env = environment(reflected, roughness);
    // The sun's highlight: GGX with the roughness (at least the sun's own size), Fresnel at the
    // half vector, the Smith visibility term approximated by 1 / (4 n.l n.v) over n.l.
    let to_sun = -frame.light_dir_world.xyz;
    let h = normalize(to_sun + to_eye);
    let nl = max(dot(n, to_sun), 0.0);
    let nv = max(dot(n, to_eye), 1e-3);
    let a = max(roughness * roughness, 0.01);
    let nh = max(dot(n, h), 0.0);
    let d = a * a / (PI * pow(nh * nh * (a * a - 1.0) + 1.0, 2.0));
    let spec = d * fresnel_dielectric(dot(h, to_eye), ior) / (4.0 * nv) * frame.sun_rgb.rgb;
    let highlight = select(vec3<f32>(0.0), spec, nl > 0.0);
    let opacity = in.params.x;
    return vec4<f32>((env * f + highlight) * opacity, f * opacity);
}
