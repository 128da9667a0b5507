//! Textures are mipmapped at upload and sampled trilinearly: the GPU's mip chain matches a CPU
//! average in linear space, and a checker floor at a grazing angle matches a supersampled
//! reference far better than without mipmaps.

mod common;

use common::golden::compare;
use common::{gpu, linear_to_srgb, render, srgb_to_linear};
use glam::{Mat4, Vec3};
use tilelight::gpu::GpuContext;
use tilelight::render::mipmaps::level_count;
use tilelight::render::readback::read_texture_level;
use tilelight::render::{Msaa, RenderOptions, RendererConfig, TileSize, OFFSCREEN_FORMAT};
use tilelight::scene::{Material, MaterialTexture, Mesh, MipFilter, SamplerDesc, TextureImage};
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
