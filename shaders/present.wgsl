// present.wgsl — exposure, tonemap and sRGB encoding of the HDR image, drawn as one
// fullscreen triangle into a window surface or an offscreen texture; or a debug view: the
// lights-per-pixel heatmap with its legend, a G-buffer channel, the edge pixels, the
// transparent surfaces' froxel lists, the shadow atlas or the shadowed lights per pixel.
//
// The loader prefixes ENCODE_SRGB: true when the target format stores its bytes as given
// (e.g. Bgra8Unorm), false when the format encodes sRGB by itself (e.g. Rgba8UnormSrgb);
// DEBUG_VIEWS: false builds the lit image alone, true the debug views (frame.debug_view); the
// tile size, for reading the lighting pass's statistics; and HEAT_STOPS, the heatmap's colours.

// The largest finite half float: the HDR image cannot hold more.
const MAX_HDR: f32 = 65504.0;

// The G-buffer is group 1, bindings 0-3 (gbuffer_samples.wgsl); the debug views show the
// surface at each pixel's centre, where the lighting pass shades a pixel of one surface.
@group(1) @binding(5) var hdr_image: texture_2d<f32>;
@group(1) @binding(6) var<storage, read> tile_stats: array<u32>;

// Mirrored by reference::tonemap.
fn tonemap(c: vec3<f32>, curve: u32) -> vec3<f32> {
    switch curve {
        case TONEMAP_REINHARD: {
            return c / (1.0 + c);
        }
        case TONEMAP_ACES: {
            // Narkowicz's fit of the ACES filmic curve.
            return (c * (2.51 * c + 0.03)) / (c * (2.43 * c + 0.59) + 0.14);
        }
        default: {
            return c;
        }
    }
}

// The sRGB transfer function (IEC 61966-2-1), mirrored by reference::linear_to_srgb.
fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let low = c * 12.92;
    let high = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(high, low, c <= vec3<f32>(0.0031308));
}

// A 3x5 pixel font for the legend's numbers: bit 14 is the top-left pixel, row by row.
fn digit_pixel(digit: u32, x: u32, y: u32) -> bool {
    let glyphs = array<u32, 10>(0x7b6fu, 0x2c97u, 0x73e7u, 0x73cfu, 0x5bc9u, 0x79cfu, 0x79efu, 0x7249u, 0x7befu, 0x7bcfu);
    return ((glyphs[digit] >> (14u - (y * 3u + x))) & 1u) != 0u;
}

// Whether pixel `p` is lit by `value` written from `origin` (top-left), glyphs scaled 2x.
fn number_pixel(value: u32, origin: vec2<f32>, p: vec2<f32>) -> bool {
    var digits = 1u;
    for (var v = value; v >= 10u; v /= 10u) {
        digits += 1u;
    }
    let q = (p - origin) / 2.0;
    if q.x < 0.0 || q.y < 0.0 || q.y >= 5.0 || q.x >= f32(digits * 4u) {
        return false;
    }
    let column = u32(q.x);
    let glyph_x = column % 4u;
    if glyph_x == 3u {
        return false;
    }
    var divisor = 1u;
    for (var k = 1u; k < digits - column / 4u; k++) {
        divisor *= 10u;
    }
    return digit_pixel((value / divisor) % 10u, glyph_x, u32(q.y));
}

// The heatmap's legend in the bottom-left corner: the colour scale from 0 to heatmap_max,
// with both numbers. Its colour where pixel `coord` is part of it (alpha 1), else alpha 0.
fn legend(coord: vec2<u32>) -> vec4<f32> {
    let size = textureDimensions(hdr_image);
    let p = vec2<f32>(coord) + 0.5;
    let bar = vec4<f32>(16.0, f32(size.y) - 28.0, 272.0, f32(size.y) - 16.0);
    if p.x >= bar.x && p.x < bar.z && p.y >= bar.y && p.y < bar.w {
        let t = (p.x - bar.x) / (bar.z - bar.x);
        let tick = fract(t * 4.0 + 0.002) < 0.008 && p.y > bar.w - 4.0;
        return vec4<f32>(select(heat(t), vec3<f32>(1.0), tick), 1.0);
    }
    let label_y = bar.y - 14.0;
    if number_pixel(0u, vec2<f32>(bar.x, label_y), p) || number_pixel(frame.heatmap_max, vec2<f32>(bar.z - 24.0, label_y), p) {
        return vec4<f32>(1.0);
    }
    return vec4<f32>(0.0);
}

// The heatmap: each pixel coloured by the lights its 8x8 cell of its tile shades.
fn heatmap(coord: vec2<u32>, point: GBufferPoint) -> vec3<f32> {
    if !point.valid {
        return vec3<f32>(0.1);
    }
    // The lighting pass's statistics (tile_stats.wgsl).
    let size = textureDimensions(hdr_image);
    let tile = coord / TILE_SIZE;
    let tiles_x = (size.x + TILE_SIZE - 1u) / TILE_SIZE;
    let lights = tile_stats[tile_stats_cell(tile.y * tiles_x + tile.x, cell_of(coord))];
    return heat(f32(lights) / f32(max(frame.heatmap_max, 1u)));
}

// The tile classes' colours, in TileClass order: ambient grey, few green, few with edges
// cyan, many orange, many with edges red.
const CLASS_COLOURS = array<vec3<f32>, 5>(
    vec3<f32>(0.35, 0.35, 0.45),
    vec3<f32>(0.1, 0.8, 0.2),
    vec3<f32>(0.0, 0.8, 0.9),
    vec3<f32>(1.0, 0.55, 0.0),
    vec3<f32>(0.95, 0.1, 0.1),
);

// The class each tile was shaded as (its header's class bits, tile_stats.wgsl) over the dimmed
// lit image, tiles outlined, and the legend: a swatch a class, in TileClass order, in the
// bottom-left corner. Black where the frame did not class its tiles.
fn tile_classes(coord: vec2<u32>) -> vec3<f32> {
    let size = textureDimensions(hdr_image);
    let p = vec2<f32>(coord) + 0.5;
    for (var c = 0u; c < CLASS_COUNT; c++) {
        let corner = vec2<f32>(16.0 + f32(c) * 20.0, f32(size.y) - 28.0);
        if all(p >= corner) && all(p < corner + 12.0) {
            return CLASS_COLOURS[c];
        }
    }
    let tile = coord / TILE_SIZE;
    let tiles_x = (size.x + TILE_SIZE - 1u) / TILE_SIZE;
    let header = tile_stats[tile_stats_header(tile.y * tiles_x + tile.x)];
    let tile_class = (header & ~TILE_STATS_GEOMETRY) >> TILE_STATS_CLASS_SHIFT;
    if tile_class == 0u {
        return vec3<f32>(0.0);
    }
    let lit = saturate(tonemap(textureLoad(hdr_image, coord, 0).rgb * frame.exposure, frame.tonemap));
    let border = any(coord % TILE_SIZE == vec2<u32>(0u));
    return select(0.6 * CLASS_COLOURS[min(tile_class - 1u, CLASS_COUNT - 1u)] + 0.4 * lit, vec3<f32>(0.0), border);
}

// The shadow atlas, a square the frame's height from the left edge: depth as grey (nearer the
// light brighter, cleared texels black), each view's tile outlined in orange; to its right the
// lit image, dimmed.
fn atlas_view(coord: vec2<u32>) -> vec3<f32> {
    let side = f32(frame.viewport_height);
    let p = vec2<f32>(coord) + 0.5;
    if p.x >= side {
        return 0.3 * saturate(tonemap(textureLoad(hdr_image, coord, 0).rgb * frame.exposure, frame.tonemap));
    }
    let uv = p / side;
    let texels = textureDimensions(shadow_atlas);
    let depth = textureLoad(shadow_atlas, min(vec2<u32>(uv * vec2<f32>(texels)), texels - 1u), 0);
    let border = 1.0 / side;
    for (var v = 0u; v < frame.shadow_views; v++) {
        let r = shadow_views[v].rect;
        let inside = all(uv >= r.xy) && all(uv < r.xy + r.zw);
        let edge = any(uv < r.xy + border) || any(uv >= r.xy + r.zw - border);
        if inside && edge {
            return vec3<f32>(1.0, 0.45, 0.0);
        }
    }
    return vec3<f32>(pow(saturate(1.0 - depth), 0.25));
}

// The shadowed lights pixel `coord` lies in the shadow of: casting lights that reach its first
// sample and that their shadow views see as at least partly blocked, on the heatmap's scale.
// Each light is visited once, at its first view.
fn shadowed_lights(coord: vec2<u32>, point: GBufferPoint) -> vec3<f32> {
    if !point.valid {
        return vec3<f32>(0.1);
    }
    let s = sample_surface(coord, 0u, point);
    var count = 0u;
    for (var v = 0u; v < frame.shadow_views; v++) {
        let light = lights[shadow_views[v].light];
        if (light.shadow & 0xffffffu) != v {
            continue;
        }
        if any(light_contribution(light, s, false) > vec3<f32>(0.0)) && shadow_visibility(light, s) < 1.0 {
            count += 1u;
        }
    }
    return heat(f32(count) / f32(max(frame.heatmap_max, 1u)));
}

fn debug_color(coord: vec2<u32>) -> vec3<f32> {
    let point = load_centre_point(coord);
    if frame.debug_view == VIEW_SHADOWS {
        return atlas_view(coord);
    }
    if frame.debug_view == VIEW_CLASSES {
        return tile_classes(coord);
    }
    if frame.debug_view == VIEW_HEATMAP || frame.debug_view == VIEW_FROXELS || frame.debug_view == VIEW_SHADOWED {
        let key = legend(coord);
        if key.a > 0.0 {
            return key.rgb;
        }
    }
    if frame.debug_view == VIEW_HEATMAP {
        return heatmap(coord, point);
    }
    if frame.debug_view == VIEW_SHADOWED {
        return shadowed_lights(coord, point);
    }
    if frame.debug_view == VIEW_EDGES {
        // The lighting pass's alpha: the samples it shaded.
        let hdr = textureLoad(hdr_image, coord, 0);
        let lit = saturate(tonemap(clamp(hdr.rgb * frame.exposure, vec3<f32>(0.0), vec3<f32>(MAX_HDR)), frame.tonemap));
        return select(lit * 0.3, vec3<f32>(1.0, 0.45, 0.0), hdr.a > 1.0);
    }
    if frame.debug_view == VIEW_FROXELS {
        // The transparent pass drew each pane's froxel list length over the lit image.
        return textureLoad(hdr_image, coord, 0).rgb;
    }
    if !point.valid {
        return vec3<f32>(0.0);
    }
    switch frame.debug_view {
        case VIEW_POSITION: {
            return fract(point.world * 0.25);
        }
        case VIEW_NORMAL: {
            return textureLoad(gbuffer_normal, coord, 0u).xyz * 0.5 + 0.5;
        }
        case VIEW_ALBEDO: {
            return textureLoad(gbuffer_albedo, coord, 0u).rgb;
        }
        case VIEW_SHININESS: {
            // Log2 scaled: 1 is black, 4096 white.
            return vec3<f32>(log2(max(textureLoad(gbuffer_albedo, coord, 0u).a, 1.0)) / 12.0);
        }
        default: {
            return vec3<f32>(0.0);
        }
    }
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let coord = vec2<u32>(position.xy);
    var color: vec3<f32>;
    if !DEBUG_VIEWS {
        let hdr = textureLoad(hdr_image, coord, 0).rgb;
        // Clamped to the largest half float first, so no exposure can overflow a tonemap's
        // products into infinity or NaN.
        let exposed = clamp(hdr * frame.exposure, vec3<f32>(0.0), vec3<f32>(MAX_HDR));
        color = saturate(tonemap(exposed, frame.tonemap));
    } else {
        // Debug views show their values as they are: no exposure, no tonemap.
        color = saturate(debug_color(coord));
    }
    if ENCODE_SRGB {
        color = linear_to_srgb(color);
    }
    return vec4<f32>(color, 1.0);
}
