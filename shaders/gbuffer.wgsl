// gbuffer.wgsl — rasterises every opaque and alpha-masked instance into depth, normal +
// specular intensity (or metalness), colour + shininess (or roughness), the surface's view
// depth at the pixel centre and emission + occlusion (the inputs of the lighting pass, which
// rebuilds world positions from the depth). The
// normal is the perturbed one where a material has a normal map (surface.wgsl); alpha-masked
// materials drop their cut-out fragments; blended ones are the transparent pass's. With
// multisampling the shader runs once a pixel and its outputs go to every sample it covers.

struct GBufferOutput {
    @location(0) normal_specular: vec4<f32>,
    @location(1) albedo_shininess: vec4<f32>,
    // The view depth of this triangle's plane at the pixel centre (interpolation without
    // `centroid` is at the centre, inside the triangle or not): one value for all the samples
    // it covers, which is how the lighting pass tells edges (gbuffer_samples.wgsl).
    @location(2) surface: f32,
    @location(3) emission_occlusion: vec4<f32>,
}

@fragment
fn fs_main(in: VertexOutput, @builtin(front_facing) front_facing: bool) -> GBufferOutput {
    let m = sample_material(in, front_facing);
    // Cut-outs (opaque materials have a cutoff of -1).
    if m.alpha < materials[instances[in.instance].material].alpha_cutoff || !m.visible {
        discard;
    }
    var out: GBufferOutput;
    out.surface = -(frame.view * vec4<f32>(in.world, 1.0)).z;
    // Each model's two material numbers share the normal's w and the albedo's alpha.
    if frame.brdf == BRDF_PBR {
        out.normal_specular = vec4<f32>(m.normal, m.metallic);
        out.albedo_shininess = vec4<f32>(m.albedo, m.roughness);
    } else {
        out.normal_specular = vec4<f32>(m.normal, m.specular);
        out.albedo_shininess = vec4<f32>(m.albedo, m.shininess);
    }
    out.emission_occlusion = vec4<f32>(m.emissive, m.occlusion);
    return out;
}
