// common.wgsl — what every pass shares: the per-frame uniforms at group 0, binding 0, the GPU
// light record, and the culling margin. The structs are mirrored by src/render/gpu_data.rs;
// tests/shaders.rs checks both layouts through naga. The numbers shared with Rust (LIGHT_*,
// TONEMAP_*, VIEW_*, CELL_SIZE, LIGHTS_PER_ROUND, ...) are not written here: the loader
// (src/render/shaders.rs) emits them from src/render/constants.rs ahead of this file.

struct FrameUniforms {
    view_proj: mat4x4<f32>,
    view: mat4x4<f32>,
    // How the G-buffer's depth becomes world positions (gbuffer_samples.wgsl): a sample at
    // normalised device x, y lies on the ray camera_position + (ray_x x + ray_y y + ray_z) t,
    // at view distance t = depth_scale / (depth + depth_offset).
    ray_x: vec3<f32>,
    depth_scale: f32,
    ray_y: vec3<f32>,
    depth_offset: f32,
    ray_z: vec3<f32>,
    _pad2: u32,
    camera_position: vec3<f32>,
    light_count: u32,
    ambient: vec3<f32>,
    // 1: specular highlights are tinted by the surface colour; 0: white highlights.
    specular_tint: u32,
    exposure: f32,
    tonemap: u32,
    debug_view: u32,
    // Lights per pixel at the top of the heatmap's colour scale.
    heatmap_max: u32,
    // Render size in pixels (the light markers are sized in pixels).
    viewport_width: u32,
    viewport_height: u32,
    // The camera's near plane and projection scale (x, y): what light binning projects with.
    near: f32,
    // Light binning (binning.wgsl): the side of a coarse tile in pixels, the coarse grid, and
    // per coarse tile its summary words (a bit per LIGHTS_PER_ROUND lights: any of them
    // binned here) then its mask words (a bit per light).
    coarse_size: u32,
    projection_scale: vec2<f32>,
    coarse_tiles_x: u32,
    coarse_tiles_y: u32,
    summary_words: u32,
    mask_words: u32,
    // Cluster slices per doubling of view distance (froxels.wgsl), and the far plane.
    cluster_depth_scale: f32,
    far: f32,
}

@group(0) @binding(0) var<uniform> frame: FrameUniforms;

struct GpuLight {
    position: vec3<f32>,
    range: f32,
    // Linear colour times intensity.
    color: vec3<f32>,
    kind: u32,
    // Unit vector: travel direction of a directional light, cone axis of a spot.
    direction: vec3<f32>,
    cos_outer: f32,
    cos_inner: f32,
    sin_outer: f32,
    _pad0: f32,
    _pad1: f32,
}

// A light's range sphere as culling tests see it: widened by a rounding margin that covers the
// differences between culling and shading arithmetic (the view transform, division
// precision), so that culling never changes the image. Light binning and the lighting pass
// both cull with it.
struct CullSphere {
    radius: f32,
    // The margin alone, for tests that widen other extents by it.
    margin: f32,
}

// The margin is relative, scaled by L1 norms (which bound the L2 norms without a square
// root); `eye_l1` is the L1 norm of the camera position.
fn cull_sphere(center: vec3<f32>, range: f32, eye_l1: f32) -> CullSphere {
    let margin = (dot(abs(center), vec3<f32>(1.0)) + eye_l1 + range) * 1e-5;
    return CullSphere(range * 1.0001 + margin, margin);
}

fn camera_l1() -> f32 {
    return dot(abs(frame.camera_position), vec3<f32>(1.0));
}

// Whether a sphere meets an axis-aligned box.
fn sphere_hits_box(center: vec3<f32>, radius: f32, lo: vec3<f32>, hi: vec3<f32>) -> bool {
    let outside = max(max(lo - center, center - hi), vec3<f32>(0.0));
    return dot(outside, outside) <= radius * radius;
}

// Wronski, "Cull that cone!": true when the sphere lies wholly outside the cone (half-angle
// <= 90 degrees) or beyond its range.
fn sphere_outside_cone(center: vec3<f32>, radius: f32, light: GpuLight) -> bool {
    let v = center - light.position;
    let along = dot(v, light.direction);
    let across = sqrt(max(dot(v, v) - along * along, 0.0));
    let distance_to_cone = light.cos_outer * across - along * light.sin_outer;
    return distance_to_cone > radius || along > radius + light.range || along < -radius;
}

// One triangle covering the whole screen, vertex `vertex` of three: (0,0), (2,0), (0,2) in uv.
// The present pass and the transparent pass's composite draw with it.
fn fullscreen_position(vertex: u32) -> vec4<f32> {
    let uv = vec2<f32>(f32((vertex << 1u) & 2u), f32(vertex & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// The heatmap's colour scale (HEAT_STOPS, emitted by the loader): dark blue, blue, green,
// yellow, red from 0 to 1; white above the scale.
fn heat(t: f32) -> vec3<f32> {
    if t > 1.0 {
        return vec3<f32>(1.0);
    }
    let stops = HEAT_STOPS;
    let x = saturate(t) * 4.0;
    let i = min(u32(x), 3u);
    return mix(stops[i], stops[i + 1u], x - f32(i));
}
