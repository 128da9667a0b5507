// transparent.wgsl — the transparent pass: alpha-blended (BLEND) surfaces drawn over the lit
// opaque image, back to front, each fragment shaded with the lights of its froxel
// (froxel_lights.wgsl) by the lighting pass's own equations, and blended premultiplied
// "over": colour * alpha + behind * (1 - alpha). Depth is tested against the opaque surfaces'
// and never written, so the panes of glass hide nothing but what the blending dims.
//
// The loader prefixes CULL (false gives the brute-force reference: every fragment visits
// every light in index order, the order a froxel list keeps, so the sums are the same bit for
// bit). At four samples the surfaces go into a multisampled layer cleared to transparent,
// resolved to one sample a pixel, and `fs_composite` blends that over the HDR image.

// The composite's input: the resolved layer, premultiplied.
@group(1) @binding(3) var glass_layer: texture_2d<f32>;

@fragment
fn fs_main(in: VertexOutput, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    let m = sample_material(in, front_facing);
    if !m.visible {
        discard;
    }
    let alpha = saturate(m.alpha);
    let p = in.world_centroid;
    let s = Surface(p, m.normal, normalize(frame.camera_position - p), m.albedo, m.shininess,
        m.specular, m.roughness, m.metallic, m.occlusion, m.emissive);
    let specular_tint = frame.specular_tint != 0u;
    var sum = ListedLights(vec3<f32>(0.0), frame.light_count);
    if CULL {
        let distance = -(frame.view * vec4<f32>(p, 1.0)).z;
        sum = froxel_lights(froxel_of(vec2<u32>(in.clip.xy), distance), s, specular_tint);
    } else {
        sum.total = add_lights(0u, frame.light_count, s, specular_tint);
    }
    if frame.debug_view == VIEW_FROXELS {
        // The lights this fragment visits, opaque, on the heatmap's scale.
        return vec4<f32>(heat(f32(sum.listed) / f32(max(frame.heatmap_max, 1u))), 1.0);
    }
    let color = ambient_term(frame.ambient, s) + sum.total + s.emissive;
    return vec4<f32>(color * alpha, alpha);
}

// Four samples: the resolved layer, blended over the HDR image by the pipeline.
@fragment
fn fs_composite(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(glass_layer, vec2<u32>(position.xy), 0);
}
