// lighting_equations.wgsl — the lighting model (docs/ARCHITECTURE.md), the one place it is written in WGSL.
// Mirrored in f64 by src/reference.rs (the CPU oracle); keep the two in step.

struct Surface {
    position: vec3<f32>,
    // Unit surface normal.
    normal: vec3<f32>,
    // Unit vector from the surface to the camera.
    to_eye: vec3<f32>,
    // Linear colour.
    albedo: vec3<f32>,
    shininess: f32,
    specular: f32,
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

// Lambert diffuse + Phong specular of one light, attenuated. Returns exactly zero wherever the
// light cannot reach, so skipping such a light (culling) leaves the sum bit-for-bit unchanged.
fn light_contribution(light: GpuLight, s: Surface, specular_tint: bool) -> vec3<f32> {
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

fn ambient_term(ambient: vec3<f32>, s: Surface) -> vec3<f32> {
    return ambient * s.albedo;
}
