// lighting.wgsl — the lighting pass: every G-buffer sample a pixel needs shaded with ambient +
// Lambert + Phong (lighting_equations.wgsl) into the HDR image, one 8x8 workgroup per screen
// tile, in three entry points over the shared pixels of lighting_pixels.wgsl:
// - `brute_force`, the reference: every sample visits every light, in the lighting order;
// - `tiled`: per tile, bound (tiled_bounds.wgsl), cull the lights that may reach each 8x8 cell
//   into an ordered list in workgroup memory and shade each pixel from its cell's entries
//   (tiled_culling.wgsl, tiled_shading.wgsl);
// - `per_pixel`: each pixel shades its own lights with no culling, no workgroup memory and no
//   barriers: its froxel's list from the cluster pass (the clustered variant: froxels.wgsl,
//   froxel_lights.wgsl), or the tile's own list from the classification (the ambient and
//   few-light tile classes).
// A frame whose tiles are classed (classify.wgsl) dispatches one pipeline a list of classed
// tiles over that list (CLASSED, LIST: class_lists.wgsl), and in a frame with shadow views a
// second one, with the shadow lookup, over the list's tiles that a light with views may reach
// (LIST_SLOT); otherwise one workgroup a tile. A light that may not reach a tile's points
// adds exactly zero there, with its lookup or without.
// Every variant sums the same lights in the same order (ascending index in the lighting order
// of shadow_lookup.wgsl) with the same functions, so their images are identical bit for bit.
//
// The loader prefixes the numbers shared with Rust (TILE_SIZE, GROUP_SIZE: invocations per
// workgroup side, TILE_SIZE / GROUP_SIZE pixels per invocation per axis; CELL_SIZE,
// LIGHTS_PER_ROUND, SAMPLES, ...) and the tiled variant's switches: BINNED (a tile's
// candidates are the lights binning.wgsl set in its coarse tile's bitmask, not every light)
// and DEPTH_SLICES (cells also cull by 32 depth slices); and EDGES, false in the pipeline of
// the many-light tiles that hold no edge pixels, which so leaves the per-sample path out.
//
// A pixel whose samples hold one surface is shaded once, at its centre on that surface (so a
// four-sample frame shades such a pixel where a one-sample frame does, with the same values);
// multisampled (SAMPLES = 4, the G-buffer in gbuffer_samples.wgsl), an edge pixel (samples of
// different surfaces) is shaded at every sample. The tiled variant's bounds read the points
// each pixel is shaded at, so each cell's bounds and depth slices hold all of them; its edge
// pixels' extra samples form one list per tile, which the whole workgroup shades, an even
// share each; `per_pixel` deals a few-light tile's edge pixels out to its invocations in turn
// (pixel_share). An edge pixel resolves as the tonemap-aware mean of its samples, each weighted
// 1 / (1 + luminance), so a bright sample cannot outweigh the rest and alias again after the
// tonemap; its alpha holds the samples shaded (1 or SAMPLES).
//
// Written for GPUs that branch and for lavapipe, which does not: it runs both sides of every
// `if` under a lane mask, and only loops end early. So work that most lights or pixels skip
// is not put behind an `if` but into loops over just the items that need it, and rounds of
// culling are few and large.

// The tile a workgroup shades: its own (one workgroup per tile), or entry `i` of its list of
// classed tiles, `listed` false past the list's end (the last row of its dispatch), with the
// class's header bits (0 unclassed). Read-only storage at a uniform index, so `listed` is
// uniform and may end the workgroup before a barrier.
struct FrameTile {
    group: vec3<u32>,
    index: u32,
    class_bits: u32,
    listed: bool,
}

// After the G-buffer (bindings 0-4), the HDR image and the statistics (lighting_pixels.wgsl).
@group(1) @binding(7) var<storage, read> class_lists: array<u32>;

// The list slot a classed pipeline shades (class_lists.wgsl): its list's tiles that lights
// with shadow views may reach when it has the lookup, the others when not.
const LIST_SLOT: u32 = LIST + select(0u, LIST_COUNT, SHADOWS);

fn frame_tile(workgroup: vec3<u32>, groups: vec3<u32>) -> FrameTile {
    let i = workgroup.y * groups.x + workgroup.x;
    if !CLASSED {
        return FrameTile(workgroup, i, 0u, true);
    }
    let listed = i < class_lists[LIST_SLOT];
    let entry = class_lists[class_list_entry(LIST_SLOT, select(0u, i, listed))];
    let index = entry & TILE_INDEX_BITS;
    let across = tiles_across();
    return FrameTile(vec3<u32>(index % across, index / across, 0u), index, entry & ~TILE_INDEX_BITS, listed);
}

fn shade_every_light(coord: vec2<u32>, size: vec2<u32>, s: u32, edge: bool) -> vec3<f32> {
    let specular_tint = frame.specular_tint != 0u;
    let texel = load_surface(coord, size, s, edge);
    let count = select(0u, frame.light_count, texel.valid);
    return sample_color(texel, add_lights(0u, count, texel.surface, specular_tint));
}

// The reference: every sample shaded visits every light, in order, with the same
// shading code, the same edge test and the same resolve. No barriers.
@compute @workgroup_size(GROUP_SIZE, GROUP_SIZE, 1)
fn brute_force(
    @builtin(workgroup_id) workgroup: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) index: u32,
) {
    let size = textureDimensions(hdr_output);
    let group = workgroup;
    let tile_index = group.y * groups.x + group.x;
    for (var k = 0u; k < PIXELS; k++) {
        let coord = pixel_coord(group, index, k);
        let edge = is_edge(coord, size);
        let color = shade_every_light(coord, size, 0u, edge);
        if edge {
            var sum = resolve_add(vec4<f32>(0.0), color);
            for (var s = 1u; s < SAMPLES; s++) {
                sum = resolve_add(sum, shade_every_light(coord, size, s, true));
            }
            write_pixel(coord, size, sum.rgb / sum.w, SAMPLES);
        } else {
            write_pixel(coord, size, color, 1u);
        }
    }
    if index < TILE_STATS_WORDS {
        atomicStore(&tile_stats[tile_stats_header(tile_index) + index], frame.light_count);
    }
}

// Three phases: bound, then cull and shade in rounds. `tile`, and so everything that steers a
// loop round a barrier, is the same in every invocation (read through workgroupUniformLoad).
@compute @workgroup_size(GROUP_SIZE, GROUP_SIZE, 1)
fn tiled(
    @builtin(workgroup_id) workgroup: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) index: u32,
) {
    let frame_tile = frame_tile(workgroup, groups);
    if !frame_tile.listed {
        return;
    }
    let size = textureDimensions(hdr_output);
    let group = frame_tile.group;
    let tile_index = frame_tile.index;
    clear_workgroup(index);
    bound_cells(group, index, size);
    let tile = workgroupUniformLoad(&boxes[0]);
    let counts = cull_and_shade(group, index, size, tile);
    if index < CELLS {
        atomicStore(&tile_stats[tile_stats_cell(tile_index, index)], counts.cell_lights);
    }
    if index == 0u {
        atomicStore(&tile_stats[tile_stats_header(tile_index)], counts.tile_lights | select(0u, TILE_STATS_GEOMETRY, tile.occupied) | frame_tile.class_bits);
    }
}

// The lights of an ambient or few-light tile (row-major `tile`) at surface s in cell `cell`:
// those of the list the classification wrote that may reach the cell (class_lists.wgsl;
// empty for an ambient tile), or, for a tile whose list did not fit its slots, every light
// binned into its coarse tile (whose words start at `coarse`). In ascending index, those
// without shadow views in a loop of their own, as binned_lights.wgsl sums them.
fn tile_lights(tile: u32, cell: u32, coarse: u32, s: Surface, specular_tint: bool) -> ListedLights {
    let header = tile_lights_header(tile);
    let length = class_lists[header];
    let listed = select(length, 0u, length == TILE_LIGHTS_BINNED);
    // The entries before `split` are lights without shadow views (a binary search of the
    // ascending entries; all of them without SHADOWS).
    var split = 0u;
    var hi = select(0u, listed, SHADOWS);
    while split < hi {
        let mid = (split + hi) / 2u;
        if class_lists[header + 1u + mid] < frame.first_shadowed {
            split = mid + 1u;
        } else {
            hi = mid;
        }
    }
    split = select(listed, split, SHADOWS);
    var total = vec3<f32>(0.0);
    var reaching = 0u;
    for (var word = 0u; word < (listed + 31u) / 32u; word++) {
        let reach = class_lists[tile_cell_lights(tile, cell, word)];
        reaching += countOneBits(reach);
        var bits = reach & bits_below(word, split);
        while bits != 0u {
            let e = word * 32u + countTrailingZeros(bits);
            bits &= bits - 1u;
            total += light_contribution(lights[class_lists[header + 1u + e]], s, specular_tint);
        }
    }
    if SHADOWS {
        for (var word = split / 32u; word < (listed + 31u) / 32u; word++) {
            var bits = class_lists[tile_cell_lights(tile, cell, word)] & ~bits_below(word, split);
            while bits != 0u {
                let e = word * 32u + countTrailingZeros(bits);
                bits &= bits - 1u;
                total += shadowed_contribution(class_lists[header + 1u + e], s, specular_tint);
            }
        }
    }
    // With a list, a walk of no trips, whose zero sum leaves `total` as it is.
    let binned = binned_lights(coarse, length == TILE_LIGHTS_BINNED, s, specular_tint);
    return ListedLights(total + binned.total, reaching + binned.listed);
}

// The lights the per-pixel entry point sums at a shading point, by the pipeline: none for the
// list of ambient tiles (a constant branch, so its pipeline holds no light code), the tile's
// own (tile_lights) for the per-pixel list of few-light tiles, else the froxel's list
// (clustered).
fn pixel_lights(coord: vec2<u32>, texel: Texel, tile: u32, coarse: u32) -> ListedLights {
    let specular_tint = frame.specular_tint != 0u;
    if CLASSED && LIST == LIST_AMBIENT {
        return ListedLights(vec3<f32>(0.0), 0u);
    }
    if CLASSED && LIST == LIST_PER_PIXEL {
        return tile_lights(tile, cell_of(coord), coarse, texel.surface, specular_tint);
    }
    return froxel_lights(froxel_of(coord, texel.distance), texel.surface, specular_tint);
}

// Sample s of pixel `coord` shaded with its lights (pixel_lights). `lights` is how many were
// summed, for the statistics.
struct ListedShade {
    color: vec3<f32>,
    lights: u32,
    valid: bool,
}

fn shade_alone(coord: vec2<u32>, size: vec2<u32>, s: u32, edge: bool, tile: u32, coarse: u32) -> ListedShade {
    let texel = load_surface(coord, size, s, edge);
    var sum = ListedLights(vec3<f32>(0.0), 0u);
    if texel.valid {
        sum = pixel_lights(coord, texel, tile, coarse);
    }
    return ListedShade(sample_color(texel, sum.total), sum.listed, texel.valid);
}

// The pixels an invocation of `per_pixel` shades: those of its own that are not edge pixels,
// at their centre (a bit of `centres` each, numbered as pixel_coord numbers them), and `edges`
// edge pixels at every sample (shared_edge_pixel): in the pipelines that test edges
// themselves, its own; in the few-light pipeline, whose tiles' edge pixels the classification
// keeps (class_lists.wgsl), edge pixel j of the tile (in the order of their bits) for j =
// index, index + INVOCATIONS, and so on. Dealt out so, a tile's extra samples fall on as few
// invocations as it has edge pixels, consecutive ones (a SIMD group, a warp), instead of
// lengthening every group whose pixels an edge crosses: lanes run in step, so a group takes
// as many trips as its busiest lane.
struct PixelShare {
    centres: u32,
    edges: u32,
}

const SHARED_EDGES: bool = CLASSED && LIST == LIST_PER_PIXEL;

fn pixel_share(group: vec3<u32>, index: u32, size: vec2<u32>, tile: u32) -> PixelShare {
    var own_edges = 0u;
    for (var k = 0u; k < PIXELS; k++) {
        own_edges |= u32(is_edge(pixel_coord(group, index, k), size)) << k;
    }
    let centres = ~own_edges & ((1u << PIXELS) - 1u);
    if !SHARED_EDGES {
        return PixelShare(centres, countOneBits(own_edges));
    }
    var tile_edges = 0u;
    for (var w = 0u; w < select(0u, TILE_EDGE_WORDS, EDGES && SAMPLES > 1u); w++) {
        tile_edges += countOneBits(class_lists[tile_edge_word(tile, w)]);
    }
    let edges = select(0u, (tile_edges - index + INVOCATIONS - 1u) / INVOCATIONS, index < tile_edges);
    return PixelShare(centres, edges);
}

// Edge pixel `e` of invocation `index`'s share (e from 0, pixel_share): its own e-th edge
// pixel, or the tile's edge pixel index + e * INVOCATIONS.
fn shared_edge_pixel(group: vec3<u32>, index: u32, share: PixelShare, tile: u32, e: u32) -> vec2<u32> {
    if !SHARED_EDGES {
        var own_edges = ~share.centres & ((1u << PIXELS) - 1u);
        for (var skip = 0u; skip < e; skip++) {
            own_edges &= own_edges - 1u;
        }
        return pixel_coord(group, index, countTrailingZeros(own_edges));
    }
    // The word holding the wanted bit, then the bit within it.
    var rank = index + e * INVOCATIONS;
    var w = 0u;
    var word = class_lists[tile_edge_word(tile, 0u)];
    while rank >= countOneBits(word) && w + 1u < TILE_EDGE_WORDS {
        rank -= countOneBits(word);
        w += 1u;
        word = class_lists[tile_edge_word(tile, w)];
    }
    for (var skip = 0u; skip < rank; skip++) {
        word &= word - 1u;
    }
    let bit = w * 32u + countTrailingZeros(word);
    return group.xy * TILE_SIZE + vec2<u32>(bit / TILE_SIZE, bit % TILE_SIZE);
}

// Each invocation shades its share of the tile's pixels (pixel_share) and raises the cells'
// and the tile's statistics to the most lights it summed in each (the pass clears them first).
@compute @workgroup_size(GROUP_SIZE, GROUP_SIZE, 1)
fn per_pixel(
    @builtin(workgroup_id) workgroup: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) index: u32,
) {
    let frame_tile = frame_tile(workgroup, groups);
    if !frame_tile.listed {
        return;
    }
    let size = textureDimensions(hdr_output);
    let group = frame_tile.group;
    let tile_index = frame_tile.index;
    let coarse = coarse_tile_base(group.xy * TILE_SIZE / max(frame.coarse_size, 1u));
    let share = pixel_share(group, index, size, tile_index);
    // The invocation's shading points in one loop, pixel by pixel (every sample of an edge
    // pixel, the centre of another), not a loop of samples in a loop of pixels: a device
    // that runs both sides of a branch then runs as many trips as the invocation with the
    // most points, not every sample of every pixel.
    let points = countOneBits(share.centres) + SAMPLES * share.edges;
    // The share's edge pixels, found before the loop: the lanes of a group run a trip's
    // every branch in step on some devices, so a search in the loop would cost every trip.
    var edge_pixels: array<vec2<u32>, PIXELS>;
    for (var e = 0u; e < share.edges; e++) {
        edge_pixels[e] = shared_edge_pixel(group, index, share, tile_index, e);
    }
    var centres = share.centres;
    var e = 0u;
    var coord = vec2<u32>(0u);
    var edge = false;
    var s = 0u;
    var sum = vec4<f32>(0.0);
    var own_longest = 0u;
    var longest = 0u;
    var pixel_longest = 0u;
    var geometry = false;
    for (var p = 0u; p < points; p++) {
        if s == 0u {
            // Centres first, then the edge pixels (none at one sample).
            edge = SAMPLES > 1u && centres == 0u;
            coord = select(pixel_coord(group, index, countTrailingZeros(centres)), edge_pixels[min(e, PIXELS - 1u)], edge);
            e += u32(edge);
            centres &= centres - 1u;
        }
        let shaded = shade_alone(coord, size, s, edge, tile_index, coarse);
        pixel_longest = max(pixel_longest, shaded.lights);
        geometry = geometry || shaded.valid;
        sum = resolve_add(sum, shaded.color);
        s += 1u;
        if !edge || s == SAMPLES {
            let color = select(sum.rgb / sum.w, shaded.color, !edge);
            write_pixel(coord, size, color, select(1u, SAMPLES, edge));
            // An edge pixel may lie in another cell than the invocation's own pixels.
            if edge && pixel_longest > 0u {
                atomicMax(&tile_stats[tile_stats_cell(tile_index, cell_of(coord))], pixel_longest);
            }
            own_longest = select(max(own_longest, pixel_longest), own_longest, edge);
            longest = max(longest, pixel_longest);
            s = 0u;
            sum = vec4<f32>(0.0);
            pixel_longest = 0u;
        }
    }
    // Only values above the cleared 0 are written: atomics serialise on some devices.
    if own_longest > 0u {
        atomicMax(&tile_stats[tile_stats_cell(tile_index, cell_of(pixel_coord(group, index, 0u)))], own_longest);
    }
    // Invocations without geometry sum no lights (longest 0), so the maximum of these is the
    // geometry bit, the class and the most lights of the tile.
    let header = longest | select(0u, TILE_STATS_GEOMETRY, geometry) | frame_tile.class_bits;
    if header > 0u {
        atomicMax(&tile_stats[tile_stats_header(tile_index)], header);
    }
}
