//! The cluster pass against a CPU computation of the same froxels, through readback: every
//! light that reaches a point of a froxel is on its list, no list names a light twice, every
//! list is in ascending order, and the buffer grows until every list fits.

mod common;

use common::{config, draw, gpu};
use glam::{DVec3, Vec3};
use tilelight::reference::light_reaches;
use tilelight::render::constants::{CLUSTER_SLICES, CLUSTER_TILE};
use tilelight::render::{ClusterData, Culling, Msaa, RenderOptions, Renderer, TileSize};
use tilelight::scene::generated;
use tilelight::{Light, Scene};

/// The frame of most checks: tiles cut at both edges.
const FRAME: (u32, u32) = (333, 197);

/// A clustered frame of `scene` of `size` pixels, `frames` times on one renderer (the lists
/// grow to the total of a frame before), with the last frame's lists read back.
fn cluster(scene: &Scene, (width, height): (u32, u32), frames: usize) -> ClusterData {
    let gpu = gpu();
    let mut renderer =
        Renderer::new(&gpu.device, config(width, height, TileSize::Px16, Msaa::X1)).unwrap();
    let options = RenderOptions {
        culling: Culling::Clustered,
        ..Default::default()
    };
    for _ in 0..frames {
        draw(&gpu, &mut renderer, scene, &options).expect("a clustered frame");
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("poll");
    }
    let lists = renderer
        .read_cluster_lists(&gpu.device, &gpu.queue)
        .unwrap();
    gpu.finish().unwrap();
    lists.expect("a clustered frame's lists")
}

/// Checks every froxel of `data` against `scene`'s lights at a grid of points through its
/// piece of the frustum; returns the lights listed over the lights that reach a sample point
/// (how tight the lists are).
fn check(scene: &Scene, (width, height): (u32, u32), data: &ClusterData) -> f64 {
    let camera = scene.camera;
    let tiles = (data.tiles_x * data.tiles_y) as usize;
    assert_eq!(data.offsets.len(), tiles * CLUSTER_SLICES as usize + 1);
    let aspect = width as f32 / height as f32;
    let inverse = (camera.projection(aspect) * camera.view())
        .as_dmat4()
        .inverse();
    let eye = camera.eye.as_dvec3();
    let forward = (camera.target - camera.eye).normalize().as_dvec3();
    let (near, far) = (f64::from(camera.near), f64::from(camera.far));
    let slice_start = |k: u32| near * (far / near).powf(f64::from(k) / f64::from(CLUSTER_SLICES));
    let (mut listed, mut reaching) = (0usize, 0usize);
    for f in 0..tiles * CLUSTER_SLICES as usize {
        let list = data
            .list(f)
            .unwrap_or_else(|| panic!("froxel {f}'s list does not fit the grown buffer"));
        assert!(
            list.windows(2).all(|w| w[0] < w[1]),
            "froxel {f}: not strictly ascending: {list:?}"
        );
        let (k, tile) = ((f / tiles) as u32, f % tiles);
        let (tx, ty) = ((tile as u32 % data.tiles_x), (tile as u32 / data.tiles_x));
        let x0 = f64::from(tx * CLUSTER_TILE);
        let y0 = f64::from(ty * CLUSTER_TILE);
        let x1 = (x0 + f64::from(CLUSTER_TILE)).min(f64::from(width));
        let y1 = (y0 + f64::from(CLUSTER_TILE)).min(f64::from(height));
        let t0 = if k == 0 { near } else { slice_start(k) };
        let t1 = if k + 1 == CLUSTER_SLICES {
            far
        } else {
            slice_start(k + 1)
        };
        let mut points = Vec::with_capacity(7 * 7 * 7);
        for i in 0..=6 {
            for j in 0..=6 {
                let px = x0 + (x1 - x0) * f64::from(i) / 6.0;
                let py = y0 + (y1 - y0) * f64::from(j) / 6.0;
                let ndc = DVec3::new(
                    2.0 * px / f64::from(width) - 1.0,
                    1.0 - 2.0 * py / f64::from(height),
                    0.5,
                );
                let ray = (inverse.project_point3(ndc) - eye).normalize();
                // View distance t is along the camera's axis, not the ray.
                let along = ray.dot(forward);
                for d in 0..=6 {
                    let t = t0 * (t1 / t0).powf(f64::from(d) / 6.0);
                    points.push(eye + ray * (t / along));
                }
            }
        }
        // A light reaches nothing beyond its range, so one farther than its range from the
        // box round every point is not tried at each point.
        let lo = points.iter().fold(DVec3::INFINITY, |a, p| a.min(*p));
        let hi = points.iter().fold(DVec3::NEG_INFINITY, |a, p| a.max(*p));
        let mut must = vec![false; scene.lights.len()];
        for (l, light) in scene.lights.iter().enumerate() {
            let near_enough = light.sphere().is_none_or(|(position, range)| {
                let position = position.as_dvec3();
                position.distance(position.clamp(lo, hi)) < f64::from(range)
            });
            must[l] = near_enough && points.iter().any(|&p| light_reaches(light, p));
        }
        for (l, &m) in must.iter().enumerate() {
            if m {
                assert!(
                    list.binary_search(&(l as u32)).is_ok(),
                    "froxel {f} (slice {k}, tile {tx},{ty}) misses light {l}: {:?}",
                    scene.lights[l]
                );
                reaching += 1;
            }
        }
        listed += list.len();
    }
    listed as f64 / reaching.max(1) as f64
}

#[test]
fn every_froxel_lists_every_light_that_reaches_it_in_ascending_order() {
    let mut scene = generated::builtin("grid", 1500, 4).unwrap();
    scene
        .lights
        .push(Light::directional(Vec3::NEG_Y, Vec3::ONE, 0.2));
    // Three frames: the first reports its total, the second grows the buffer to it.
    let data = cluster(&scene, FRAME, 3);
    let ratio = check(&scene, FRAME, &data);
    let (bytes, longest) = data.bytes_and_longest();
    println!(
        "{} froxels, {bytes} bytes of lists and offsets, longest list {longest}, {ratio:.2} \
         lights listed per light reaching a sample point",
        data.offsets.len() - 1
    );
    // The lists are the same frame to frame.
    assert_eq!(cluster(&scene, FRAME, 3).offsets, data.offsets);
}

/// More lights reach every froxel than any fixed cap of the clustered renderers we compare
/// with (64, 100) would hold.
#[test]
fn lists_are_uncapped() {
    let mut scene = generated::grid();
    let mut field = generated::LightField::for_bounds(Vec3::splat(-20.0), Vec3::splat(20.0));
    field.range = (500.0, 1000.0);
    field.intensity = 0.002;
    scene.lights = field.generate(2100, 99);
    // A small frame: every light reaches every froxel, so the check tries them all at each.
    let size = (96, 64);
    let data = cluster(&scene, size, 3);
    check(&scene, size, &data);
    let (_, longest) = data.bytes_and_longest();
    assert!(
        longest >= 2000,
        "the longest list holds only {longest} lights"
    );
}
