// lighting.wgsl — tiled deferred lighting: per screen tile, cull every light into an ordered
// list in workgroup memory, then shade every pixel of the tile with the listed lights.
//
// The loader prefixes three constants: TILE_SIZE (pixels per tile side), GROUP_SIZE
// (invocations per workgroup side; TILE_SIZE / GROUP_SIZE pixels per invocation per axis) and
// CULL (false gives the brute-force reference: every pixel visits every light, same code).

const SPAN: u32 = TILE_SIZE / GROUP_SIZE;
const PIXELS: u32 = SPAN * SPAN;
const INVOCATIONS: u32 = GROUP_SIZE * GROUP_SIZE;
// Lights tested per round: 4 per invocation at 16x16, 16 at 8x8.
const CHUNK: u32 = 1024u;
const CHUNK_WORDS: u32 = CHUNK / 32u;
const TESTS_PER_INVOCATION: u32 = CHUNK / INVOCATIONS;
// Light indices the tile list holds. A round only runs while a whole chunk still fits, and a
// full list is shaded and emptied before the next round: no tile ever drops a light, however
// many touch it.
const LIST_CAPACITY: u32 = 2048u;

@group(0) @binding(0) var gbuffer_position: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var hdr_output: texture_storage_2d<rgba16float, write>;
// Lights that passed culling, per tile (for statistics and the heatmap); bit 31 is set when
// the tile has geometry.
@group(0) @binding(4) var<storage, read_write> tile_light_counts: array<u32>;
@group(1) @binding(0) var<uniform> frame: FrameUniforms;
@group(2) @binding(0) var<storage, read> lights: array<GpuLight>;

// Bounds of the tile's G-buffer points as order-preserving keys: world x, y, z then view x, y, z.
// Bounds of the actual points are tighter than the tile frustum cut at the depth range.
var<workgroup> bounds_lo: array<atomic<u32>, 6>;
var<workgroup> bounds_hi: array<atomic<u32>, 6>;
// One bit per light of the chunk (set only on a hit, so atomics stay rare), and the tile's
// light list in ascending light index (plain memory: every invocation reads all of it).
var<workgroup> chunk_words: array<atomic<u32>, CHUNK_WORDS>;
var<workgroup> tile_list: array<u32, LIST_CAPACITY>;
var<workgroup> tile_list_length: u32;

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

// Conservative: false only when light `i` adds exactly zero to every point of the tile. The
// small relative margins (scaled by L1 norms, which bound the L2 norms without a square root)
// cover rounding differences between this test and the shading code (the view transform,
// division precision), so culling can never change the image. Fields are loaded as each test
// needs them: most lights fail the first test, which reads 16 of the record's 64 bytes.
fn light_touches_tile(i: u32, tile: TileBounds, eye_l1: f32) -> bool {
    let kind = lights[i].kind;
    if kind == LIGHT_DIRECTIONAL {
        return true;
    }
    let center = lights[i].position;
    let range = lights[i].range;
    let scale = dot(abs(center), vec3<f32>(1.0)) + eye_l1 + range;
    let radius = range * 1.0001 + scale * 1e-5;
    if !sphere_hits_box(center, radius, tile.world_lo, tile.world_hi) {
        return false;
    }
    let view_center = (frame.view * vec4<f32>(center, 1.0)).xyz;
    if !sphere_hits_box(view_center, radius, tile.view_lo, tile.view_hi) {
        return false;
    }
    if kind == LIGHT_SPOT {
        let box_center = 0.5 * (tile.world_lo + tile.world_hi);
        let extent = 0.5 * length(tile.world_hi - tile.world_lo);
        if sphere_outside_cone(box_center, extent * 1.0001 + scale * 1e-5, lights[i]) {
            return false;
        }
    }
    return true;
}

// The G-buffer texel at `coord` as a surface; `valid` is false off screen and for background.
struct Texel {
    surface: Surface,
    valid: bool,
}

fn load_surface(coord: vec2<u32>, size: vec2<u32>) -> Texel {
    var texel: Texel;
    texel.valid = false;
    if all(coord < size) {
        let position = textureLoad(gbuffer_position, coord, 0);
        // Background (w = 0) is neither bounded nor shaded.
        if position.w > 0.0 {
            let normal = textureLoad(gbuffer_normal, coord, 0);
            let albedo = textureLoad(gbuffer_albedo, coord, 0);
            let p = position.xyz;
            texel.surface = Surface(p, normalize(normal.xyz), normalize(frame.camera_position - p), albedo.rgb, albedo.a, normal.w);
            texel.valid = true;
        }
    }
    return texel;
}

fn pixel_coord(group: vec3<u32>, local: vec3<u32>, k: u32) -> vec2<u32> {
    return group.xy * TILE_SIZE + local.xy + vec2<u32>(k % SPAN, k / SPAN) * GROUP_SIZE;
}

fn write_pixel(coord: vec2<u32>, size: vec2<u32>, texel: Texel, total: vec3<f32>) {
    if all(coord < size) {
        var color = vec3<f32>(0.0);
        if texel.valid {
            color = ambient_term(frame.ambient, texel.surface) + total;
        }
        textureStore(hdr_output, coord, vec4<f32>(color, 1.0));
    }
}

// Adds the listed lights, in list order, to each of this invocation's pixels. The surfaces
// are read again here rather than kept from before the barriers: values held across a
// barrier are spilled on some devices (lavapipe), which made shading twice as slow.
fn shade_list(group: vec3<u32>, local: vec3<u32>, size: vec2<u32>, totals: ptr<function, array<vec3<f32>, PIXELS>>) {
    let count = tile_list_length;
    let specular_tint = frame.specular_tint != 0u;
    for (var k = 0u; k < PIXELS; k++) {
        let texel = load_surface(pixel_coord(group, local, k), size);
        if texel.valid {
            var total = (*totals)[k];
            for (var i = 0u; i < count; i++) {
                total += light_contribution(lights[tile_list[i]], texel.surface, specular_tint);
            }
            (*totals)[k] = total;
        }
    }
}

// The reference: every pixel visits every light, in index order, with the same shading code.
fn brute_force(group: vec3<u32>, local: vec3<u32>, size: vec2<u32>) {
    let specular_tint = frame.specular_tint != 0u;
    for (var k = 0u; k < PIXELS; k++) {
        let coord = pixel_coord(group, local, k);
        let texel = load_surface(coord, size);
        var total = vec3<f32>(0.0);
        if texel.valid {
            for (var i = 0u; i < frame.light_count; i++) {
                total += light_contribution(lights[i], texel.surface, specular_tint);
            }
        }
        write_pixel(coord, size, texel, total);
    }
}

@compute @workgroup_size(GROUP_SIZE, GROUP_SIZE, 1)
fn main(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_id) local: vec3<u32>,
    @builtin(local_invocation_index) index: u32,
) {
    let size = textureDimensions(hdr_output);
    let tile_index = group.y * groups.x + group.x;
    // CULL is a constant: every invocation takes the same branch, and the brute-force variant
    // has no barriers at all.
    if !CULL {
        brute_force(group, local, size);
        if index == 0u {
            tile_light_counts[tile_index] = frame.light_count;
        }
        return;
    }

    if index < 6u {
        atomicStore(&bounds_lo[index], 0xffffffffu);
        atomicStore(&bounds_hi[index], 0u);
    }
    if index < CHUNK_WORDS {
        atomicStore(&chunk_words[index], 0u);
    }
    if index == 0u {
        tile_list_length = 0u;
    }
    workgroupBarrier();
    // Off-screen pixels of edge tiles stay in the workgroup with nothing to do: every
    // invocation must reach every barrier.
    for (var k = 0u; k < PIXELS; k++) {
        let coord = pixel_coord(group, local, k);
        if all(coord < size) {
            let position = textureLoad(gbuffer_position, coord, 0);
            if position.w > 0.0 {
                let p = position.xyz;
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
    workgroupBarrier();

    // The same values in every invocation: control flow below stays workgroup-uniform.
    let tile_has_geometry = atomicLoad(&bounds_lo[0]) <= atomicLoad(&bounds_hi[0]);
    var tile: TileBounds;
    if tile_has_geometry {
        tile.world_lo = vec3<f32>(from_order_key(atomicLoad(&bounds_lo[0])), from_order_key(atomicLoad(&bounds_lo[1])), from_order_key(atomicLoad(&bounds_lo[2])));
        tile.world_hi = vec3<f32>(from_order_key(atomicLoad(&bounds_hi[0])), from_order_key(atomicLoad(&bounds_hi[1])), from_order_key(atomicLoad(&bounds_hi[2])));
        tile.view_lo = vec3<f32>(from_order_key(atomicLoad(&bounds_lo[3])), from_order_key(atomicLoad(&bounds_lo[4])), from_order_key(atomicLoad(&bounds_lo[5])));
        tile.view_hi = vec3<f32>(from_order_key(atomicLoad(&bounds_hi[3])), from_order_key(atomicLoad(&bounds_hi[4])), from_order_key(atomicLoad(&bounds_hi[5])));
    }

    let light_count = select(0u, frame.light_count, tile_has_geometry);
    let eye_l1 = dot(abs(frame.camera_position), vec3<f32>(1.0));
    var totals: array<vec3<f32>, PIXELS>;
    var tile_lights = 0u;
    var base = 0u;
    loop {
        // Fill: append chunk after chunk of surviving lights while a whole chunk still fits.
        loop {
            let length = tile_list_length;
            if base >= light_count || length + CHUNK > LIST_CAPACITY {
                break;
            }
            for (var j = 0u; j < TESTS_PER_INVOCATION; j++) {
                let slot = index + j * INVOCATIONS;
                let light_index = base + slot;
                if light_index < light_count && light_touches_tile(light_index, tile, eye_l1) {
                    atomicOr(&chunk_words[slot / 32u], 1u << (slot % 32u));
                }
            }
            workgroupBarrier();
            // One invocation appends the chunk's lights word by word, low bit to high: the
            // list stays in ascending light index, the brute-force order. Reading a word
            // clears it for the next chunk.
            if index == 0u {
                var end = length;
                for (var word = 0u; word < CHUNK_WORDS; word++) {
                    var bits = atomicExchange(&chunk_words[word], 0u);
                    while bits != 0u {
                        tile_list[end] = base + word * 32u + countTrailingZeros(bits);
                        end += 1u;
                        bits &= bits - 1u;
                    }
                }
                tile_list_length = end;
            }
            workgroupBarrier();
            base += CHUNK;
        }
        tile_lights += tile_list_length;
        if base >= light_count {
            break;
        }
        // The list is nearly full and lights remain (a tile touched by very many lights):
        // shade what it holds, empty it, continue.
        shade_list(group, local, size, &totals);
        workgroupBarrier();
        if index == 0u {
            tile_list_length = 0u;
        }
        workgroupBarrier();
    }
    shade_list(group, local, size, &totals);

    for (var k = 0u; k < PIXELS; k++) {
        let coord = pixel_coord(group, local, k);
        write_pixel(coord, size, load_surface(coord, size), totals[k]);
    }
    if index == 0u {
        tile_light_counts[tile_index] = tile_lights | select(0u, 0x80000000u, tile_has_geometry);
    }
}
