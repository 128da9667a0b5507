//! CPU reference shading in f64: the oracle the GPU passes are tested against. It mirrors
//! shaders/lighting_equations.wgsl (both shading models), the shadow lookup of shaders/shadow_lookup.wgsl (against a
//! read-back atlas) and the tonemap of shaders/present.wgsl formula for formula.

use glam::{DVec2, DVec3, DVec4};

use crate::render::config::{Brdf, Tonemap};
use crate::render::constants::SHADOW_NONE;
use crate::render::readback::{GBufferImage, ShadowImage};
use crate::scene::{Camera, Light, LightKind};

/// One G-buffer texel as the lighting pass sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    pub position: DVec3,
    pub normal: DVec3,
    /// Phong's albedo, the metallic-roughness base colour.
    pub albedo: DVec3,
    /// Phong's exponent and specular intensity, or under [`Brdf::Pbr`] the perceptual
    /// roughness and the metalness (the G-buffer keeps either pair in the same channels).
    pub shininess: f64,
    pub specular: f64,
    /// The ambient light that reaches the surface (0..1), multiplying the ambient term.
    pub occlusion: f64,
    /// Emitted radiance, added after lighting.
    pub emissive: DVec3,
}

/// Everything but the surface that shading needs.
#[derive(Debug, Clone, Copy)]
pub struct ShadingInputs<'a> {
    pub lights: &'a [Light],
    pub ambient: DVec3,
    /// The camera that drew the frame: the eye, and the rays through pixel centres.
    pub camera: &'a Camera,
    pub specular_tint: bool,
    /// The shading model.
    pub brdf: Brdf,
    /// The frame's shadows, read back; None shades every light unshadowed.
    pub shadows: Option<&'a ShadowImage>,
}

/// `saturate(1 - d^2/r^2)^2`, zero at and beyond the range.
pub fn distance_attenuation(distance_sq: f64, range: f64) -> f64 {
    let range_sq = range * range;
    if distance_sq >= range_sq {
        return 0.0;
    }
    let x = 1.0 - distance_sq / range_sq;
    x * x
}

/// `smoothstep(cos_outer, cos_inner, cos_angle)`, zero at and outside the outer cone.
pub fn cone_attenuation(cos_angle: f64, cos_outer: f64, cos_inner: f64) -> f64 {
    if cos_angle <= cos_outer {
        return 0.0;
    }
    let t = ((cos_angle - cos_outer) / (cos_inner - cos_outer).max(1e-6)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn reflect(i: DVec3, n: DVec3) -> DVec3 {
    i - 2.0 * n.dot(i) * n
}

/// KHR_lights_punctual's falloff `max(min(1 - (d/r)^4, 1), 0) / d^2`, zero at and beyond the
/// range.
pub fn punctual_falloff(distance_sq: f64, range: f64) -> f64 {
    let range_sq = range * range;
    if distance_sq >= range_sq {
        return 0.0;
    }
    let x = distance_sq / range_sq;
    (1.0 - x * x) / distance_sq
}

/// KHR_lights_punctual's spot cone `t^2`, zero at and outside the outer cone.
pub fn punctual_cone(cos_angle: f64, cos_outer: f64, cos_inner: f64) -> f64 {
    if cos_angle <= cos_outer {
        return 0.0;
    }
    let t = ((cos_angle - cos_outer) / (cos_inner - cos_outer).max(1e-6)).clamp(0.0, 1.0);
    t * t
}

/// Direction to the light and attenuation at `position` under `brdf`'s falloff and cone;
/// `None` where the light adds nothing.
fn incidence(light: &Light, position: DVec3, brdf: Brdf) -> Option<(DVec3, f64)> {
    let falloff = match brdf {
        Brdf::Phong => distance_attenuation,
        Brdf::Pbr => punctual_falloff,
    };
    let cone = match brdf {
        Brdf::Phong => cone_attenuation,
        Brdf::Pbr => punctual_cone,
    };
    match light.kind {
        LightKind::Directional { direction } => Some((-direction.as_dvec3().normalize(), 1.0)),
        LightKind::Point { position: q, range } => {
            let d = q.as_dvec3() - position;
            if d.length_squared() <= 0.0 {
                return None;
            }
            let attenuation = falloff(d.length_squared(), f64::from(range));
            (attenuation > 0.0).then(|| (d.normalize(), attenuation))
        }
        LightKind::Spot {
            position: q,
            direction,
            range,
            inner_angle,
            outer_angle,
        } => {
            let d = q.as_dvec3() - position;
            if d.length_squared() <= 0.0 {
                return None;
            }
            let l = d.normalize();
            let attenuation = falloff(d.length_squared(), f64::from(range))
                * cone(
                    (-l).dot(direction.as_dvec3().normalize()),
                    f64::from(outer_angle).cos(),
                    f64::from(inner_angle).cos(),
                );
            (attenuation > 0.0).then_some((l, attenuation))
        }
    }
}

/// One light's reflected radiance on a surface seen from `eye` under the inputs' model.
pub fn light_contribution(light: &Light, s: &Surface, inputs: &ShadingInputs) -> DVec3 {
    match inputs.brdf {
        Brdf::Phong => phong_light(light, s, inputs.eye(), inputs.specular_tint),
        Brdf::Pbr => metallic_roughness_light(light, s, inputs.eye()),
    }
}

/// glTF 2.0's metallic-roughness BRDF (Appendix B) for one light, `s.shininess` the perceptual
/// roughness and `s.specular` the metalness: `(diffuse + specular) * radiance * n.l`.
pub fn metallic_roughness_light(light: &Light, s: &Surface, eye: DVec3) -> DVec3 {
    let Some((l, attenuation)) = incidence(light, s.position, Brdf::Pbr) else {
        return DVec3::ZERO;
    };
    let n = s.normal;
    let n_dot_l = n.dot(l);
    if n_dot_l <= 0.0 {
        return DVec3::ZERO;
    }
    let (roughness, metallic) = (s.shininess, s.specular);
    let v = (eye - s.position).normalize();
    let h = (l + v).normalize();
    let n_dot_v = n.dot(v).clamp(0.0, 1.0);
    let n_dot_h = n.dot(h).clamp(0.0, 1.0);
    let v_dot_h = v.dot(h).clamp(0.0, 1.0);
    let n_dot_l = n_dot_l.min(1.0);
    let a = roughness * roughness;
    let a2 = a * a;
    let f0 = DVec3::splat(0.04).lerp(s.albedo, metallic);
    let fresnel = f0 + (DVec3::ONE - f0) * (1.0 - v_dot_h).powi(5);
    let ggx_v = n_dot_l * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt();
    let ggx_l = n_dot_v * (n_dot_l * n_dot_l * (1.0 - a2) + a2).sqrt();
    let visibility = 0.5 / (ggx_v + ggx_l);
    let f = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    let distribution = a2 / (std::f64::consts::PI * f * f);
    let diffuse = (DVec3::ONE - fresnel) * s.albedo * (1.0 - metallic) / std::f64::consts::PI;
    let specular = fresnel * (distribution * visibility);
    let radiance = light.color.as_dvec3() * f64::from(light.intensity) * attenuation;
    (diffuse + specular) * radiance * n_dot_l
}

/// Lambert diffuse + Phong specular of one light on a surface seen from `eye`.
pub fn phong_light(light: &Light, s: &Surface, eye: DVec3, specular_tint: bool) -> DVec3 {
    let Some((l, attenuation)) = incidence(light, s.position, Brdf::Phong) else {
        return DVec3::ZERO;
    };
    let n_dot_l = s.normal.dot(l);
    if n_dot_l <= 0.0 {
        return DVec3::ZERO;
    }
    let light_color = light.color.as_dvec3() * f64::from(light.intensity);
    let diffuse = n_dot_l.min(1.0) * light_color * s.albedo;
    let to_eye = (eye - s.position).normalize();
    let r_dot_v = reflect(-l, s.normal).dot(to_eye).clamp(0.0, 1.0);
    let highlight = if r_dot_v > 0.0 {
        r_dot_v.powf(s.shininess)
    } else {
        0.0
    };
    let mut specular = highlight * light_color * s.specular;
    if specular_tint {
        specular *= s.albedo;
    }
    (diffuse + specular) * attenuation
}

/// Whether a light adds anything at all to this surface point (the "truly reaches" count of
/// the culling-tightness measure). Both models reach the same points: inside the range and, for
/// a spot, its outer cone.
pub fn light_reaches(light: &Light, position: DVec3) -> bool {
    incidence(light, position, Brdf::Phong).is_some()
}

/// The ambient light a surface reflects: `ambient * albedo` (Phong) or
/// `ambient * mix(base, 0, metallic)` (metallic-roughness), times the occlusion.
pub fn ambient_term(s: &Surface, inputs: &ShadingInputs) -> DVec3 {
    let reflected = match inputs.brdf {
        Brdf::Phong => s.albedo,
        Brdf::Pbr => s.albedo * (1.0 - s.specular),
    };
    inputs.ambient * reflected * s.occlusion
}

/// Linear HDR colour of a surface: ambient plus every light, each past its shadow, plus the
/// emission.
pub fn shade(s: &Surface, inputs: &ShadingInputs) -> DVec3 {
    ambient_term(s, inputs)
        + s.emissive
        + inputs
            .lights
            .iter()
            .enumerate()
            .map(|(i, light)| {
                let c = light_contribution(light, s, inputs);
                match inputs.shadows {
                    Some(shadows) if c != DVec3::ZERO => {
                        c * shadow_visibility(shadows, i, light, s)
                    }
                    _ => c,
                }
            })
            .sum::<DVec3>()
}

/// How far a GPU may stray from [`shade`] because of its shadow filtering: 1/16 of the
/// unshadowed contribution of every light whose lookup at `s` is partly lit. The GPU finds the
/// point's place among the texels in f32 and the reference in f64, so the kernel's weights
/// (continuous in that place) differ slightly, and a texel whose depth is the point's to
/// rounding may compare the other way.
pub fn shadow_slack(s: &Surface, inputs: &ShadingInputs) -> DVec3 {
    let Some(shadows) = inputs.shadows else {
        return DVec3::ZERO;
    };
    inputs
        .lights
        .iter()
        .enumerate()
        .map(|(i, light)| {
            let c = light_contribution(light, s, inputs);
            let v = if c == DVec3::ZERO {
                1.0
            } else {
                shadow_visibility(shadows, i, light, s)
            };
            if v > 0.0 && v < 1.0 {
                c / 16.0
            } else {
                DVec3::ZERO
            }
        })
        .sum()
}

/// The normal offset of the shadow lookup, in texels of the view.
const SHADOW_NORMAL_OFFSET: f64 = 1.5;

/// The share (0 to 1) of light `index` that reaches `s` past the casters, as the shadow lookup
/// finds it: the light's view that holds the point (cube face, cascade or spot view), the point
/// moved off its surface by the normal offset, and percentage-closer filtering with the kernel
/// of 3x3 bilinear taps one texel apart (the 4x4 texels around the point, weighted 1 - f, 1,
/// 1, f a column and a row), read as four 2x2 quads kept inside the view's tile.
pub fn shadow_visibility(shadows: &ShadowImage, index: usize, light: &Light, s: &Surface) -> f64 {
    let word = shadows
        .light_words
        .get(index)
        .copied()
        .unwrap_or(SHADOW_NONE);
    if word == SHADOW_NONE {
        return 1.0;
    }
    let (first, count) = ((word & 0xff_ffff) as usize, (word >> 24) as usize);
    let k = match light.kind {
        LightKind::Directional { .. } => {
            let view = shadows.camera_view.as_dmat4();
            let distance = -view.transform_point3(s.position).z;
            match (0..count).find(|&c| distance <= f64::from(shadows.views[first + c].split_far)) {
                Some(c) => c,
                None => return 1.0,
            }
        }
        LightKind::Point { position, .. } | LightKind::Spot { position, .. } => {
            if count == 1 {
                0
            } else {
                let d = s.position - position.as_dvec3();
                let a = d.abs();
                if a.x >= a.y && a.x >= a.z {
                    usize::from(d.x < 0.0)
                } else if a.y >= a.z {
                    2 + usize::from(d.y < 0.0)
                } else {
                    4 + usize::from(d.z < 0.0)
                }
            }
        }
    };
    let view = &shadows.views[first + k];
    let m = glam::Mat4::from_cols_array_2d(&view.view_proj).as_dmat4();
    let w = (m * s.position.extend(1.0)).w;
    let offset = s.normal * (SHADOW_NORMAL_OFFSET * f64::from(view.texel_size) * w.max(0.0));
    let clip: DVec4 = m * (s.position + offset).extend(1.0);
    if clip.w <= 0.0 || clip.z < 0.0 {
        return 1.0;
    }
    let ndc = clip.truncate() / clip.w;
    let rect = view.rect.map(f64::from);
    let (origin, size) = (DVec2::new(rect[0], rect[1]), DVec2::new(rect[2], rect[3]));
    let side = f64::from(shadows.side);
    let t = (origin + (ndc.truncate() * DVec2::new(0.5, -0.5) + 0.5) * size) * side - 0.5;
    let base = t.floor();
    let f = t - base;
    let (lo, hi) = (origin * side + 1.0, (origin + size) * side - 1.0);
    let depth = ndc.z.min(1.0);
    let pass = |x: f64, y: f64| {
        let last = i64::from(shadows.side) - 1;
        let (x, y) = ((x as i64).clamp(0, last), (y as i64).clamp(0, last));
        let stored = f64::from(shadows.depth[(y * (last + 1) + x) as usize]);
        f64::from(u8::from(depth <= stored))
    };
    // Four 2x2 quads of comparisons (LessEqual): the quad left of and above corner `base`
    // (columns and rows base - 1, base: weights 1 - f, 1) and so on to corner base + 2
    // (base + 1, base + 2: weights 1, f), each corner kept a texel inside the tile.
    let mut lit = 0.0;
    for (upper_x, upper_y) in [(false, false), (true, false), (false, true), (true, true)] {
        let step = DVec2::new(f64::from(u8::from(upper_x)), f64::from(u8::from(upper_y))) * 2.0;
        let corner = (base + step).clamp(lo, hi);
        let weights = |upper: bool, f: f64| if upper { [1.0, f] } else { [1.0 - f, 1.0] };
        let (wx, wy) = (weights(upper_x, f.x), weights(upper_y, f.y));
        for (j, wy) in wy.iter().enumerate() {
            for (i, wx) in wx.iter().enumerate() {
                let x = corner.x - 1.0 + i as f64;
                let y = corner.y - 1.0 + j as f64;
                lit += pass(x, y) * wx * wy;
            }
        }
    }
    lit / 9.0
}

impl ShadingInputs<'_> {
    pub fn eye(&self) -> DVec3 {
        self.camera.eye.as_dvec3()
    }
}

/// The centre of pixel (`x`, `y`) of a `width` x `height` frame of `camera` at view depth
/// `depth`, in f64 from the camera's own basis and field of view (not the shaders' ray
/// uniforms): the eye plus `depth` times the ray through the centre scaled to unit view depth.
pub fn pixel_centre_at_depth(
    camera: &Camera,
    (width, height): (u32, u32),
    (x, y): (u32, u32),
    depth: f64,
) -> DVec3 {
    let eye = camera.eye.as_dvec3();
    let forward = (camera.target.as_dvec3() - eye).normalize();
    let right = forward.cross(camera.up.as_dvec3()).normalize();
    let up = right.cross(forward);
    let (w, h) = (f64::from(width), f64::from(height));
    let ndc = DVec2::new(
        2.0 * (f64::from(x) + 0.5) / w - 1.0,
        1.0 - 2.0 * (f64::from(y) + 0.5) / h,
    );
    let tan = (0.5 * f64::from(camera.fov_y)).tan();
    eye + (right * (ndc.x * tan * w / h) + up * (ndc.y * tan) + forward) * depth
}

impl GBufferImage {
    /// The surface at record `index` (sample-major, then row-major: `index < width * height`
    /// is a pixel's first sample), `None` for background.
    pub fn surface(&self, index: usize) -> Option<Surface> {
        let p = self.position[index];
        if p[3] <= 0.0 {
            return None;
        }
        let n = self.normal[index];
        let a = self.albedo[index];
        let e = self.emission[index];
        let v = |c: [f32; 4]| DVec3::new(c[0].into(), c[1].into(), c[2].into());
        Some(Surface {
            position: v(p),
            normal: v(n).normalize(),
            albedo: v(a),
            shininess: a[3].into(),
            specular: n[3].into(),
            occlusion: e[3].into(),
            emissive: v(e),
        })
    }

    /// Pixel `pixel`'s surface at its centre, where the lighting pass shades a pixel whose
    /// samples hold one surface: the centre placed by [`pixel_centre_at_depth`] at the surface
    /// depth the G-buffer keeps there, with the first sample's normal and material. `None` for
    /// background.
    pub fn centre_surface(&self, pixel: usize, camera: &Camera) -> Option<Surface> {
        let depth = self.surface_depth[pixel];
        let sample = self.surface(pixel).filter(|_| depth > 0.0)?;
        let (x, y) = (pixel as u32 % self.width, pixel as u32 / self.width);
        Some(Surface {
            position: pixel_centre_at_depth(
                camera,
                (self.width, self.height),
                (x, y),
                depth.into(),
            ),
            ..sample
        })
    }
}

/// The expected HDR colour of every pixel of a G-buffer whose pixels each hold one surface (a
/// one-sample frame): its surface shaded at its centre (black for background).
pub fn shade_gbuffer(gbuffer: &GBufferImage, inputs: &ShadingInputs) -> Vec<DVec3> {
    shade_resolved(gbuffer, inputs, |_| false)
}

/// The weight of a sample's colour in an edge pixel's resolve, the lighting pass's
/// `resolve_add`: 1 / (1 + luminance), the tonemap-aware weight.
pub fn resolve_weight(c: DVec3) -> f64 {
    1.0 / (1.0 + c.dot(DVec3::new(0.2126, 0.7152, 0.0722)))
}

/// The expected HDR colour of every pixel of a G-buffer: its surface shaded at its centre, or
/// where `edge(pixel)` the weighted mean ([`resolve_weight`]) of all its samples' colours,
/// each at the sample's own position.
pub fn shade_resolved(
    gbuffer: &GBufferImage,
    inputs: &ShadingInputs,
    edge: impl Fn(usize) -> bool,
) -> Vec<DVec3> {
    let pixels = (gbuffer.width * gbuffer.height) as usize;
    let colour = |s: Option<Surface>| s.map_or(DVec3::ZERO, |s| shade(&s, inputs));
    (0..pixels)
        .map(|p| {
            if !edge(p) {
                return colour(gbuffer.centre_surface(p, inputs.camera));
            }
            let (sum, weights) = (0..gbuffer.samples as usize)
                .map(|s| colour(gbuffer.surface(s * pixels + p)))
                .fold((DVec3::ZERO, 0.0), |(sum, weights), c| {
                    let w = resolve_weight(c);
                    (sum + c * w, weights + w)
                });
            sum / weights
        })
        .collect()
}

/// The present pass's tonemap, before clamping and encoding.
pub fn tonemap(c: DVec3, operator: Tonemap) -> DVec3 {
    match operator {
        Tonemap::None => c,
        Tonemap::Reinhard => c / (DVec3::ONE + c),
        Tonemap::Aces => (c * (2.51 * c + 0.03)) / (c * (2.43 * c + 0.59) + 0.14),
    }
}

/// The sRGB transfer function (IEC 61966-2-1).
pub fn linear_to_srgb(x: f64) -> f64 {
    if x <= 0.0031308 {
        x * 12.92
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The 8-bit sRGB value the present pass should write for an HDR colour.
pub fn present(hdr: DVec3, exposure: f64, operator: Tonemap) -> [u8; 3] {
    let exposed = (hdr * exposure).clamp(DVec3::ZERO, DVec3::splat(65504.0));
    let c = tonemap(exposed, operator).clamp(DVec3::ZERO, DVec3::ONE);
    c.to_array()
        .map(|x| (linear_to_srgb(x) * 255.0).round() as u8)
}

/// For every pixel, how many lights truly reach it (inside the range and, for spots, the outer
/// cone; directional lights reach everything); 0 for background. The denominator of culling
/// tightness.
pub fn count_reaching_lights(gbuffer: &GBufferImage, lights: &[Light]) -> Vec<u32> {
    count_reaching_per_block(gbuffer, lights, 1)
}

/// For every pixel, how many lights truly reach some pixel of its `block` x `block` square
/// (aligned to the image origin); 0 for background. With `block` the cell size this is the
/// least any culling that keeps one light list per cell can shade: the tightness it gives
/// over [`count_reaching_lights`] is the limit of per-cell culling.
///
/// Lights are binned into a uniform grid over the G-buffer's bounds so that tens of
/// thousands of lights stay cheap; block rows are split across threads.
pub fn count_reaching_per_block(gbuffer: &GBufferImage, lights: &[Light], block: u32) -> Vec<u32> {
    let surfaces: Vec<Option<Surface>> = (0..gbuffer.position.len())
        .map(|i| gbuffer.surface(i))
        .collect();
    let Some((lo, hi)) = surfaces
        .iter()
        .flatten()
        .map(|s| (s.position, s.position))
        .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
    else {
        return vec![0; surfaces.len()];
    };
    const CELLS: usize = 32;
    let extent = (hi - lo).max(DVec3::splat(1e-6));
    let cell_of = |p: DVec3| {
        let c = ((p - lo) / extent * CELLS as f64).floor();
        c.clamp(DVec3::ZERO, DVec3::splat((CELLS - 1) as f64))
            .as_uvec3()
    };
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); CELLS * CELLS * CELLS];
    let mut everywhere = 0;
    for (index, light) in lights.iter().enumerate() {
        let Some((center, range)) = light.sphere() else {
            everywhere += 1;
            continue;
        };
        let (center, range) = (center.as_dvec3(), f64::from(range));
        if (center - center.clamp(lo, hi)).length() >= range {
            continue;
        }
        let (a, b) = (cell_of(center - range), cell_of(center + range));
        for z in a.z..=b.z {
            for y in a.y..=b.y {
                for x in a.x..=b.x {
                    grid[(z as usize * CELLS + y as usize) * CELLS + x as usize].push(index as u32);
                }
            }
        }
    }
    let (width, block) = (gbuffer.width as usize, block.max(1) as usize);
    let rows = block * width;
    let mut counts = vec![0u32; surfaces.len()];
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = surfaces.len().div_ceil(rows).div_ceil(threads).max(1) * rows;
    std::thread::scope(|scope| {
        for (out, input) in counts.chunks_mut(chunk).zip(surfaces.chunks(chunk)) {
            let grid = &grid;
            scope.spawn(move || {
                let mut reaching = Vec::new();
                for (out, input) in out.chunks_mut(rows).zip(input.chunks(rows)) {
                    let height = input.len() / width;
                    for x0 in (0..width).step_by(block) {
                        let pixels = || {
                            (0..height).flat_map(move |y| {
                                (x0..(x0 + block).min(width)).map(move |x| y * width + x)
                            })
                        };
                        reaching.clear();
                        for i in pixels() {
                            if let Some(s) = &input[i] {
                                let c = cell_of(s.position);
                                let cell = &grid
                                    [(c.z as usize * CELLS + c.y as usize) * CELLS + c.x as usize];
                                reaching.extend(
                                    cell.iter().copied().filter(|&l| {
                                        light_reaches(&lights[l as usize], s.position)
                                    }),
                                );
                            }
                        }
                        reaching.sort_unstable();
                        reaching.dedup();
                        for i in pixels() {
                            if input[i].is_some() {
                                out[i] = everywhere + reaching.len() as u32;
                            }
                        }
                    }
                }
            });
        }
    });
    counts
}
