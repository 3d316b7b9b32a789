// Instanced sprites: one instance per particle, a four-vertex triangle strip each.
// The colour comes from a 256-entry table indexed by the particle's value.

struct Uniforms {
    view: mat4x4<f32>,
    // vmin, 1/(vmax - vmin), half sprite width and height in NDC
    range: vec4<f32>,
    // clip plane: particles with dot(n, x) > w are not drawn
    clip: vec4<f32>,
    // x: clip on, y: shade as spheres (3D), z: round sprites (else squares that tile in 2D),
    // w: depth behind the clip plane drawn flat (the cut face)
    flags: vec4<f32>,
    // x: strength of the colour of water particles (z = 1 in 2D frames; 1 as they are)
    water: vec4<f32>,
    lut: array<vec4<f32>, 256>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

struct VOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
    // 1 on the cut face of a clip: drawn flat, as a section
    @location(2) flat_face: f32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @location(0) p: vec3<f32>, @location(1) value: f32) -> VOut {
    // strip order (-1,-1), (1,-1), (-1,1), (1,1)
    let c = vec2<f32>(f32(vi & 1u), f32(vi >> 1u)) * 2.0 - 1.0;
    var out: VOut;
    out.uv = c;
    out.flat_face = 0.0;
    if (u.flags.x > 0.5) {
        let d = dot(u.clip.xyz, p) - u.clip.w;
        if (d > 0.0) {
            out.pos = vec4<f32>(4.0, 4.0, 0.5, 1.0); // outside the view: clipped
            out.color = vec4<f32>(0.0);
            return out;
        }
        if (d > -u.flags.w) {
            out.flat_face = 1.0;
        }
    }
    let centre = u.view * vec4<f32>(p, 1.0);
    out.pos = vec4<f32>(centre.xy + c * u.range.zw, 0.5, 1.0);
    if (value > 1.0e38) {
        out.color = vec4<f32>(0.55, 0.55, 0.58, 1.0); // no value here
    } else {
        let t = clamp((value - u.range.x) * u.range.y, 0.0, 1.0);
        let k = min(u32(t * 256.0), 255u);
        out.color = u.lut[k];
    }
    if (u.flags.z < 0.5 && p.z > 0.5) {
        // water as a dim tint of its colour (opaque: overlapping squares would show a grid)
        out.color = vec4<f32>(mix(vec3<f32>(0.004, 0.008, 0.02), out.color.rgb, u.water.x), 1.0);
    }
    return out;
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
    let r2 = dot(in.uv, in.uv);
    if (u.flags.z > 0.5 && r2 > 1.0) {
        discard;
    }
    var shade = 1.0;
    if (u.flags.y > 0.5 && in.flat_face < 0.5) {
        shade = 0.55 + 0.45 * sqrt(max(1.0 - r2, 0.0));
    }
    return vec4<f32>(in.color.rgb * shade, 1.0);
}
