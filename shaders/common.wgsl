// common.wgsl — what every pass shares after the view group (view.wgsl): the culling margin
// and the tests built on it, the order keys that bound floats with atomics, and the heatmap's
// colours. The numbers shared with Rust (LIGHT_*, TONEMAP_*, VIEW_*, CELL_SIZE,
// LIGHTS_PER_ROUND, ...) are not written here: the loader (src/render/shaders.rs) emits them
// from src/render/constants.rs ahead of this file.

// A light's range sphere as culling tests see it: widened by a rounding margin that covers the
// differences between culling and shading arithmetic (the view transform, division
// precision), so that culling never changes the image. Light binning and the lighting pass
// both cull with it.
struct CullSphere {
    radius: f32,
    // The margin alone, for tests that widen other extents by it.
    margin: f32,
}

// The margin is relative, scaled by L1 norms (which bound the L2 norms without a square
// root); `eye_l1` is the L1 norm of the camera position.
fn cull_sphere(center: vec3<f32>, range: f32, eye_l1: f32) -> CullSphere {
    let margin = (dot(abs(center), vec3<f32>(1.0)) + eye_l1 + range) * 1e-5;
    return CullSphere(range * 1.0001 + margin, margin);
}

// Whether light `i` may reach a point of the world-space box lo..hi: false only where it adds
// exactly zero there (its cull sphere misses the box). Directional lights reach everywhere.
// Reads 16 of the light's 64 bytes (and its kind), not the whole record.
fn light_may_reach_box(i: u32, lo: vec3<f32>, hi: vec3<f32>, eye_l1: f32) -> bool {
    let center = lights[i].position;
    let radius = cull_sphere(center, lights[i].range, eye_l1).radius;
    return lights[i].kind == LIGHT_DIRECTIONAL || sphere_hits_box(center, radius, lo, hi);
}

// Maps a float to a u32 whose unsigned order is the float's order (negatives included), so
// workgroup atomicMin/atomicMax can bound signed coordinates.
fn order_key(f: f32) -> u32 {
    let bits = bitcast<u32>(f);
    return select(bits | 0x80000000u, ~bits, (bits & 0x80000000u) != 0u);
}

fn from_order_key(key: u32) -> f32 {
    return bitcast<f32>(select(~key, key & 0x7fffffffu, (key & 0x80000000u) != 0u));
}

fn camera_l1() -> f32 {
    return dot(abs(frame.camera_position), vec3<f32>(1.0));
}

// Whether the world box lo..hi lies wholly outside the cone of `light`, a spot (false for any
// other kind): the test of the sphere round the box, widened by the light's cull margin
// (cull_sphere's, which the caller has already).
fn spot_misses_box(light: GpuLight, margin: f32, lo: vec3<f32>, hi: vec3<f32>) -> bool {
    let center = 0.5 * (lo + hi);
    let extent = 0.5 * length(hi - lo);
    return light.kind == LIGHT_SPOT && sphere_outside_cone(center, extent * 1.0001 + margin, light);
}

// Whether a sphere meets an axis-aligned box.
fn sphere_hits_box(center: vec3<f32>, radius: f32, lo: vec3<f32>, hi: vec3<f32>) -> bool {
    let outside = max(max(lo - center, center - hi), vec3<f32>(0.0));
    return dot(outside, outside) <= radius * radius;
}

// Wronski, "Cull that cone!": true when the sphere lies wholly outside the cone (half-angle
// <= 90 degrees) or beyond its range.
fn sphere_outside_cone(center: vec3<f32>, radius: f32, light: GpuLight) -> bool {
    let v = center - light.position;
    let along = dot(v, light.direction);
    let across = sqrt(max(dot(v, v) - along * along, 0.0));
    let distance_to_cone = light.cos_outer * across - along * light.sin_outer;
    return distance_to_cone > radius || along > radius + light.range || along < -radius;
}

// The binning masks (view.wgsl): the mask words one summary bit's lights take...
const ROUND_WORDS: u32 = LIGHTS_PER_ROUND / 32u;

// ...and the first word (its summary words, then its mask words) of coarse tile `coarse`.
fn coarse_tile_base(coarse: vec2<u32>) -> u32 {
    return (coarse.y * frame.coarse_tiles_x + coarse.x) * (frame.summary_words + frame.mask_words);
}

// The bits of mask word `word` (items word * 32 ..) whose items come before item `end`.
fn bits_below(word: u32, end: u32) -> u32 {
    let base = word * 32u;
    let partial = (1u << ((end - base) & 31u)) - 1u;
    return select(select(partial, 0u, end <= base), 0xffffffffu, end >= base + 32u);
}

// The heatmap's colour scale (HEAT_STOPS, emitted by the loader): dark blue, blue, green,
// yellow, red from 0 to 1; white above the scale.
fn heat(t: f32) -> vec3<f32> {
    if t > 1.0 {
        return vec3<f32>(1.0);
    }
    let stops = HEAT_STOPS;
    let x = saturate(t) * 4.0;
    let i = min(u32(x), 3u);
    return mix(stops[i], stops[i + 1u], x - f32(i));
}
