// froxels.wgsl — the cluster grid, shared by the cluster pass (clusters.wgsl), which lists
// the lights of every froxel, and the clustered lighting pass, which shades them.
//
// A froxel is a cluster tile (CLUSTER_TILE pixels square, inside one coarse tile of the
// binning grid, whose lights are its candidates) by one of CLUSTER_SLICES depth slices, spaced
// exponentially in view distance: slice k starts at near * 2^(k / cluster_depth_scale), the
// first reaches back to the eye and the last to the far plane. Froxel f is slice f / tiles of
// cluster tile f % tiles (row-major). Its bounds are the
// view-space box of its piece of the frustum, widened so that rounding in the slice a point is
// given (log2) and in the bounds (exp2) can never leave a point outside its froxel's box.

// Relative widening of a froxel's depth range and extent: exp2 and log2 are within a few ULP.
const FROXEL_PAD: f32 = 1e-3;

fn cluster_tiles_x() -> u32 {
    return (frame.viewport_width + CLUSTER_TILE - 1u) / CLUSTER_TILE;
}

fn froxel_tiles() -> u32 {
    return cluster_tiles_x() * ((frame.viewport_height + CLUSTER_TILE - 1u) / CLUSTER_TILE);
}

fn froxel_count() -> u32 {
    return froxel_tiles() * CLUSTER_SLICES;
}

// The froxel of a point at view distance `distance` in pixel `coord`.
fn froxel_of(coord: vec2<u32>, distance: f32) -> u32 {
    let tile = coord / CLUSTER_TILE;
    let slice = floor(log2(max(distance, frame.near) / frame.near) * frame.cluster_depth_scale);
    let k = u32(clamp(slice, 0.0, f32(CLUSTER_SLICES - 1u)));
    return k * froxel_tiles() + tile.y * cluster_tiles_x() + tile.x;
}

// The view distance at which slice k starts.
fn slice_start(k: u32) -> f32 {
    return frame.near * exp2(f32(k) / frame.cluster_depth_scale);
}

struct FroxelBox {
    lo: vec3<f32>,
    hi: vec3<f32>,
}

// The cluster tile (x, y) of froxel f.
fn froxel_tile(f: u32) -> vec2<u32> {
    let tile = f % froxel_tiles();
    return vec2<u32>(tile % cluster_tiles_x(), tile / cluster_tiles_x());
}

fn froxel_box(f: u32) -> FroxelBox {
    let k = f / froxel_tiles();
    let tile = froxel_tile(f);
    let near = select(slice_start(k) * (1.0 - FROXEL_PAD), 0.0, k == 0u);
    let far = select(slice_start(k + 1u), frame.far, k + 1u == CLUSTER_SLICES) * (1.0 + FROXEL_PAD);
    // The tile's pixels in normalised device coordinates (y up).
    let size = vec2<f32>(f32(frame.viewport_width), f32(frame.viewport_height));
    let first = vec2<f32>(tile * CLUSTER_TILE);
    let last = min(first + f32(CLUSTER_TILE), size);
    let ndc_lo = vec2<f32>(first.x / size.x * 2.0 - 1.0, 1.0 - last.y / size.y * 2.0);
    let ndc_hi = vec2<f32>(last.x / size.x * 2.0 - 1.0, 1.0 - first.y / size.y * 2.0);
    // View x = ndc x * distance / P00 (and y likewise), at the nearest or farthest distance.
    let scale = frame.projection_scale;
    let lo = min(ndc_lo * near, ndc_lo * far) / scale;
    let hi = max(ndc_hi * near, ndc_hi * far) / scale;
    let pad = FROXEL_PAD * far * max(1.0 / scale.x, 1.0 / scale.y);
    return FroxelBox(vec3<f32>(lo - pad, -far), vec3<f32>(hi + pad, -near));
}

// Conservative: false only when light `light` adds exactly zero to every point of the froxel
// `box`, by the lighting pass's culling sphere and, for a spot, its cone.
fn light_reaches_froxel(light: GpuLight, box: FroxelBox, eye_l1: f32) -> bool {
    if light.kind == LIGHT_DIRECTIONAL {
        return true;
    }
    let sphere = cull_sphere(light.position, light.range, eye_l1);
    let view_center = (frame.view * vec4<f32>(light.position, 1.0)).xyz;
    if !sphere_hits_box(view_center, sphere.radius, box.lo, box.hi) {
        return false;
    }
    if light.kind != LIGHT_SPOT {
        return true;
    }
    // The box's centre in world space: the camera's axes are ray_x * P00, ray_y * P11 and
    // -ray_z; a rigid transform keeps the box's half-diagonal.
    let c = 0.5 * (box.lo + box.hi);
    let scale = frame.projection_scale;
    let center = frame.camera_position + frame.ray_x * (scale.x * c.x) + frame.ray_y * (scale.y * c.y) - frame.ray_z * c.z;
    let extent = 0.5 * length(box.hi - box.lo);
    return !sphere_outside_cone(center, extent * 1.0001 + sphere.margin, light);
}

// The first word of the binning masks (summary words, then mask words) of the coarse tile
// that holds froxel f's cluster tile.
fn coarse_base(f: u32) -> u32 {
    return coarse_tile_base(froxel_tile(f) * CLUSTER_TILE / frame.coarse_size);
}
