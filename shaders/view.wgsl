// view.wgsl — the view group, group 0 of every pass that draws, culls or shades: the per-frame
// uniforms, the scene's lights, the light-binning masks, the cluster lists and the shadows. Declared here
// alone; the Rust owner is src/render/view.rs (`ViewBindings`), whose layout entries follow
// these bindings, and tests/shaders.rs checks both. The structs are mirrored by
// src/render/gpu_data.rs and checked through naga.
//
// The binning and cluster passes write the masks and the lists through groups of their own;
// the view group they bind holds placeholders in those slots (a buffer may not be read and
// written in one dispatch), so they read only `frame` and `lights` from it.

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
    // Views in the shadow atlas this frame (shadow_views[0 .. shadow_views]).
    shadow_views: u32,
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
    // The lighting order (shadow_lookup.wgsl): lights[first_shadowed ..] have shadow views
    // this frame, the lights before them none.
    first_shadowed: u32,
    // The shading model (BRDF_PHONG or BRDF_PBR, lighting_equations.wgsl): what the G-buffer's
    // material channels hold and how a light's colour falls off.
    brdf: u32,
    // Tile classes (classify.wgsl): a tile whose coarse tile bins at most this many lights is
    // in the few-light class.
    few_lights: u32,
    _pad2: u32,
}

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
    // SHADOW_NONE, or the light's first shadow view in the low 24 bits and its view count
    // above (shadow_views).
    shadow: u32,
    _pad1: f32,
}

// One view of the shadow atlas (src/render/shadow_views.rs plans them).
struct ShadowView {
    // World to the view's clip space: depth 0 at its near plane, 1 at its far one.
    view_proj: mat4x4<f32>,
    // The view's tile in atlas UV: origin xy, side zw.
    rect: vec4<f32>,
    // The world size of a texel at clip w = 1 (w is the distance along a perspective view's
    // axis, 1 in an orthographic view).
    texel_size: f32,
    // A directional light's cascade shades points up to this view distance.
    split_far: f32,
    // The light the view belongs to.
    light: u32,
    _pad1: f32,
}

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
// In the lighting order: the frame's shadow-casting lights last (shadow_lookup.wgsl).
@group(0) @binding(1) var<storage, read> lights: array<GpuLight>;
// Written by binning.wgsl: per coarse tile, summary words then mask words (see FrameUniforms).
@group(0) @binding(2) var<storage, read> coarse_masks: array<u32>;
// Written by clusters.wgsl: froxel f's lights are
// cluster_indices[cluster_offsets[f] .. cluster_offsets[f + 1]] (froxels.wgsl).
@group(0) @binding(3) var<storage, read> cluster_offsets: array<u32>;
@group(0) @binding(4) var<storage, read> cluster_indices: array<u32>;
// Written by the shadow pass: every shadow view's depth, each in its own square tile.
@group(0) @binding(5) var shadow_atlas: texture_depth_2d;
@group(0) @binding(6) var shadow_sampler: sampler_comparison;
@group(0) @binding(7) var<storage, read> shadow_views: array<ShadowView>;
