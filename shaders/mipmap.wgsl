// mipmap.wgsl — one level of a texture's mip chain from the level above it: a fullscreen
// triangle whose every pixel is one bilinear tap at the shared corner of the 2x2 source texels
// under it, their average. Sampling an sRGB texture decodes and writing an sRGB target
// encodes, so the average is taken in linear space, as filtering must be.

@group(0) @binding(0) var source: texture_2d<f32>;
@group(0) @binding(1) var source_sampler: sampler;

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) vertex: u32) -> VertexOutput {
    // (0,0), (2,0), (0,2) in uv: one triangle covering the target; uv's y runs down.
    let uv = vec2<f32>(f32((vertex << 1u) & 2u), f32(vertex & 2u));
    var out: VertexOutput;
    out.clip = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    return textureSampleLevel(source, source_sampler, in.uv, 0.0);
}
