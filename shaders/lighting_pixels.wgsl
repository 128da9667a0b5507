// lighting_pixels.wgsl — what every lighting variant (lighting.wgsl) shares: a workgroup's
// pixels (an 8x8 workgroup per tile, SPAN x SPAN pixels an invocation, numbered cell by cell),
// the G-buffer samples read as surfaces, the edge test, the tonemap-aware resolve of an edge
// pixel's samples, and the pass's outputs (the HDR image and the tile statistics).

const SPAN: u32 = TILE_SIZE / GROUP_SIZE;

const PIXELS: u32 = SPAN * SPAN;

const INVOCATIONS: u32 = GROUP_SIZE * GROUP_SIZE;

const INVOCATIONS_PER_CELL: u32 = INVOCATIONS / CELLS;

const BLOCKS_PER_CELL_SIDE: u32 = CELL_SIZE / SPAN;

// The G-buffer is group 1, bindings 0-4 (gbuffer_samples.wgsl). HdrOutput, the HDR image's
// storage-texture type, comes from the prefix (the format is the renderer's HDR format).
@group(1) @binding(5) var hdr_output: HdrOutput;

// Per-tile culling statistics (tile_stats.wgsl), for benchmarks and the heatmap. Atomic for
// the clustered variant, whose invocations take the maximum of their lists without a barrier.
@group(1) @binding(6) var<storage, read_write> tile_stats: array<atomic<u32>>;

// Shading point s of pixel `coord` as a surface (the centre unless the pixel is an edge, whose
// samples are shaded one by one); `valid` is false off screen and for background (which is
// neither bounded nor shaded).
struct Texel {
    surface: Surface,
    // The view distance (the clustered entry point finds the froxel by it).
    distance: f32,
    valid: bool,
}

// Shading point s of pixel `coord` (load_shading_point: the centre unless `edge`) in world and
// view space, for the bounds.
struct Point {
    world: vec3<f32>,
    view: vec3<f32>,
    valid: bool,
}

fn load_point(coord: vec2<u32>, size: vec2<u32>, s: u32, edge: bool) -> Point {
    var point = Point(vec3<f32>(0.0), vec3<f32>(0.0), false);
    if all(coord < size) {
        let p = load_shading_point(coord, s, edge);
        point = Point(p.world, p.view, p.valid);
    }
    return point;
}

fn load_surface(coord: vec2<u32>, size: vec2<u32>, s: u32, edge: bool) -> Texel {
    var texel: Texel;
    texel.valid = false;
    if all(coord < size) {
        let point = load_shading_point(coord, s, edge);
        texel.valid = point.valid;
        texel.distance = -point.view.z;
        if texel.valid {
            texel.surface = sample_surface(coord, s, point);
        }
    }
    return texel;
}

// Whether pixel `coord` is an edge pixel of the frame (false off screen, and in the pipelines
// of tiles classed as holding none: EDGES). The pipelines of the lit classes read the bit the
// classification kept for it (class_lists.wgsl), which tested every pixel of their tiles with
// this test: so each pixel is tested once a frame, not once to classify and again to shade.
// The ambient tiles' pipeline tests for itself, since the classification tests no pixel of a
// tile whose coarse tile holds no binned light.
fn is_edge(coord: vec2<u32>, size: vec2<u32>) -> bool {
    var edge = false;
    if EDGES && SAMPLES > 1u && all(coord < size) {
        if CLASSED && LIST != LIST_AMBIENT {
            let tile = coord / TILE_SIZE;
            let bit = tile_edge_bit(coord % TILE_SIZE);
            let word = class_lists[tile_edge_word(tile.y * tiles_across() + tile.x, bit / 32u)];
            edge = (word & (1u << (bit % 32u))) != 0u;
        } else {
            edge = is_edge_pixel(coord);
        }
    }
    return edge;
}

// The radiance of a shaded sample: ambient plus the lights' sum, then the emission; none for
// background.
fn sample_color(texel: Texel, total: vec3<f32>) -> vec3<f32> {
    let color = ambient_term(frame.ambient, texel.surface) + total + texel.surface.emissive;
    return select(vec3<f32>(0.0), color, texel.valid);
}

// Adds a sample's colour to an edge pixel's resolve: rgb the weighted sum, w the weights.
// The weight 1 / (1 + luminance) is the tonemap-aware one (Karis): the mean of c / (1 + l(c))
// is what a Reinhard-like tonemap sees, so an edge against a bright light does not alias
// again after the tonemap.
fn resolve_add(sum: vec4<f32>, color: vec3<f32>) -> vec4<f32> {
    let weight = 1.0 / (1.0 + dot(color, vec3<f32>(0.2126, 0.7152, 0.0722)));
    return sum + vec4<f32>(color * weight, weight);
}

// Pixel k of invocation `index`. An invocation has a SPAN x SPAN block of neighbours in one
// cell, so it bounds its pixels itself before the workgroup atomics; and invocations are
// numbered cell by cell, so consecutive ones (a SIMD group, a warp) share a cell and walk
// the same light list in step.
fn pixel_coord(group: vec3<u32>, index: u32, k: u32) -> vec2<u32> {
    let cell = index / INVOCATIONS_PER_CELL;
    let block = index % INVOCATIONS_PER_CELL;
    let cell_origin = vec2<u32>(cell % CELLS_PER_SIDE, cell / CELLS_PER_SIDE) * CELL_SIZE;
    let block_origin = vec2<u32>(block % BLOCKS_PER_CELL_SIDE, block / BLOCKS_PER_CELL_SIDE) * SPAN;
    return group.xy * TILE_SIZE + cell_origin + block_origin + vec2<u32>(k % SPAN, k / SPAN);
}

// Writes a pixel's radiance and the samples it shaded.
fn write_pixel(coord: vec2<u32>, size: vec2<u32>, color: vec3<f32>, samples: u32) {
    if all(coord < size) {
        textureStore(hdr_output, coord, vec4<f32>(color, f32(samples)));
    }
}
