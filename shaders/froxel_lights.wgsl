// froxel_lights.wgsl — a point shaded with its froxel's light list: the clustered lighting
// pass and the transparent pass both sum their lights here, from the view group's lights,
// binning masks and cluster lists (view.wgsl).

struct FroxelLights {
    // The sum of the lights' contributions, in list (ascending index) order.
    total: vec3<f32>,
    // The list's length, for statistics and the froxel view.
    listed: u32,
}

// The lights of froxel f at surface s, in ascending index (the lighting order of
// shadow_lookup.wgsl, so those with shadow views last): its list where the list fitted the
// buffer, else every light binned in its coarse tile. That is a superset in the same order,
// and the lights the list leaves out add exactly zero here (the culling rules), so the sum is
// the same bit for bit. Both are loops whose trip count is zero when not taken, not the sides
// of an `if`: lavapipe and SwiftShader run both sides of a branch, and on SwiftShader the
// fallback (almost never taken) with the cluster pass's froxel test made the clustered
// lighting pass of an empty frame three times as slow.
fn froxel_lights(f: u32, s: Surface, specular_tint: bool) -> FroxelLights {
    let start = cluster_offsets[f];
    let end = cluster_offsets[f + 1u];
    let fits = end <= arrayLength(&cluster_indices);
    let listed_end = select(start, end, fits);
    let split = shadow_split(0u, frame.light_count);
    var total = vec3<f32>(0.0);
    // The list ascends, so its lights without shadow views come first.
    var j = start;
    for (; j < listed_end; j++) {
        let i = cluster_indices[j];
        if i >= split {
            break;
        }
        total += light_contribution(lights[i], s, specular_tint);
    }
    if SHADOWS {
        for (; j < listed_end; j++) {
            total += shadowed_contribution(cluster_indices[j], s, specular_tint);
        }
    }
    let words = select(frame.mask_words, 0u, fits);
    for (var w = 0u; w < min(words, (split + 31u) / 32u); w++) {
        // In the loop, which runs only on this path: the coarse tile's divisions, done for
        // every pixel, cost SwiftShader a fifth of an empty frame's pass.
        var bits = coarse_masks[coarse_base(f) + frame.summary_words + w] & bits_below(w, split);
        while bits != 0u {
            let i = w * 32u + countTrailingZeros(bits);
            bits &= bits - 1u;
            total += light_contribution(lights[i], s, specular_tint);
        }
    }
    if SHADOWS {
        for (var w = split / 32u; w < words; w++) {
            var bits = coarse_masks[coarse_base(f) + frame.summary_words + w] & ~bits_below(w, split);
            while bits != 0u {
                let i = w * 32u + countTrailingZeros(bits);
                bits &= bits - 1u;
                total += shadowed_contribution(i, s, specular_tint);
            }
        }
    }
    return FroxelLights(total, end - start);
}
