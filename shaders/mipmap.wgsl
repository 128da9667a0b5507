// mipmap.wgsl — one level of a texture's mip chain from the level above it: a fullscreen
// triangle (fullscreen.wgsl) whose every pixel is one bilinear tap at the shared corner of the
// 2x2 source texels under it, their average. Sampling an sRGB texture decodes and writing an sRGB target
// encodes, so the average is taken in linear space, as filtering must be.

@group(0) @binding(0) var source: texture_2d<f32>;
@group(0) @binding(1) var source_sampler: sampler;

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    return textureSampleLevel(source, source_sampler, in.uv, 0.0);
}
