// gbuffer_readback.wgsl — copies every sample of the G-buffer into a buffer, with the world
// position rebuilt from depth exactly as the lighting pass rebuilds an edge sample's: how tests
// and the CPU reference read the G-buffer (multisampled textures cannot be copied to a buffer).
//
// One band of rows a dispatch (`band`: its first row and its rows), so that no binding
// outgrows the device's storage limit. Per sample, five vec4s: world position and 1 (0 for
// background), normal and specular intensity, albedo and shininess (the metallic-roughness
// model's metalness and roughness there), the surface depth, emission and occlusion.
// Sample-major within the band: sample s of pixel (x, first + y) is record
// (s * rows + y) * width + x.

@group(2) @binding(0) var<storage, read_write> samples_out: array<vec4<f32>>;
@group(2) @binding(1) var<uniform> band: vec4<u32>;

@compute @workgroup_size(READBACK_GROUP_SIZE, READBACK_GROUP_SIZE, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(gbuffer_normal);
    let rows = band.y;
    if id.x >= size.x || id.y >= rows {
        return;
    }
    let coord = vec2<u32>(id.x, band.x + id.y);
    for (var s = 0u; s < SAMPLES; s++) {
        let point = load_gbuffer_point(coord, s);
        let record = READBACK_VEC4S_PER_SAMPLE * ((s * rows + id.y) * size.x + id.x);
        samples_out[record] = vec4<f32>(point.world, f32(point.valid));
        samples_out[record + 1u] = textureLoad(gbuffer_normal, coord, s);
        samples_out[record + 2u] = textureLoad(gbuffer_albedo, coord, s);
        samples_out[record + 3u] = vec4<f32>(textureLoad(gbuffer_surface, coord, s).r, 0.0, 0.0, 0.0);
        samples_out[record + 4u] = textureLoad(gbuffer_emission, coord, s);
    }
}
