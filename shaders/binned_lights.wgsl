// binned_lights.wgsl — a point shaded with every light binned into its coarse tile
// (binning.wgsl), in ascending index: the fallback of a froxel whose list did not fit
// (froxel_lights.wgsl) and of a few-light tile whose list did not fit its slots (lighting.wgsl).

// The lights binned into the coarse tile whose words start at `base`, at surface s, summed in
// ascending index (the lighting order of shadow_lookup.wgsl, those with shadow views last),
// and how many they were. Only the rounds whose summary bit is set are read, so a tile far
// from most lights reads few words. A light binned here that cannot reach s adds exactly zero
// (the culling rules), so the sum equals brute force's bit for bit. With `walk` false nothing
// is read: a loop of no trips rather than the side of an `if`, since the CPU drivers run both
// sides of a branch.
fn binned_lights(base: u32, walk: bool, s: Surface, specular_tint: bool) -> ListedLights {
    let split = shadow_split(0u, frame.light_count);
    var total = vec3<f32>(0.0);
    var count = 0u;
    for (var summary = 0u; summary < select(0u, frame.summary_words, walk); summary++) {
        var rounds = coarse_masks[base + summary];
        while rounds != 0u {
            let round = summary * 32u + countTrailingZeros(rounds);
            rounds &= rounds - 1u;
            let end = min((round + 1u) * ROUND_WORDS, frame.mask_words);
            for (var w = round * ROUND_WORDS; w < end; w++) {
                let word = coarse_masks[base + frame.summary_words + w];
                count += countOneBits(word);
                // A word's lights below `split` (no shadow views), then its others: still
                // ascending, since every light of a later word lies above both.
                var bits = word & bits_below(w, split);
                while bits != 0u {
                    let i = w * 32u + countTrailingZeros(bits);
                    bits &= bits - 1u;
                    total += light_contribution(lights[i], s, specular_tint);
                }
                if SHADOWS {
                    bits = word & ~bits_below(w, split);
                    while bits != 0u {
                        let i = w * 32u + countTrailingZeros(bits);
                        bits &= bits - 1u;
                        total += shadowed_contribution(i, s, specular_tint);
                    }
                }
            }
        }
    }
    return ListedLights(total, count);
}
