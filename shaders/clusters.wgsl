// clusters.wgsl — the cluster pass: for every froxel (froxels.wgsl), the lights that can
// reach it, in ascending light index and uncapped, as one list per froxel in one buffer.
//
// Three entry points, dispatched in order after light binning: `count` (one invocation a
// froxel: how many of its coarse tile's binned lights reach it, into cluster_offsets[f + 1]),
// `scan` (one workgroup: those counts into running totals, so froxel f's list is
// cluster_indices[cluster_offsets[f] .. cluster_offsets[f + 1]]) and `fill` (the same test
// again, writing the lights). Each froxel walks its candidates in ascending order by itself,
// so the lists come out in ascending order with no atomics, the same every run. A froxel whose
// list would not fit the buffer writes nothing; its shaders then visit every light binned in
// its coarse tile, a superset in the same order that sums to the same bit for bit
// (froxel_lights.wgsl), and the renderer grows the buffer for the next frame: no light is ever
// dropped.

// The masks this pass reads and the lists it writes, through its own group (the view group's
// slots for them are placeholders here).
@group(1) @binding(0) var<storage, read> binned_masks: array<u32>;
@group(1) @binding(1) var<storage, read_write> offsets_out: array<u32>;
@group(1) @binding(2) var<storage, read_write> indices_out: array<u32>;

const SCAN_GROUP: u32 = 256u;

var<workgroup> partial_sums: array<u32, SCAN_GROUP>;

// Counts the lights of froxel f, and when `fill` writes them from indices_out[start].
fn walk_froxel(f: u32, start: u32, fill: bool) -> u32 {
    let box = froxel_box(f);
    let eye_l1 = camera_l1();
    let base = coarse_base(f);
    var n = 0u;
    // Rounds of LIGHTS_PER_ROUND lights with their summary bit set, then their mask words.
    for (var sw = 0u; sw < frame.summary_words; sw++) {
        var rounds = binned_masks[base + sw];
        while rounds != 0u {
            let round = sw * 32u + countTrailingZeros(rounds);
            rounds &= rounds - 1u;
            for (var w = round * (LIGHTS_PER_ROUND / 32u); w < min((round + 1u) * (LIGHTS_PER_ROUND / 32u), frame.mask_words); w++) {
                var bits = binned_masks[base + frame.summary_words + w];
                while bits != 0u {
                    let i = w * 32u + countTrailingZeros(bits);
                    bits &= bits - 1u;
                    if light_reaches_froxel(lights[i], box, eye_l1) {
                        if fill {
                            indices_out[start + n] = i;
                        }
                        n += 1u;
                    }
                }
            }
        }
    }
    return n;
}

fn froxel_index(id: vec3<u32>, groups: vec3<u32>) -> u32 {
    return id.y * groups.x * CLUSTER_GROUP_SIZE + id.x;
}

@compute @workgroup_size(CLUSTER_GROUP_SIZE, 1, 1)
fn count(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let f = froxel_index(id, groups);
    if f == 0u {
        offsets_out[0] = 0u;
    }
    if f < froxel_count() {
        offsets_out[f + 1u] = walk_froxel(f, 0u, false);
    }
}

// Running totals of offsets_out[1..=froxels], in place: each invocation sums a run of
// counts, one invocation adds up the runs, and each invocation writes its run's totals.
@compute @workgroup_size(SCAN_GROUP, 1, 1)
fn scan(@builtin(local_invocation_index) index: u32) {
    let total = froxel_count();
    let run = (total + SCAN_GROUP - 1u) / SCAN_GROUP;
    let first = 1u + index * run;
    let last = min(first + run, total + 1u);
    var sum = 0u;
    for (var i = first; i < last; i++) {
        sum += offsets_out[i];
    }
    partial_sums[index] = sum;
    workgroupBarrier();
    if index == 0u {
        var running = 0u;
        for (var i = 0u; i < SCAN_GROUP; i++) {
            let here = partial_sums[i];
            partial_sums[i] = running;
            running += here;
        }
    }
    workgroupBarrier();
    var running = partial_sums[index];
    for (var i = first; i < last; i++) {
        running += offsets_out[i];
        offsets_out[i] = running;
    }
}

@compute @workgroup_size(CLUSTER_GROUP_SIZE, 1, 1)
fn fill(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let f = froxel_index(id, groups);
    if f < froxel_count() && offsets_out[f + 1u] <= arrayLength(&indices_out) {
        walk_froxel(f, offsets_out[f], true);
    }
}
