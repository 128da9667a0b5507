// binning.wgsl — light binning, once a frame before the lighting pass: each light sets its bit
// in the bitmask of every coarse screen tile its range can reach, so that a lighting tile tests
// only the lights of its coarse tile.
//
// Light-major: one invocation a light. A light covers a rectangle of coarse tiles, the
// projection of a sphere that holds all it can light (its range sphere; for a spot, a smaller
// sphere round its cone), so its bits are set with atomicOr and the order in which lights
// arrive changes nothing: the masks are the same every run. Besides its mask words, a coarse
// tile has summary words, a bit per LIGHTS_PER_ROUND lights set when any of them is binned
// here, so the lighting pass skips runs of lights that reach nowhere near it.
//
// Conservative by construction: a light may miss a coarse tile only if its sphere, cut by
// the near plane, projects wholly outside it. The rectangle grows by a pixel and the sphere
// by a rounding margin; a light too large or too far to project safely in f32 covers every
// coarse tile.

// Beyond this (view-space coordinate plus radius) squares could overflow f32: bin everywhere.
const SAFE_EXTENT: f32 = 1e18;

// The masks this pass writes (the view group's `coarse_masks` is a placeholder here).
@group(1) @binding(0) var<storage, read_write> masks_out: array<atomic<u32>>;

// A sphere that holds everything the light can reach: the range sphere of a point light; for
// a spot, the smallest sphere round its cone of half-angle `a` cut by the range sphere (for
// a <= 45 degrees the sphere through apex and rim, else the one round the rim).
fn bounding_sphere(light: GpuLight) -> vec4<f32> {
    if light.kind != LIGHT_SPOT {
        return vec4<f32>(light.position, light.range);
    }
    if light.cos_outer >= 0.70710678 {
        let radius = light.range / (2.0 * light.cos_outer);
        return vec4<f32>(light.position + light.direction * radius, radius);
    }
    return vec4<f32>(light.position + light.direction * (light.range * light.cos_outer), light.range * light.sin_outer);
}

// The range of slopes u / d seen from the eye over the disk of centre (u, d) and radius r,
// in one view-space plane (u: x or y, d: depth in front of the eye), cut to d >= near.
// Its extremes lie where the near line cuts the circle or at the tangent points from the eye
// (those in front of the near line). Empty (lo > hi) when the disk lies behind the near line.
fn slope_range(u: f32, d: f32, r: f32, near: f32) -> vec2<f32> {
    var lo = 3.0e38;
    var hi = -3.0e38;
    let offset = d - near;
    if abs(offset) < r {
        let half_chord = sqrt(r * r - offset * offset);
        lo = min(lo, (u - half_chord) / near);
        hi = max(hi, (u + half_chord) / near);
    }
    let l2 = u * u + d * d;
    if l2 > r * r {
        // Tangent points (t / l2) * (u t -+ r d, d t +- r u), t the tangent length.
        let t = sqrt(l2 - r * r);
        let a = vec2<f32>(u * t - r * d, d * t + r * u);
        let b = vec2<f32>(u * t + r * d, d * t - r * u);
        if a.y * t >= near * l2 {
            lo = min(lo, a.x / a.y);
            hi = max(hi, a.x / a.y);
        }
        if b.y * t >= near * l2 {
            lo = min(lo, b.x / b.y);
            hi = max(hi, b.x / b.y);
        }
    }
    return vec2<f32>(lo, hi);
}

// The coarse tiles light `i` may reach, as (x0, y0, x1, y1) inclusive; x0 > x1 for none.
fn coarse_rect(i: u32) -> vec4<i32> {
    let grid = vec2<i32>(i32(frame.coarse_tiles_x), i32(frame.coarse_tiles_y));
    let everywhere = vec4<i32>(0, 0, grid.x - 1, grid.y - 1);
    let light = lights[i];
    if light.kind == LIGHT_DIRECTIONAL {
        return everywhere;
    }
    let sphere = bounding_sphere(light);
    let view = (frame.view * vec4<f32>(sphere.xyz, 1.0)).xyz;
    // The lighting pass's culling margin.
    let r = cull_sphere(sphere.xyz, sphere.w, camera_l1()).radius;
    if max(max(abs(view.x), abs(view.y)), abs(view.z)) + r > SAFE_EXTENT {
        return everywhere;
    }
    // G-buffer points lie beyond the near plane; half of it leaves room for rounding.
    let near = 0.5 * frame.near;
    let sx = slope_range(view.x, -view.z, r, near);
    let sy = slope_range(view.y, -view.z, r, near);
    if sx.x > sx.y || sy.x > sy.y {
        return vec4<i32>(0, 0, -1, -1);
    }
    // Slopes to pixels (y grows downwards), one pixel wider each side, clamped to the screen
    // before converting so that huge slopes stay representable.
    let size = vec2<f32>(f32(frame.viewport_width), f32(frame.viewport_height));
    let scale = frame.projection_scale;
    let lo = vec2<f32>((1.0 + scale.x * sx.x) * 0.5 * size.x, (1.0 - scale.y * sy.y) * 0.5 * size.y) - 1.0;
    let hi = vec2<f32>((1.0 + scale.x * sx.y) * 0.5 * size.x, (1.0 - scale.y * sy.x) * 0.5 * size.y) + 1.0;
    if any(hi < vec2<f32>(0.0)) || any(lo >= size) {
        return vec4<i32>(0, 0, -1, -1);
    }
    let coarse = f32(frame.coarse_size);
    let first = vec2<i32>(floor(max(lo, vec2<f32>(0.0)) / coarse));
    let last = vec2<i32>(floor(min(hi, size - 1.0) / coarse));
    return vec4<i32>(max(first, vec2<i32>(0)), min(last, grid - 1));
}

@compute @workgroup_size(BINNING_GROUP_SIZE, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Dispatched as rows of at most 65535 workgroups: more lights than one row holds.
    let i = id.y * groups.x * BINNING_GROUP_SIZE + id.x;
    if i >= frame.light_count {
        return;
    }
    let rect = coarse_rect(i);
    let stride = frame.summary_words + frame.mask_words;
    let summary_word = i / (32u * LIGHTS_PER_ROUND);
    let summary_bit = 1u << ((i / LIGHTS_PER_ROUND) % 32u);
    let mask_word = frame.summary_words + i / 32u;
    let mask_bit = 1u << (i % 32u);
    for (var y = rect.y; y <= rect.w; y++) {
        for (var x = rect.x; x <= rect.z; x++) {
            let base = (u32(y) * frame.coarse_tiles_x + u32(x)) * stride;
            atomicOr(&masks_out[base + mask_word], mask_bit);
            atomicOr(&masks_out[base + summary_word], summary_bit);
        }
    }
}
