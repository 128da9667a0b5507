// gbuffer.wgsl — rasterises every instance into world position, normal + specular intensity,
// and colour + shininess (the inputs of the lighting pass).

struct InstanceData {
    model: mat4x4<f32>,
    // Inverse transpose of the model matrix, for normals under non-uniform scale.
    normal_matrix: mat4x4<f32>,
    material: u32,
    // 1 when the transform mirrors (negative determinant): the winding of front faces flips.
    mirrored: u32,
    _pad0: u32,
    _pad1: u32,
}

struct MaterialData {
    base_color: vec3<f32>,
    shininess: f32,
    specular: f32,
    double_sided: u32,
    _pad0: u32,
    _pad1: u32,
    // The base-colour texture's UV transform (KHR_texture_transform): uv' = (row0.xyz .
    // (u, v, 1), row1.xyz . (u, v, 1)).
    uv_row0: vec4<f32>,
    uv_row1: vec4<f32>,
}

@group(1) @binding(0) var<storage, read> instances: array<InstanceData>;
@group(1) @binding(1) var<storage, read> materials: array<MaterialData>;
@group(2) @binding(0) var base_color_texture: texture_2d<f32>;
@group(2) @binding(1) var base_color_sampler: sampler;

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) @interpolate(flat) instance: u32,
}

@vertex
fn vs_main(v: VertexInput, @builtin(instance_index) instance: u32) -> VertexOutput {
    let data = instances[instance];
    let world = data.model * vec4<f32>(v.position, 1.0);
    var out: VertexOutput;
    out.clip = frame.view_proj * world;
    out.world = world.xyz;
    out.normal = (data.normal_matrix * vec4<f32>(v.normal, 0.0)).xyz;
    // Affine, so transforming at the vertices is exact after interpolation.
    let material = materials[data.material];
    let uv = vec3<f32>(v.uv, 1.0);
    out.uv = vec2<f32>(dot(material.uv_row0.xyz, uv), dot(material.uv_row1.xyz, uv));
    out.instance = instance;
    return out;
}

struct GBufferOutput {
    // w = 1 marks geometry; the clear value w = 0 marks background.
    @location(0) position: vec4<f32>,
    @location(1) normal_specular: vec4<f32>,
    @location(2) albedo_shininess: vec4<f32>,
}

@fragment
fn fs_main(in: VertexOutput, @builtin(front_facing) front_facing: bool) -> GBufferOutput {
    // Derivatives and implicit-LOD sampling first, while control flow is still uniform.
    let face_normal = cross(dpdx(in.world), dpdy(in.world));
    let texel = textureSample(base_color_texture, base_color_sampler, in.uv);
    let data = instances[in.instance];
    let material = materials[data.material];
    // One pipeline draws single- and double-sided materials: back faces of single-sided ones
    // are dropped here, and double-sided back faces shade with the normal turned to the viewer.
    let front = front_facing != (data.mirrored != 0u);
    if !front && material.double_sided == 0u {
        discard;
    }
    var normal = in.normal;
    if dot(normal, normal) < 1e-12 {
        // Opposing vertex normals can cancel; fall back to the face normal, turned to the eye.
        normal = face_normal * sign(dot(face_normal, frame.camera_position - in.world));
    } else if !front {
        normal = -normal;
    }
    var out: GBufferOutput;
    out.position = vec4<f32>(in.world, 1.0);
    out.normal_specular = vec4<f32>(normalize(normal), material.specular);
    out.albedo_shininess = vec4<f32>(material.base_color * texel.rgb, material.shininess);
    return out;
}
