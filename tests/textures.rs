//! Textures are mipmapped at upload and sampled trilinearly: the GPU's mip chain matches a CPU
//! average in linear space, and a checker floor at a grazing angle matches a supersampled
//! reference far better than without mipmaps.

mod common;

use common::golden::compare;
use common::{gpu, linear_to_srgb, render, srgb_to_linear};
use glam::{DVec2, Mat4, Vec2, Vec3};
use tilelight::gpu::GpuContext;
use tilelight::render::mipmaps::level_count;
use tilelight::render::readback::read_texture_level;
use tilelight::render::{Brdf, Msaa, RenderOptions, RendererConfig, TileSize, OFFSCREEN_FORMAT};
use tilelight::scene::{
    Material, MaterialTexture, Mesh, MipFilter, SamplerDesc, TextureImage, UvTransform,
    MIN_ROUGHNESS,
};
use tilelight::{Camera, GpuScene, Renderer, Scene};

/// The next level of an RGBA8 sRGB image: each texel the linear-space mean of the 2x2 above.
fn cpu_level(width: u32, height: u32, rgba: &[u8]) -> Vec<f64> {
    let (w, h) = ((width / 2).max(1), (height / 2).max(1));
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            for c in 0..4 {
                let mut sum = 0.0;
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (sx, sy) = ((2 * x + dx).min(width - 1), (2 * y + dy).min(height - 1));
                    let v = rgba[((sy * width + sx) * 4 + c) as usize];
                    sum += if c == 3 {
                        f64::from(v) / 255.0
                    } else {
                        srgb_to_linear(v)
                    };
                }
                let mean = sum / 4.0;
                out.push(if c == 3 {
                    mean * 255.0
                } else {
                    linear_to_srgb(mean)
                });
            }
        }
    }
    out
}

fn textured_scene(image: TextureImage, sampler: SamplerDesc) -> Scene {
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.0, 0.6, 6.0),
        Vec3::new(0.0, 0.0, -20.0),
    ));
    scene.ambient = Vec3::ONE;
    scene.textures.push(image);
    let mut floor = Mesh::plane(120.0);
    // 40 repeats of the checker across the floor.
    for uv in &mut floor.uvs {
        *uv *= 40.0;
    }
    let floor = scene.add_mesh(floor);
    let material = scene.add_material(Material {
        base_color: Vec3::ONE,
        base_color_texture: Some(MaterialTexture {
            texture: 0,
            sampler,
            texcoord: 0,
            transform: Default::default(),
        }),
        specular: 0.0,
        ..Default::default()
    });
    scene.add_instance(floor, material, Mat4::IDENTITY);
    scene
}

/// The scene on the GPU, its textures with their mip chains made.
fn upload(gpu: &GpuContext, scene: &Scene) -> GpuScene {
    let config = RendererConfig {
        width: 8,
        height: 8,
        output_format: OFFSCREEN_FORMAT,
        tile_size: TileSize::Px16,
        msaa: Msaa::X1,
    };
    let renderer = Renderer::new(&gpu.device, config).unwrap();
    renderer
        .upload_scene(&gpu.device, &gpu.queue, scene)
        .unwrap()
}

fn checker(size: u32, square: u32) -> TextureImage {
    let mut rgba8 = Vec::new();
    for y in 0..size {
        for x in 0..size {
            let v = if (x / square + y / square) % 2 == 0 {
                235
            } else {
                20
            };
            rgba8.extend([v, v, v, 255]);
        }
    }
    TextureImage {
        name: "checker".into(),
        width: size,
        height: size,
        rgba8,
        srgb: true,
    }
}

#[test]
fn the_mip_chain_is_the_linear_mean_of_the_level_above() {
    let gpu = gpu();
    // An uneven, non-square image: 12x5 has levels 6x2, 3x1, 1x1.
    let (width, height) = (12u32, 5u32);
    let rgba8: Vec<u8> = (0..width * height * 4)
        .map(|i| ((i * 97 + i / 7 * 13) % 256) as u8)
        .collect();
    let image = TextureImage {
        name: "pattern".into(),
        width,
        height,
        rgba8: rgba8.clone(),
        srgb: true,
    };
    let scene = textured_scene(image, SamplerDesc::default());
    let gpu_scene = upload(&gpu, &scene);
    let texture = &gpu_scene.textures()[0];
    assert_eq!(texture.mip_level_count(), level_count(width, height));
    assert_eq!(texture.mip_level_count(), 4);
    // Each level against the CPU mean of the GPU's level above (the 2x2 box of the pass; odd
    // edges take a bilinear tap, so only even-sized parents are compared exactly).
    let (mut w, mut h, mut above) = (width, height, rgba8);
    for level in 1..texture.mip_level_count() {
        let gpu_level = read_texture_level(&gpu.device, &gpu.queue, texture, level).unwrap();
        if w % 2 == 0 && h % 2 == 0 {
            let want = cpu_level(w, h, &above);
            for (i, (&got, &want)) in gpu_level.iter().zip(&want).enumerate() {
                assert!(
                    (f64::from(got) - want).abs() <= 1.0,
                    "level {level} byte {i}: GPU {got}, CPU {want:.2}"
                );
            }
        }
        (w, h, above) = ((w / 2).max(1), (h / 2).max(1), gpu_level);
    }
    gpu.finish().unwrap();
}

#[test]
fn a_checker_at_a_grazing_angle_matches_a_supersampled_reference() {
    let gpu = gpu();
    let (width, height) = (160, 90);
    let options = RenderOptions::default();
    let shoot = |sampler: SamplerDesc, scale: u32| {
        let scene = textured_scene(checker(64, 8), sampler);
        render(
            &gpu,
            &scene,
            width * scale,
            height * scale,
            TileSize::Px16,
            &options,
        )
        .image
    };
    // The reference: 4x4 samples a pixel, box-filtered (in linear light) down.
    let big = shoot(SamplerDesc::default(), 4);
    let reference = image::RgbaImage::from_fn(width, height, |x, y| {
        let mut sum = [0.0f64; 3];
        for dy in 0..4 {
            for dx in 0..4 {
                let p = big.get_pixel(x * 4 + dx, y * 4 + dy);
                for (total, &channel) in sum.iter_mut().zip(&p.0[..3]) {
                    *total += srgb_to_linear(channel);
                }
            }
        }
        let v = sum.map(|s| linear_to_srgb(s / 16.0).round() as u8);
        image::Rgba([v[0], v[1], v[2], 255])
    });
    let mipmapped = shoot(SamplerDesc::default(), 1);
    let single_level = shoot(
        SamplerDesc {
            mip_filter: MipFilter::None,
            ..Default::default()
        },
        1,
    );
    common::save_for_review("grazing_mipmapped", &mipmapped);
    common::save_for_review("grazing_single_level", &single_level);
    common::save_for_review("grazing_reference", &reference);
    // The far floor, where the texture shrinks (the near floor is magnified alike in all).
    let far = |image: &image::RgbaImage| {
        image::imageops::crop_imm(image, 0, height / 3, width, height / 3).to_image()
    };
    let with = compare(&far(&reference), &far(&mipmapped)).0.flip_mean;
    let without = compare(&far(&reference), &far(&single_level)).0.flip_mean;
    // Without mipmaps the far floor aliases into moiré: measurably further from the reference.
    // (Measured: 0.13 against 0.23 on lavapipe, 0.14 against 0.22 on SwiftShader.)
    assert!(
        with < without * 0.75,
        "FLIP against the supersampled reference: {with:.4} mipmapped, {without:.4} without"
    );
}

#[test]
fn the_gbuffer_samples_the_mip_level_its_footprint_calls_for() {
    // A one-texel checker: level 0 alternates two colours and every level below it is their
    // mean, so a pixel is that mean exactly when it samples level 1 or coarser. (Sampling level
    // 0 alone, as with textureSampleLevel(.., 0.0), fails here.)
    let gpu = gpu();
    let (width, height) = (160u32, 90u32);
    let image = checker(64, 1);
    let size = f64::from(image.width);
    let scene = textured_scene(image, SamplerDesc::default());
    // What levels 1 and below hold on the GPU (each within a rounding step of the mean).
    let gpu_scene = upload(&gpu, &scene);
    let texture = &gpu_scene.textures()[0];
    let (mut lowest, mut highest) = (f64::MAX, f64::MIN);
    for level in 1..texture.mip_level_count() {
        let bytes = read_texture_level(&gpu.device, &gpu.queue, texture, level).unwrap();
        for &red in bytes.iter().step_by(4) {
            lowest = lowest.min(srgb_to_linear(red));
            highest = highest.max(srgb_to_linear(red));
        }
    }
    let grey = (lowest + highest) / 2.0;
    let within = (highest - lowest) / 2.0 + 2e-3;
    // The scene's camera looks along the floor: most of it is seen at a grazing angle.
    let frame = render(
        &gpu,
        &scene,
        width,
        height,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    // The floor's texel coordinates at a pixel, from its world position in the G-buffer
    // (Mesh::plane(120): u along x, v along z, 40 repeats).
    let texel = |x: u32, y: u32| {
        let p = frame.gbuffer.position[(y * width + x) as usize];
        let uv = |c: f32| (f64::from(c) + 60.0) / 120.0 * 40.0 * size;
        (p[3] > 0.0).then(|| (uv(p[0]), uv(p[2])))
    };
    let mut minified = 0;
    for y in 0..height - 1 {
        for x in 0..width - 1 {
            let (Some(here), Some(right), Some(below)) =
                (texel(x, y), texel(x + 1, y), texel(x, y + 1))
            else {
                continue;
            };
            // The finest level the footprint calls for: its steps in texels to the next pixel
            // right and below; with anisotropic filtering (the sampler asks for up to 16 taps)
            // the shorter step, or a sixteenth of the longer, which is finer than without it.
            let step = |a: (f64, f64)| ((a.0 - here.0).powi(2) + (a.1 - here.1).powi(2)).sqrt();
            let (long, short) = (step(right).max(step(below)), step(right).min(step(below)));
            let level = short.max(long / 16.0).log2();
            // Half a level's margin for the GPU's 2x2-quad derivatives.
            if level >= 1.5 {
                minified += 1;
                let albedo = f64::from(frame.gbuffer.albedo[(y * width + x) as usize][0]);
                assert!(
                    (albedo - grey).abs() <= within,
                    "pixel ({x}, {y}) calls for level {level:.2} or coarser but samples \
                     {albedo:.4}, outside what levels 1 and below hold ({lowest:.4} to \
                     {highest:.4})"
                );
            }
        }
    }
    assert!(minified > 400, "only {minified} minified pixels");
}

/// An image of `size` x `size` texels of seeded random colours (a small LCG), alpha opaque.
fn random_texels(size: u32, seed: u64, srgb: bool) -> TextureImage {
    let mut state = seed;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 56) as u8
    };
    let rgba8 = (0..size * size)
        .flat_map(|_| [next(), next(), next(), 255])
        .collect();
    TextureImage {
        name: format!("random {seed}"),
        width: size,
        height: size,
        rgba8,
        srgb,
    }
}

/// KHR_texture_transform's matrix, written from its spec (translation x rotation x scale, the
/// rotation [cos sin; -sin cos]), not from the importer's rows.
fn khr_transform(t: &UvTransform, uv: DVec2) -> DVec2 {
    let (s, c) = f64::from(t.rotation).sin_cos();
    let scaled = DVec2::new(uv.x * f64::from(t.scale.x), uv.y * f64::from(t.scale.y));
    DVec2::new(c * scaled.x + s * scaled.y, -s * scaled.x + c * scaled.y) + t.offset.as_dvec2()
}

/// A bilinear, repeating sample of `image` at `uv` on the CPU, in linear light for sRGB
/// images (the GPU decodes before it filters), channels 0..3.
fn bilinear(image: &TextureImage, uv: DVec2) -> [f64; 3] {
    let size = f64::from(image.width);
    let t = uv * size - 0.5;
    let (x0, y0) = (t.x.floor(), t.y.floor());
    let (fx, fy) = (t.x - x0, t.y - y0);
    let texel = |x: f64, y: f64| {
        let wrap = |v: f64| v.rem_euclid(size) as u32;
        let i = ((wrap(y) * image.width + wrap(x)) * 4) as usize;
        [0, 1, 2].map(|c| {
            let v = image.rgba8[i + c];
            if image.srgb {
                srgb_to_linear(v)
            } else {
                f64::from(v) / 255.0
            }
        })
    };
    let [a, b, c, d] = [
        texel(x0, y0),
        texel(x0 + 1.0, y0),
        texel(x0, y0 + 1.0),
        texel(x0 + 1.0, y0 + 1.0),
    ];
    [0, 1, 2].map(|k| {
        let top = a[k] + (b[k] - a[k]) * fx;
        let bottom = c[k] + (d[k] - c[k]) * fx;
        top + (bottom - top) * fy
    })
}

/// `sample_material` against a CPU sampler: a flat quad facing the eye, its base colour and
/// metallic-roughness maps magnified (one level, bilinear, repeating) through UV transforms, the
/// UV at each pixel centre from the camera ray's hit on the quad's plane. The G-buffer's
/// albedo, metalness and roughness agree within the filter's weight precision (Vulkan
/// guarantees 4 sub-texel bits; lavapipe and SwiftShader have 8: 1/256 of a texel step an
/// axis) plus the 16-bit planes' rounding; a transform with its rotation turned the other way
/// does not.
#[test]
fn the_gbuffer_samples_the_cpu_samplers_texels_at_the_rays_uv() {
    let gpu = gpu();
    let (width, height) = (96u32, 64u32);
    let mut scene = Scene::new(Camera::look_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO));
    scene.textures.push(random_texels(8, 1, true));
    scene.textures.push(random_texels(4, 2, false));
    let base_transform = UvTransform {
        offset: Vec2::new(0.3, -0.2),
        rotation: 0.4,
        scale: Vec2::new(1.5, 0.8),
    };
    let map_transform = UvTransform {
        offset: Vec2::new(-0.1, 0.25),
        rotation: -1.1,
        scale: Vec2::new(0.7, 1.2),
    };
    // One level, so no anisotropic filtering (whose taps are the device's own): bilinear.
    let sampler = SamplerDesc {
        mip_filter: MipFilter::None,
        ..Default::default()
    };
    let map = |texture, transform| MaterialTexture {
        texture,
        sampler,
        texcoord: 0,
        transform,
    };
    let base_color = Vec3::new(1.0, 0.8, 0.6);
    let material = scene.add_material(Material {
        base_color,
        base_color_texture: Some(map(0, base_transform)),
        metallic: 1.0,
        roughness: 1.0,
        metallic_roughness_texture: Some(map(1, map_transform)),
        ..Default::default()
    });
    // Mesh::plane lies in y = 0 (u along x, v along z); turned to face +z, v runs down.
    let quad = scene.add_mesh(Mesh::plane(2.0));
    scene.add_instance(
        quad,
        material,
        Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
    );
    let options = RenderOptions {
        brdf: Brdf::Pbr,
        ..Default::default()
    };
    let frame = render(&gpu, &scene, width, height, TileSize::Px16, &options);
    let camera = &scene.camera;
    let inverse = (camera.projection(width as f32 / height as f32) * camera.view())
        .as_dmat4()
        .inverse();
    let eye = camera.eye.as_dvec3();
    let (mut checked, mut worst, mut worst_turned) = (0, 0.0f64, 0.0f64);
    for y in 0..height {
        for x in 0..width {
            let ndc = DVec2::new(
                2.0 * (f64::from(x) + 0.5) / f64::from(width) - 1.0,
                1.0 - 2.0 * (f64::from(y) + 0.5) / f64::from(height),
            );
            let ray = (inverse.project_point3(ndc.extend(0.5)) - eye).normalize();
            let hit = eye + ray * (-eye.z / ray.z);
            // Pixels inside the quad's edges only.
            if hit.x.abs() > 0.97 || hit.y.abs() > 0.97 {
                continue;
            }
            let uv = DVec2::new((hit.x + 1.0) / 2.0, (1.0 - hit.y) / 2.0);
            let i = (y * width + x) as usize;
            let (albedo, normal) = (frame.gbuffer.albedo[i], frame.gbuffer.normal[i]);
            let expect = |base: &UvTransform, maps: &UvTransform| {
                let colour = bilinear(&scene.textures[0], khr_transform(base, uv));
                let [_, roughness, metallic] =
                    bilinear(&scene.textures[1], khr_transform(maps, uv));
                [
                    colour[0] * f64::from(base_color.x),
                    colour[1] * f64::from(base_color.y),
                    colour[2] * f64::from(base_color.z),
                    roughness.max(f64::from(MIN_ROUGHNESS)),
                    metallic,
                ]
            };
            let got = [albedo[0], albedo[1], albedo[2], albedo[3], normal[3]].map(f64::from);
            let error = |want: [f64; 5]| {
                got.iter()
                    .zip(want)
                    .map(|(g, w)| (g - w).abs())
                    .fold(0.0, f64::max)
            };
            worst = worst.max(error(expect(&base_transform, &map_transform)));
            let turned = |t: &UvTransform| UvTransform {
                rotation: -t.rotation,
                ..*t
            };
            worst_turned = worst_turned.max(error(expect(
                &turned(&base_transform),
                &turned(&map_transform),
            )));
            checked += 1;
        }
    }
    println!("{checked} pixels: worst {worst:.5}, {worst_turned:.3} with the rotations turned");
    assert!(checked > 1500, "only {checked} pixels on the quad");
    // Each axis's weight within 1/256 (rounding is the device's: lavapipe's worst is 1.2/256,
    // SwiftShader's 0.07/256) on a texel step of at most 1, and a 16-bit float's half step at 1.
    assert!(
        worst < 2.0 / 256.0 + 1.0 / 2048.0,
        "the G-buffer is {worst} from the CPU sampler"
    );
    assert!(
        worst_turned > 0.1,
        "the comparison cannot tell the rotation's sign: {worst_turned}"
    );
}
