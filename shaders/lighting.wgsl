// lighting.wgsl — tiled deferred lighting: per screen tile, cull lights in batches into a
// bitmask, then shade every pixel of the tile with the lights that survived, in index order.
//
// The loader prefixes three constants: TILE_SIZE (pixels per tile side), GROUP_SIZE
// (invocations per workgroup side; TILE_SIZE / GROUP_SIZE pixels per invocation per axis) and
// CULL (false gives the brute-force reference: every pixel visits every light, same code).

const SPAN: u32 = TILE_SIZE / GROUP_SIZE;
const PIXELS: u32 = SPAN * SPAN;
const INVOCATIONS: u32 = GROUP_SIZE * GROUP_SIZE;
// Lights culled per round. A fixed batch walked round after round means no per-tile list can
// overflow: a tile touched by every light in the scene still shades every one of them.
const BATCH: u32 = 256u;
const MASK_WORDS: u32 = BATCH / 32u;
const LIGHTS_PER_INVOCATION: u32 = BATCH / INVOCATIONS;

@group(0) @binding(0) var gbuffer_position: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var hdr_output: texture_storage_2d<rgba16float, write>;
// Lights that passed culling, per tile (for statistics and the heatmap).
@group(0) @binding(4) var<storage, read_write> tile_light_counts: array<u32>;
@group(1) @binding(0) var<uniform> frame: FrameUniforms;
@group(2) @binding(0) var<storage, read> lights: array<GpuLight>;

// Bounds of the tile's G-buffer points as order-preserving keys: world x, y, z then view x, y, z.
// Bounds of the actual points are tighter than the tile frustum cut at the depth range.
var<workgroup> bounds_lo: array<atomic<u32>, 6>;
var<workgroup> bounds_hi: array<atomic<u32>, 6>;
var<workgroup> batch_mask: array<atomic<u32>, MASK_WORDS>;

// Maps a float to a u32 whose unsigned order is the float's order (negatives included), so
// workgroup atomicMin/atomicMax can bound signed coordinates.
fn order_key(f: f32) -> u32 {
    let bits = bitcast<u32>(f);
    return select(bits | 0x80000000u, ~bits, (bits & 0x80000000u) != 0u);
}

fn from_order_key(key: u32) -> f32 {
    return bitcast<f32>(select(~key, key & 0x7fffffffu, (key & 0x80000000u) != 0u));
}

struct TileBounds {
    world_lo: vec3<f32>,
    world_hi: vec3<f32>,
    view_lo: vec3<f32>,
    view_hi: vec3<f32>,
}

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

// Conservative: false only when the light adds exactly zero to every point of the tile. The
// small relative margins cover rounding differences between this test and the shading code
// (the view transform, division precision), so culling can never change the image.
fn light_touches_tile(light: GpuLight, tile: TileBounds) -> bool {
    if light.kind == LIGHT_DIRECTIONAL {
        return true;
    }
    let scale = length(light.position) + length(frame.camera_position) + light.range;
    let radius = light.range * 1.0001 + scale * 1e-5;
    if !sphere_hits_box(light.position, radius, tile.world_lo, tile.world_hi) {
        return false;
    }
    let view_center = (frame.view * vec4<f32>(light.position, 1.0)).xyz;
    if !sphere_hits_box(view_center, radius, tile.view_lo, tile.view_hi) {
        return false;
    }
    if light.kind == LIGHT_SPOT {
        let center = 0.5 * (tile.world_lo + tile.world_hi);
        let extent = 0.5 * length(tile.world_hi - tile.world_lo);
        if sphere_outside_cone(center, extent * 1.0001 + scale * 1e-5, light) {
            return false;
        }
    }
    return true;
}

@compute @workgroup_size(GROUP_SIZE, GROUP_SIZE, 1)
fn main(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_id) local: vec3<u32>,
    @builtin(local_invocation_index) index: u32,
) {
    if index < 6u {
        atomicStore(&bounds_lo[index], 0xffffffffu);
        atomicStore(&bounds_hi[index], 0u);
    }
    workgroupBarrier();

    // Load this invocation's pixels. Out-of-screen pixels of edge tiles stay in the loop with
    // valid = false: every invocation must reach every barrier.
    let size = textureDimensions(hdr_output);
    var coords: array<vec2<u32>, PIXELS>;
    var surfaces: array<Surface, PIXELS>;
    var valid: array<bool, PIXELS>;
    for (var k = 0u; k < PIXELS; k++) {
        let coord = group.xy * TILE_SIZE + local.xy + vec2<u32>(k % SPAN, k / SPAN) * GROUP_SIZE;
        coords[k] = coord;
        valid[k] = false;
        if all(coord < size) {
            let position = textureLoad(gbuffer_position, coord, 0);
            // Background (w = 0) is neither bounded nor shaded.
            if position.w > 0.0 {
                let normal = textureLoad(gbuffer_normal, coord, 0);
                let albedo = textureLoad(gbuffer_albedo, coord, 0);
                let p = position.xyz;
                surfaces[k] = Surface(
                    p,
                    normalize(normal.xyz),
                    normalize(frame.camera_position - p),
                    albedo.rgb,
                    albedo.a,
                    normal.w,
                );
                valid[k] = true;
                if CULL {
                    let v = (frame.view * vec4<f32>(p, 1.0)).xyz;
                    for (var axis = 0u; axis < 3u; axis++) {
                        atomicMin(&bounds_lo[axis], order_key(p[axis]));
                        atomicMax(&bounds_hi[axis], order_key(p[axis]));
                        atomicMin(&bounds_lo[axis + 3u], order_key(v[axis]));
                        atomicMax(&bounds_hi[axis + 3u], order_key(v[axis]));
                    }
                }
            }
        }
    }
    workgroupBarrier();

    // The same values in every invocation: control flow below stays workgroup-uniform.
    let tile_has_geometry = atomicLoad(&bounds_lo[0]) <= atomicLoad(&bounds_hi[0]);
    var tile: TileBounds;
    if CULL && tile_has_geometry {
        tile.world_lo = vec3<f32>(from_order_key(atomicLoad(&bounds_lo[0])), from_order_key(atomicLoad(&bounds_lo[1])), from_order_key(atomicLoad(&bounds_lo[2])));
        tile.world_hi = vec3<f32>(from_order_key(atomicLoad(&bounds_hi[0])), from_order_key(atomicLoad(&bounds_hi[1])), from_order_key(atomicLoad(&bounds_hi[2])));
        tile.view_lo = vec3<f32>(from_order_key(atomicLoad(&bounds_lo[3])), from_order_key(atomicLoad(&bounds_lo[4])), from_order_key(atomicLoad(&bounds_lo[5])));
        tile.view_hi = vec3<f32>(from_order_key(atomicLoad(&bounds_hi[3])), from_order_key(atomicLoad(&bounds_hi[4])), from_order_key(atomicLoad(&bounds_hi[5])));
    }

    let light_count = frame.light_count;
    let specular_tint = frame.specular_tint != 0u;
    var totals: array<vec3<f32>, PIXELS>;
    var tile_lights = 0u;
    for (var base = 0u; base < light_count; base += BATCH) {
        if index < MASK_WORDS {
            atomicStore(&batch_mask[index], 0u);
        }
        workgroupBarrier();
        if !CULL || tile_has_geometry {
            for (var j = 0u; j < LIGHTS_PER_INVOCATION; j++) {
                let slot = index + j * INVOCATIONS;
                let light_index = base + slot;
                if light_index < light_count && (!CULL || light_touches_tile(lights[light_index], tile)) {
                    atomicOr(&batch_mask[slot / 32u], 1u << (slot % 32u));
                }
            }
        }
        workgroupBarrier();
        // Walk the mask low bit to high: ascending light index, as in the brute-force order,
        // so the sums are bit-identical to brute force and from run to run.
        for (var word = 0u; word < MASK_WORDS; word++) {
            var bits = atomicLoad(&batch_mask[word]);
            tile_lights += countOneBits(bits);
            while bits != 0u {
                let light = lights[base + word * 32u + countTrailingZeros(bits)];
                bits &= bits - 1u;
                for (var k = 0u; k < PIXELS; k++) {
                    if valid[k] {
                        totals[k] += light_contribution(light, surfaces[k], specular_tint);
                    }
                }
            }
        }
        // Nobody may clear the mask for the next batch while another invocation still reads it.
        workgroupBarrier();
    }

    for (var k = 0u; k < PIXELS; k++) {
        if all(coords[k] < size) {
            var color = vec3<f32>(0.0);
            if valid[k] {
                color = ambient_term(frame.ambient, surfaces[k]) + totals[k];
            }
            textureStore(hdr_output, coords[k], vec4<f32>(color, 1.0));
        }
    }
    if index == 0u {
        tile_light_counts[group.y * groups.x + group.x] = tile_lights;
    }
}
