// scene_records.wgsl — what every pass that draws the scene's meshes shares (the G-buffer,
// transparent and shadow passes): the instance and material records (group 1), a material's
// textures (group 2), the vertex layout and the UV transform.

struct InstanceData {
    model: mat4x4<f32>,
    // Inverse transpose of the model matrix, for normals under non-uniform scale.
    normal_matrix: mat4x4<f32>,
    material: u32,
    // 1 when the transform mirrors (negative determinant): the winding of front faces flips,
    // and so does the handedness of the tangent basis.
    mirrored: u32,
    _pad0: u32,
    _pad1: u32,
}

struct MaterialData {
    base_color: vec3<f32>,
    shininess: f32,
    specular: f32,
    double_sided: u32,
    // Fragments whose alpha is below this are dropped (-1 for opaque materials).
    alpha_cutoff: f32,
    // glTF normalTexture.scale: multiplies the map's X and Y.
    normal_scale: f32,
    // The textures' UV transforms (KHR_texture_transform): uv' = (row0.xyz . (u, v, 1),
    // row1.xyz . (u, v, 1)), for the base colour and the normal map.
    uv_row0: vec4<f32>,
    uv_row1: vec4<f32>,
    normal_uv_row0: vec4<f32>,
    normal_uv_row1: vec4<f32>,
    base_alpha: f32,
    has_normal_map: u32,
    // glTF's metallic and perceptual roughness factors (the metallic-roughness map's B and G
    // multiply them).
    metallic: f32,
    roughness: f32,
    // Emitted radiance (the emissive map multiplies it), added after lighting.
    emissive: vec3<f32>,
    // occlusion = 1 + strength * (R - 1) of the occlusion map.
    occlusion_strength: f32,
    // The UV transforms of the metallic-roughness, occlusion and emissive maps (read with the
    // base colour's UV set).
    metallic_roughness_uv_row0: vec4<f32>,
    metallic_roughness_uv_row1: vec4<f32>,
    occlusion_uv_row0: vec4<f32>,
    occlusion_uv_row1: vec4<f32>,
    emissive_uv_row0: vec4<f32>,
    emissive_uv_row1: vec4<f32>,
    // Which of those three maps the material has (MAP_* bits); the others are not sampled.
    maps: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

const MAP_METALLIC_ROUGHNESS: u32 = 1u;
const MAP_OCCLUSION: u32 = 2u;
const MAP_EMISSIVE: u32 = 4u;

@group(1) @binding(0) var<storage, read> instances: array<InstanceData>;
@group(1) @binding(1) var<storage, read> materials: array<MaterialData>;
@group(2) @binding(0) var base_color_texture: texture_2d<f32>;
@group(2) @binding(1) var base_color_sampler: sampler;
@group(2) @binding(2) var normal_texture: texture_2d<f32>;
@group(2) @binding(3) var normal_sampler: sampler;
@group(2) @binding(4) var metallic_roughness_texture: texture_2d<f32>;
@group(2) @binding(5) var metallic_roughness_sampler: sampler;
@group(2) @binding(6) var occlusion_texture: texture_2d<f32>;
@group(2) @binding(7) var occlusion_sampler: sampler;
@group(2) @binding(8) var emissive_texture: texture_2d<f32>;
@group(2) @binding(9) var emissive_sampler: sampler;

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    // xyz the tangent, w the bitangent's sign (glTF TANGENT).
    @location(3) tangent: vec4<f32>,
    // Linear RGBA, multiplying the material's colour and alpha.
    @location(4) color: vec4<f32>,
}

fn transform_uv(row0: vec4<f32>, row1: vec4<f32>, uv: vec2<f32>) -> vec2<f32> {
    let p = vec3<f32>(uv, 1.0);
    return vec2<f32>(dot(row0.xyz, p), dot(row1.xyz, p));
}
