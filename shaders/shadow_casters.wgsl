// shadow_casters.wgsl — the shadow pass: draws one shadow view's casters into its atlas tile,
// depth only, after scene_records.wgsl (groups 1 and 2). Group 0 is the view's matrix at a
// dynamic offset (not the view group, which samples the atlas this pass writes). Opaque
// casters need no fragment stage; alpha-masked ones drop their cut-out fragments as the
// G-buffer does. The tile is cleared first by fullscreen.wgsl's triangle.

struct CasterView {
    view_proj: mat4x4<f32>,
}

@group(0) @binding(0) var<uniform> caster_view: CasterView;

struct CasterOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) alpha: f32,
    @location(2) @interpolate(flat) instance: u32,
}

@vertex
fn vs_caster(v: VertexInput, @builtin(instance_index) instance: u32) -> CasterOutput {
    let data = instances[instance];
    let material = &materials[data.material];
    var out: CasterOutput;
    out.clip = caster_view.view_proj * (data.model * vec4<f32>(v.position, 1.0));
    out.uv = transform_uv(material.uv_row0, material.uv_row1, v.uv);
    out.alpha = v.color.a;
    out.instance = instance;
    return out;
}

@fragment
fn fs_cutout(in: CasterOutput) {
    let material = &materials[instances[in.instance].material];
    let texel = textureSample(base_color_texture, base_color_sampler, in.uv);
    if material.base_alpha * texel.a * in.alpha < material.alpha_cutoff {
        discard;
    }
}
