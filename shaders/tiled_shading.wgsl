// tiled_shading.wgsl — the tiled variant's shading of its list: each pixel adds the listed
// lights that reach its cell, in list order, and the edge pixels' extra samples, one list per
// tile that the whole workgroup shades an even share of, resolve through the list's memory.

// The pixel and sample of entry `entry` of the tile's sample list: entries 0..EXTRA_SAMPLES-1
// are samples 1.. of the first edge pixel of the first invocation that has one, and so on.
struct ListedSample {
    coord: vec2<u32>,
    sample: u32,
}

fn listed_sample(group: vec3<u32>, entry: u32) -> ListedSample {
    let ordinal = entry / ENTRIES_PER_EDGE;
    // The invocation whose edge pixels hold `ordinal`: the last whose count before it is at
    // most `ordinal` (a binary search of the prefix sum).
    var lo = 0u;
    var hi = INVOCATIONS - 1u;
    while lo < hi {
        let mid = (lo + hi + 1u) / 2u;
        if edges_before[mid] <= ordinal {
            lo = mid;
        } else {
            hi = mid - 1u;
        }
    }
    var bits = edge_bits[lo];
    for (var k = edges_before[lo]; k < ordinal; k++) {
        bits &= bits - 1u;
    }
    return ListedSample(pixel_coord(group, lo, countTrailingZeros(bits)), 1u + entry % ENTRIES_PER_EDGE);
}

// The first entry of the tile list (entries below `length`, ascending) whose light has shadow
// views; `length` without SHADOWS.
fn first_shadowed_entry(length: u32) -> u32 {
    var lo = 0u;
    var hi = select(0u, length, SHADOWS);
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if tile_list[mid] < frame.first_shadowed {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return select(length, lo, SHADOWS);
}

// Adds the listed lights of `cell` (entries of the tile list below `length`) to `total`: the
// entries below `split` without a shadow lookup, the rest with one, each in a loop of its own.
fn add_cell_lights(texel: Texel, cell: u32, length: u32, split: u32, total: vec3<f32>, specular_tint: bool) -> vec3<f32> {
    // Off-screen and background samples shade nothing: their loops are empty.
    let end = select(0u, length, texel.valid);
    var sum = total;
    for (var word = 0u; word < (min(split, end) + 31u) / 32u; word++) {
        var bits = atomicLoad(&cell_masks[cell][word]) & bits_below(word, split);
        while bits != 0u {
            let entry = word * 32u + countTrailingZeros(bits);
            bits &= bits - 1u;
            sum += light_contribution(lights[tile_list[entry]], texel.surface, specular_tint);
        }
    }
    if SHADOWS {
        for (var word = split / 32u; word < (end + 31u) / 32u; word++) {
            var bits = atomicLoad(&cell_masks[cell][word]) & ~bits_below(word, split);
            while bits != 0u {
                let entry = word * 32u + countTrailingZeros(bits);
                bits &= bits - 1u;
                sum += shadowed_contribution(tile_list[entry], texel.surface, specular_tint);
            }
        }
    }
    return sum;
}

// Adds the listed lights of each pixel's cell, in list order, to its first shading point (its
// centre, or an edge pixel's first sample), and of this invocation's share of the sample list
// (entries index, index + INVOCATIONS, ...) to theirs. When `last`, simple pixels are written and the totals become colours, for the
// resolve. The surfaces are read again here rather than kept from before the barriers: values
// held across a barrier are spilled on some devices (lavapipe), which made shading twice as
// slow.
fn shade_cells(group: vec3<u32>, index: u32, size: vec2<u32>, length: u32, entries: u32, totals: ptr<function, array<vec3<f32>, PIXELS>>, sample_totals: ptr<function, array<vec3<f32>, ENTRY_SLOTS>>, last: bool) {
    let specular_tint = frame.specular_tint != 0u;
    let edges = edge_bits[index];
    let split = first_shadowed_entry(length);
    for (var k = 0u; k < PIXELS; k++) {
        let coord = pixel_coord(group, index, k);
        let texel = load_surface(coord, size, 0u, (edges & (1u << k)) != 0u);
        let total = add_cell_lights(texel, cell_of(coord), length, split, (*totals)[k], specular_tint);
        if last {
            let color = sample_color(texel, total);
            (*totals)[k] = color;
            if (edges & (1u << k)) == 0u {
                write_pixel(coord, size, color, 1u);
            }
        } else {
            (*totals)[k] = total;
        }
    }
    // At one sample the list is empty; the constant keeps its loop out of the variant, since
    // a device that runs a loop's body once before its test (lavapipe) would pay for it.
    if EXTRA_SAMPLES > 0u {
        for (var t = 0u; index + t * INVOCATIONS < entries; t++) {
            let listed = listed_sample(group, index + t * INVOCATIONS);
            let texel = load_surface(listed.coord, size, listed.sample, true);
            let total = add_cell_lights(texel, cell_of(listed.coord), length, split, (*sample_totals)[t], specular_tint);
            (*sample_totals)[t] = select(total, sample_color(texel, total), last);
        }
    }
}

// Writes the edge pixels: each owner adds its pixels' listed samples, in sample order, to its
// first sample's colour. The listed colours reach their owners through the tile list's
// memory (no longer needed), RESOLVE_BATCH entries at a time.
fn resolve_edges(group: vec3<u32>, index: u32, size: vec2<u32>, entries: u32, colors: ptr<function, array<vec3<f32>, PIXELS>>, sample_colors: ptr<function, array<vec3<f32>, ENTRY_SLOTS>>) {
    let edges = edge_bits[index];
    var sums: array<vec4<f32>, PIXELS>;
    for (var k = 0u; k < PIXELS; k++) {
        sums[k] = resolve_add(vec4<f32>(0.0), (*colors)[k]);
    }
    let batches = (entries + RESOLVE_BATCH - 1u) / RESOLVE_BATCH;
    for (var b = 0u; b < batches; b++) {
        let first = b * RESOLVE_BATCH;
        // Everyone is done with the tile list (or the previous batch).
        workgroupBarrier();
        for (var t = 0u; index + t * INVOCATIONS < entries; t++) {
            let entry = index + t * INVOCATIONS;
            if entry >= first && entry < first + RESOLVE_BATCH {
                let color = (*sample_colors)[t];
                for (var c = 0u; c < 3u; c++) {
                    tile_list[(entry - first) * 3u + c] = bitcast<u32>(color[c]);
                }
            }
        }
        workgroupBarrier();
        var bits = edges;
        var ordinal = edges_before[index];
        while bits != 0u {
            let k = countTrailingZeros(bits);
            bits &= bits - 1u;
            let entry = ordinal * EXTRA_SAMPLES;
            if entry >= first && entry < first + RESOLVE_BATCH {
                for (var e = 0u; e < EXTRA_SAMPLES; e++) {
                    let word = (entry + e - first) * 3u;
                    let color = vec3<f32>(bitcast<f32>(tile_list[word]), bitcast<f32>(tile_list[word + 1u]), bitcast<f32>(tile_list[word + 2u]));
                    sums[k] = resolve_add(sums[k], color);
                }
            }
            ordinal += 1u;
        }
    }
    var bits = edges;
    while bits != 0u {
        let k = countTrailingZeros(bits);
        bits &= bits - 1u;
        write_pixel(pixel_coord(group, index, k), size, sums[k].rgb / sums[k].w, SAMPLES);
    }
}
