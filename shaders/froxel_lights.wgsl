// froxel_lights.wgsl — a point shaded with its froxel's light list: the clustered lighting
// pass and the transparent pass both sum their lights here. Each user declares `lights`, the
// binning masks (`coarse_masks`) and the cluster lists (`cluster_offsets`, `cluster_indices`).

struct FroxelLights {
    // The sum of the lights' contributions, in list (ascending index) order.
    total: vec3<f32>,
    // The list's length, for statistics and the froxel view.
    listed: u32,
}

// The lights of froxel f at surface s. A froxel whose list did not fit the buffer tests its
// coarse tile's lights here, with the cluster pass's own test and order, so the sum is the same.
fn froxel_lights(f: u32, s: Surface, specular_tint: bool) -> FroxelLights {
    var total = vec3<f32>(0.0);
    let start = cluster_offsets[f];
    let end = cluster_offsets[f + 1u];
    if end <= arrayLength(&cluster_indices) {
        for (var j = start; j < end; j++) {
            total += light_contribution(lights[cluster_indices[j]], s, specular_tint);
        }
    } else {
        let box = froxel_box(f);
        let eye_l1 = camera_l1();
        let base = coarse_base(f);
        for (var w = 0u; w < frame.mask_words; w++) {
            var bits = coarse_masks[base + frame.summary_words + w];
            while bits != 0u {
                let i = w * 32u + countTrailingZeros(bits);
                bits &= bits - 1u;
                if light_reaches_froxel(lights[i], box, eye_l1) {
                    total += light_contribution(lights[i], s, specular_tint);
                }
            }
        }
    }
    return FroxelLights(total, end - start);
}
