// present.wgsl — exposure, tonemap and sRGB encoding of the HDR image, drawn as one
// fullscreen triangle into a window surface or an offscreen texture.
//
// The loader prefixes ENCODE_SRGB: true when the target format stores its bytes as given
// (e.g. Bgra8Unorm), false when the format encodes sRGB by itself (e.g. Rgba8UnormSrgb).

const TONEMAP_NONE: u32 = 0u;
const TONEMAP_REINHARD: u32 = 1u;
const TONEMAP_ACES: u32 = 2u;

@group(0) @binding(0) var hdr_image: texture_2d<f32>;
@group(0) @binding(1) var<uniform> frame: FrameUniforms;

@vertex
fn vs_main(@builtin(vertex_index) vertex: u32) -> @builtin(position) vec4<f32> {
    // (0,0), (2,0), (0,2) in uv: one triangle covering the whole screen.
    let uv = vec2<f32>(f32((vertex << 1u) & 2u), f32(vertex & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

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

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let hdr = textureLoad(hdr_image, vec2<u32>(position.xy), 0).rgb;
    var color = saturate(tonemap(max(hdr, vec3<f32>(0.0)) * frame.exposure, frame.tonemap));
    if ENCODE_SRGB {
        color = linear_to_srgb(color);
    }
    return vec4<f32>(color, 1.0);
}
