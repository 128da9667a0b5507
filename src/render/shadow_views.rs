//! Shadow planning on the CPU: which lights cast this frame, each one's views (six cube faces,
//! one spot frustum or the directional cascades), the views' tiles in the shadow atlas, and
//! the per-light words the shaders find them by.
//!
//! Tile sides are powers of two. Sorted largest first and laid out in Morton (Z) order, such
//! tiles pack an atlas without gaps: each starts at a multiple of its own area, which in
//! Morton order is an aligned square. So the views fit exactly when their areas sum to at
//! most the atlas's.

use glam::{Mat4, Vec3, Vec4};

use crate::render::config::Shadows;
use crate::render::constants::{SHADOW_CASCADES, SHADOW_NONE, SHADOW_TILE_MAX, SHADOW_TILE_MIN};
use crate::render::gpu_data::GpuShadowView;
use crate::scene::{Camera, Light, LightKind};

/// A spot light whose cone is wider than this (half-angle) is drawn as six cube faces, like
/// a point light: one perspective view would spread its texels too thin.
const WIDEST_SPOT_VIEW: f32 = std::f32::consts::FRAC_PI_3;

/// Cube faces in the order the shaders pick them (shadow_lookup.wgsl): +x, -x, +y, -y, +z, -z,
/// each with its up vector.
const CUBE_FACES: [(Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::NEG_Y),
    (Vec3::NEG_X, Vec3::NEG_Y),
    (Vec3::Y, Vec3::Z),
    (Vec3::NEG_Y, Vec3::NEG_Z),
    (Vec3::Z, Vec3::NEG_Y),
    (Vec3::NEG_Z, Vec3::NEG_Y),
];

/// What a view's texels depend on besides the scene: its matrix's bits and its tile.
pub type ViewKey = ([u32; 16], [u32; 3]);

/// A view to draw: its GPU record, its tile in texels, the light it belongs to, and the planes
/// (world space, inside where positive) its casters must meet.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedView {
    pub light: u32,
    pub gpu: GpuShadowView,
    /// x, y, side in texels.
    pub tile: [u32; 3],
    pub planes: [Vec4; 6],
    /// The light's range sphere (point and spot lights), which its casters must meet too.
    pub sphere: Option<(Vec3, f32)>,
}

impl PlannedView {
    /// What the view's texels depend on besides the scene: if a still frame's view has the
    /// key the atlas tile already holds, the tile is kept.
    pub fn key(&self) -> ViewKey {
        let m: [f32; 16] = bytemuck::cast(self.gpu.view_proj);
        (m.map(f32::to_bits), self.tile)
    }

    /// Whether a box (min, max) may be seen by this view.
    pub fn meets(&self, (lo, hi): (Vec3, Vec3)) -> bool {
        if let Some((centre, radius)) = self.sphere {
            if centre.clamp(lo, hi).distance_squared(centre) > radius * radius {
                return false;
            }
        }
        // A box is outside when its corner furthest along a plane's normal is behind it.
        self.planes.iter().all(|p| {
            let n = p.truncate();
            let far = Vec3::select(n.cmpge(Vec3::ZERO), hi, lo);
            n.dot(far) + p.w >= 0.0
        })
    }
}

/// One frame's shadow plan.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShadowPlan {
    pub views: Vec<PlannedView>,
    /// Per light: `SHADOW_NONE`, or its first view | view count << 24.
    pub light_words: Vec<u32>,
    /// Lights asked to cast that reach the screen but did not fit at the smallest tile.
    pub unfit: u32,
    // Reused space: planning a frame allocates nothing once the plan has grown.
    casters: Vec<Caster>,
    order: Vec<usize>,
    tiles: Vec<[u32; 3]>,
}

/// What the planner needs of the frame.
pub struct PlanInput<'a> {
    pub lights: &'a [Light],
    pub shadows: Shadows,
    pub camera: &'a Camera,
    pub size: (u32, u32),
    pub atlas: u32,
    /// The scene's bounds: a directional light's cascades reach to their far side.
    pub bounds: Option<(Vec3, Vec3)>,
}

#[derive(Debug, Clone, PartialEq)]
struct Caster {
    light: u32,
    importance: f32,
    views: u32,
    side: u32,
    /// Its first tile in `ShadowPlan::tiles`.
    first_tile: usize,
}

impl ShadowPlan {
    /// Plans the frame into `self`, reusing its space.
    pub fn plan(&mut self, input: &PlanInput) {
        self.views.clear();
        self.light_words.clear();
        self.light_words.resize(input.lights.len(), SHADOW_NONE);
        self.unfit = 0;
        let Some(bounds) = input.bounds else {
            return;
        };
        let aspect = input.size.0 as f32 / input.size.1 as f32;
        let view = input.camera.view();
        let view_proj = input.camera.projection(aspect) * view;
        let screen = input.size.0.max(input.size.1) as f32;
        let planes = frustum_planes(view_proj);
        let asked = |light: &Light| match input.shadows {
            Shadows::Off => false,
            Shadows::Marked => light.casts_shadow,
            Shadows::Brightest(_) | Shadows::All => true,
        };
        let casters = &mut self.casters;
        casters.clear();
        casters.extend(
            input
                .lights
                .iter()
                .enumerate()
                .filter(|(_, light)| asked(light))
                .filter_map(|(i, light)| {
                    let importance = screen_share(light, input.camera, &view, &planes, aspect);
                    (importance > 0.0).then(|| Caster {
                        light: i as u32,
                        importance,
                        views: view_count(light),
                        side: tile_side(light, importance, screen),
                        first_tile: 0,
                    })
                }),
        );
        casters.sort_by(|a, b| {
            b.importance
                .total_cmp(&a.importance)
                .then(a.light.cmp(&b.light))
        });
        if let Shadows::Brightest(n) = input.shadows {
            casters.truncate(n as usize);
        }
        let capacity = u64::from(input.atlas).pow(2);
        let area = |shift: u32| -> u64 {
            casters
                .iter()
                .map(|c| {
                    u64::from(c.views) * u64::from((c.side >> shift).max(SHADOW_TILE_MIN)).pow(2)
                })
                .sum()
        };
        // Halve every tile until the views fit or all are at the smallest side; then the
        // least important lights that still do not fit are left out, and counted.
        let levels = (SHADOW_TILE_MAX / SHADOW_TILE_MIN).trailing_zeros();
        let shift = (0..=levels)
            .find(|&s| area(s) <= capacity)
            .unwrap_or(levels);
        let (mut used, mut unfit) = (0, 0);
        casters.retain_mut(|c| {
            c.side = (c.side >> shift).max(SHADOW_TILE_MIN);
            let need = u64::from(c.views) * u64::from(c.side).pow(2);
            let fits = used + need <= capacity;
            used += if fits { need } else { 0 };
            unfit += u32::from(!fits);
            fits
        });
        self.unfit = unfit;
        // Tiles largest first (a stable sort: ties in rank order), laid out in Morton order of
        // the smallest tile's cells.
        self.order.clear();
        self.order.extend(0..casters.len());
        self.order
            .sort_by_key(|&i| std::cmp::Reverse(casters[i].side));
        self.tiles.clear();
        let mut cell = 0u64;
        for &i in &self.order {
            let side = casters[i].side;
            let cells = u64::from(side / SHADOW_TILE_MIN).pow(2);
            casters[i].first_tile = self.tiles.len();
            for _ in 0..casters[i].views {
                let (x, y) = morton_decode(cell);
                self.tiles
                    .push([x * SHADOW_TILE_MIN, y * SHADOW_TILE_MIN, side]);
                cell += cells;
            }
        }
        let cascades = Cascades::new(input.camera, aspect, bounds);
        for caster in casters.iter() {
            let light = &input.lights[caster.light as usize];
            let first = self.views.len() as u32;
            self.light_words[caster.light as usize] = first | (caster.views << 24);
            let tiles = &self.tiles[caster.first_tile..caster.first_tile + caster.views as usize];
            for (k, &tile) in tiles.iter().enumerate() {
                let (view_proj, texel_size, split_far) =
                    view_of(light, k, tile[2], &cascades, bounds);
                let atlas = input.atlas as f32;
                let side = tile[2] as f32 / atlas;
                self.views.push(PlannedView {
                    light: caster.light,
                    gpu: GpuShadowView {
                        view_proj: view_proj.to_cols_array_2d(),
                        rect: [tile[0] as f32 / atlas, tile[1] as f32 / atlas, side, side],
                        texel_size,
                        split_far,
                        light: caster.light,
                        _pad1: 0.0,
                    },
                    tile,
                    planes: frustum_planes(view_proj),
                    sphere: light.sphere(),
                });
            }
        }
    }
}

/// Views a casting light takes: six cube faces, one spot view, or the cascades.
fn view_count(light: &Light) -> u32 {
    match light.kind {
        LightKind::Directional { .. } => SHADOW_CASCADES,
        LightKind::Spot { outer_angle, .. } if outer_angle <= WIDEST_SPOT_VIEW => 1,
        LightKind::Point { .. } | LightKind::Spot { .. } => 6,
    }
}

/// A view's tile side from what the screen needs of its light: half the side, in pixels, of
/// the screen rectangle its range covers (a cube face or a spot cone sees about half the
/// light's reach across), rounded up to a power of two within the tile limits, so that a texel
/// covers about a pixel where the light falls. A directional light's cascades get the largest
/// tile.
fn tile_side(light: &Light, share: f32, screen: f32) -> u32 {
    if matches!(light.kind, LightKind::Directional { .. }) {
        return SHADOW_TILE_MAX;
    }
    let pixels = (0.5 * share.sqrt() * screen) as u32;
    pixels
        .next_power_of_two()
        .clamp(SHADOW_TILE_MIN, SHADOW_TILE_MAX)
}

/// The share of the screen (0 to 1) a light's range covers: the rectangle bounding its range
/// sphere's projection, clipped to the screen; all of it for a directional light or an eye
/// inside the range. Zero only when the sphere lies wholly outside the view frustum (the light
/// reaches no visible point); a sphere the frustum test keeps gets at least a sliver.
fn screen_share(
    light: &Light,
    camera: &Camera,
    view: &Mat4,
    planes: &[Vec4; 6],
    aspect: f32,
) -> f32 {
    let Some((centre, radius)) = light.sphere() else {
        return 1.0;
    };
    if planes
        .iter()
        .any(|p| p.truncate().dot(centre) + p.w < -radius * p.truncate().length())
    {
        return 0.0;
    }
    let c = view.transform_point3(centre);
    let depth = -c.z;
    if depth <= radius + camera.near {
        return 1.0;
    }
    let scale = 1.0 / (0.5 * camera.fov_y).tan();
    let spread = radius / (depth * depth - radius * radius).sqrt() * scale;
    let (x, y) = (c.x / depth * scale / aspect, c.y / depth * scale);
    let span =
        |centre: f32, half: f32| ((centre + half).min(1.0) - (centre - half).max(-1.0)).max(0.0);
    let share = span(x, spread / aspect) * span(y, spread) / 4.0;
    share.clamp(1e-6, 1.0)
}

/// The camera's view split for a directional light's cascades: split distances from the near
/// plane to the far side of the scene (at most the far plane), half logarithmic and half even
/// (the "practical" split), and each slice's bounding sphere.
struct Cascades {
    spheres: [(Vec3, f32); SHADOW_CASCADES as usize],
    far: [f32; SHADOW_CASCADES as usize],
}

impl Cascades {
    fn new(camera: &Camera, aspect: f32, (lo, hi): (Vec3, Vec3)) -> Self {
        let forward = (camera.target - camera.eye).normalize();
        // The scene's far side along the view axis bounds how far shadows need to reach.
        let corners = box_corners(lo, hi);
        let reach = corners
            .iter()
            .map(|&p| (p - camera.eye).dot(forward))
            .fold(camera.near, f32::max)
            .min(camera.far);
        let n = SHADOW_CASCADES as f32;
        let split = |i: f32| {
            let log = camera.near * (reach / camera.near).powf(i / n);
            let even = camera.near + (reach - camera.near) * i / n;
            0.5 * (log + even)
        };
        let tan_y = (0.5 * camera.fov_y).tan();
        let mut spheres = [(Vec3::ZERO, 0.0); SHADOW_CASCADES as usize];
        let mut far = [0.0; SHADOW_CASCADES as usize];
        for (i, (sphere, far)) in spheres.iter_mut().zip(&mut far).enumerate() {
            let (d0, d1) = (split(i as f32), split(i as f32 + 1.0));
            *far = if i + 1 == SHADOW_CASCADES as usize {
                reach
            } else {
                d1
            };
            // The sphere through the slice's far corners and centred on its axis holds the
            // whole slice; its radius does not change as the camera turns, so texels do not
            // swim.
            let (h0, h1) = (d0 * tan_y, d1 * tan_y);
            let (w0, w1) = (h0 * aspect, h1 * aspect);
            let (r0, r1) = (w0 * w0 + h0 * h0, w1 * w1 + h1 * h1);
            // The centre at distance t on the axis is equidistant from both rings.
            let t = ((d1 * d1 + r1 - d0 * d0 - r0) / (2.0 * (d1 - d0))).clamp(d0, d1);
            let radius = ((d1 - t).powi(2) + r1).max((t - d0).powi(2) + r0).sqrt();
            *sphere = (camera.eye + forward * t, radius);
        }
        Self { spheres, far }
    }
}

/// The eight corners of a box.
fn box_corners(lo: Vec3, hi: Vec3) -> [Vec3; 8] {
    std::array::from_fn(|i| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// View k of a casting light with a tile of `side` texels: its world-to-clip matrix, its
/// texel size at unit clip w, and how far (view distance) it shades.
fn view_of(
    light: &Light,
    k: usize,
    side: u32,
    cascades: &Cascades,
    (lo, hi): (Vec3, Vec3),
) -> (Mat4, f32, f32) {
    let texels = side as f32;
    let perspective = |position: Vec3, direction: Vec3, up: Vec3, fov: f32, range: f32| {
        // The near plane at a thousandth of the range (at most 5 cm): casters closer to the
        // light than that do not cast.
        let near = (range * 1e-3).min(0.05);
        let proj = Mat4::perspective_rh(fov, 1.0, near, range);
        let view = Mat4::look_to_rh(position, direction, up);
        (proj * view, 2.0 * (0.5 * fov).tan() / texels, f32::MAX)
    };
    match light.kind {
        LightKind::Point { position, range } => {
            let (direction, up) = CUBE_FACES[k];
            perspective(position, direction, up, std::f32::consts::FRAC_PI_2, range)
        }
        LightKind::Spot {
            position,
            direction,
            range,
            outer_angle,
            ..
        } => {
            if outer_angle > WIDEST_SPOT_VIEW {
                let (face, up) = CUBE_FACES[k];
                return perspective(position, face, up, std::f32::consts::FRAC_PI_2, range);
            }
            let direction = direction.normalize();
            let up = if direction.y.abs() > 0.9 {
                Vec3::Z
            } else {
                Vec3::Y
            };
            perspective(position, direction, up, 2.0 * outer_angle, range)
        }
        LightKind::Directional { direction } => {
            let direction = direction.normalize();
            let (centre, radius) = cascades.spheres[k];
            let up = if direction.y.abs() > 0.9 {
                Vec3::Z
            } else {
                Vec3::Y
            };
            let view = Mat4::look_to_rh(Vec3::ZERO, direction, up);
            // Snap the centre to whole texels in the light's plane, so that a moving camera
            // does not make the shadow's edges crawl.
            let texel = 2.0 * radius / texels;
            let c = view.transform_point3(centre);
            let (x, y) = ((c.x / texel).round() * texel, (c.y / texel).round() * texel);
            // Depth covers the whole scene along the light, so casters outside the slice
            // but between it and the light still cast.
            let depths = box_corners(lo, hi).map(|p| -view.transform_point3(p).z);
            let near = depths.iter().copied().fold(f32::INFINITY, f32::min);
            let far = depths.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            let pad = 1e-3 * (far - near).max(1e-3);
            let proj = Mat4::orthographic_rh(
                x - radius,
                x + radius,
                y - radius,
                y + radius,
                near - pad,
                far + pad,
            );
            (proj * view, texel, cascades.far[k])
        }
    }
}

/// The six planes of a view-projection matrix's frustum (depth 0..1), as (normal, d) with
/// inside where normal . p + d >= 0 (Gribb and Hartmann).
fn frustum_planes(m: Mat4) -> [Vec4; 6] {
    let r = m.transpose();
    let (x, y, z, w) = (r.x_axis, r.y_axis, r.z_axis, r.w_axis);
    [w + x, w - x, w + y, w - y, z, w - z]
}

/// The x, y of Morton index `i` (bits interleaved, x in the even ones).
fn morton_decode(i: u64) -> (u32, u32) {
    let compact = |mut v: u64| {
        v &= 0x5555_5555_5555_5555;
        v = (v | (v >> 1)) & 0x3333_3333_3333_3333;
        v = (v | (v >> 2)) & 0x0f0f_0f0f_0f0f_0f0f;
        v = (v | (v >> 4)) & 0x00ff_00ff_00ff_00ff;
        v = (v | (v >> 8)) & 0x0000_ffff_0000_ffff;
        v = (v | (v >> 16)) & 0x0000_0000_ffff_ffff;
        v as u32
    };
    (compact(i), compact(i >> 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(lights: &[Light], shadows: Shadows, atlas: u32) -> ShadowPlan {
        let camera = Camera::look_at(Vec3::new(0.0, 5.0, 12.0), Vec3::ZERO);
        let mut plan = ShadowPlan::default();
        plan.plan(&PlanInput {
            lights,
            shadows,
            camera: &camera,
            size: (640, 360),
            atlas,
            bounds: Some((Vec3::splat(-5.0), Vec3::splat(5.0))),
        });
        plan
    }

    #[test]
    fn tiles_never_overlap_and_stay_inside_the_atlas() {
        let lights: Vec<Light> = (0..300)
            .map(|i| {
                let x = (i % 20) as f32 - 10.0;
                let z = (i / 20) as f32 - 7.0;
                let range = 1.0 + (i % 7) as f32;
                Light::point(Vec3::new(x, 1.0, z), range, Vec3::ONE, 1.0)
            })
            .chain([Light::directional(Vec3::NEG_Y, Vec3::ONE, 1.0)])
            .collect();
        let atlas = 2048;
        let p = plan(&lights, Shadows::All, atlas);
        assert!(!p.views.is_empty());
        let mut covered =
            vec![false; (atlas * atlas / (SHADOW_TILE_MIN * SHADOW_TILE_MIN)) as usize];
        for v in &p.views {
            let [x, y, side] = v.tile;
            assert!(
                side.is_power_of_two() && x % side == 0 && y % side == 0,
                "{:?}",
                v.tile
            );
            assert!(x + side <= atlas && y + side <= atlas, "{:?}", v.tile);
            for cy in (y..y + side).step_by(SHADOW_TILE_MIN as usize) {
                for cx in (x..x + side).step_by(SHADOW_TILE_MIN as usize) {
                    let cell = (cy / SHADOW_TILE_MIN * (atlas / SHADOW_TILE_MIN)
                        + cx / SHADOW_TILE_MIN) as usize;
                    assert!(!covered[cell], "tiles overlap at {cx}, {cy}");
                    covered[cell] = true;
                }
            }
        }
        // Every light got its views or is counted; none is dropped silently.
        let casting = p.light_words.iter().filter(|&&w| w != SHADOW_NONE).count() as u32;
        let camera = Camera::look_at(Vec3::new(0.0, 5.0, 12.0), Vec3::ZERO);
        let aspect = 640.0 / 360.0;
        let view_proj = camera.projection(aspect) * camera.view();
        let visible = lights
            .iter()
            .filter(|l| {
                let planes = frustum_planes(view_proj);
                screen_share(l, &camera, &camera.view(), &planes, aspect) > 0.0
            })
            .count() as u32;
        assert!(visible > 250, "{visible} lights reach the screen");
        assert_eq!(
            casting + p.unfit,
            visible,
            "casting {casting}, unfit {}",
            p.unfit
        );
    }

    #[test]
    fn an_atlas_too_small_for_every_light_counts_the_rest_as_unfit() {
        let lights = vec![Light::point(Vec3::ZERO, 20.0, Vec3::ONE, 1.0); 200];
        // 1024^2 holds 1024 tiles of 32^2: 170 lights of six faces.
        let p = plan(&lights, Shadows::All, 1024);
        assert_eq!(p.unfit, 200 - 170);
        assert!(p.views.iter().all(|v| v.tile[2] == SHADOW_TILE_MIN));
    }

    #[test]
    fn marked_lights_cast_by_default_and_brightest_picks_the_widest() {
        let near = Light::point(Vec3::new(0.0, 1.0, 0.0), 8.0, Vec3::ONE, 1.0);
        let small = Light::point(Vec3::new(2.0, 1.0, 0.0), 0.5, Vec3::ONE, 1.0);
        let lights = [small.casting_shadow(), near];
        let marked = plan(&lights, Shadows::Marked, 4096);
        assert_eq!(marked.light_words[1], SHADOW_NONE);
        assert_eq!(marked.light_words[0], 6 << 24);
        let brightest = plan(&lights, Shadows::Brightest(1), 4096);
        assert_eq!(brightest.light_words[0], SHADOW_NONE);
        assert_eq!(brightest.light_words[1], 6 << 24);
        assert!(plan(&lights, Shadows::Off, 4096).views.is_empty());
    }

    #[test]
    fn a_light_whose_range_misses_the_view_gets_no_views_and_is_not_unfit() {
        let behind = Light::point(Vec3::new(0.0, 5.0, 40.0), 2.0, Vec3::ONE, 1.0);
        let p = plan(&[behind], Shadows::All, 4096);
        assert!(p.views.is_empty());
        assert_eq!(p.unfit, 0);
    }

    #[test]
    fn morton_order_walks_aligned_squares() {
        assert_eq!(morton_decode(0), (0, 0));
        assert_eq!(morton_decode(1), (1, 0));
        assert_eq!(morton_decode(2), (0, 1));
        assert_eq!(morton_decode(3), (1, 1));
        assert_eq!(morton_decode(4), (2, 0));
        assert_eq!(morton_decode(15), (3, 3));
    }
}
