// lighting_equations.wgsl — the two shading models (docs/ARCHITECTURE.md), the one place each
// is written in WGSL: Phong, and glTF's metallic-roughness under KHR_lights_punctual's units.
// `frame.brdf` picks one for the frame. Mirrored in f64 by src/reference.rs (the CPU oracle);
// keep the two in step.

const PI: f32 = 3.14159265358979;

struct Surface {
    position: vec3<f32>,
    // Unit surface normal.
    normal: vec3<f32>,
    // Unit vector from the surface to the camera.
    to_eye: vec3<f32>,
    // Linear colour (Phong's albedo, the metallic-roughness base colour).
    albedo: vec3<f32>,
    // Phong: the exponent and the specular intensity.
    shininess: f32,
    specular: f32,
    // Metallic-roughness: perceptual roughness (MIN_ROUGHNESS..1) and metalness (0..1). The
    // G-buffer keeps them where Phong's shininess and specular are.
    roughness: f32,
    metallic: f32,
    // How much ambient light reaches the surface (0..1), and the radiance it emits.
    occlusion: f32,
    emissive: vec3<f32>,
}

// saturate(1 - d^2/r^2)^2, written so it is exactly zero at and beyond the range whatever the
// precision of the division: culling relies on that zero.
fn distance_attenuation(distance_sq: f32, range: f32) -> f32 {
    let range_sq = range * range;
    if distance_sq >= range_sq {
        return 0.0;
    }
    let x = 1.0 - distance_sq / range_sq;
    return x * x;
}

// smoothstep(cos_outer, cos_inner, cos_angle), exactly zero at and outside the outer cone and
// defined when inner == outer (where WGSL's smoothstep is not).
fn cone_attenuation(cos_angle: f32, cos_outer: f32, cos_inner: f32) -> f32 {
    if cos_angle <= cos_outer {
        return 0.0;
    }
    let t = saturate((cos_angle - cos_outer) / max(cos_inner - cos_outer, 1e-6));
    return t * t * (3.0 - 2.0 * t);
}

// One light's reflected radiance under the frame's shading model. Exactly zero wherever the
// light cannot reach (beyond its range, outside a spot's cone, behind the surface), so
// skipping such a light (culling) leaves the sum bit-for-bit unchanged.
fn light_contribution(light: GpuLight, s: Surface, specular_tint: bool) -> vec3<f32> {
    if frame.brdf == BRDF_PBR {
        return metallic_roughness_light(light, s);
    }
    return phong_light(light, s, specular_tint);
}

// Lambert diffuse + Phong specular of one light, attenuated by the windowed falloff.
fn phong_light(light: GpuLight, s: Surface, specular_tint: bool) -> vec3<f32> {
    var to_light = -light.direction;
    var attenuation = 1.0;
    if light.kind != LIGHT_DIRECTIONAL {
        let d = light.position - s.position;
        let distance_sq = dot(d, d);
        attenuation = distance_attenuation(distance_sq, light.range);
        // A light exactly on the surface has no direction: it adds nothing.
        if attenuation <= 0.0 || distance_sq <= 0.0 {
            return vec3<f32>(0.0);
        }
        to_light = d * inverseSqrt(distance_sq);
        if light.kind == LIGHT_SPOT {
            attenuation *= cone_attenuation(dot(-to_light, light.direction), light.cos_outer, light.cos_inner);
            if attenuation <= 0.0 {
                return vec3<f32>(0.0);
            }
        }
    }
    let n_dot_l = dot(s.normal, to_light);
    // Light from behind the surface adds neither diffuse nor specular.
    if n_dot_l <= 0.0 {
        return vec3<f32>(0.0);
    }
    let diffuse = saturate(n_dot_l) * light.color * s.albedo;
    let r_dot_v = saturate(dot(reflect(-to_light, s.normal), s.to_eye));
    // pow(0, a) is exp2(a * -inf) on some GPUs: keep the zero explicit.
    var specular = select(0.0, pow(r_dot_v, s.shininess), r_dot_v > 0.0) * light.color * s.specular;
    if specular_tint {
        specular *= s.albedo;
    }
    return (diffuse + specular) * attenuation;
}

// KHR_lights_punctual's falloff, max(min(1 - (d/r)^4, 1), 0) / d^2: inverse-square, windowed
// to exactly zero at and beyond the range. The caller excludes d = 0.
fn punctual_falloff(distance_sq: f32, range: f32) -> f32 {
    let range_sq = range * range;
    if distance_sq >= range_sq {
        return 0.0;
    }
    let x = distance_sq / range_sq;
    return (1.0 - x * x) / distance_sq;
}

// KHR_lights_punctual's spot cone: t^2, t = (cos - cos_outer) / (cos_inner - cos_outer) within
// 0..1; exactly zero at and outside the outer cone.
fn punctual_cone(cos_angle: f32, cos_outer: f32, cos_inner: f32) -> f32 {
    if cos_angle <= cos_outer {
        return 0.0;
    }
    let t = saturate((cos_angle - cos_outer) / max(cos_inner - cos_outer, 1e-6));
    return t * t;
}

// glTF 2.0's metallic-roughness BRDF (Appendix B, as glTF-Sample-Renderer writes it) for one
// light: (diffuse + specular) * radiance * n.l, with a = roughness^2, the GGX distribution,
// height-correlated Smith visibility, Schlick Fresnel (f0 = mix(0.04, base, metallic),
// f90 = 1) and diffuse (1 - F) * mix(base, 0, metallic) / pi. Point and spot colours are in
// candela, directional ones in lux.
fn metallic_roughness_light(light: GpuLight, s: Surface) -> vec3<f32> {
    var to_light = -light.direction;
    var radiance = light.color;
    if light.kind != LIGHT_DIRECTIONAL {
        let d = light.position - s.position;
        let distance_sq = dot(d, d);
        // A light exactly on the surface has no direction: it adds nothing.
        if distance_sq <= 0.0 {
            return vec3<f32>(0.0);
        }
        var attenuation = punctual_falloff(distance_sq, light.range);
        if attenuation <= 0.0 {
            return vec3<f32>(0.0);
        }
        to_light = d * inverseSqrt(distance_sq);
        if light.kind == LIGHT_SPOT {
            attenuation *= punctual_cone(dot(-to_light, light.direction), light.cos_outer, light.cos_inner);
            if attenuation <= 0.0 {
                return vec3<f32>(0.0);
            }
        }
        radiance *= attenuation;
    }
    let n_dot_l = dot(s.normal, to_light);
    if n_dot_l <= 0.0 {
        return vec3<f32>(0.0);
    }
    let n = s.normal;
    let v = s.to_eye;
    let h = normalize(to_light + v);
    let n_dot_v = saturate(dot(n, v));
    let n_dot_h = saturate(dot(n, h));
    let v_dot_h = saturate(dot(v, h));
    let l = saturate(n_dot_l);
    let a = s.roughness * s.roughness;
    let a2 = a * a;
    let f0 = mix(vec3<f32>(0.04), s.albedo, s.metallic);
    let fresnel = f0 + (vec3<f32>(1.0) - f0) * pow(1.0 - v_dot_h, 5.0);
    let ggx_v = l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    let ggx_l = n_dot_v * sqrt(l * l * (1.0 - a2) + a2);
    let visibility = 0.5 / (ggx_v + ggx_l);
    // GGX's denominator (n.h)^2 (a2 - 1) + 1 is 1 - (n.h)^2 + (n.h a)^2, and 1 - (n.h)^2 is
    // |n x h|^2 for unit vectors: the cross product keeps the f32 digits that the difference
    // loses at a smooth surface's peak (n.h near 1, a2 near 0). Where n.h clamps to 0 (a view
    // below the shading normal) the denominator is 1, as the clamped formula's.
    let n_cross_h = cross(n, h);
    let sin_sq = select(1.0, dot(n_cross_h, n_cross_h), dot(n, h) > 0.0);
    let f = sin_sq + (n_dot_h * a) * (n_dot_h * a);
    let distribution = a2 / (PI * f * f);
    let diffuse = (vec3<f32>(1.0) - fresnel) * mix(s.albedo, vec3<f32>(0.0), s.metallic) / PI;
    let specular = fresnel * (distribution * visibility);
    return (diffuse + specular) * radiance * l;
}

// Ambient light reflected: Phong's ambient * albedo, metallic-roughness's
// ambient * mix(base, 0, metallic); both times the occlusion.
fn ambient_term(ambient: vec3<f32>, s: Surface) -> vec3<f32> {
    if frame.brdf == BRDF_PBR {
        return ambient * mix(s.albedo, vec3<f32>(0.0), s.metallic) * s.occlusion;
    }
    return ambient * s.albedo * s.occlusion;
}
