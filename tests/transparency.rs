//! The transparent pass: alpha-blended panes shaded from their froxels' lists equal brute
//! force bit for bit (panes at several depths, lights between pane and wall or in front of a
//! pane only, a pane over the whole screen, panes on froxel depth boundaries, 2100 lights on
//! every froxel), the blend matches a CPU reference of back-to-front compositing (square panes,
//! and panes turned, textured, seen from behind and cut by pixels at four samples), the sort
//! follows depth, alpha 0 and 1 are exact, and the froxel view shows the lists.

mod common;

use common::culling::{brute, compare, tiled, unproject, HEIGHT, WIDTH};
use common::glass::{self, add_pane};
use common::{config, draw, golden, gpu, read_frame, render_at, Frame};
use glam::{DVec3, Vec3};
use tilelight::gpu::GpuContext;
use tilelight::reference::{self, ShadingInputs, Surface};
use tilelight::render::constants::heat_colour;
use tilelight::render::constants::{CLUSTER_SLICES, CLUSTER_TILE};
use tilelight::render::{
    Brdf, Culling, DebugView, Msaa, RenderOptions, Renderer, ShadingMode, TileSize,
};
use tilelight::scene::generated;
use tilelight::scene::gltf_import::{self, ImportOptions};
use tilelight::scene::{AlphaMode, Material};
use tilelight::{Light, Scene};

/// Tiled (binned and flat culling, which must bin for the panes too) against brute force at
/// both sample counts.
fn equals_brute_force(gpu: &GpuContext, name: &str, scene: &Scene) {
    for msaa in Msaa::ALL {
        let reference = brute(gpu, scene, msaa);
        for culling in [Culling::Binned, Culling::Flat] {
            let frame = tiled(gpu, scene, TileSize::Px16, culling, msaa);
            let name = format!("{name}-{}-msaa{}", culling.name(), msaa.name());
            let channels = compare(&name, &frame, &reference);
            println!("{name}: {channels} channels identical");
        }
    }
}

/// The HDR colour of pixel (x, y).
fn rgb(frame: &Frame, x: u32, y: u32) -> Vec3 {
    let [r, g, b, _] = frame.hdr.pixel(x, y);
    Vec3::new(r, g, b)
}

#[test]
fn panes_at_several_depths_equal_brute_force_in_every_variant() {
    let gpu = gpu();
    let scene = glass::panes(300, 7);
    for msaa in Msaa::ALL {
        let reference = brute(&gpu, &scene, msaa);
        for culling in Culling::ALL {
            let frame = tiled(&gpu, &scene, TileSize::Px16, culling, msaa);
            let name = format!("panes-{}-msaa{}", culling.name(), msaa.name());
            let channels = compare(&name, &frame, &reference);
            println!("{name}: {channels} channels identical");
        }
    }
}

#[test]
fn a_light_between_pane_and_wall_shows_through_the_pane() {
    let gpu = gpu();
    let (dark, lit) = glass::light_between_pane_and_wall();
    equals_brute_force(&gpu, "between", &lit);
    let (x, y) = (WIDTH / 2, HEIGHT / 2);
    let before = rgb(&brute(&gpu, &dark, Msaa::X1), x, y);
    let after = rgb(&brute(&gpu, &lit, Msaa::X1), x, y);
    assert!(
        after.min_element() > before.max_element() + 0.05,
        "the wall's light should show through the pane: {before} -> {after}"
    );
}

#[test]
fn a_light_in_front_of_the_pane_only_lights_the_pane() {
    let gpu = gpu();
    let (dark, lit) = glass::light_in_front_of_pane();
    equals_brute_force(&gpu, "in-front", &lit);
    let (before, after) = (brute(&gpu, &dark, Msaa::X1), brute(&gpu, &lit, Msaa::X1));
    let (x, y) = (WIDTH / 2, HEIGHT / 2);
    assert!(
        rgb(&after, x, y).x > rgb(&before, x, y).x + 0.05,
        "the pane should be lit"
    );
    // Away from the pane the wall is untouched, bit for bit.
    for (x, y) in [(5, 5), (WIDTH - 5, HEIGHT - 5), (20, HEIGHT / 2)] {
        assert_eq!(
            after.hdr.pixel(x, y),
            before.hdr.pixel(x, y),
            "wall at ({x}, {y})"
        );
    }
}

#[test]
fn a_pane_over_the_whole_screen_equals_brute_force() {
    equals_brute_force(&gpu(), "whole-screen", &glass::whole_screen_pane());
}

#[test]
fn panes_on_froxel_depth_boundaries_equal_brute_force() {
    equals_brute_force(&gpu(), "froxel-boundaries", &glass::froxel_boundary_panes());
}

#[test]
fn lights_beyond_any_cap_on_every_froxel_equal_brute_force() {
    let gpu = gpu();
    let scene = glass::lights_on_every_froxel();
    let lights = scene.lights.len();
    assert!(lights > 1500, "{lights} lights");
    // The first frame's lists do not fit (each froxel shades its coarse tile's binned lights);
    // the second frame's do.
    let options = RenderOptions::default();
    for msaa in Msaa::ALL {
        let reference = brute(&gpu, &scene, msaa);
        let mut renderer =
            Renderer::new(&gpu.device, config(WIDTH, HEIGHT, TileSize::Px16, msaa)).unwrap();
        for frame_index in 0..2 {
            let output = draw(&gpu, &mut renderer, &scene, &options).unwrap();
            let frame = read_frame(&gpu, &renderer, &output).unwrap();
            let lists = renderer
                .read_cluster_lists(&gpu.device, &gpu.queue)
                .unwrap()
                .expect("the panes' cluster lists");
            let froxels = lists.offsets.len() - 1;
            if frame_index == 0 {
                // The fallback ran: lists that do not fit are shaded from the binning masks.
                let overflowing = (0..froxels).filter(|&f| lists.list(f).is_none()).count();
                assert!(
                    overflowing > 0,
                    "every froxel's list fitted the first frame"
                );
            } else {
                for f in 0..froxels {
                    let list = lists.list(f).expect("the grown lists fit");
                    assert_eq!(list.len(), lights, "froxel {f}");
                }
            }
            let name = format!("uncapped-frame{frame_index}-msaa{}", msaa.name());
            compare(&name, &frame, &reference);
        }
    }
}

/// What the CPU reference shades `scene`'s frame with: its lights under the default options,
/// Phong, and the shadows the frame read back.
fn reference_inputs<'a>(frame: &'a Frame, scene: &'a Scene) -> ShadingInputs<'a> {
    ShadingInputs {
        lights: &scene.lights,
        ambient: scene.ambient.as_dvec3(),
        camera: &scene.camera,
        specular_tint: RenderOptions::default().specular_tint,
        brdf: Brdf::Phong,
        shadows: frame.shadows.as_ref(),
    }
}

/// The CPU reference of a frame of `scene` whose panes all face the eye square on (planes of
/// constant z) and cover its centre: per pixel, the wall from the read-back G-buffer, and
/// each pane hit by the pixel's ray shaded in f64 and blended over it, farthest first.
fn composite_reference(frame: &Frame, scene: &Scene, panes: &[(f32, usize)]) -> Vec<DVec3> {
    let inputs = reference_inputs(frame, scene);
    let behind = reference::shade_gbuffer(&frame.gbuffer, &inputs);
    let mut order = panes.to_vec();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    (0..WIDTH * HEIGHT)
        .map(|i| {
            let (x, y) = (i % WIDTH, i / WIDTH);
            let along = unproject(&scene.camera, x as f32 + 0.5, y as f32 + 0.5, 1.0).as_dvec3();
            let eye = scene.camera.eye.as_dvec3();
            let ray = (along - eye).normalize();
            let mut colour = behind[i as usize];
            for &(z, material) in &order {
                let m = &scene.materials[material];
                let position = eye + ray * ((f64::from(z) - eye.z) / ray.z);
                let surface = Surface {
                    position,
                    normal: DVec3::Z,
                    albedo: m.base_color.as_dvec3(),
                    shininess: m.shininess.into(),
                    specular: m.specular.into(),
                    occlusion: 1.0,
                    emissive: DVec3::ZERO,
                };
                let alpha = f64::from(m.base_alpha);
                colour = reference::shade(&surface, &inputs) * alpha + colour * (1.0 - alpha);
            }
            colour
        })
        .collect()
}

/// The wall behind two panes over the whole view, drawn nearest first in scene order (the
/// pass must sort them), lit by `lights`; with the panes' z and material indices.
fn two_panes(lights: &[Light]) -> (Scene, [(f32, usize); 2]) {
    let mut scene = glass::wall();
    let far_pane = scene.add_material(glass::glass(Vec3::new(0.9, 0.3, 0.2), 0.55));
    let near_pane = scene.add_material(glass::glass(Vec3::new(0.2, 0.5, 0.9), 0.35));
    add_pane(
        &mut scene,
        Vec3::new(0.0, 1.0, 9.0),
        (100.0, 100.0),
        0.0,
        near_pane,
    );
    add_pane(
        &mut scene,
        Vec3::new(0.0, 1.0, 4.0),
        (100.0, 100.0),
        0.0,
        far_pane,
    );
    scene.lights.extend_from_slice(lights);
    (scene, [(9.0, near_pane), (4.0, far_pane)])
}

#[test]
fn blending_matches_a_cpu_reference_of_back_to_front_compositing() {
    let gpu = gpu();
    let points: Vec<Light> = [(0, 2.0), (1, 6.0), (2, 11.0), (3, 6.5)]
        .into_iter()
        .map(|(k, z)| {
            let at = Vec3::new(k as f32 * 2.0 - 3.0, 1.0 + (k % 2) as f32, z);
            Light::point(at, 6.0, Vec3::new(1.0, 0.8, 0.6), 1.5)
        })
        .collect();
    let directional = [
        Light::directional(Vec3::new(0.3, -0.4, -1.0), Vec3::new(1.0, 0.9, 0.8), 0.8),
        Light::directional(Vec3::new(-0.5, 0.2, -1.0), Vec3::new(0.3, 0.4, 1.0), 0.4),
    ];
    // The reference shades the panes at the pixel centre. At four samples the pipeline
    // shades a fragment somewhere among its covered samples (the centroid) and the lighting
    // pass a simple pixel at its first sample, so the four-sample frame is held to it under
    // directional lights, whose light barely changes across a pixel; point lights near the
    // panes are checked at one sample, where both points are the pixel centre.
    let cases = [
        (points.as_slice(), Msaa::X1),
        (directional.as_slice(), Msaa::X1),
        (directional.as_slice(), Msaa::X4),
    ];
    for (lights, msaa) in cases {
        let (scene, panes) = two_panes(lights);
        let size = config(WIDTH, HEIGHT, TileSize::Px16, msaa);
        let frame = render_at(&gpu, &scene, size, &RenderOptions::default());
        let expected = composite_reference(&frame, &scene, &panes);
        let worst = worst_relative_error(&frame, &expected);
        let what = format!("{} lights, msaa {}", lights.len(), msaa.name());
        println!("{what}: worst relative error {worst:.2e}");
        // Three roundings to half floats (the wall, then each blend) are a few steps of 2^-11;
        // four samples add the layer's rounding and the fragment's shift from the centre.
        let bound = match msaa {
            Msaa::X1 => 3e-3,
            Msaa::X4 => 5e-3,
        };
        assert!(
            worst < bound,
            "{what}: blend differs from the CPU reference by {worst:.2e}"
        );
    }
}

/// The largest relative error of `frame`'s HDR against `expected` (relative to at least 0.05).
fn worst_relative_error(frame: &Frame, expected: &[DVec3]) -> f64 {
    let mut worst = (0.0f64, 0u32);
    for (i, want) in expected.iter().enumerate() {
        let [r, g, b, _] = frame.hdr.pixel(i as u32 % WIDTH, i as u32 / WIDTH);
        let got = DVec3::new(r.into(), g.into(), b.into());
        let error = ((got - want).abs() / want.abs().max(DVec3::splat(0.05))).max_element();
        if error > worst.0 {
            worst = (error, i as u32);
        }
    }
    worst.0
}

#[test]
fn panes_blend_in_depth_order_whatever_the_scene_order() {
    let gpu = gpu();
    let centre = (WIDTH / 2, HEIGHT / 2);
    let frame_of = |red_z: f32, blue_z: f32, red_first: bool| {
        let mut scene = glass::wall();
        scene.lights.push(Light::directional(
            Vec3::new(0.3, -0.4, -1.0),
            Vec3::ONE,
            1.0,
        ));
        let matte = |colour| Material {
            specular: 0.0,
            ..glass::glass(colour, 0.6)
        };
        let red = scene.add_material(matte(Vec3::new(1.0, 0.0, 0.0)));
        let blue = scene.add_material(matte(Vec3::new(0.0, 0.0, 1.0)));
        let panes = [(red, red_z), (blue, blue_z)];
        for k in 0..2 {
            let (material, z) = panes[if red_first { k } else { 1 - k }];
            add_pane(
                &mut scene,
                Vec3::new(0.0, 1.0, z),
                (6.0, 6.0),
                0.0,
                material,
            );
        }
        brute(&gpu, &scene, Msaa::X1)
    };
    let red_front = frame_of(8.0, 4.0, true);
    let c = rgb(&red_front, centre.0, centre.1);
    assert!(c.x > 1.5 * c.z, "red in front should dominate: {c}");
    let blue_front = frame_of(4.0, 8.0, true);
    let c = rgb(&blue_front, centre.0, centre.1);
    assert!(c.z > 1.5 * c.x, "blue in front should dominate: {c}");
    // The order of the instances in the scene does not matter, only depth.
    let reordered = frame_of(8.0, 4.0, false);
    assert_eq!(red_front.hdr.bits, reordered.hdr.bits);
}

#[test]
fn alpha_zero_leaves_the_image_and_alpha_one_hides_what_is_behind() {
    let gpu = gpu();
    let bare = glass::panes(100, 9);
    let mut clear = bare.clone();
    for material in &mut clear.materials[1..] {
        material.base_alpha = 0.0;
    }
    for msaa in Msaa::ALL {
        let options = RenderOptions::default();
        let size = config(WIDTH, HEIGHT, TileSize::Px16, msaa);
        let mut wall_only = bare.clone();
        wall_only.instances.truncate(1);
        let (a, b) = (
            render_at(&gpu, &clear, size, &options),
            render_at(&gpu, &wall_only, size, &options),
        );
        assert_eq!(a.hdr.bits, b.hdr.bits, "alpha 0 at msaa {}", msaa.name());
    }
    // An opaque-alpha pane over two different walls: where it covers, the same pixels.
    let mut grey = glass::wall();
    glass::centre_pane(
        &mut grey,
        8.0,
        3.0,
        glass::glass(Vec3::new(0.4, 0.7, 0.3), 1.0),
    );
    grey.lights
        .push(Light::point(Vec3::new(1.0, 2.0, 12.0), 8.0, Vec3::ONE, 1.0));
    let mut red = grey.clone();
    red.materials[0].base_color = Vec3::new(0.9, 0.1, 0.1);
    let (a, b) = (brute(&gpu, &grey, Msaa::X1), brute(&gpu, &red, Msaa::X1));
    let (x, y) = (WIDTH / 2, HEIGHT / 2);
    for (dx, dy) in [(0, 0), (-10, -10), (10, 10)] {
        let (px, py) = ((x as i32 + dx) as u32, (y as i32 + dy) as u32);
        assert_eq!(
            a.hdr.pixel(px, py),
            b.hdr.pixel(px, py),
            "covered pixel ({px}, {py})"
        );
    }
    assert_ne!(
        a.hdr.pixel(5, 5),
        b.hdr.pixel(5, 5),
        "the walls differ where uncovered"
    );
}

#[test]
fn the_froxel_view_shows_each_panes_list_length() {
    let gpu = gpu();
    let mut scene = glass::panes(400, 2);
    // A pane facing the eye 10 units away, inside one depth slice.
    let distance = 10.0;
    glass::centre_pane(&mut scene, distance, 2.0, glass::glass(Vec3::ONE, 0.5));
    for mode in [ShadingMode::Tiled, ShadingMode::BruteForce] {
        let options = RenderOptions {
            mode,
            debug_view: DebugView::Froxels,
            ..Default::default()
        };
        let mut renderer =
            Renderer::new(&gpu.device, config(WIDTH, HEIGHT, TileSize::Px16, Msaa::X1)).unwrap();
        // The second frame's lists fit.
        draw(&gpu, &mut renderer, &scene, &options).unwrap();
        draw(&gpu, &mut renderer, &scene, &options).unwrap();
        let hdr = renderer.read_hdr(&gpu.device, &gpu.queue).unwrap();
        let (x, y) = (WIDTH / 2, HEIGHT / 2);
        let listed = match mode {
            ShadingMode::Tiled => {
                let lists = renderer
                    .read_cluster_lists(&gpu.device, &gpu.queue)
                    .unwrap()
                    .unwrap();
                let camera = scene.camera;
                let scale = CLUSTER_SLICES as f32 / (camera.far / camera.near).log2();
                let slice = ((distance / camera.near).log2() * scale).floor() as u32;
                let tile = (y / CLUSTER_TILE) * lists.tiles_x + x / CLUSTER_TILE;
                let f = slice * lists.tiles_x * lists.tiles_y + tile;
                lists.list(f as usize).unwrap().len()
            }
            ShadingMode::BruteForce => scene.lights.len(),
        };
        let want = heat_colour(listed as f32 / scene.lights.len() as f32);
        let got = hdr.pixel(x, y);
        for c in 0..3 {
            assert!(
                (got[c] - want[c]).abs() < 2e-3,
                "{}: {listed} lights listed, colour {got:?}, heat {want:?}",
                mode.name()
            );
        }
    }
}

#[test]
fn alpha_blend_modes_match_brute_force_and_their_golden() {
    let gpu = gpu();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/alpha_blend_modes.gltf");
    let scene = gltf_import::load(&path, &ImportOptions::default()).expect("the fixture");
    let modes: Vec<AlphaMode> = scene.materials.iter().map(|m| m.alpha_mode).collect();
    assert_eq!(
        modes,
        [
            AlphaMode::Opaque,
            AlphaMode::Mask(0.25),
            AlphaMode::Mask(0.75),
            AlphaMode::Blend,
            AlphaMode::Blend,
            AlphaMode::Opaque
        ]
    );
    let reference = brute(&gpu, &scene, Msaa::X4);
    let frame = tiled(&gpu, &scene, TileSize::Px16, Culling::Binned, Msaa::X4);
    compare("alpha-blend-modes", &frame, &reference);
    golden::check("alpha_blend_modes", &frame.image);
}

#[test]
fn the_benchmark_glass_covers_its_share_of_the_frame() {
    let gpu = gpu();
    let (width, height) = (320, 180);
    let mut bare = generated::builtin("boxes", 64, 1).unwrap();
    bare.ambient = Vec3::splat(0.05);
    let mut glazed = bare.clone();
    generated::add_glass_panes(&mut glazed, 0.1, width as f32 / height as f32);
    let size = config(width, height, TileSize::Px16, Msaa::X1);
    let options = RenderOptions::default();
    let (a, b) = (
        render_at(&gpu, &bare, size, &options),
        render_at(&gpu, &glazed, size, &options),
    );
    let covered = a
        .hdr
        .bits
        .iter()
        .zip(&b.hdr.bits)
        .filter(|(a, b)| a != b)
        .count();
    let share = covered as f64 / f64::from(width * height);
    println!("the panes change {:.2}% of the pixels", share * 100.0);
    assert!(
        (share - 0.1).abs() < 0.01,
        "the panes cover {:.2}% of the frame",
        share * 100.0
    );
}

/// A pane of `add_pane` as the CPU sees it: its centre, turn about y, size and material.
struct PaneShape {
    at: DVec3,
    turn: f64,
    size: (f64, f64),
    material: usize,
}

impl PaneShape {
    /// Where `ray` from `eye` meets the pane's plane: the distance, the pane's UV (Mesh::plane's:
    /// u along its width, v down its height), its front normal, and how far inside the pane's
    /// edges the hit lies (negative outside).
    fn hit(&self, eye: DVec3, ray: DVec3) -> (f64, [f64; 2], DVec3, f64) {
        let normal = DVec3::new(self.turn.sin(), 0.0, self.turn.cos());
        let t = (self.at - eye).dot(normal) / ray.dot(normal);
        let d = eye + ray * t - self.at;
        // Into the pane's own axes: its width along (cos, 0, -sin), its height along y.
        let across = DVec3::new(self.turn.cos(), 0.0, -self.turn.sin());
        let (x, y) = (d.dot(across), d.y);
        let inside = (0.5 * self.size.0 - x.abs()).min(0.5 * self.size.1 - y.abs());
        let uv = [x / self.size.0 + 0.5, 0.5 - y / self.size.1];
        (t, uv, normal, inside)
    }

    fn add_to(&self, scene: &mut Scene) {
        let size = (self.size.0 as f32, self.size.1 as f32);
        add_pane(
            scene,
            self.at.as_vec3(),
            size,
            self.turn as f32,
            self.material,
        );
    }
}

/// The four sample positions of Vulkan's standard 4x pattern, in the pixel.
const STANDARD_4X: [(f64, f64); 4] = [
    (0.375, 0.125),
    (0.875, 0.375),
    (0.125, 0.625),
    (0.625, 0.875),
];

/// The CPU reference of panes in any pose over the wall: per sample, every pane its ray meets
/// (drawn when it faces the eye or is double-sided, shaded at the pixel centre's ray with its
/// normal turned to the eye, its base colour and alpha times its nearest-filtered texel) is
/// blended premultiplied into a layer, farthest first; the samples' layers are averaged and
/// put over the wall shaded from the read-back G-buffer, as the four-sample pass resolves and
/// composites. The panes are shaded `shift` pixels off the centre. None where a ray passes
/// near a pane's edge or a texel's border.
fn posed_pane_reference(
    frame: &Frame,
    scene: &Scene,
    panes: &[PaneShape],
    msaa: Msaa,
    shift: (f64, f64),
) -> Vec<Option<DVec3>> {
    let inputs = reference_inputs(frame, scene);
    let behind = reference::shade_gbuffer(&frame.gbuffer, &inputs);
    let eye = scene.camera.eye.as_dvec3();
    let ray = |x: f64, y: f64| {
        let along = unproject(&scene.camera, x as f32, y as f32, 1.0).as_dvec3();
        (along - eye).normalize()
    };
    let samples: &[(f64, f64)] = match msaa {
        Msaa::X1 => &[(0.5, 0.5)],
        Msaa::X4 => &STANDARD_4X,
    };
    (0..WIDTH * HEIGHT)
        .map(|i| {
            let (x, y) = (f64::from(i % WIDTH), f64::from(i / WIDTH));
            let centre = ray(x + 0.5 + shift.0, y + 0.5 + shift.1);
            let mut layer = DVec3::ZERO;
            let mut coverage = 0.0;
            for &(sx, sy) in samples {
                let through = ray(x + sx, y + sy);
                let mut hits = Vec::new();
                for pane in panes {
                    let (t, _, normal, inside) = pane.hit(eye, through);
                    // A ray within a hundredth of a unit (an eighth of a pixel here) of an
                    // edge: which side the rasteriser puts it on is its own rule.
                    if inside.abs() < 0.01 {
                        return None;
                    }
                    if t > 0.0 && inside > 0.0 {
                        hits.push((pane, t, normal));
                    }
                }
                hits.sort_by(|a, b| b.1.total_cmp(&a.1));
                let (mut colour, mut alpha) = (DVec3::ZERO, 0.0);
                for (pane, _, normal) in hits {
                    let m = &scene.materials[pane.material];
                    let facing = normal.dot(eye - pane.at) > 0.0;
                    if !facing && !m.double_sided {
                        continue;
                    }
                    let (t, uv, _, centre_inside) = pane.hit(eye, centre);
                    let mut albedo = m.base_color.as_dvec3();
                    let mut a = f64::from(m.base_alpha);
                    if let Some(map) = &m.base_color_texture {
                        let image = &scene.textures[map.texture];
                        let texel = uv.map(|c| c * f64::from(image.width));
                        // An edge pixel whose centre is off the pane samples its texture
                        // where the device puts the centroid.
                        if centre_inside < 0.0 || texel.iter().any(|c| (c - c.round()).abs() < 1e-3)
                        {
                            return None;
                        }
                        let [tx, ty] = texel.map(|c| c.floor() as u32);
                        let k = ((ty * image.width + tx) * 4) as usize;
                        let unorm = |c: usize| f64::from(image.rgba8[k + c]) / 255.0;
                        let rgb = DVec3::new(unorm(0), unorm(1), unorm(2));
                        albedo *= rgb;
                        a *= f64::from(image.rgba8[k + 3]) / 255.0;
                    }
                    let surface = Surface {
                        position: eye + centre * t,
                        normal: if facing { normal } else { -normal },
                        albedo,
                        shininess: m.shininess.into(),
                        specular: m.specular.into(),
                        occlusion: 1.0,
                        emissive: DVec3::ZERO,
                    };
                    colour = reference::shade(&surface, &inputs) * a + colour * (1.0 - a);
                    alpha = a + alpha * (1.0 - a);
                }
                layer += colour / samples.len() as f64;
                coverage += alpha / samples.len() as f64;
            }
            Some(layer + behind[i as usize] * (1.0 - coverage))
        })
        .collect()
}

/// Panes with edges in view, turned, seen from behind, and of textured alpha, against the CPU
/// compositing reference (`posed_pane_reference`): at one sample under point and spot lights
/// near the panes (a fragment is shaded at the pixel centre), and at four, with the panes'
/// edges crossing pixels, under directional lights (a fragment is shaded at its centroid,
/// which the device picks among its covered samples: a directional light's shading barely
/// changes across a pixel). A single-sided pane seen from behind is not drawn.
#[test]
fn posed_panes_match_the_cpu_compositing_reference() {
    let gpu = gpu();
    let mut scene = glass::wall();
    // Four texels of different colour and alpha, read nearest.
    scene.textures.push(tilelight::scene::TextureImage {
        name: "alpha quads".into(),
        width: 2,
        height: 2,
        rgba8: vec![
            250, 240, 230, 255, 40, 200, 90, 160, 200, 60, 40, 70, 120, 120, 250, 10,
        ],
        // Linear, so the check is of the blend and not of the device's sRGB decode (which
        // `tests/textures.rs` bounds).
        srgb: false,
    });
    let nearest = tilelight::scene::SamplerDesc {
        mag_linear: false,
        min_linear: false,
        mip_filter: tilelight::scene::MipFilter::None,
        ..Default::default()
    };
    let textured = scene.add_material(Material {
        base_color_texture: Some(tilelight::scene::MaterialTexture {
            texture: 0,
            sampler: nearest,
            texcoord: 0,
            transform: Default::default(),
        }),
        ..glass::glass(Vec3::new(1.0, 0.9, 0.8), 0.9)
    });
    let two_sided = scene.add_material(Material {
        double_sided: true,
        ..glass::glass(Vec3::new(0.3, 0.6, 0.9), 0.45)
    });
    let one_sided = scene.add_material(glass::glass(Vec3::new(0.9, 0.2, 0.2), 0.6));
    let panes = [
        PaneShape {
            at: DVec3::new(-1.7, 1.3, 4.0),
            turn: 0.35,
            size: (3.1, 2.6),
            material: textured,
        },
        PaneShape {
            at: DVec3::new(1.4, 0.6, 7.0),
            turn: std::f64::consts::PI + 0.5,
            size: (2.2, 3.0),
            material: two_sided,
        },
        PaneShape {
            at: DVec3::new(0.2, 2.9, 10.0),
            turn: std::f64::consts::PI,
            size: (1.5, 1.0),
            material: one_sided,
        },
    ];
    for pane in &panes {
        pane.add_to(&mut scene);
    }
    let near = [
        Light::point(
            Vec3::new(-1.0, 2.0, 6.0),
            7.0,
            Vec3::new(1.0, 0.8, 0.6),
            1.5,
        ),
        Light::point(Vec3::new(2.5, 0.0, 9.0), 6.0, Vec3::new(0.6, 0.8, 1.0), 1.2),
        Light::spot(
            Vec3::new(-1.5, 3.5, 8.0),
            Vec3::new(0.0, -0.5, -1.0),
            12.0,
            0.2,
            0.45,
            Vec3::new(1.0, 1.0, 0.7),
            2.0,
        ),
        Light::spot(
            Vec3::new(2.0, 1.0, 12.0),
            Vec3::new(-0.1, 0.0, -1.0),
            14.0,
            0.1,
            0.3,
            Vec3::new(0.7, 1.0, 0.8),
            1.6,
        ),
    ];
    let directional = [
        Light::directional(Vec3::new(0.3, -0.4, -1.0), Vec3::new(1.0, 0.9, 0.8), 0.8),
        Light::directional(Vec3::new(-0.5, 0.2, -1.0), Vec3::new(0.3, 0.4, 1.0), 0.4),
    ];
    for (lights, msaa) in [(&near[..], Msaa::X1), (&directional[..], Msaa::X4)] {
        scene.lights = lights.to_vec();
        let frame = render_at(
            &gpu,
            &scene,
            config(WIDTH, HEIGHT, TileSize::Px16, msaa),
            &RenderOptions::default(),
        );
        // The rasteriser snaps vertices to 1/16 of a pixel (Vulkan's least sub-pixel
        // precision), which moves the point a fragment is shaded at by as much: the frame must
        // lie within the references shaded that far off the centre each way, less roundings.
        let snap = 1.0 / 16.0;
        let references: Vec<_> = [
            (0.0, 0.0),
            (snap, 0.0),
            (-snap, 0.0),
            (0.0, snap),
            (0.0, -snap),
        ]
        .map(|shift| posed_pane_reference(&frame, &scene, &panes, msaa, shift))
        .into();
        let (mut checked, mut worst) = (0, (0.0f64, 0u32));
        for i in 0..(WIDTH * HEIGHT) as usize {
            let Some(wanted) = references.iter().map(|r| r[i]).collect::<Option<Vec<_>>>() else {
                continue;
            };
            let lo = wanted.iter().fold(DVec3::INFINITY, |a, b| a.min(*b));
            let hi = wanted.iter().fold(DVec3::NEG_INFINITY, |a, b| a.max(*b));
            let [r, g, b, _] = frame.hdr.pixel(i as u32 % WIDTH, i as u32 / WIDTH);
            let got = DVec3::new(r.into(), g.into(), b.into());
            let outside = (lo - got).max(got - hi).max(DVec3::ZERO);
            let error = (outside / wanted[0].abs().max(DVec3::splat(0.05))).max_element();
            if error > worst.0 {
                worst = (error, i as u32);
            }
            checked += 1;
        }
        let what = format!("{} lights, msaa {}", lights.len(), msaa.name());
        let (x, y) = (worst.1 % WIDTH, worst.1 / WIDTH);
        println!(
            "{what}: {checked} pixels, worst relative error {:.2e} at ({x}, {y})",
            worst.0
        );
        assert!(
            checked > (WIDTH * HEIGHT * 9 / 10) as usize,
            "{what}: only {checked} pixels checked"
        );
        // Outside that range, as for the square panes: half-float roundings of the wall, each
        // blend and, at four samples, the layer; four samples add the centroid's shift.
        let bound = match msaa {
            Msaa::X1 => 3e-3,
            Msaa::X4 => 5e-3,
        };
        assert!(
            worst.0 < bound,
            "{what}: the panes differ from the CPU reference by {:.2e} at ({x}, {y})",
            worst.0
        );
    }
}
