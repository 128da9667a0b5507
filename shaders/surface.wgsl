// surface.wgsl — what the G-buffer and transparent passes share (after scene_records.wgsl):
// the vertex stage, and a material evaluated at a fragment (its colour, alpha and perturbed
// normal, turned to the viewer on a double-sided back face).

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) tangent: vec4<f32>,
    @location(4) color: vec4<f32>,
    @location(5) normal_uv: vec2<f32>,
    @location(6) @interpolate(flat) instance: u32,
    // The world position at the centroid of the samples the fragment covers, inside the
    // triangle: what the transparent pass shades (at four samples the pixel centre can lie
    // outside it, where extrapolation can leave the pixel's froxel).
    @location(7) @interpolate(perspective, centroid) world_centroid: vec3<f32>,
    // The mesh's UV, for the maps whose transforms apply per fragment (metallic-roughness,
    // occlusion, emission: an affine map of an interpolated UV is the interpolated map).
    @location(8) mesh_uv: vec2<f32>,
}

@vertex
fn vs_main(v: VertexInput, @builtin(instance_index) instance: u32) -> VertexOutput {
    let data = instances[instance];
    let world = data.model * vec4<f32>(v.position, 1.0);
    var out: VertexOutput;
    out.clip = frame.view_proj * world;
    out.world = world.xyz;
    out.world_centroid = world.xyz;
    out.normal = (data.normal_matrix * vec4<f32>(v.normal, 0.0)).xyz;
    // Tangents are surface directions: they transform with the model matrix itself.
    let handedness = select(1.0, -1.0, data.mirrored != 0u);
    out.tangent = vec4<f32>((data.model * vec4<f32>(v.tangent.xyz, 0.0)).xyz, v.tangent.w * handedness);
    out.color = v.color;
    // Affine, so transforming at the vertices is exact after interpolation.
    let material = &materials[data.material];
    out.uv = transform_uv(material.uv_row0, material.uv_row1, v.uv);
    out.normal_uv = transform_uv(material.normal_uv_row0, material.normal_uv_row1, v.uv);
    out.mesh_uv = v.uv;
    out.instance = instance;
    return out;
}

// A material at a fragment. `visible` is false for a back face of a single-sided material.
struct MaterialSample {
    // Unit; a double-sided back face's is the front's turned round.
    normal: vec3<f32>,
    albedo: vec3<f32>,
    // The factor's alpha times the texture's, as sampled at its mip level, times the vertex's.
    alpha: f32,
    shininess: f32,
    specular: f32,
    // Metallic-roughness (roughness at MIN_ROUGHNESS at least), the ambient occlusion and the
    // emitted radiance.
    metallic: f32,
    roughness: f32,
    occlusion: f32,
    emissive: vec3<f32>,
    visible: bool,
}

// Below this perceptual roughness the GGX lobe is narrower than the G-buffer's half-float
// normal resolves (Filament's bound; scene::MIN_ROUGHNESS).
const MIN_ROUGHNESS: f32 = 0.045;

// Called first in a fragment shader: its derivatives and implicit-LOD samples need uniform
// control flow.
fn sample_material(in: VertexOutput, front_facing: bool) -> MaterialSample {
    let face_normal = cross(dpdx(in.world), dpdy(in.world));
    let texel = textureSample(base_color_texture, base_color_sampler, in.uv);
    let normal_texel = textureSample(normal_texture, normal_sampler, in.normal_uv);
    // Pointers, not copies: a fragment reads only the fields it uses.
    let data = &instances[in.instance];
    let material = &materials[data.material];
    // The maps a material has, sampled with the UV's derivatives taken here, in uniform
    // control flow: a branch on the material is not uniform to WGSL's analysis, and explicit
    // gradients need no uniformity, so a map the material lacks costs nothing.
    let uv = in.mesh_uv;
    let uv_dx = dpdx(uv);
    let uv_dy = dpdy(uv);
    var metallic_roughness = vec4<f32>(1.0);
    if (material.maps & MAP_METALLIC_ROUGHNESS) != 0u {
        metallic_roughness = sample_map(metallic_roughness_texture, metallic_roughness_sampler,
            material.metallic_roughness_uv_row0, material.metallic_roughness_uv_row1, uv, uv_dx, uv_dy);
    }
    var occlusion = 1.0;
    if (material.maps & MAP_OCCLUSION) != 0u {
        occlusion = sample_map(occlusion_texture, occlusion_sampler,
            material.occlusion_uv_row0, material.occlusion_uv_row1, uv, uv_dx, uv_dy).r;
    }
    var emissive = vec3<f32>(1.0);
    if (material.maps & MAP_EMISSIVE) != 0u {
        emissive = sample_map(emissive_texture, emissive_sampler,
            material.emissive_uv_row0, material.emissive_uv_row1, uv, uv_dx, uv_dy).rgb;
    }
    var out: MaterialSample;
    out.alpha = material.base_alpha * texel.a * in.color.a;
    // One pipeline draws single- and double-sided materials: back faces of single-sided ones
    // are not drawn, and double-sided back faces shade with the normal turned to the viewer.
    let front = front_facing != (data.mirrored != 0u);
    out.visible = front || material.double_sided != 0u;
    var normal = in.normal;
    if dot(normal, normal) < 1e-12 {
        // Opposing vertex normals can cancel; fall back to the face normal, turned to the eye.
        normal = face_normal * sign(dot(face_normal, frame.camera_position - in.world));
    } else {
        if material.has_normal_map != 0u {
            normal = perturbed(normalize(normal), in.tangent, normal_texel.xyz, material.normal_scale);
        }
        // A back face is the front face turned round, its normal map included.
        if !front {
            normal = -normal;
        }
    }
    out.normal = normalize(normal);
    out.albedo = material.base_color * texel.rgb * in.color.rgb;
    out.shininess = material.shininess;
    out.specular = material.specular;
    out.metallic = saturate(material.metallic * metallic_roughness.b);
    out.roughness = clamp(material.roughness * metallic_roughness.g, MIN_ROUGHNESS, 1.0);
    out.occlusion = 1.0 + material.occlusion_strength * (occlusion - 1.0);
    out.emissive = material.emissive * emissive;
    return out;
}

// A map at `uv` through its UV transform (rows `row0`, `row1`), with the UV's screen
// derivatives carried through the transform's linear part.
fn sample_map(map: texture_2d<f32>, map_sampler: sampler, row0: vec4<f32>, row1: vec4<f32>,
    uv: vec2<f32>, uv_dx: vec2<f32>, uv_dy: vec2<f32>) -> vec4<f32> {
    let linear = mat2x2<f32>(vec2<f32>(row0.x, row1.x), vec2<f32>(row0.y, row1.y));
    return textureSampleGrad(map, map_sampler, transform_uv(row0, row1, uv), linear * uv_dx,
        linear * uv_dy);
}

// The normal map's normal in the tangent basis (T, B = cross(N, T) * w, N), the tangent made
// orthogonal to the interpolated normal first. A degenerate tangent leaves the normal as it is.
fn perturbed(n: vec3<f32>, tangent: vec4<f32>, map: vec3<f32>, scale: f32) -> vec3<f32> {
    let along = tangent.xyz - n * dot(n, tangent.xyz);
    if dot(along, along) < 1e-12 {
        return n;
    }
    let t = normalize(along);
    let b = cross(n, t) * tangent.w;
    let m = map * 2.0 - 1.0;
    return normalize(t * (m.x * scale) + b * (m.y * scale) + n * m.z);
}
