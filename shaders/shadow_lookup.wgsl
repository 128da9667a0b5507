// shadow_lookup.wgsl — the one shadow lookup: how much of a light passes the shadow casters to
// a surface, read from the light's views in the shadow atlas (view.wgsl), and the light's
// contribution with it, which every lighting variant and the transparent pass add up.

// How far the lookup moves the point off its surface, in texels of its view (normal offset):
// far enough that a surface does not shadow itself where its depth texels slope past it.
const SHADOW_NORMAL_OFFSET: f32 = 1.5;

// Light `index`'s shadow word (view.wgsl's light_shadows).
fn shadow_word(index: u32) -> u32 {
    return textureLoad(light_shadows, vec2<u32>(index % SHADOW_WORDS_ROW, index / SHADOW_WORDS_ROW), 0).x;
}

// Which of a light's `count` views (from `first`) holds point `p` at view distance `distance`:
// the cube face of the direction from the light (six views), the first cascade that reaches
// the distance (a directional light), or the single spot view. `count` when none does.
fn shadow_view_of(light: GpuLight, first: u32, count: u32, p: vec3<f32>) -> u32 {
    if light.kind == LIGHT_DIRECTIONAL {
        let distance = -(frame.view * vec4<f32>(p, 1.0)).z;
        for (var c = 0u; c < count; c++) {
            if distance <= shadow_views[first + c].split_far {
                return c;
            }
        }
        return count;
    }
    if count == 1u {
        return 0u;
    }
    // The major axis of the direction picks the face: +x, -x, +y, -y, +z, -z.
    let d = p - light.position;
    let a = abs(d);
    if a.x >= a.y && a.x >= a.z {
        return select(1u, 0u, d.x >= 0.0);
    }
    if a.y >= a.z {
        return select(3u, 2u, d.y >= 0.0);
    }
    return select(5u, 4u, d.z >= 0.0);
}

// The share (0 to 1) of light `index` that reaches surface `s` past the casters: 1 for a light
// without shadow views. Percentage-closer filtering over a 3x3 grid of taps one texel apart,
// each tap a bilinear 2x2 comparison (the sampler's): a 4x4-texel tent. The taps stay inside
// the view's tile, so a neighbouring tile never leaks in.
fn shadow_visibility(index: u32, light: GpuLight, s: Surface) -> f32 {
    let word = shadow_word(index);
    if word == SHADOW_NONE {
        return 1.0;
    }
    let first = word & 0xffffffu;
    let count = word >> 24u;
    let k = shadow_view_of(light, first, count, s.position);
    if k >= count {
        return 1.0;
    }
    let view = shadow_views[first + k];
    let w = (view.view_proj * vec4<f32>(s.position, 1.0)).w;
    let offset = s.normal * (SHADOW_NORMAL_OFFSET * view.texel_size * max(w, 0.0));
    let clip = view.view_proj * vec4<f32>(s.position + offset, 1.0);
    // Behind the view, or nearer the light than its near plane: nothing lies in front.
    if clip.w <= 0.0 || clip.z < 0.0 {
        return 1.0;
    }
    let ndc = clip.xyz / clip.w;
    let uv = view.rect.xy + (ndc.xy * vec2<f32>(0.5, -0.5) + 0.5) * view.rect.zw;
    let texel = 1.0 / f32(textureDimensions(shadow_atlas).x);
    let lo = view.rect.xy + vec2<f32>(texel);
    let hi = view.rect.xy + view.rect.zw - vec2<f32>(texel);
    let depth = min(ndc.z, 1.0);
    var lit = 0.0;
    for (var y = -1; y <= 1; y++) {
        for (var x = -1; x <= 1; x++) {
            let at = clamp(uv + vec2<f32>(f32(x), f32(y)) * texel, lo, hi);
            lit += textureSampleCompareLevel(shadow_atlas, shadow_sampler, at, depth);
        }
    }
    return lit / 9.0;
}

// Light `index`'s contribution to `s` (lighting_equations.wgsl) past the shadow casters: zero
// wherever the light cannot reach, as culling needs, and looked up only where it adds light in
// a frame with shadow views. The loader's SHADOWS switch is false in the lighting pass's
// variant for frames without shadow views, which then carries no lookup at all: inlined into
// the light loops, its texture sampling would cost the loops even where it never runs.
fn shadowed_contribution(index: u32, s: Surface, specular_tint: bool) -> vec3<f32> {
    let light = lights[index];
    let c = light_contribution(light, s, specular_tint);
    if !SHADOWS || frame.shadow_views == 0u || all(c == vec3<f32>(0.0)) {
        return c;
    }
    return c * shadow_visibility(index, light, s);
}
