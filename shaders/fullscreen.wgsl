// fullscreen.wgsl — one triangle over the whole target, the vertex stage of every fullscreen
// draw (the present pass, the transparent pass's composite, the mip-chain pass).

struct FullscreenVertex {
    @builtin(position) clip: vec4<f32>,
    // 0 to 1 across the target, y down, as texture coordinates run.
    @location(0) uv: vec2<f32>,
}

// Vertex `vertex` of three: (0,0), (2,0), (0,2) in uv, so the triangle covers the target once.
@vertex
fn vs_fullscreen(@builtin(vertex_index) vertex: u32) -> FullscreenVertex {
    let uv = vec2<f32>(f32((vertex << 1u) & 2u), f32(vertex & 2u));
    return FullscreenVertex(vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0), uv);
}
