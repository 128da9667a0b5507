// gbuffer_samples.wgsl — the G-buffer as its readers see it (lighting, present, markers,
// readback): read one sample at a time, with each sample's world position rebuilt from its
// depth, the pixel centre's from the surface depth, and the test of whether a pixel's samples
// hold one surface or an edge.
//
// The loader prefixes the G-buffer's bindings (group 1: gbuffer_depth, gbuffer_normal,
// gbuffer_albedo, gbuffer_surface, from `targets::GBUFFER_PLANES`), SAMPLES (1 or 4), SAMPLE_OFFSETS
// and the aliases GBufferColour and GBufferDepth: texture_2d<f32> and texture_depth_2d at one
// sample, their multisampled forms at four. textureLoad's last argument is the mip level of
// the first and the sample of the second, so `textureLoad(t, coord, s)` reads sample s of
// either (s = 0, level 0, at one sample).

// Two samples hold one surface when their normals are within this angle (8 degrees, the
// threshold of Lauritzen's tiled deferred MSAA)...
const EDGE_COS_NORMAL: f32 = 0.990268;
// ...and their surfaces' planes meet the pixel centre's ray at view depths within this
// fraction of each other. Samples of one triangle hold the same value bit for bit, triangles
// of one plane agree to rounding, and a silhouette over a parallel surface behind it (a box top
// over the floor) differs by the gap between them. 1e-4 also split the facets of smooth
// meshes (the planes of two facets 10 degrees apart part by about 2.5e-4 of the depth at the
// centre of a pixel on their shared edge), a third more edge pixels on the grid scene, where
// the interpolated normals agree; 1e-3 keeps them one surface up to about 40 degrees.
const EDGE_DEPTH_FRACTION: f32 = 1e-3;

// Where sample s lies in its pixel: the centre at one sample, WebGPU's standard pattern at
// four (SAMPLE_OFFSETS, from Msaa::sample_offsets).
fn sample_offset(s: u32) -> vec2<f32> {
    let offsets = SAMPLE_OFFSETS;
    return offsets[min(s, SAMPLES - 1u)];
}

// A point of pixel `coord` (on screen) in world and view space: `valid` is false for
// background, whose depth keeps the clear value 1.0 (the depth test is `less`, so no geometry
// is drawn at 1.0) and its surface depth the clear value 0.
struct GBufferPoint {
    world: vec3<f32>,
    view: vec3<f32>,
    valid: bool,
}

// The point lies on the sample's ray from the eye at the view distance its depth encodes: a
// divide, not an inverse view-projection (cheaper, and depth + depth_offset is exact where the
// two nearly cancel), and its view position without the view matrix.
fn load_gbuffer_point(coord: vec2<u32>, s: u32) -> GBufferPoint {
    let depth = textureLoad(gbuffer_depth, coord, s);
    let distance = frame.depth_scale / (depth + frame.depth_offset);
    return point_on_ray(coord, sample_offset(s), distance, depth < 1.0);
}

// The centre of pixel `coord` on the surface its first sample holds: the point a pixel whose
// samples hold one surface is shaded at, at every sample count. The surface plane's view depth
// at the centre is what the G-buffer keeps there, in f32 (more precise than the depth buffer,
// whose 0..1 range spends its bits near the near plane).
fn load_centre_point(coord: vec2<u32>) -> GBufferPoint {
    let distance = textureLoad(gbuffer_surface, coord, 0u).r;
    return point_on_ray(coord, vec2<f32>(0.5), distance, distance > 0.0);
}

// Shading point s of pixel `coord`: its centre where its samples hold one surface (s is 0),
// sample s of an edge pixel.
fn load_shading_point(coord: vec2<u32>, s: u32, edge: bool) -> GBufferPoint {
    if edge {
        return load_gbuffer_point(coord, s);
    }
    return load_centre_point(coord);
}

// The point at `offset` in pixel `coord` at view depth `distance`, on the ray from the eye.
fn point_on_ray(coord: vec2<u32>, offset: vec2<f32>, distance: f32, valid: bool) -> GBufferPoint {
    let size = vec2<f32>(f32(frame.viewport_width), f32(frame.viewport_height));
    let uv = (vec2<f32>(coord) + offset) / size;
    let ndc = vec2<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
    let ray = frame.ray_x * ndc.x + frame.ray_y * ndc.y + frame.ray_z;
    let view = vec3<f32>(ndc / frame.projection_scale * distance, -distance);
    return GBufferPoint(frame.camera_position + ray * distance, view, valid);
}

// Whether the samples of pixel `coord` (on screen) hold different surfaces: one is background
// and another not, or two normals or surface depths disagree. Always false at one sample.
// Background is where the surface depth keeps its clear value 0 (geometry lies beyond the
// near plane), so the test reads no depth.
fn is_edge_pixel(coord: vec2<u32>) -> bool {
    var edge = false;
    if SAMPLES > 1u {
        let normal = textureLoad(gbuffer_normal, coord, 0u).xyz;
        let surface = textureLoad(gbuffer_surface, coord, 0u).r;
        let background = surface <= 0.0;
        for (var s = 1u; s < SAMPLES; s++) {
            let other_normal = textureLoad(gbuffer_normal, coord, s).xyz;
            let other_surface = textureLoad(gbuffer_surface, coord, s).r;
            let other_background = other_surface <= 0.0;
            let bent = dot(normal, other_normal) < EDGE_COS_NORMAL;
            let apart = abs(surface - other_surface) > EDGE_DEPTH_FRACTION * max(abs(surface), abs(other_surface));
            edge = edge || background != other_background || (!background && (bent || apart));
        }
    }
    return edge;
}
