//! Shadows: held to an independent CPU ray caster of the lighting equations through an
//! analytic scene (boxes on a floor under a point, a spot and a directional light), tiled
//! equal to brute force bit for bit with shadowed lights in every culling variant at one and
//! four samples, both on lavapipe and on SwiftShader; still frames that redraw no shadow view,
//! lights at the edges of what a shadow view can hold, an atlas the device cannot hold, and
//! the two shadow debug views.

mod common;

use common::culling::{compare, seeded_scene, WIDTH};
use common::{config, gpu, read_frame, swiftshader, Frame};
use glam::{Mat4, Vec3};
use tilelight::gpu::GpuContext;
use tilelight::render::{
    Culling, GpuScene, Msaa, OffscreenTarget, RenderOptions, Renderer, ShadingMode, ShadowStats,
    Shadows, TileSize, Tonemap,
};
use tilelight::scene::{generated, LightKind, Material, Mesh};
use tilelight::{Camera, Error, Light, Scene};

const W: u32 = 320;
const H: u32 = 240;

/// A renderer with its scene uploaded, rendering frames on demand.
struct Bench {
    renderer: Renderer,
    scene: GpuScene,
    output: OffscreenTarget,
}

impl Bench {
    fn new(gpu: &GpuContext, scene: &Scene, width: u32, height: u32, msaa: Msaa) -> Self {
        let renderer =
            Renderer::new(&gpu.device, config(width, height, TileSize::Px16, msaa)).unwrap();
        let uploaded = renderer
            .upload_scene(&gpu.device, &gpu.queue, scene)
            .unwrap();
        let output = OffscreenTarget::new(&gpu.device, width, height).unwrap();
        Self {
            renderer,
            scene: uploaded,
            output,
        }
    }

    fn try_frame(
        &mut self,
        gpu: &GpuContext,
        camera: &Camera,
        options: &RenderOptions,
    ) -> tilelight::Result<(Frame, ShadowStats)> {
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        self.renderer.render(
            &gpu.queue,
            &mut encoder,
            &self.scene,
            camera,
            options,
            &self.output.view,
            None,
        )?;
        gpu.queue.submit([encoder.finish()]);
        let frame = read_frame(gpu, &self.renderer, &self.output)?;
        gpu.finish()?;
        Ok((frame, self.renderer.shadow_stats()))
    }

    fn frame(
        &mut self,
        gpu: &GpuContext,
        camera: &Camera,
        options: &RenderOptions,
    ) -> (Frame, ShadowStats) {
        self.try_frame(gpu, camera, options).expect("render")
    }
}

// ---------------------------------------------------------------------------------------
// The analytic scene and its ray caster.

/// An axis-aligned box: centre, half extents, and its material.
#[derive(Clone, Copy)]
struct Cuboid {
    centre: Vec3,
    half: Vec3,
}

const FLOOR_HALF: f32 = 10.0;
const ALBEDO: Vec3 = Vec3::new(0.8, 0.75, 0.7);
const SHININESS: f32 = 24.0;
const SPECULAR: f32 = 0.25;

fn cuboids() -> Vec<Cuboid> {
    let on_floor = |x: f32, z: f32, size: Vec3| Cuboid {
        centre: Vec3::new(x, 0.5 * size.y, z),
        half: 0.5 * size,
    };
    vec![
        on_floor(-2.0, 0.0, Vec3::new(1.0, 2.0, 1.0)),
        on_floor(1.5, -1.0, Vec3::new(1.5, 1.0, 1.5)),
        on_floor(0.5, 2.0, Vec3::new(0.6, 1.5, 0.6)),
    ]
}

fn analytic_lights() -> [(&'static str, Light); 3] {
    let spot_at = Vec3::new(-4.0, 5.0, 3.0);
    [
        (
            "point",
            Light::point(Vec3::new(0.3, 3.5, 0.4), 12.0, Vec3::ONE, 1.3),
        ),
        (
            "spot",
            Light::spot(
                spot_at,
                (Vec3::new(0.0, 0.0, 0.5) - spot_at).normalize(),
                16.0,
                25f32.to_radians(),
                35f32.to_radians(),
                Vec3::ONE,
                1.4,
            ),
        ),
        (
            "directional",
            Light::directional(Vec3::new(0.9, -0.8, 0.5), Vec3::ONE, 0.9),
        ),
    ]
}

fn analytic_camera() -> Camera {
    Camera::look_at(Vec3::new(1.0, 7.5, 9.0), Vec3::new(0.0, 0.0, 0.5))
}

fn analytic_scene(light: Light) -> Scene {
    let mut scene = Scene::new(analytic_camera());
    scene.ambient = Vec3::ZERO;
    let material = scene.add_material(Material::new(ALBEDO, SHININESS, SPECULAR));
    let floor = scene.add_mesh(Mesh::plane(2.0 * FLOOR_HALF));
    scene.add_instance(floor, material, Mat4::IDENTITY);
    let cube = scene.add_mesh(Mesh::cuboid(Vec3::ONE));
    for c in cuboids() {
        let transform = Mat4::from_translation(c.centre) * Mat4::from_scale(2.0 * c.half);
        scene.add_instance(cube, material, transform);
    }
    scene.lights.push(light.casting_shadow());
    scene
}

/// The nearest hit along a ray: distance, normal, and which surface (0 floor, 1.. boxes).
fn cast(origin: Vec3, direction: Vec3, boxes: &[Cuboid]) -> Option<(f32, Vec3, usize)> {
    let mut best: Option<(f32, Vec3, usize)> = None;
    if direction.y < 0.0 {
        let t = -origin.y / direction.y;
        let p = origin + direction * t;
        if t > 0.0 && p.x.abs() <= FLOOR_HALF && p.z.abs() <= FLOOR_HALF {
            best = Some((t, Vec3::Y, 0));
        }
    }
    for (i, b) in boxes.iter().enumerate() {
        if let Some((t, n)) = hit_box(origin, direction, b) {
            if best.is_none_or(|(bt, _, _)| t < bt) {
                best = Some((t, n, i + 1));
            }
        }
    }
    best
}

/// Slab test: the entry distance and face normal of a ray into a box (None when it misses or
/// starts inside).
fn hit_box(origin: Vec3, direction: Vec3, b: &Cuboid) -> Option<(f32, Vec3)> {
    let (lo, hi) = (b.centre - b.half, b.centre + b.half);
    let mut t_near = f32::NEG_INFINITY;
    let mut t_far = f32::INFINITY;
    let mut normal = Vec3::ZERO;
    for axis in 0..3 {
        let (o, d) = (origin[axis], direction[axis]);
        if d.abs() < 1e-12 {
            if o < lo[axis] || o > hi[axis] {
                return None;
            }
            continue;
        }
        let (mut t0, mut t1) = ((lo[axis] - o) / d, (hi[axis] - o) / d);
        let mut n = Vec3::ZERO;
        n[axis] = -d.signum();
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        if t0 > t_near {
            t_near = t0;
            normal = n;
        }
        t_far = t_far.min(t1);
    }
    (t_near <= t_far && t_near > 0.0).then_some((t_near, normal))
}

/// The lighting equations, written from their definition (ambient + Lambert + Phong, the
/// windowed range falloff and the smoothstep cone), for one light without its shadow.
fn shade(light: &Light, p: Vec3, n: Vec3, to_eye: Vec3) -> Vec3 {
    let (to_light, attenuation) = match light.kind {
        LightKind::Directional { direction } => (-direction.normalize(), 1.0),
        LightKind::Point { position, range } => {
            let d = position - p;
            let x = (1.0 - d.length_squared() / (range * range)).max(0.0f32);
            (d.normalize(), x * x)
        }
        LightKind::Spot {
            position,
            direction,
            range,
            inner_angle,
            outer_angle,
        } => {
            let d = position - p;
            let x = (1.0 - d.length_squared() / (range * range)).max(0.0f32);
            let l = d.normalize();
            let cos = (-l).dot(direction.normalize());
            let (co, ci) = (outer_angle.cos(), inner_angle.cos());
            let t = ((cos - co) / (ci - co)).clamp(0.0, 1.0);
            (l, x * x * t * t * (3.0 - 2.0 * t))
        }
    };
    let n_dot_l = n.dot(to_light);
    if n_dot_l <= 0.0 || attenuation <= 0.0 {
        return Vec3::ZERO;
    }
    let colour = light.color * light.intensity;
    let reflected = 2.0 * n_dot_l * n - to_light;
    let r_dot_v = reflected.dot(to_eye).max(0.0);
    let specular = if r_dot_v > 0.0 {
        r_dot_v.powf(SHININESS)
    } else {
        0.0
    };
    (colour * ALBEDO * n_dot_l + colour * SPECULAR * specular) * attenuation
}

/// Whether `light` reaches `p` (on a surface of normal `n`) past the boxes.
fn reaches(light: &Light, p: Vec3, n: Vec3, boxes: &[Cuboid]) -> bool {
    let origin = p + n * 1e-3;
    let (direction, distance) = match light.kind {
        LightKind::Directional { direction } => (-direction.normalize(), f32::INFINITY),
        LightKind::Point { position, .. } | LightKind::Spot { position, .. } => {
            let d = position - origin;
            (d.normalize(), d.length())
        }
    };
    !boxes
        .iter()
        .any(|b| hit_box(origin, direction, b).is_some_and(|(t, _)| t < distance))
}

/// What the ray caster sees at a pixel centre: the surface, whether the light reaches it, and
/// its colour with that verdict.
#[derive(Clone, Copy)]
struct Truth {
    surface: usize,
    lit: bool,
    colour: Vec3,
    unshadowed: Vec3,
}

fn ray_cast(light: &Light) -> Vec<Option<Truth>> {
    let camera = analytic_camera();
    let inverse = (camera.projection(W as f32 / H as f32) * camera.view()).inverse();
    let boxes = cuboids();
    (0..W * H)
        .map(|i| {
            let (x, y) = ((i % W) as f32 + 0.5, (i / W) as f32 + 0.5);
            let ndc = glam::Vec2::new(2.0 * x / W as f32 - 1.0, 1.0 - 2.0 * y / H as f32);
            let far = inverse.project_point3(ndc.extend(0.5));
            let direction = (far - camera.eye).normalize();
            let (t, n, surface) = cast(camera.eye, direction, &boxes)?;
            let p = camera.eye + direction * t;
            let unshadowed = shade(light, p, n, -direction);
            let lit = reaches(light, p, n, &boxes);
            Some(Truth {
                surface,
                lit,
                colour: if lit { unshadowed } else { Vec3::ZERO },
                unshadowed,
            })
        })
        .collect()
}

fn srgb(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    255.0
        * if v <= 0.003_130_8 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        }
}

/// Pixels whose neighbours within `band` pixels all see the same surface with the same
/// verdict: filtering and silhouettes leave them alone.
fn interior(truth: &[Option<Truth>], x: u32, y: u32, band: i32) -> bool {
    let Some(t) = truth[(y * W + x) as usize] else {
        return false;
    };
    for dy in -band..=band {
        for dx in -band..=band {
            let (nx, ny) = (x as i32 + dx, y as i32 + dy);
            if nx < 0 || ny < 0 || nx >= W as i32 || ny >= H as i32 {
                return false;
            }
            match truth[(ny as u32 * W + nx as u32) as usize] {
                Some(n) if n.surface == t.surface && n.lit == t.lit => {}
                _ => return false,
            }
        }
    }
    true
}

#[test]
fn shadows_match_shadow_rays_cast_through_an_analytic_scene() {
    shadow_rays_agree(&gpu());
}

/// Each analytic light alone: at least 99.5% of the pixels away from boundaries within 2/255
/// of the ray caster, plenty lit and plenty in shadow, and partly lit pixels at the
/// boundaries.
fn shadow_rays_agree(gpu: &GpuContext) {
    let options = RenderOptions {
        tonemap: Tonemap::None,
        ..Default::default()
    };
    for (name, light) in analytic_lights() {
        let scene = analytic_scene(light);
        let mut bench = Bench::new(gpu, &scene, W, H, Msaa::X1);
        let (frame, stats) = bench.frame(gpu, &scene.camera, &options);
        assert_eq!(stats.lights, 1, "{name}: {stats:?}");
        let truth = ray_cast(&light);
        let (mut compared, mut agree, mut shadowed, mut lit, mut penumbra) = (0, 0, 0, 0, 0);
        let mut boundary = 0;
        let mut worst = (0.0f32, 0, 0);
        for y in 0..H {
            for x in 0..W {
                let gpu_colour = Vec3::from_slice(&frame.hdr.pixel(x, y)[..3]);
                let Some(t) = truth[(y * W + x) as usize] else {
                    continue;
                };
                if !interior(&truth, x, y, 3) {
                    // A filtered boundary: some light, not all, where the surface is lit
                    // enough to tell.
                    let full = t.unshadowed.max_element();
                    let share = gpu_colour.max_element() / full;
                    if interior_surface(&truth, x, y) && full > 0.1 {
                        penumbra += usize::from(share > 0.15 && share < 0.85);
                        boundary += usize::from(on_shadow_boundary(&truth, x, y));
                    }
                    continue;
                }
                compared += 1;
                let d = (0..3)
                    .map(|c| (srgb(gpu_colour[c]) - srgb(t.colour[c])).abs())
                    .fold(0.0, f32::max);
                if d <= 2.0 {
                    agree += 1;
                }
                if d > worst.0 {
                    worst = (d, x, y);
                }
                if t.lit && t.unshadowed.max_element() > 0.05 {
                    lit += 1;
                } else if !t.lit && t.unshadowed.max_element() > 0.05 {
                    shadowed += 1;
                }
            }
        }
        let share = agree as f64 / compared as f64;
        println!(
            "{name}: {agree} of {compared} pixels within 2/255 ({:.3}%), {lit} lit, {shadowed} \
             in shadow, {penumbra} partly lit pixels along {boundary} boundary pixels; worst \
             {:.1} at {:?}",
            100.0 * share,
            worst.0,
            (worst.1, worst.2)
        );
        if share < 0.995 {
            let path = common::save_for_review(&format!("shadow-rays-{name}"), &frame.image);
            panic!(
                "{name}: {agree} of {compared} pixels agree with the shadow rays ({:.2}%); \
                 worst {:.1}/255 at {:?}; image {}",
                100.0 * share,
                worst.0,
                (worst.1, worst.2),
                path.display()
            );
        }
        // The scene shows shadows at all: plenty of lit and of shadowed pixels compared.
        assert!(
            lit > 2000 && shadowed > 800,
            "{name}: {lit} lit, {shadowed} shadowed"
        );
        // The 3x3 kernel of bilinear taps blurs each boundary over about four texels; one
        // bilinear tap (a broken kernel) over two, and a single texel over none.
        let width = penumbra as f64 / boundary.max(1) as f64;
        assert!(
            width > PENUMBRA_WIDTH,
            "{name}: {penumbra} partly lit pixels along {boundary} boundary pixels"
        );
    }
}

/// Whether a pixel's ray-cast verdict differs from a 4-neighbour's on the same surface.
fn on_shadow_boundary(truth: &[Option<Truth>], x: u32, y: u32) -> bool {
    let t = truth[(y * W + x) as usize].expect("a surface");
    [(1, 0), (-1, 0), (0, 1), (0, -1)]
        .iter()
        .any(|&(dx, dy): &(i32, i32)| {
            let (nx, ny) = (x as i32 + dx, y as i32 + dy);
            nx >= 0
                && ny >= 0
                && nx < W as i32
                && ny < H as i32
                && truth[(ny as u32 * W + nx as u32) as usize]
                    .is_some_and(|n| n.surface == t.surface && n.lit != t.lit)
        })
}

/// Partly lit pixels (15% to 85% of the light) per boundary pixel the kernel leaves at least:
/// on lavapipe the 3x3 kernel left 0.64 to 0.80 for the three lights, a single bilinear tap
/// 0.22 to 0.32.
const PENUMBRA_WIDTH: f64 = 0.45;

/// Whether the pixel's neighbours within 3 pixels all see its surface (a shadow boundary, not
/// a silhouette).
fn interior_surface(truth: &[Option<Truth>], x: u32, y: u32) -> bool {
    let Some(t) = truth[(y * W + x) as usize] else {
        return false;
    };
    (-3..=3).all(|dy: i32| {
        (-3..=3).all(|dx: i32| {
            let (nx, ny) = (x as i32 + dx, y as i32 + dy);
            nx >= 0
                && ny >= 0
                && nx < W as i32
                && ny < H as i32
                && truth[(ny as u32 * W + nx as u32) as usize]
                    .is_some_and(|n| n.surface == t.surface)
        })
    })
}

// ---------------------------------------------------------------------------------------
// Tiled against brute force with shadows.

/// `scene` shaded brute force and in every culling variant at `msaa`, all with its shadows:
/// each tiled frame must equal brute force bit for bit. Returns the brute-force frame's stats.
fn every_variant_equals_brute(
    gpu: &GpuContext,
    name: &str,
    scene: &Scene,
    msaa: Msaa,
) -> ShadowStats {
    let brute_options = RenderOptions {
        mode: ShadingMode::BruteForce,
        ..Default::default()
    };
    let mut bench = Bench::new(gpu, scene, WIDTH, common::culling::HEIGHT, msaa);
    let (brute, stats) = bench.frame(gpu, &scene.camera, &brute_options);
    for culling in Culling::ALL {
        let options = RenderOptions {
            culling,
            ..Default::default()
        };
        let (tiled, _) = bench.frame(gpu, &scene.camera, &options);
        let channels = compare(
            &format!("{name}-{}-msaa{}", culling.name(), msaa.name()),
            &tiled,
            &brute,
        );
        println!(
            "{name}, {}, msaa {}: {channels} channels identical",
            culling.name(),
            msaa.name()
        );
    }
    stats
}

/// Every eighth light of a seeded scene marked to cast: 48 of 400 (and both directional
/// lights).
fn shadowed_seeded_scene(seed: u64) -> Scene {
    let mut scene = seeded_scene(seed, 398);
    for (i, light) in scene.lights.iter_mut().enumerate() {
        let directional = matches!(light.kind, LightKind::Directional { .. });
        light.casts_shadow = directional || i % 8 == 0;
    }
    scene
}

#[test]
fn tiled_equals_brute_force_with_shadowed_lights() {
    tiled_equals_brute_with_shadows(&gpu(), &[2, 5]);
}

/// The seeded scenes of `seeds` with 48 of 400 lights shadowed, the analytic scene with all
/// three lights, and the glass scene with every light shadowed: every culling variant equals
/// brute force at one and four samples.
fn tiled_equals_brute_with_shadows(gpu: &GpuContext, seeds: &[u64]) {
    for &seed in seeds {
        let scene = shadowed_seeded_scene(seed);
        let marked = scene.lights.iter().filter(|l| l.casts_shadow).count();
        assert_eq!(scene.lights.len(), 400);
        assert!(marked >= 48, "{marked} marked");
        for msaa in Msaa::ALL {
            let stats =
                every_variant_equals_brute(gpu, &format!("shadowed-seed-{seed}"), &scene, msaa);
            assert!(
                stats.lights > 10 && stats.views > 30,
                "seed {seed}: {stats:?}"
            );
            assert_eq!(stats.unfit, 0, "seed {seed}: {stats:?}");
        }
    }
    for msaa in Msaa::ALL {
        let (_, light) = analytic_lights()[0];
        let mut scene = analytic_scene(light);
        for (_, light) in analytic_lights() {
            scene.lights.push(light.casting_shadow());
        }
        every_variant_equals_brute(gpu, "analytic", &scene, msaa);
        let mut glass = generated::builtin("glass", 40, 3).unwrap();
        for light in &mut glass.lights {
            light.casts_shadow = true;
        }
        let stats = every_variant_equals_brute(gpu, "glass", &glass, msaa);
        assert!(stats.lights > 0, "glass: {stats:?}");
    }
}

/// The shadow rays and tiled against brute force on the second driver, in a child process
/// (`common::swiftshader`), on one seeded scene: SwiftShader is several times slower than
/// lavapipe.
#[test]
fn shadows_hold_on_swiftshader() {
    if !swiftshader::in_child() {
        return swiftshader::run_in_child("shadows_hold_on_swiftshader");
    }
    let gpu = gpu();
    println!("adapter: {}", gpu.adapter_summary());
    assert!(gpu.adapter_summary().starts_with("SwiftShader"));
    shadow_rays_agree(&gpu);
    tiled_equals_brute_with_shadows(&gpu, &[5]);
}

// ---------------------------------------------------------------------------------------
// Still frames, and lights at the edges of a view.

#[test]
fn a_still_frame_redraws_no_shadow_view_and_a_moved_light_redraws_only_its_own() {
    let gpu = gpu();
    let mut scene = shadowed_seeded_scene(3);
    let mut bench = Bench::new(&gpu, &scene, 256, 160, Msaa::X1);
    let options = RenderOptions::default();
    let (first, stats) = bench.frame(&gpu, &scene.camera, &options);
    assert!(
        stats.views > 0 && stats.views_drawn == stats.views,
        "{stats:?}"
    );
    let (second, still) = bench.frame(&gpu, &scene.camera, &options);
    assert_eq!(
        still.views_drawn, 0,
        "a still frame redrew views: {still:?}"
    );
    assert_eq!(still.draws, 0, "{still:?}");
    assert_eq!(
        first.hdr.bits, second.hdr.bits,
        "the kept tiles shade the same image"
    );

    // Nudge one shadowed point light: its six faces are redrawn, no other view.
    let plan = bench.renderer.shadow_plan();
    let moved = plan.views.iter().map(|v| v.light).find(|&l| {
        matches!(scene.lights[l as usize].kind, LightKind::Point { .. })
            && plan.views.iter().filter(|v| v.light == l).count() == 6
    });
    let moved = moved.expect("a shadowed point light") as usize;
    if let LightKind::Point { position, .. } = &mut scene.lights[moved].kind {
        position.x += 0.01;
    }
    bench
        .scene
        .set_lights(&gpu.device, &gpu.queue, &scene.lights)
        .unwrap();
    let (_, after) = bench.frame(&gpu, &scene.camera, &options);
    assert_eq!(after.views, still.views, "{after:?}");
    assert_eq!(
        after.views_drawn, 6,
        "moving one point light redrew {after:?}"
    );
}

#[test]
fn lights_at_the_edges_of_a_shadow_view_render_without_nan_or_error() {
    let gpu = gpu();
    let mut scene = analytic_scene(analytic_lights()[0].1);
    let eye = scene.camera.eye;
    let inside_box = cuboids()[0].centre;
    scene.lights = vec![
        Light::point(eye, 6.0, Vec3::ONE, 1.0),
        Light::point(inside_box, 4.0, Vec3::ONE, 1.0),
        Light::point(Vec3::new(0.0, 3.0, 0.0), 1e4, Vec3::ONE, 1e-3),
        Light::point(Vec3::new(0.0, 0.5, 3.0), 1e-3, Vec3::ONE, 1.0),
        Light::spot(
            Vec3::new(1.0, 4.0, 1.0),
            Vec3::NEG_Y,
            10.0,
            80f32.to_radians(),
            std::f32::consts::FRAC_PI_2,
            Vec3::ONE,
            1.0,
        ),
        Light::spot(eye, Vec3::NEG_Y, 10.0, 0.0, 1e-3, Vec3::ONE, 1.0),
    ];
    for msaa in Msaa::ALL {
        let mut bench = Bench::new(&gpu, &scene, 200, 150, msaa);
        let options = RenderOptions {
            shadows: Shadows::All,
            ..Default::default()
        };
        let (frame, stats) = bench.frame(&gpu, &scene.camera, &options);
        assert!(stats.lights >= 4, "{stats:?}");
        let bad = frame
            .hdr
            .pixels()
            .filter(|p| p.iter().any(|c| !c.is_finite()))
            .count();
        assert_eq!(bad, 0, "msaa {}: {bad} pixels are not finite", msaa.name());
    }
}

#[test]
fn an_atlas_the_device_cannot_hold_is_an_error_naming_the_limit() {
    let gpu = gpu();
    let scene = analytic_scene(analytic_lights()[0].1);
    let mut bench = Bench::new(&gpu, &scene, 64, 48, Msaa::X1);
    let limit = gpu.device.limits().max_texture_dimension_2d;
    for side in [1000, 512, 32768] {
        let options = RenderOptions {
            shadow_atlas: side,
            ..Default::default()
        };
        match bench.try_frame(&gpu, &scene.camera, &options) {
            Err(Error::InvalidOptions(e)) => {
                assert!(e.to_string().contains(&side.to_string()), "{e}")
            }
            Err(e) => panic!("atlas {side}: {e}"),
            Ok(_) => panic!("atlas {side} was accepted"),
        }
    }
    if limit < 16384 {
        let options = RenderOptions {
            shadow_atlas: 16384,
            ..Default::default()
        };
        match bench.try_frame(&gpu, &scene.camera, &options) {
            Err(e @ Error::ExceedsDevice { .. }) => {
                assert!(e.to_string().contains(&limit.to_string()), "{e}")
            }
            Err(e) => panic!("atlas 16384: {e}"),
            Ok(_) => panic!("atlas 16384 was accepted above the device's {limit}"),
        }
    }
    // The renderer still works after the refusals.
    let (_, stats) = bench.frame(&gpu, &scene.camera, &RenderOptions::default());
    assert_eq!(stats.lights, 1);
}

// ---------------------------------------------------------------------------------------
// The debug views.

#[test]
fn the_shadowed_view_marks_the_pixels_the_shadow_rays_find_in_shadow() {
    let gpu = gpu();
    let (name, light) = analytic_lights()[0];
    let scene = analytic_scene(light);
    let mut bench = Bench::new(&gpu, &scene, W, H, Msaa::X1);
    let options = RenderOptions {
        debug_view: tilelight::render::DebugView::Shadowed,
        heatmap_max: 1,
        ..Default::default()
    };
    let (frame, _) = bench.frame(&gpu, &scene.camera, &options);
    let truth = ray_cast(&light);
    let (mut compared, mut agree) = (0, 0);
    for y in 0..H - 40 {
        // (the legend's rows excluded)
        for x in 0..W {
            let Some(t) = truth[(y * W + x) as usize] else {
                continue;
            };
            if !interior(&truth, x, y, 3) || t.unshadowed.max_element() <= 0.0 {
                continue;
            }
            // One shadowed light on a scale of one: the heatmap's top (red) in shadow, its
            // bottom (dark blue) in the light.
            let red = frame.image.get_pixel(x, y).0[0] > 200;
            compared += 1;
            agree += usize::from(red != t.lit);
        }
    }
    let share = agree as f64 / compared as f64;
    println!(
        "{name}: the shadowed view agrees with the shadow rays at {agree} of {compared} pixels"
    );
    assert!(compared > 20000 && share > 0.995, "{agree} of {compared}");
}

#[test]
fn the_shadows_view_outlines_every_tile_of_the_atlas() {
    let gpu = gpu();
    let scene = analytic_scene(analytic_lights()[1].1);
    let (width, height) = (320, 256);
    let mut bench = Bench::new(&gpu, &scene, width, height, Msaa::X1);
    let options = RenderOptions {
        debug_view: tilelight::render::DebugView::Shadows,
        shadow_atlas: 1024,
        ..Default::default()
    };
    let (frame, stats) = bench.frame(&gpu, &scene.camera, &options);
    assert_eq!(stats.views, 1, "{stats:?}");
    // The atlas fills the left 256x256 pixels: a pixel is a quarter of the atlas's 4x4 texels.
    let view = &bench.renderer.shadow_plan().views[0];
    let [x, y, side] = view.tile;
    let to_pixel = |t: u32| t * height / 1024;
    let orange = |px: u32, py: u32| {
        let p = frame.image.get_pixel(px, py).0;
        p[0] > 200 && p[1] > 100 && p[1] < 200 && p[2] < 40
    };
    let (left, top, right) = (to_pixel(x), to_pixel(y), to_pixel(x + side) - 1);
    assert!(
        orange(left, top + 5) && orange(right, top + 5),
        "the tile's sides are outlined"
    );
    assert!(
        !orange(left + side / 8, top + side / 8),
        "inside the tile is depth, not outline"
    );
    // Past the atlas, the dimmed lit image.
    assert!(!orange(height + 10, 10));
}
