//! Four samples a pixel: the lighting pass's edge pixels are exactly those whose samples see
//! different surfaces, on a hand-built scene whose surfaces a CPU ray caster knows.

mod common;

use std::f32::consts::FRAC_PI_2;

use common::{config, gpu, linear_to_srgb, render_at, save_for_review, srgb_to_linear};
use glam::{DVec3, Mat4, Quat, Vec3};
use tilelight::render::{Brdf, Culling, DebugView, Msaa, RenderOptions, ShadingMode, TileSize};
use tilelight::scene::{Material, Mesh};
use tilelight::{Camera, Light, Scene};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 180;

/// A box in front of a far wall, a crease (two panels meeting at 80 degrees) and a floor seen
/// at a grazing angle towards the horizon.
fn edge_scene() -> Scene {
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.0, 1.2, 12.0),
        Vec3::new(0.0, 1.0, 0.0),
    ));
    let plane = scene.add_mesh(Mesh::plane(1.0));
    let cube = scene.add_mesh(Mesh::cuboid(Vec3::ONE));
    let mut grey = Material::new(Vec3::splat(0.7), 32.0, 0.5);
    grey.double_sided = true;
    let grey = scene.add_material(grey);
    // Facing +z: the plane turned up from the floor.
    let upright = Quat::from_rotation_x(FRAC_PI_2);
    let wall = Mat4::from_scale_rotation_translation(
        Vec3::splat(60.0),
        upright,
        Vec3::new(0.0, 0.0, -30.0),
    );
    let floor = Mat4::from_scale(Vec3::splat(120.0));
    let block = Mat4::from_scale_rotation_translation(
        Vec3::new(2.0, 2.0, 2.0),
        Quat::from_rotation_y(0.5),
        Vec3::new(-3.0, 1.5, 0.0),
    );
    scene.add_instance(plane, grey, floor);
    scene.add_instance(plane, grey, wall);
    scene.add_instance(cube, grey, block);
    // The crease: two 2x2 panels on a vertical ridge at (3.5, 1.5, -1), each turned 40
    // degrees from facing the camera, so the ridge is a valley seen from the front.
    let ridge = Vec3::new(3.5, 1.5, -1.0);
    for side in [1.0f32, -1.0] {
        let yaw = Quat::from_rotation_y(side * 40f32.to_radians());
        let half_width = yaw * Vec3::new(side, 0.0, 0.0);
        scene.add_instance(
            plane,
            grey,
            Mat4::from_scale_rotation_translation(
                Vec3::splat(2.0),
                yaw * upright,
                ridge - half_width,
            ),
        );
    }
    scene.lights = vec![Light::directional(
        Vec3::new(-0.3, -1.0, -0.5),
        Vec3::ONE,
        1.0,
    )];
    scene
}

/// A surface: the instance and its face's normal (the two triangles of a face are one).
type SurfaceId = (usize, [i64; 3]);

/// Every triangle of the scene in world space, with the surface it belongs to.
fn triangles(scene: &Scene) -> Vec<([DVec3; 3], SurfaceId)> {
    let mut out = Vec::new();
    for (n, instance) in scene.instances.iter().enumerate() {
        let mesh = &scene.meshes[instance.mesh];
        let m = instance.transform.as_dmat4();
        for t in mesh.indices.chunks_exact(3) {
            let v = [t[0], t[1], t[2]]
                .map(|i| m.transform_point3(mesh.positions[i as usize].as_dvec3()));
            let normal = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
            let key = (normal * 1000.0).round().to_array().map(|c| c.abs() as i64);
            out.push((v, (n, key)));
        }
    }
    out
}

/// Where a ray meets the scene first: its distance along the (unit) ray, the surface, and the
/// face's normal turned to the ray's origin.
struct Hit {
    t: f64,
    surface: SurfaceId,
    normal: DVec3,
}

/// The first surface the ray from `origin` along `dir` meets (Möller–Trumbore), if any.
fn cast(tris: &[([DVec3; 3], SurfaceId)], origin: DVec3, dir: DVec3) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for (v, id) in tris {
        let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
        let p = dir.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            continue;
        }
        let s = origin - v[0];
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let w = dir.dot(q) / det;
        let t = e2.dot(q) / det;
        if u < 0.0 || w < 0.0 || u + w > 1.0 || t <= 0.0 {
            continue;
        }
        if best.as_ref().is_none_or(|b| t < b.t) {
            let normal = e1.cross(e2).normalize();
            let normal = if normal.dot(dir) > 0.0 {
                -normal
            } else {
                normal
            };
            best = Some(Hit {
                t,
                surface: *id,
                normal,
            });
        }
    }
    best
}

/// The unit ray from the eye through point (`px`, `py`) of the frame, in pixels.
fn ray_through(camera: &Camera, (width, height): (u32, u32), px: f64, py: f64) -> DVec3 {
    let inverse = (camera.projection(width as f32 / height as f32) * camera.view())
        .as_dmat4()
        .inverse();
    let ndc = DVec3::new(
        2.0 * px / f64::from(width) - 1.0,
        1.0 - 2.0 * py / f64::from(height),
        0.5,
    );
    let eye = camera.eye.as_dvec3();
    (inverse.project_point3(ndc) - eye).normalize()
}

#[test]
fn edge_pixels_are_exactly_those_whose_samples_see_different_surfaces() {
    let gpu = gpu();
    let scene = edge_scene();
    let frame = render_at(
        &gpu,
        &scene,
        config(WIDTH, HEIGHT, TileSize::Px16, Msaa::X4),
        &RenderOptions::default(),
    );
    let camera = scene.camera;
    let tris = triangles(&scene);
    let eye = camera.eye.as_dvec3();
    // The surfaces under a pixel's samples, each shifted by (dx, dy) pixels.
    let seen = |x: u32, y: u32, shift: (f64, f64)| -> Vec<Option<SurfaceId>> {
        Msaa::X4
            .sample_offsets()
            .iter()
            .map(|&[ox, oy]| {
                let px = f64::from(x) + f64::from(ox) + shift.0;
                let py = f64::from(y) + f64::from(oy) + shift.1;
                cast(&tris, eye, ray_through(&camera, (WIDTH, HEIGHT), px, py))
                    .map(|hit| hit.surface)
            })
            .collect()
    };
    let differ = |s: &[Option<SurfaceId>]| s.iter().any(|id| *id != s[0]);
    let (mut expected, mut ambiguous, mut mismatched) = (0, 0, Vec::new());
    let mut found = 0;
    let mut picture = image::RgbaImage::new(WIDTH, HEIGHT);
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let gpu_edge = frame.hdr.pixel(x, y)[3] == 4.0;
            found += usize::from(gpu_edge);
            let want = differ(&seen(x, y, (0.0, 0.0)));
            // A sample within 1/64 pixel of a silhouette may fall either way under the
            // rasteriser's fixed-point snapping: such pixels are not held to either answer.
            let unsure = [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)]
                .iter()
                .any(|&(dx, dy)| differ(&seen(x, y, (dx / 64.0, dy / 64.0))) != want);
            expected += usize::from(want);
            ambiguous += usize::from(unsure);
            if !unsure && gpu_edge != want {
                mismatched.push((x, y, gpu_edge));
            }
            let shade = [
                if gpu_edge { 255 } else { 40 },
                if want { 255 } else { 40 },
                40,
                255,
            ];
            picture.put_pixel(x, y, image::Rgba(shade));
        }
    }
    let share = found as f64 / f64::from(WIDTH * HEIGHT);
    println!(
        "{found} edge pixels ({:.2}% of the frame), {expected} expected, {ambiguous} within \
         1/64 pixel of a silhouette, {} mismatched",
        share * 100.0,
        mismatched.len()
    );
    assert!(expected > 400, "the scene shows too few edges: {expected}");
    // The edges view shows exactly these pixels, in orange.
    let view = RenderOptions {
        debug_view: DebugView::Edges,
        ..Default::default()
    };
    let shown = render_at(
        &gpu,
        &scene,
        config(WIDTH, HEIGHT, TileSize::Px16, Msaa::X4),
        &view,
    );
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let orange = shown.image.get_pixel(x, y).0[..3] == [255, 179, 0];
            assert_eq!(
                orange,
                frame.hdr.pixel(x, y)[3] == 4.0,
                "the edges view at ({x}, {y}): {:?}",
                shown.image.get_pixel(x, y)
            );
        }
    }
    assert!(
        mismatched.is_empty(),
        "{} pixels classified wrongly (x, y, GPU says edge), first {:?}; map (red GPU, green \
         CPU): {}",
        mismatched.len(),
        &mismatched[..mismatched.len().min(8)],
        save_for_review("msaa-edges", &picture).display()
    );
}

/// The G-buffer against rays cast on the CPU through each sample's point of the pixel (not the
/// readback shader's rebuild): the world position rebuilt from depth, the normal, and the
/// surface depth (the view depth of the hit face's plane at the pixel centre), at one sample and
/// four. Samples within 1/16 pixel of a silhouette are left out, and each bound holds the
/// footprint of a 1/16-pixel shift on the surface: a conformant Vulkan rasteriser snaps vertices
/// to at least 1/16 pixel (subPixelPrecisionBits >= 4). The rebuilt position also carries the
/// depth buffer's rounding, 4 steps of 2^-24 near depth 1, mapped to view depth by the
/// projection's slope z^2 (far - near) / (far near); the normal the half float's, under 1e-3.
#[test]
fn the_gbuffer_holds_what_rays_cast_on_the_cpu_meet() {
    let gpu = gpu();
    let scene = edge_scene();
    let camera = scene.camera;
    let tris = triangles(&scene);
    let eye = camera.eye.as_dvec3();
    let forward = (camera.target - camera.eye).normalize().as_dvec3();
    let (near, far) = (f64::from(camera.near), f64::from(camera.far));
    let size = (WIDTH, HEIGHT);
    for msaa in Msaa::ALL {
        let frame = render_at(
            &gpu,
            &scene,
            config(WIDTH, HEIGHT, TileSize::Px16, msaa),
            &RenderOptions::default(),
        );
        let g = &frame.gbuffer;
        let pixels = (WIDTH * HEIGHT) as usize;
        let (mut checked, mut worst) = (0usize, [0.0f64; 3]);
        for (s, &[ox, oy]) in msaa.sample_offsets().iter().enumerate() {
            for y in 0..HEIGHT {
                for x in 0..WIDTH {
                    let (px, py) = (f64::from(x) + f64::from(ox), f64::from(y) + f64::from(oy));
                    let hit_at = |dx: f64, dy: f64| {
                        let dir = ray_through(&camera, size, px + dx, py + dy);
                        cast(&tris, eye, dir).map(|hit| (eye + dir * hit.t, hit))
                    };
                    let here = hit_at(0.0, 0.0);
                    let shifts = [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)]
                        .map(|(dx, dy)| hit_at(dx / 16.0, dy / 16.0));
                    let surface = |h: &Option<(DVec3, Hit)>| h.as_ref().map(|(_, hit)| hit.surface);
                    if shifts.iter().any(|h| surface(h) != surface(&here)) {
                        continue;
                    }
                    let record = s * pixels + (y * WIDTH + x) as usize;
                    let got = g.position[record];
                    let Some((point, hit)) = here else {
                        assert!(
                            got[3] == 0.0,
                            "sample {s} of ({x}, {y}) sees nothing on the CPU, {got:?} on the GPU"
                        );
                        continue;
                    };
                    assert!(
                        got[3] > 0.0,
                        "sample {s} of ({x}, {y}): background on the GPU, {point} on the CPU"
                    );
                    let footprint = shifts
                        .iter()
                        .flatten()
                        .map(|(p, _)| p.distance(point))
                        .fold(0.0, f64::max);
                    // Position: the depth buffer's rounding as a distance along the ray.
                    let z = (point - eye).dot(forward);
                    let along = (point - eye).length() / z;
                    let rounding =
                        4.0 * 2f64.powi(-24) * z * z * (far - near) / (far * near) * along;
                    let rebuilt = DVec3::new(got[0].into(), got[1].into(), got[2].into());
                    let position_error =
                        rebuilt.distance(point) / (footprint + rounding + 1e-6 * z);
                    // Surface depth: the hit face's plane at the centre ray.
                    let centre = ray_through(&camera, size, f64::from(x) + 0.5, f64::from(y) + 0.5);
                    let t_centre = hit.normal.dot(point - eye) / hit.normal.dot(centre);
                    let centre_depth = t_centre * centre.dot(forward);
                    let depth_error = (f64::from(g.surface_depth[record]) - centre_depth).abs()
                        / (footprint + 1e-6 * centre_depth);
                    let n = g.normal[record];
                    let normal_error = DVec3::new(n[0].into(), n[1].into(), n[2].into())
                        .distance(hit.normal)
                        / 1e-3;
                    for (w, e) in worst
                        .iter_mut()
                        .zip([position_error, depth_error, normal_error])
                    {
                        *w = w.max(e);
                    }
                    assert!(
                        position_error <= 1.0 && depth_error <= 1.0 && normal_error <= 1.0,
                        "msaa {}, sample {s} of ({x}, {y}): position {rebuilt} against {point} \
                         ({position_error:.2} of its bound), surface depth {} against \
                         {centre_depth} ({depth_error:.2}), normal {n:?} against {} \
                         ({normal_error:.2})",
                        msaa.name(),
                        g.surface_depth[record],
                        hit.normal
                    );
                    checked += 1;
                }
            }
        }
        println!(
            "msaa {}: {checked} samples; worst share of the bound: position {:.3}, surface depth \
             {:.3}, normal {:.3}",
            msaa.name(),
            worst[0],
            worst[1],
            worst[2]
        );
        assert!(checked > (WIDTH * HEIGHT) as usize * msaa.samples() as usize * 9 / 10);
    }
}

/// The edge scene with lighting that changes fast across the floor, the wall and the box (small
/// point lights close to them, a narrow spot and a shadow-casting point light), where a shading
/// point off the pixel centre shows.
fn lit_edge_scene() -> Scene {
    let mut scene = edge_scene();
    for (i, x) in [-6.0f32, -3.0, 0.0, 3.0, 6.0].into_iter().enumerate() {
        let colour = Vec3::new(1.0, 0.4 + 0.1 * i as f32, 0.2);
        scene
            .lights
            .push(Light::point(Vec3::new(x, 0.15, 2.0), 1.5, colour, 3.0));
        scene.lights.push(Light::point(
            Vec3::new(x, 1.5 + 0.3 * i as f32, -29.7),
            2.0,
            Vec3::new(colour.z, colour.y, colour.x),
            3.0,
        ));
    }
    scene.lights.push(Light::spot(
        Vec3::new(0.0, 5.0, 4.0),
        Vec3::new(0.0, -1.0, -0.2),
        12.0,
        4f32.to_radians(),
        6f32.to_radians(),
        Vec3::ONE,
        4.0,
    ));
    let mut caster = Light::point(
        Vec3::new(-1.0, 4.0, 2.5),
        14.0,
        Vec3::new(0.6, 0.7, 1.0),
        2.0,
    );
    caster.casts_shadow = true;
    scene.lights.push(caster);
    scene
}

/// A pixel whose samples hold one surface is shaded at its centre, as at one sample. Wherever
/// the four-sample G-buffer keeps what the one-sample G-buffer holds at a pixel (the same
/// triangle drawn at its centre: surface depth, normal and material equal bit for bit), its
/// lighting is equal bit for bit, in brute force, tiled and clustered. Elsewhere the two
/// rasterisations interpolate the surface depth a few f32 steps apart (lavapipe's multisampled
/// path sets up its planes differently), or draw another triangle of the plane at the centre:
/// the colours are held within two steps of the half-float HDR image (2e-3 relative, as each
/// image rounds on its own; 1e-4 absolute below 0.05), far more than such steps move a light's
/// term. (Shaded at a sample, 0.39 pixel from the
/// centre, these pixels differed by up to 10 8-bit steps where the light changes fast.)
#[test]
fn simple_pixels_at_four_samples_are_shaded_as_at_one() {
    let gpu = gpu();
    let scene = lit_edge_scene();
    // The variants that read the G-buffer each their own way (tiled_vs_brute holds the other
    // culling variants to brute force at four samples).
    for (mode, culling) in [
        (ShadingMode::BruteForce, Culling::Binned),
        (ShadingMode::Tiled, Culling::Binned),
        (ShadingMode::Tiled, Culling::Clustered),
    ] {
        let options = RenderOptions {
            mode,
            culling,
            ..Default::default()
        };
        let at = |msaa| {
            render_at(
                &gpu,
                &scene,
                config(WIDTH, HEIGHT, TileSize::Px16, msaa),
                &options,
            )
        };
        let (one, four) = (at(Msaa::X1), at(Msaa::X4));
        let (a, b) = (&one.gbuffer, &four.gbuffer);
        let (mut same, mut near, mut lit) = (0usize, 0usize, 0usize);
        let (mut worst, mut depth_apart) = (0.0f64, 0.0f64);
        for p in 0..(WIDTH * HEIGHT) as usize {
            let (x, y) = (p as u32 % WIDTH, p as u32 / WIDTH);
            if four.hdr.pixel(x, y)[3] != 1.0 || b.surface_depth[p] <= 0.0 {
                continue;
            }
            let material = a.normal[p].map(f32::to_bits) == b.normal[p].map(f32::to_bits)
                && a.albedo[p].map(f32::to_bits) == b.albedo[p].map(f32::to_bits);
            let (d1, d4) = (a.surface_depth[p], b.surface_depth[p]);
            lit += usize::from(one.hdr.pixel(x, y)[0] > 0.05);
            if material && d1.to_bits() == d4.to_bits() {
                same += 1;
                assert_eq!(
                    four.hdr.bits[p][..3],
                    one.hdr.bits[p][..3],
                    "{mode:?} {culling:?}: pixel ({x}, {y}) at four samples differs from one sample"
                );
                continue;
            }
            near += 1;
            depth_apart = depth_apart.max(f64::from((d1 - d4).abs() / d1));
            let (c1, c4) = (one.hdr.pixel(x, y), four.hdr.pixel(x, y));
            for (u, v) in c1[..3].iter().zip(&c4[..3]) {
                let (u, v) = (f64::from(*u), f64::from(*v));
                worst = worst.max((u - v).abs() / (2e-3 * u.abs()).max(1e-4));
            }
        }
        println!(
            "{mode:?} {culling:?}: simple pixels holding the one-sample frame's G-buffer \
             values: {same}, all equal bit for bit; others: {near}, surface depths up to \
             {depth_apart:.1e} apart, worst {worst:.3} of the bound; {lit} lit"
        );
        assert!(
            worst <= 1.0,
            "{mode:?} {culling:?}: {worst:.3} times the bound"
        );
        assert!(
            same > 10_000 && near > 1000 && lit > 20_000,
            "{same} and {near} pixels compared, {lit} lit"
        );
    }
}

/// Thin geometry: bars and fins at several angles in front of a lit wall, the edges that
/// alias worst.
fn thin_bars() -> Scene {
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.0, 2.0, 9.0),
        Vec3::new(0.0, 2.0, 0.0),
    ));
    let plane = scene.add_mesh(Mesh::plane(1.0));
    let cube = scene.add_mesh(Mesh::cuboid(Vec3::ONE));
    let wall = scene.add_material(Material::new(Vec3::new(0.8, 0.75, 0.7), 16.0, 0.2));
    let bar = scene.add_material(Material::new(Vec3::new(0.1, 0.2, 0.5), 64.0, 0.9));
    scene.add_instance(
        plane,
        wall,
        Mat4::from_scale_rotation_translation(
            Vec3::splat(30.0),
            Quat::from_rotation_x(FRAC_PI_2),
            Vec3::new(0.0, 0.0, -2.0),
        ),
    );
    for i in 0..14 {
        let angle = i as f32 * 0.23 - 1.4;
        scene.add_instance(
            cube,
            bar,
            Mat4::from_scale_rotation_translation(
                Vec3::new(0.04 + 0.01 * (i % 3) as f32, 5.0, 0.3),
                Quat::from_rotation_z(angle) * Quat::from_rotation_y(0.3 * i as f32),
                Vec3::new(i as f32 * 0.55 - 3.6, 2.0, (i % 4) as f32 * 0.4),
            ),
        );
    }
    scene.ambient = Vec3::splat(0.05);
    scene.lights = vec![
        Light::directional(Vec3::new(-0.2, -0.5, -1.0), Vec3::ONE, 0.8),
        Light::point(Vec3::new(1.0, 3.0, 2.0), 8.0, Vec3::new(1.0, 0.8, 0.5), 3.0),
    ];
    scene
}

/// The mean error, in 8-bit steps, of `image` against a render of the same view at `scale`
/// times its width and height boxed down in linear light, over the geometric edges only:
/// pixels whose block of the big render holds more than one surface (normals apart by more
/// than about 2.5 degrees, or geometry beside background). Texture detail inside a face is the
/// mip chain's job, not anti-aliasing's.
fn edge_error(image: &image::RgbaImage, big: &common::Frame, scale: u32) -> (f64, usize) {
    let (w, h) = image.dimensions();
    let big_w = w * scale;
    let (mut sum, mut count) = (0.0, 0);
    for y in 0..h {
        for x in 0..w {
            let texels: Vec<usize> = (0..scale * scale)
                .map(|k| ((y * scale + k / scale) * big_w + x * scale + k % scale) as usize)
                .collect();
            let first = texels[0];
            let g = &big.gbuffer;
            let surface = |i: usize| (g.position[i][3] > 0.0, g.normal[i]);
            let (valid, n) = surface(first);
            let edge = texels.iter().any(|&i| {
                let (v, m) = surface(i);
                v != valid || (v && n[0] * m[0] + n[1] * m[1] + n[2] * m[2] < 0.999)
            });
            if !edge {
                continue;
            }
            for c in 0..3 {
                let mean = texels
                    .iter()
                    .map(|&i| srgb_to_linear(big.image.as_raw()[i * 4 + c]))
                    .sum::<f64>()
                    / texels.len() as f64;
                let got = f64::from(image.get_pixel(x, y).0[c]);
                sum += (got - linear_to_srgb(mean)).abs();
            }
            count += 1;
        }
    }
    (sum / (3 * count.max(1)) as f64, count)
}

#[test]
fn four_samples_halve_the_edge_error_against_a_supersampled_reference() {
    let gpu = gpu();
    let colonnade = tilelight::scene::gltf_import::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/colonnade.gltf"),
        &Default::default(),
    )
    .expect("the bundled colonnade");
    let (w, h, scale) = (200, 112, 4);
    for (name, scene, brdf) in [
        ("colonnade", colonnade, Brdf::Pbr),
        ("thin bars", thin_bars(), Brdf::Phong),
    ] {
        let options = RenderOptions {
            brdf,
            ..Default::default()
        };
        let at = |w, h, msaa| render_at(&gpu, &scene, config(w, h, TileSize::Px16, msaa), &options);
        let big = at(w * scale, h * scale, Msaa::X1);
        let (one, edges) = edge_error(&at(w, h, Msaa::X1).image, &big, scale);
        let (four, _) = edge_error(&at(w, h, Msaa::X4).image, &big, scale);
        println!(
            "{name}: edge error against 16x supersampled, {edges} edge pixels: {one:.2} steps at \
             1 sample, {four:.2} at 4, ratio {:.2}",
            four / one
        );
        assert!(edges > 300, "{name}: too few edge pixels ({edges})");
        assert!(
            four <= 0.5 * one,
            "{name}: 4 samples leave {four:.2} steps of edge error, 1 sample {one:.2}"
        );
    }
}

/// At four samples a 1280x720 G-buffer read back is larger than one storage binding of
/// lavapipe (128 MiB): it comes back in bands of rows, each sample in its place.
#[test]
fn a_gbuffer_larger_than_one_binding_reads_back_whole() {
    let gpu = gpu();
    let (width, height) = (1280, 720);
    let mut scene = Scene::new(Camera::look_at(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO));
    let plane = scene.add_mesh(Mesh::plane(1.0));
    let grey = scene.add_material(Material::new(Vec3::splat(0.5), 8.0, 0.0));
    let wall = Mat4::from_scale_rotation_translation(
        Vec3::splat(100.0),
        Quat::from_rotation_x(FRAC_PI_2),
        Vec3::ZERO,
    );
    scene.add_instance(plane, grey, wall);
    let frame = render_at(
        &gpu,
        &scene,
        config(width, height, TileSize::Px16, Msaa::X4),
        &RenderOptions::default(),
    );
    let g = &frame.gbuffer;
    // Five vec4s a sample (gbuffer_readback.wgsl).
    let bytes = g.position.len() as u64 * 80;
    assert!(
        bytes > gpu.device.limits().max_storage_buffer_binding_size,
        "{bytes} bytes fit one binding"
    );
    let pixels = (width * height) as usize;
    for s in 0..4 {
        let mut last_y = f32::INFINITY;
        for y in 0..height as usize {
            let p = g.position[s * pixels + y * width as usize + width as usize / 2];
            assert!(p[3] > 0.0 && p[2].abs() < 1e-3, "sample {s} row {y}: {p:?}");
            // Rows run down the wall: world y falls row by row, across every band.
            assert!(
                p[1] < last_y,
                "sample {s} row {y}: y {} after {last_y}",
                p[1]
            );
            last_y = p[1];
        }
    }
}
