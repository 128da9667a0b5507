// froxel_lights.wgsl — a point shaded with its froxel's light list: the clustered lighting
// pass and the transparent pass both sum their lights here, from the view group's lights,
// binning masks and cluster lists (view.wgsl).

// Lights summed at a point from a list (a froxel's, a coarse tile's).
struct ListedLights {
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
fn froxel_lights(f: u32, s: Surface, specular_tint: bool) -> ListedLights {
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
    total += binned_lights(coarse_base(f), !fits, s, specular_tint).total;
    return ListedLights(total, end - start);
}
