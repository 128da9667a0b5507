// common.wgsl — what every pass shares: the per-frame uniforms at group 0, binding 0, and
// the GPU light record. Mirrored by src/render/gpu_data.rs; tests/shaders.rs checks both
// layouts through naga. The constants shared with Rust (LIGHT_*, TONEMAP_*, VIEW_*,
// CELL_SIZE) are not written here: the loader (src/render/shaders.rs) emits them from the
// Rust definitions ahead of this file.

struct FrameUniforms {
    view_proj: mat4x4<f32>,
    view: mat4x4<f32>,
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
    // Side of a lighting tile in pixels (for reading the per-tile statistics).
    tile_size: u32,
    // Render size in pixels (the light markers are sized in pixels).
    viewport_width: u32,
    viewport_height: u32,
    // The camera's near plane and projection scale (x, y): what light binning projects with.
    near: f32,
    projection_scale: vec2<f32>,
    // Light binning (binning.wgsl): the side of a coarse tile in pixels, the coarse grid, and
    // per coarse tile its summary words (a bit per 1024 lights: any of them binned here) then
    // its mask words (a bit per light).
    coarse_size: u32,
    coarse_tiles_x: u32,
    coarse_tiles_y: u32,
    summary_words: u32,
    mask_words: u32,
    _pad0: u32,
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
