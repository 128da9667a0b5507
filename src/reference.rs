//! CPU reference shading in f64: the oracle the GPU passes are tested against. It mirrors
//! shaders/lighting_equations.wgsl and the tonemap of shaders/present.wgsl formula for formula.

use glam::DVec3;

use crate::render::config::Tonemap;
use crate::render::readback::GBufferImage;
use crate::scene::{Light, LightKind};

/// One G-buffer texel as the lighting pass sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    pub position: DVec3,
    pub normal: DVec3,
    pub albedo: DVec3,
    pub shininess: f64,
    pub specular: f64,
}

/// Everything but the surface that shading needs.
#[derive(Debug, Clone, Copy)]
pub struct ShadingInputs<'a> {
    pub lights: &'a [Light],
    pub ambient: DVec3,
    pub eye: DVec3,
    pub specular_tint: bool,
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

/// Direction to the light and attenuation at `position`; `None` where the light adds nothing.
fn incidence(light: &Light, position: DVec3) -> Option<(DVec3, f64)> {
    match light.kind {
        LightKind::Directional { direction } => Some((-direction.as_dvec3().normalize(), 1.0)),
        LightKind::Point { position: q, range } => {
            let d = q.as_dvec3() - position;
            let attenuation = distance_attenuation(d.length_squared(), f64::from(range));
            (attenuation > 0.0 && d.length_squared() > 0.0).then(|| (d.normalize(), attenuation))
        }
        LightKind::Spot {
            position: q,
            direction,
            range,
            inner_angle,
            outer_angle,
        } => {
            let d = q.as_dvec3() - position;
            let l = d.normalize();
            let attenuation = distance_attenuation(d.length_squared(), f64::from(range))
                * cone_attenuation(
                    (-l).dot(direction.as_dvec3().normalize()),
                    f64::from(outer_angle).cos(),
                    f64::from(inner_angle).cos(),
                );
            (attenuation > 0.0 && d.length_squared() > 0.0).then_some((l, attenuation))
        }
    }
}

/// Lambert diffuse + Phong specular of one light on a surface seen from `eye`.
pub fn light_contribution(light: &Light, s: &Surface, eye: DVec3, specular_tint: bool) -> DVec3 {
    let Some((l, attenuation)) = incidence(light, s.position) else {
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
/// the culling-tightness measure).
pub fn light_reaches(light: &Light, position: DVec3) -> bool {
    incidence(light, position).is_some()
}

/// Linear HDR colour of a surface: ambient plus every light.
pub fn shade(s: &Surface, inputs: &ShadingInputs) -> DVec3 {
    inputs.ambient * s.albedo
        + inputs
            .lights
            .iter()
            .map(|light| light_contribution(light, s, inputs.eye, inputs.specular_tint))
            .sum::<DVec3>()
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
        let v = |c: [f32; 4]| DVec3::new(c[0].into(), c[1].into(), c[2].into());
        Some(Surface {
            position: v(p),
            normal: v(n).normalize(),
            albedo: v(a),
            shininess: a[3].into(),
            specular: n[3].into(),
        })
    }
}

/// The expected HDR colour of every pixel of a G-buffer (black for background).
pub fn shade_gbuffer(gbuffer: &GBufferImage, inputs: &ShadingInputs) -> Vec<DVec3> {
    (0..gbuffer.position.len())
        .map(|i| {
            gbuffer
                .surface(i)
                .map_or(DVec3::ZERO, |s| shade(&s, inputs))
        })
        .collect()
}

/// The weight of a sample's colour in an edge pixel's resolve, the lighting pass's
/// `resolve_add`: 1 / (1 + luminance), the tonemap-aware weight.
pub fn resolve_weight(c: DVec3) -> f64 {
    1.0 / (1.0 + c.dot(DVec3::new(0.2126, 0.7152, 0.0722)))
}

/// The expected HDR colour of every pixel of a multisampled G-buffer: its first sample's
/// colour, or where `edge(pixel)` the weighted mean ([`resolve_weight`]) of all its samples'.
pub fn shade_resolved(
    gbuffer: &GBufferImage,
    inputs: &ShadingInputs,
    edge: impl Fn(usize) -> bool,
) -> Vec<DVec3> {
    let pixels = (gbuffer.width * gbuffer.height) as usize;
    let colour = |i: usize| {
        gbuffer
            .surface(i)
            .map_or(DVec3::ZERO, |s| shade(&s, inputs))
    };
    (0..pixels)
        .map(|p| {
            if !edge(p) {
                return colour(p);
            }
            let (sum, weights) = (0..gbuffer.samples as usize)
                .map(|s| colour(s * pixels + p))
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
