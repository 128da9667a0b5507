// markers.wgsl — a small glowing disc at every point and spot light, so the lights themselves
// can be seen: one instanced draw of camera-facing quads, added into the HDR image after
// lighting and before the tonemap. Directional lights have no position and draw nothing.
//
// The shader tests depth itself, against every sample of the G-buffer's depth (group 1,
// gbuffer_samples.wgsl): a disc shows in proportion to the samples it is in front of, so its
// occluded edge is as smooth as the geometry's.

// Radius of a marker in pixels at 720 lines; it scales with the render height.
const MARKER_RADIUS: f32 = 3.0;
// A marker's core is this many times the light's colour x intensity: bright enough to read
// as a light source after the tonemap.
const MARKER_GAIN: f32 = 4.0;

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    // Position within the disc: the unit circle is its edge.
    @location(0) disc: vec2<f32>,
    @location(1) @interpolate(flat) color: vec3<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) vertex: u32, @builtin(instance_index) index: u32) -> VertexOutput {
    let light = lights[index];
    // Two triangles: corners (-1,-1) (1,-1) (-1,1) and (-1,1) (1,-1) (1,1).
    let corners = array<vec2<f32>, 6>(vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0), vec2(-1.0, 1.0), vec2(1.0, -1.0), vec2(1.0, 1.0));
    let corner = corners[vertex];
    var out: VertexOutput;
    out.disc = corner;
    out.color = light.color * MARKER_GAIN;
    let center = frame.view_proj * vec4<f32>(light.position, 1.0);
    let size = vec2<f32>(f32(frame.viewport_width), f32(frame.viewport_height));
    let radius = MARKER_RADIUS * max(size.y / 720.0, 1.0);
    // Offsets in clip space are scaled by w, so the disc keeps its size in pixels.
    out.clip = center + vec4<f32>(corner * radius * 2.0 / size * center.w, 0.0, 0.0);
    // Behind the eye, or directional: outside every clip volume, so nothing is drawn.
    if light.kind == LIGHT_DIRECTIONAL || center.w <= 0.0 {
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    }
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let r2 = dot(in.disc, in.disc);
    if r2 > 1.0 {
        discard;
    }
    let coord = vec2<u32>(in.clip.xy);
    var visible = 0u;
    for (var s = 0u; s < SAMPLES; s++) {
        visible += u32(in.clip.z < textureLoad(gbuffer_depth, coord, s));
    }
    // A bright core fading to nothing at the edge.
    let glow = (1.0 - r2) * (1.0 - r2) * f32(visible) / f32(SAMPLES);
    return vec4<f32>(in.color * glow, 0.0);
}
