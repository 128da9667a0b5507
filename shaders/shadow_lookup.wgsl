// shadow_lookup.wgsl — the one shadow lookup: how much of a light passes the shadow casters to
// a surface, read from the light's views in the shadow atlas (view.wgsl), and the light's
// contribution with it, which every lighting variant and the transparent pass add up.
//
// The lighting order: the renderer binds the lights with those that have shadow views this
// frame last, lights[frame.first_shadowed ..], each part in the scene's order. Every variant
// sums a point's lights in this order, the first part with `light_contribution` alone and the
// rest with `shadowed_contribution`, each in loops of its own, so the lookup never sits in a
// loop over lights that cast none: lavapipe runs both sides of every `if` under a lane mask,
// so a lookup behind an `if` costs every light it is compiled against. The loader's SHADOWS
// switch is false in the lighting pass's variant for frames without shadow views, which then
// carries no lookup at all (first_shadowed is the light count there).

// How far the lookup moves the point off its surface, in texels of its view (normal offset):
// far enough that a surface does not shadow itself where its depth texels slope past it.
const SHADOW_NORMAL_OFFSET: f32 = 1.5;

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

// The share (0 to 1) of `light` that reaches surface `s` past the casters: 1 for a light
// without shadow views. Percentage-closer filtering with the kernel of a 3x3 grid of bilinear
// taps one texel apart: the 4x4 texels around the point, columns weighted 1 - f, 1, 1, f
// (f the point's place between texel centres) and rows likewise, over 9. It is read as four
// gathers of 2x2 comparisons (16 texels, where nine bilinear taps read 36), weighted in f32 on
// every device (a sampler's bilinear weights have 8 bits on many GPUs). The quads stay inside
// the view's tile, so a neighbouring tile never leaks in.
fn shadow_visibility(light: GpuLight, s: Surface) -> f32 {
    let word = light.shadow;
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
    let side = f32(textureDimensions(shadow_atlas).x);
    // The point in the atlas's texels, less half a texel: texel i's centre is at i.
    let t = (view.rect.xy + (ndc.xy * vec2<f32>(0.5, -0.5) + 0.5) * view.rect.zw) * side - 0.5;
    let base = floor(t);
    let f = t - base;
    // A quad's corner between its texel columns (and rows): base for base - 1 and base, base + 2
    // for base + 1 and base + 2; kept a texel inside the tile's edges.
    let lo = view.rect.xy * side + 1.0;
    let hi = (view.rect.xy + view.rect.zw) * side - 1.0;
    let depth = min(ndc.z, 1.0);
    var lit = 0.0;
    for (var q = 0u; q < 4u; q++) {
        let upper = vec2<bool>((q & 1u) != 0u, q >= 2u);
        let corner = clamp(base + select(vec2<f32>(0.0), vec2<f32>(2.0), upper), lo, hi);
        // x: (low column, high row), y: (high, high), z: (high, low), w: (low, low).
        let g = textureGatherCompare(shadow_atlas, shadow_sampler, corner / side, depth);
        let low = select(1.0 - f, vec2<f32>(1.0), upper);
        let high = select(vec2<f32>(1.0), f, upper);
        lit += dot(g, vec4<f32>(low.x * high.y, high.x * high.y, high.x * low.y, low.x * low.y));
    }
    return lit / 9.0;
}

// Where lights first .. end (lighting order) reach the shadow-casting ones: `end` without
// SHADOWS, where every light shades without a lookup.
fn shadow_split(first: u32, end: u32) -> u32 {
    return select(end, clamp(frame.first_shadowed, first, end), SHADOWS);
}

// Light `index`'s contribution to `s` (lighting_equations.wgsl) past the shadow casters: zero
// wherever the light cannot reach, as culling needs, and looked up only where it adds light.
fn shadowed_contribution(index: u32, s: Surface, specular_tint: bool) -> vec3<f32> {
    let light = lights[index];
    let c = light_contribution(light, s, specular_tint);
    if all(c == vec3<f32>(0.0)) {
        return c;
    }
    return c * shadow_visibility(light, s);
}

// The sum of lights first .. end (in the lighting order) at `s`, in order: every light of a
// brute-force sum.
fn add_lights(first: u32, end: u32, s: Surface, specular_tint: bool) -> vec3<f32> {
    let split = shadow_split(first, end);
    var total = vec3<f32>(0.0);
    for (var i = first; i < split; i++) {
        total += light_contribution(lights[i], s, specular_tint);
    }
    if SHADOWS {
        for (var i = split; i < end; i++) {
            total += shadowed_contribution(i, s, specular_tint);
        }
    }
    return total;
}
