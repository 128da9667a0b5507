//! The light-binning pre-pass against a CPU computation of the same coarse tiles, through
//! readback: every coarse tile a light's reach projects into holds the light, and no tile
//! more than a couple of pixels beyond that projection does.

mod common;

use glam::{Mat4, Vec3, Vec4Swizzles};
use tilelight::render::constants::LIGHTS_PER_ROUND;
use tilelight::render::grids::COARSE_SIZE;
use tilelight::render::{
    BinningMasks, Culling, Msaa, OffscreenTarget, RenderOptions, Renderer, RendererConfig,
    TileSize, OFFSCREEN_FORMAT,
};
use tilelight::scene::{generated, LightKind};
use tilelight::{Light, Scene};

const WIDTH: u32 = 333;
const HEIGHT: u32 = 197;

/// A renderer of the tests' size.
fn renderer(gpu: &tilelight::gpu::GpuContext) -> Renderer {
    let config = RendererConfig {
        width: WIDTH,
        height: HEIGHT,
        output_format: OFFSCREEN_FORMAT,
        tile_size: TileSize::Px16,
        msaa: Msaa::X1,
    };
    Renderer::new(&gpu.device, config).expect("renderer")
}

fn bin(scene: &Scene) -> BinningMasks {
    let gpu = common::gpu();
    let mut renderer = renderer(&gpu);
    let gpu_scene = renderer
        .upload_scene(&gpu.device, &gpu.queue, scene)
        .expect("upload");
    bin_with(&gpu, &mut renderer, &gpu_scene, scene)
}

/// One binned frame of `scene` (already uploaded as `gpu_scene`), its masks read back.
fn bin_with(
    gpu: &tilelight::gpu::GpuContext,
    renderer: &mut Renderer,
    gpu_scene: &tilelight::GpuScene,
    scene: &Scene,
) -> BinningMasks {
    let output = OffscreenTarget::new(&gpu.device, WIDTH, HEIGHT).expect("output");
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    let options = RenderOptions {
        culling: Culling::Binned,
        ..Default::default()
    };
    renderer
        .render(
            &gpu.queue,
            &mut encoder,
            gpu_scene,
            &scene.camera,
            &options,
            &output.view,
            None,
        )
        .expect("render");
    gpu.queue.submit([encoder.finish()]);
    let masks = renderer
        .read_binning_masks(&gpu.device, &gpu.queue)
        .expect("readback")
        .expect("a binned frame");
    gpu.finish().expect("no validation errors");
    masks
}

/// A sphere holding all a light reaches (the range sphere; a spot's cone inside it), or None
/// for a directional light.
fn reach_sphere(light: &Light) -> Option<(Vec3, f32)> {
    match light.kind {
        LightKind::Directional { .. } => None,
        LightKind::Point { position, range } => Some((position, range)),
        LightKind::Spot {
            position,
            direction,
            range,
            outer_angle,
            ..
        } => {
            let axis = direction.normalize();
            let (sin, cos) = outer_angle.sin_cos();
            Some(if cos >= std::f32::consts::FRAC_1_SQRT_2 {
                let radius = range / (2.0 * cos);
                (position + axis * radius, radius)
            } else {
                (position + axis * range * cos, range * sin)
            })
        }
    }
}

/// Pixel-space bounds (x0, y0, x1, y1) of the sphere's part in front of the near plane,
/// from points spread over its surface and over its disc in the near plane; None when none
/// of it is in front.
fn projected_bounds(
    view: Mat4,
    projection: Mat4,
    near: f32,
    center: Vec3,
    radius: f32,
) -> Option<[f32; 4]> {
    let c = (view * center.extend(1.0)).xyz();
    let mut points = Vec::new();
    let n = 20000;
    for i in 0..n {
        // A Fibonacci sphere: directions evenly spread.
        let z = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
        let phi = i as f32 * 2.399_963;
        let ring = (1.0 - z * z).sqrt();
        points.push(c + radius * Vec3::new(ring * phi.cos(), ring * phi.sin(), z));
    }
    let offset = -near - c.z;
    if offset.abs() < radius {
        let disc = (radius * radius - offset * offset).sqrt();
        for i in 0..4096 {
            let a = i as f32 / 4096.0 * std::f32::consts::TAU;
            for s in [0.25, 0.5, 0.75, 1.0] {
                points.push(Vec3::new(
                    c.x + s * disc * a.cos(),
                    c.y + s * disc * a.sin(),
                    -near,
                ));
            }
        }
    }
    let mut bounds: Option<[f32; 4]> = None;
    for p in points.into_iter().filter(|p| p.z <= -near) {
        let clip = projection * p.extend(1.0);
        let x = (clip.x / clip.w + 1.0) * 0.5 * WIDTH as f32;
        let y = (1.0 - clip.y / clip.w) * 0.5 * HEIGHT as f32;
        let b = bounds.get_or_insert([x, y, x, y]);
        *b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
    }
    bounds
}

/// The coarse tiles a pixel rectangle touches, as inclusive ranges; None when it is off
/// screen.
fn coarse_range(b: [f32; 4], tiles: (u32, u32)) -> Option<[u32; 4]> {
    if b[2] < 0.0 || b[3] < 0.0 || b[0] >= WIDTH as f32 || b[1] >= HEIGHT as f32 {
        return None;
    }
    let tile = |v: f32, size: u32, count: u32| {
        ((v.clamp(0.0, size as f32 - 1.0) / COARSE_SIZE as f32) as u32).min(count - 1)
    };
    Some([
        tile(b[0], WIDTH, tiles.0),
        tile(b[1], HEIGHT, tiles.1),
        tile(b[2], WIDTH, tiles.0),
        tile(b[3], HEIGHT, tiles.1),
    ])
}

fn contains(range: Option<[u32; 4]>, x: u32, y: u32) -> bool {
    range.is_some_and(|r| (r[0]..=r[2]).contains(&x) && (r[1]..=r[3]).contains(&y))
}

/// For every light and coarse tile: binned where its projection falls (the least the pass
/// may set), not binned beyond its projection widened by `slack` pixels (the most).
fn check(scene: &Scene, masks: &BinningMasks, slack: f32) -> usize {
    let grid = masks.grid;
    assert_eq!(grid.coarse_size, COARSE_SIZE);
    assert_eq!(
        (grid.tiles_x, grid.tiles_y),
        (WIDTH.div_ceil(COARSE_SIZE), HEIGHT.div_ceil(COARSE_SIZE))
    );
    let camera = scene.camera;
    let (view, projection) = (
        camera.view(),
        camera.projection(WIDTH as f32 / HEIGHT as f32),
    );
    let binned: Vec<Vec<Vec<u32>>> = (0..grid.tiles_y)
        .map(|y| (0..grid.tiles_x).map(|x| masks.lights(x, y)).collect())
        .collect();
    let mut bins = 0;
    for (index, light) in scene.lights.iter().enumerate() {
        let index = index as u32;
        let (least, most) = match reach_sphere(light) {
            None => (Some([0, 0, grid.tiles_x - 1, grid.tiles_y - 1]), None),
            Some((center, radius)) => {
                match projected_bounds(view, projection, camera.near, center, radius) {
                    None => (None, None),
                    Some(b) => (
                        coarse_range(b, (grid.tiles_x, grid.tiles_y)),
                        coarse_range(
                            [b[0] - slack, b[1] - slack, b[2] + slack, b[3] + slack],
                            (grid.tiles_x, grid.tiles_y),
                        ),
                    ),
                }
            }
        };
        let most = most.or(least);
        for y in 0..grid.tiles_y {
            for x in 0..grid.tiles_x {
                let is_binned = binned[y as usize][x as usize].binary_search(&index).is_ok();
                bins += usize::from(is_binned);
                assert!(
                    is_binned || !contains(least, x, y),
                    "light {index} ({light:?}) projects into coarse tile ({x}, {y}) but is not binned there"
                );
                assert!(
                    !is_binned || contains(most, x, y),
                    "light {index} ({light:?}) is binned into coarse tile ({x}, {y}), beyond its projection {least:?}"
                );
            }
        }
    }
    // The summary holds a bit for exactly the rounds of lights with a light binned.
    for y in 0..grid.tiles_y {
        for x in 0..grid.tiles_x {
            let mut rounds: Vec<u32> = binned[y as usize][x as usize]
                .iter()
                .map(|l| l / LIGHTS_PER_ROUND)
                .collect();
            rounds.dedup();
            assert_eq!(
                masks.rounds(x, y),
                rounds,
                "summary of coarse tile ({x}, {y})"
            );
        }
    }
    bins
}

#[test]
fn binning_matches_the_projection_of_hand_placed_lights() {
    let mut scene = generated::grid();
    let camera = scene.camera;
    let forward = (camera.target - camera.eye).normalize();
    let right = forward.cross(camera.up).normalize();
    let up = right.cross(forward);
    let at = |x: f32, y: f32, depth: f32| camera.eye + forward * depth + right * x + up * y;
    let white = Vec3::ONE;
    scene.lights = vec![
        // Small lights in front, left, right, high and low: a tile or two each.
        Light::point(at(0.0, 0.0, 20.0), 1.0, white, 1.0),
        Light::point(at(-6.0, 2.0, 15.0), 0.8, white, 1.0),
        Light::point(at(7.0, -3.0, 18.0), 1.5, white, 1.0),
        // A large light in front: many tiles.
        Light::point(at(1.0, 1.0, 12.0), 6.0, white, 1.0),
        // Off screen to the left, and beyond the top: nothing, or an edge.
        Light::point(at(-40.0, 0.0, 10.0), 2.0, white, 1.0),
        Light::point(at(0.0, 9.0, 15.0), 3.0, white, 1.0),
        // Behind the camera: nothing.
        Light::point(at(0.0, 0.0, -5.0), 2.0, white, 1.0),
        // Containing the eye, and crossing the near plane beside it: the whole screen or a
        // side of it.
        Light::point(at(0.2, 0.1, 0.0), 3.0, white, 1.0),
        Light::point(at(1.5, 0.0, camera.near), 1.2, white, 1.0),
        // Spots: narrow (the sphere through apex and rim) and wide (round the rim).
        Light::spot(at(-3.0, 0.0, 10.0), forward, 8.0, 0.1, 0.2, white, 1.0),
        Light::spot(at(3.0, 1.0, 14.0), -up, 4.0, 0.5, 1.2, white, 1.0),
        // Directional: everywhere.
        Light::directional(Vec3::new(0.0, -1.0, 0.2), white, 0.5),
    ];
    let masks = bin(&scene);
    let bins = check(&scene, &masks, 2.0);
    // Not a pass that bins nothing or everything.
    let tiles = (masks.grid.tiles_x * masks.grid.tiles_y) as usize;
    assert!(
        bins > 2 * tiles && bins < scene.lights.len() * tiles,
        "{bins} bins"
    );
}

#[test]
fn binning_matches_the_projection_of_thousands_of_lights() {
    // More lights than one summary word covers, in and around the view.
    let mut scene = generated::grid();
    let field = generated::LightField::for_bounds(Vec3::splat(-30.0), Vec3::splat(30.0));
    scene.lights = field.generate(3000, 5);
    let masks = bin(&scene);
    assert_eq!(masks.grid.summary_words, 1);
    assert_eq!(masks.grid.mask_words, 3000_u32.div_ceil(32));
    check(&scene, &masks, 2.0);
}

#[test]
fn the_masks_grow_with_the_light_count() {
    // Counts that are not whole words or windows, growing and shrinking on one renderer: the
    // mask buffer grows by half again (to whole words), and each frame bins only its lights.
    let gpu = common::gpu();
    let mut scene = generated::grid();
    let field = generated::LightField::for_bounds(Vec3::splat(-20.0), Vec3::splat(20.0));
    let mut renderer = renderer(&gpu);
    let mut gpu_scene = renderer
        .upload_scene(&gpu.device, &gpu.queue, &scene)
        .expect("upload");
    for count in [0, 1, 33, 1030, 77, 2500] {
        scene.lights = field.generate(count, count as u64);
        gpu_scene
            .set_lights(&gpu.device, &gpu.queue, &scene.lights)
            .expect("lights");
        let masks = bin_with(&gpu, &mut renderer, &gpu_scene, &scene);
        assert_eq!(
            masks.grid.mask_words,
            (count as u32).div_ceil(32),
            "{count}"
        );
        check(&scene, &masks, 2.0);
    }
}
