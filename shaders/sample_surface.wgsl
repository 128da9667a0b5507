// sample_surface.wgsl — sample s of the G-buffer as the lighting equations' surface (after
// gbuffer_samples.wgsl and lighting_equations.wgsl): what the lighting pass shades and the
// shadow debug view looks up.

fn sample_surface(coord: vec2<u32>, s: u32, point: GBufferPoint) -> Surface {
    let normal = textureLoad(gbuffer_normal, coord, s);
    let albedo = textureLoad(gbuffer_albedo, coord, s);
    let emission = textureLoad(gbuffer_emission, coord, s);
    let p = point.world;
    // The material channels hold the frame's model's two numbers (gbuffer.wgsl).
    return Surface(p, normalize(normal.xyz), normalize(frame.camera_position - p), albedo.rgb,
        albedo.a, normal.w, albedo.a, normal.w, emission.a, emission.rgb);
}
