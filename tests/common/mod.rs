//! Helpers shared by the integration tests: a GPU context that fails loudly, and rendering a
//! scene offscreen with everything read back.
#![allow(dead_code)]

pub mod culling;
pub mod glass;
pub mod golden;
pub mod pbr;
pub mod swiftshader;
pub mod xserver;

use tilelight::gpu::GpuContext;
use tilelight::render::{
    Brdf, GBufferImage, HdrImage, Msaa, OffscreenTarget, RenderOptions, Renderer, RendererConfig,
    ShadingMode, ShadowImage, TileSize, TileStats, OFFSCREEN_FORMAT,
};
use tilelight::Scene;

/// What the CPU reference shades `frame` of `scene` with under `brdf`: the scene's lights,
/// ambient and camera, white highlights, and the frame's shadows.
pub fn shading_inputs<'a>(
    scene: &'a Scene,
    frame: &'a Frame,
    brdf: Brdf,
) -> tilelight::reference::ShadingInputs<'a> {
    tilelight::reference::ShadingInputs {
        lights: &scene.lights,
        ambient: scene.ambient.as_dvec3(),
        camera: &scene.camera,
        specular_tint: false,
        brdf,
        shadows: frame.shadows.as_ref(),
    }
}

/// Every pixel of a one-sample `frame` of `scene` within 1e-3 relative (1e-4 absolute for dim
/// channels) of the CPU reference under `inputs`, plus the shadow filter's slack where a lookup
/// is partly lit; `what` names the case in a failure.
pub fn assert_matches_reference(
    frame: &Frame,
    scene: &Scene,
    inputs: &tilelight::reference::ShadingInputs,
    what: &str,
) {
    use glam::DVec3;
    use tilelight::reference;
    let expected = reference::shade_gbuffer(&frame.gbuffer, inputs);
    for (i, (want, got)) in expected.iter().zip(frame.hdr.pixels()).enumerate() {
        let got = DVec3::new(got[0].into(), got[1].into(), got[2].into());
        let slack = frame
            .gbuffer
            .centre_surface(i, &scene.camera)
            .map_or(DVec3::ZERO, |s| reference::shadow_slack(&s, inputs));
        let bound = want.abs().max(DVec3::splat(1e-4)) * 1e-3 + slack;
        let error = ((got - *want).abs() / bound).max_element();
        assert!(
            error <= 1.0,
            "{what}, pixel {i}: GPU {got}, CPU {want} ({error:.2} times the bound)"
        );
    }
}

/// A headless GPU context. No adapter is a test failure, never a skip.
pub fn gpu() -> GpuContext {
    match GpuContext::new_headless() {
        Ok(gpu) => gpu,
        Err(e) => panic!(
            "GPU tests need an adapter: {e}\n(on Debian: apt-get install -y mesa-vulkan-drivers libvulkan1)"
        ),
    }
}

/// Everything a test may want to look at after one frame.
pub struct Frame {
    pub hdr: HdrImage,
    pub gbuffer: GBufferImage,
    pub image: image::RgbaImage,
    pub tile_stats: TileStats,
    pub tiles_x: u32,
    /// The shadow atlas and its records, where the frame cast shadows.
    pub shadows: Option<ShadowImage>,
}

pub fn render(
    gpu: &GpuContext,
    scene: &Scene,
    width: u32,
    height: u32,
    tile_size: TileSize,
    options: &RenderOptions,
) -> Frame {
    try_render(gpu, scene, width, height, tile_size, options).expect("render")
}

pub fn try_render(
    gpu: &GpuContext,
    scene: &Scene,
    width: u32,
    height: u32,
    tile_size: TileSize,
    options: &RenderOptions,
) -> tilelight::Result<Frame> {
    try_render_at(
        gpu,
        scene,
        config(width, height, tile_size, Msaa::X1),
        options,
    )
}

/// A renderer configuration for an offscreen frame.
pub fn config(width: u32, height: u32, tile_size: TileSize, msaa: Msaa) -> RendererConfig {
    RendererConfig {
        width,
        height,
        output_format: OFFSCREEN_FORMAT,
        tile_size,
        msaa,
    }
}

/// One frame of `scene` under `config`, everything read back.
pub fn render_at(
    gpu: &GpuContext,
    scene: &Scene,
    config: RendererConfig,
    options: &RenderOptions,
) -> Frame {
    try_render_at(gpu, scene, config, options).expect("render")
}

pub fn try_render_at(
    gpu: &GpuContext,
    scene: &Scene,
    config: RendererConfig,
    options: &RenderOptions,
) -> tilelight::Result<Frame> {
    let mut renderer = Renderer::new(&gpu.device, config)?;
    let output = draw(gpu, &mut renderer, scene, options)?;
    let frame = read_frame(gpu, &renderer, &output)?;
    gpu.finish()?;
    Ok(frame)
}

/// Everything of the last frame `renderer` drew into `output`, read back.
pub fn read_frame(
    gpu: &GpuContext,
    renderer: &Renderer,
    output: &OffscreenTarget,
) -> tilelight::Result<Frame> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    Ok(Frame {
        hdr: renderer.read_hdr(device, queue)?,
        gbuffer: renderer.read_gbuffer(device, queue)?,
        image: output.read(device, queue)?,
        tile_stats: renderer.read_tile_stats(device, queue)?,
        tiles_x: renderer.targets().tiles_x,
        shadows: renderer.read_shadows(device, queue)?,
    })
}

/// Uploads `scene` to `renderer`, renders one frame of the renderer's size into a new offscreen
/// target and submits it; the target is returned for reading back.
pub fn draw(
    gpu: &GpuContext,
    renderer: &mut Renderer,
    scene: &Scene,
    options: &RenderOptions,
) -> tilelight::Result<OffscreenTarget> {
    let (width, height) = (renderer.config().width, renderer.config().height);
    let gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, scene)?;
    let output = OffscreenTarget::new(&gpu.device, width, height)?;
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    renderer.render(
        &gpu.queue,
        &mut encoder,
        &gpu_scene,
        &scene.camera,
        options,
        &output.view,
        None,
    )?;
    gpu.queue.submit([encoder.finish()]);
    Ok(output)
}

pub fn mode(mode: ShadingMode) -> RenderOptions {
    RenderOptions {
        mode,
        ..Default::default()
    }
}

/// Distance in units in the last place between two half floats of the same sign (and a large
/// number across signs, except +0/-0).
pub fn f16_ulps(a: u16, b: u16) -> u32 {
    let key = |bits: u16| {
        if bits & 0x8000 != 0 {
            -i32::from(bits & 0x7fff)
        } else {
            i32::from(bits)
        }
    };
    key(a).abs_diff(key(b))
}

/// Writes an image under target/test-output/ for a person to look at; returns its path.
pub fn save_for_review(name: &str, image: &image::RgbaImage) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("test-output");
    std::fs::create_dir_all(&dir).expect("create target/tmp/test-output");
    let path = dir.join(format!("{name}.png"));
    image.save(&path).expect("save review image");
    path
}

/// An 8-bit sRGB value in linear light (IEC 61966-2-1).
pub fn srgb_to_linear(v: u8) -> f64 {
    let c = f64::from(v) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A linear value as an sRGB value on the 0..255 scale, unrounded.
pub fn linear_to_srgb(c: f64) -> f64 {
    255.0 * tilelight::reference::linear_to_srgb(c.clamp(0.0, 1.0))
}
