//! Property-based exactness: random scenes (one with alpha-blended glass), cameras (near and
//! far planes too), ambient, shininess and specular, light shapes (a quarter of the lights
//! casting shadows), frame sizes and sample counts, each rendered tiled (at a random tile size
//! and culling variant) and brute force on one device. One case in 32 has 1025 to 2100 lights
//! (unshadowed) on a frame of at most 48x32, so that tiles refill their lists and cull a second
//! round of 1024. The frames must be equal bit for bit with no validation error, and a light with a NaN
//! or a negative range must be refused with the typed error, never rendered.
//!
//! Renderers are kept by tile size and sample count, resized to each case, and grow their
//! binning masks and cluster lists as cases need: a case draws on a fresh renderer (`fresh`,
//! one case in 16, as each costs its pipelines' compilation) or on one that earlier cases grew, which decides whether its first frame
//! takes the cluster fallback.
//!
//! `cargo test` runs a fixed seed: 200 cases of up to 300 lights and 160x90 pixels. The long
//! run is `TILELIGHT_PROPTEST_LONG=1 cargo test --release --test properties`: up to 3000
//! lights and 700x400, `TILELIGHT_PROPTEST_CASES` cases (10,000 unless set), the seed
//! `TILELIGHT_PROPTEST_SEED` (64 hex digits) or a random one, printed first. A failing case's
//! seed goes to `tests/properties.proptest-regressions`, which every run, short or long,
//! replays first: commit it with the fix.

mod common;

use std::cell::RefCell;
use std::collections::HashMap;
use std::f32::consts::FRAC_PI_2;

use glam::Vec3;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngAlgorithm, TestRng, TestRunner};
use tilelight::error::{Error, LightError};
use tilelight::gpu::GpuContext;
use tilelight::render::{
    Brdf, Culling, Msaa, RenderOptions, Renderer, RendererConfig, ShadingMode, TileClass,
    TileClasses, TileSize, OFFSCREEN_FORMAT,
};
use tilelight::scene::{generated, roughness_from_shininess};
use tilelight::{Camera, Light, Scene};

/// How big the cases get, and how many there are.
struct Sizes {
    lights: usize,
    width: u32,
    height: u32,
    cases: u32,
}

fn sizes() -> Sizes {
    if std::env::var_os("TILELIGHT_PROPTEST_LONG").is_some() {
        let cases = std::env::var("TILELIGHT_PROPTEST_CASES")
            .ok()
            .and_then(|c| c.parse().ok())
            .unwrap_or(10_000);
        Sizes {
            lights: 3000,
            width: 700,
            height: 400,
            cases,
        }
    } else {
        Sizes {
            lights: 300,
            width: 160,
            height: 90,
            cases: 200,
        }
    }
}

/// Where a light sits: anywhere around the scene, or where binning is easiest to get wrong.
#[derive(Debug, Clone, Copy)]
enum Place {
    /// A point in the scene's bounds grown by half on every side, as fractions of them.
    Around(Vec3),
    /// Exactly at the eye.
    AtEye,
    /// On the near plane, at a point of the screen (normalised device coordinates).
    OnNearPlane(f32, f32),
    /// Behind the camera, this far.
    Behind(f32),
}

#[derive(Debug, Clone, Copy)]
enum Shape {
    Point,
    /// Outer and inner half-angles as fractions: outer of 90 degrees, inner of the outer.
    Spot {
        outer: f32,
        inner: f32,
    },
    Directional,
}

#[derive(Debug, Clone, Copy)]
struct LightCase {
    shape: Shape,
    place: Place,
    /// A unit direction, as two angles.
    aim: (f32, f32),
    range: f32,
    color: Vec3,
    intensity: f32,
    /// Marked to cast a shadow (the renderer's default `Shadows::Marked` then casts it).
    casts_shadow: bool,
}

#[derive(Debug, Clone)]
struct Case {
    scene: &'static str,
    /// The eye as a fraction of the grown bounds, like `Place::Around`.
    eye: Vec3,
    /// The view direction as two angles; `None` looks straight down.
    look: Option<(f32, f32)>,
    fov_y: f32,
    width: u32,
    height: u32,
    tile: TileSize,
    culling: Culling,
    msaa: Msaa,
    /// The near plane, and the far plane as a multiple of it.
    near: f32,
    far_ratio: f32,
    ambient: Vec3,
    /// Every material's shininess, and its specular intensity (under the metallic-roughness
    /// model: the roughness the shininess corresponds to, and the metalness).
    shininess: f32,
    specular: f32,
    brdf: Brdf,
    /// The tiled frame's tile classes: the default, off, or thresholds that put every lit
    /// tile in the many or the few classes.
    classes: TileClasses,
    /// Drawn on a renderer of its own rather than one that earlier cases grew.
    fresh: bool,
    lights: Vec<LightCase>,
}

fn unit(v: f32) -> impl Strategy<Value = f32> {
    (0.0..=1.0f32).prop_map(move |t| t * v)
}

fn fraction3() -> impl Strategy<Value = Vec3> {
    (unit(1.0), unit(1.0), unit(1.0)).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Small values as often as large ones: a uniform pick below a uniform bound.
fn size(max: u32) -> impl Strategy<Value = u32> {
    (1..=max).prop_flat_map(|bound| 1..=bound)
}

fn light_case() -> impl Strategy<Value = LightCase> {
    let shape = prop_oneof![
        3 => Just(Shape::Point),
        3 => (0.0..=1.0f32, prop_oneof![Just(1.0f32), Just(0.0f32), 0.0..=1.0f32])
            .prop_map(|(outer, inner)| Shape::Spot { outer, inner }),
        1 => Just(Shape::Directional),
    ];
    let place = prop_oneof![
        6 => fraction3().prop_map(Place::Around),
        1 => Just(Place::AtEye),
        1 => (-1.0..=1.0f32, -1.0..=1.0f32).prop_map(|(x, y)| Place::OnNearPlane(x, y)),
        1 => (0.0..=20.0f32).prop_map(Place::Behind),
    ];
    (
        shape,
        place,
        (unit(std::f32::consts::TAU), unit(std::f32::consts::PI)),
        // Ranges from 1e-3 to 1e4, log-uniform.
        (-3.0..=4.0f32).prop_map(|e| 10f32.powf(e)),
        fraction3(),
        // Intensities from 1e-2 to 1e3, log-uniform: a bright light makes its range's rim count.
        (-2.0..=3.0f32).prop_map(|e| 10f32.powf(e)),
        prop::bool::weighted(0.25),
    )
        .prop_map(
            |(shape, place, aim, range, color, intensity, casts_shadow)| LightCase {
                shape,
                place,
                aim,
                range,
                color,
                intensity,
                casts_shadow,
            },
        )
}

fn case(sizes: &Sizes) -> impl Strategy<Value = Case> {
    let look = prop_oneof![
        4 => (unit(std::f32::consts::TAU), unit(std::f32::consts::PI)).prop_map(Some),
        1 => Just(None),
    ];
    // Lights: most cases up to the size's count; one in 32 past a culling round of 1024,
    // casting no shadows (hundreds of shadowed lights would spend the case in the shadow pass).
    let lights = prop_oneof![
        31 => prop::collection::vec(light_case(), 0..=sizes.lights),
        1 => prop::collection::vec(light_case(), 1025..=2100).prop_map(|mut lights| {
            for light in &mut lights {
                light.casts_shadow = false;
            }
            lights
        }),
    ];
    let camera = (
        look,
        0.2..=2.5f32,
        prop_oneof![Just(0.1f32), 0.01..=1.0f32],
        prop_oneof![Just(5000.0f32), 20.0..=5000.0f32],
    );
    let surfaces = (
        fraction3().prop_map(|a| a * 0.3),
        prop_oneof![Just(32.0f32), 1.0..=512.0f32],
        unit(1.0),
    );
    (
        prop_oneof![Just("grid"), Just("boxes"), Just("cubes"), Just("glass")],
        fraction3(),
        camera,
        (size(sizes.width), size(sizes.height)),
        prop::sample::select(TileSize::ALL.to_vec()),
        prop::sample::select(Culling::ALL.to_vec()),
        prop::sample::select(Msaa::ALL.to_vec()),
        surfaces,
        prop::bool::weighted(1.0 / 16.0),
        lights,
    )
        .prop_map(
            |(
                scene,
                eye,
                (look, fov_y, near, far_ratio),
                (width, height),
                tile,
                culling,
                msaa,
                (ambient, shininess, specular),
                fresh,
                lights,
            )| {
                // The model follows from digits of the eye's draw rather than a draw of its
                // own, so the cases (and the seeds kept in the regression file) are the ones
                // they were before the model was a choice.
                let brdf = Brdf::ALL[((eye.x * 1024.0) as usize) % Brdf::ALL.len()];
                let classes = [
                    TileClasses::default(),
                    TileClasses::Off,
                    TileClasses::FewLights(0),
                    TileClasses::FewLights(1 << 20),
                ][((eye.y * 1024.0) as usize) % 4];
                // Past 1024 lights the frame is tiny, to keep the case cheap.
                let (width, height) = if lights.len() > 1024 {
                    (width.min(48), height.min(32))
                } else {
                    (width, height)
                };
                Case {
                    scene,
                    eye,
                    look,
                    fov_y,
                    width,
                    height,
                    tile,
                    culling,
                    msaa,
                    near,
                    far_ratio,
                    ambient,
                    shininess,
                    specular,
                    brdf,
                    classes,
                    fresh,
                    lights,
                }
            },
        )
}

fn direction((azimuth, polar): (f32, f32)) -> Vec3 {
    Vec3::new(
        polar.sin() * azimuth.cos(),
        polar.cos(),
        polar.sin() * azimuth.sin(),
    )
}

impl Case {
    fn scene(&self) -> Scene {
        let mut scene = generated::builtin(self.scene, 0, 0).unwrap();
        let (lo, hi) = scene.bounds().unwrap();
        let (lo, hi) = (lo - (hi - lo) * 0.5, hi + (hi - lo) * 0.5);
        let around = |f: Vec3| lo + (hi - lo) * f;
        let eye = around(self.eye);
        let mut camera = match self.look {
            Some(look) => Camera::look_at(eye, eye + direction(look)),
            None => Camera {
                up: Vec3::Z,
                ..Camera::look_at(eye, eye - Vec3::Y)
            },
        };
        camera.fov_y = self.fov_y;
        camera.near = self.near;
        camera.far = self.near * self.far_ratio;
        // A direction almost along `up` is refused by the camera; such a case looks another way.
        if camera.validate().is_err() {
            camera.up = Vec3::X;
        }
        scene.camera = camera;
        scene.ambient = self.ambient;
        for material in &mut scene.materials {
            material.shininess = self.shininess;
            material.specular = self.specular;
            material.roughness = roughness_from_shininess(self.shininess);
            material.metallic = self.specular;
        }
        let forward = (camera.target - camera.eye).normalize();
        let aspect = self.width as f32 / self.height as f32;
        let inverse = (camera.projection(aspect) * camera.view()).inverse();
        scene.lights = self
            .lights
            .iter()
            .map(|l| {
                let position = match l.place {
                    Place::Around(f) => around(f),
                    Place::AtEye => camera.eye,
                    // Depth 0 in the renderer's clip space is the near plane.
                    Place::OnNearPlane(x, y) => inverse.project_point3(Vec3::new(x, y, 0.0)),
                    Place::Behind(d) => camera.eye - forward * d,
                };
                let aim = direction(l.aim);
                let light = match l.shape {
                    Shape::Point => Light::point(position, l.range, l.color, l.intensity),
                    Shape::Spot { outer, inner } => {
                        // Outer half-angles from just above 0 to exactly 90 degrees.
                        let outer = (outer * FRAC_PI_2).max(1e-6);
                        Light::spot(
                            position,
                            aim,
                            l.range,
                            inner * outer,
                            outer,
                            l.color,
                            l.intensity,
                        )
                    }
                    Shape::Directional => Light::directional(aim, l.color, l.intensity),
                };
                Light {
                    casts_shadow: l.casts_shadow,
                    ..light
                }
            })
            .collect();
        scene
    }
}

/// Renderers by tile size and sample count, resized to each case (building one for every case
/// would dominate).
struct Bench {
    gpu: GpuContext,
    renderers: HashMap<(TileSize, Msaa), Renderer>,
    /// Tiles of each class over the tiled frames so far.
    class_tiles: [u64; TileClass::ALL.len()],
}

impl Bench {
    fn new() -> Self {
        Self {
            gpu: common::gpu(),
            renderers: HashMap::new(),
            class_tiles: [0; TileClass::ALL.len()],
        }
    }

    /// The frame's HDR bits for `options`, or the renderer's error: on a new renderer where
    /// `fresh`, else on the kept one of the case's tile size and sample count.
    fn render(
        &mut self,
        scene: &Scene,
        case: &Case,
        options: &RenderOptions,
        fresh: bool,
    ) -> tilelight::Result<Vec<[u16; 4]>> {
        let gpu = &self.gpu;
        let (width, height) = (case.width, case.height);
        let config = RendererConfig {
            width,
            height,
            output_format: OFFSCREEN_FORMAT,
            tile_size: case.tile,
            msaa: case.msaa,
        };
        let key = (case.tile, case.msaa);
        if fresh {
            self.renderers.remove(&key);
        }
        let renderer = match self.renderers.entry(key) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(Renderer::new(&gpu.device, config)?)
            }
        };
        renderer.resize(&gpu.device, width, height)?;
        common::draw(gpu, renderer, scene, options)?;
        let hdr = renderer.read_hdr(&gpu.device, &gpu.queue)?;
        if options.mode == ShadingMode::Tiled {
            let counts = renderer
                .read_tile_stats(&gpu.device, &gpu.queue)?
                .class_counts();
            for (total, n) in self.class_tiles.iter_mut().zip(counts) {
                *total += u64::from(n);
            }
        }
        gpu.finish()?;
        Ok(hdr.bits)
    }

    /// Tiled against brute force: equal bits, or what differs and where.
    fn check(&mut self, case: &Case) -> Result<(), TestCaseError> {
        let scene = case.scene();
        let brute = RenderOptions {
            mode: ShadingMode::BruteForce,
            brdf: case.brdf,
            ..Default::default()
        };
        let tiled = RenderOptions {
            culling: case.culling,
            brdf: case.brdf,
            tile_classes: case.classes,
            ..Default::default()
        };
        let fail = |e: Error| TestCaseError::fail(format!("the renderer refused the case: {e}"));
        // The tiled frame is the one whose lists the renderer's state decides.
        let want = self.render(&scene, case, &brute, false).map_err(fail)?;
        let got = self
            .render(&scene, case, &tiled, case.fresh)
            .map_err(fail)?;
        if let Some(i) = (0..want.len()).find(|&i| want[i] != got[i]) {
            let (x, y) = (i as u32 % case.width, i as u32 / case.width);
            let differing = want.iter().zip(&got).filter(|(a, b)| a != b).count();
            return Err(TestCaseError::fail(format!(
                "tiled ({:?}, {}, classes {}, {} samples) differs from brute force at pixel \
                 ({x}, {y}): {:?} against {:?}; {differing} pixels differ",
                case.tile,
                case.culling.name(),
                case.classes.name(),
                case.msaa.samples(),
                got[i],
                want[i]
            )));
        }
        Ok(())
    }
}

/// Where failing cases' seeds are kept, and replayed first by every run.
const REGRESSIONS: &str = "tests/properties.proptest-regressions";

/// A runner of `cases` cases: with `random_seed`, from `TILELIGHT_PROPTEST_SEED` (64 hex digits)
/// or a random seed, printed first so that a run can be repeated; else from a fixed seed, the
/// same cases on every run and every machine. Failures persist to [`REGRESSIONS`].
fn runner(cases: u32, random_seed: bool) -> TestRunner {
    let config = Config {
        cases,
        // Shrinking a failure renders each candidate twice: keep it bounded.
        max_shrink_iters: 2000,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..Config::default()
    };
    let seed: [u8; 32] = if random_seed {
        let seed = std::env::var("TILELIGHT_PROPTEST_SEED").ok().map(|hex| {
            let bytes: Vec<u8> = (0..hex.len())
                .step_by(2)
                .filter_map(|i| {
                    hex.get(i..i + 2)
                        .and_then(|b| u8::from_str_radix(b, 16).ok())
                })
                .collect();
            bytes
                .try_into()
                .expect("TILELIGHT_PROPTEST_SEED is 64 hex digits")
        });
        let seed = seed.unwrap_or_else(new_seed);
        let hex: String = seed.iter().map(|b| format!("{b:02x}")).collect();
        eprintln!("seed: TILELIGHT_PROPTEST_SEED={hex}");
        seed
    } else {
        [7; 32]
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed))
}

/// A random seed: the standard library's per-process random hash keys, with the time.
fn new_seed() -> [u8; 32] {
    use std::hash::{BuildHasher, Hasher};
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let mut seed = [0u8; 32];
    for (i, chunk) in seed.chunks_exact_mut(8).enumerate() {
        let mut hasher = std::collections::hash_map::RandomState::new().build_hasher();
        hasher.write_u128(now);
        hasher.write_usize(i);
        chunk.copy_from_slice(&hasher.finish().to_le_bytes());
    }
    seed
}

#[test]
fn random_scenes_render_tiled_exactly_as_brute_force() {
    let sizes = sizes();
    let long = std::env::var_os("TILELIGHT_PROPTEST_LONG").is_some();
    // The runner takes a shared closure; the cases run one after another.
    let bench = RefCell::new(Bench::new());
    let started = std::time::Instant::now();
    // A long run reports as it goes, so a run cut short still says how far it got.
    let done = std::cell::Cell::new(0u32);
    let result = runner(sizes.cases, long).run(&case(&sizes), |case| {
        bench.borrow_mut().check(&case)?;
        done.set(done.get() + 1);
        if long && done.get() % 250 == 0 {
            eprintln!(
                "{} cases passed in {:.0} s",
                done.get(),
                started.elapsed().as_secs_f64()
            );
        }
        Ok(())
    });
    println!(
        "{} cases in {:.1} s on {}",
        sizes.cases,
        started.elapsed().as_secs_f64(),
        bench.borrow().gpu.adapter_summary()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    // The cases reached every tile class.
    let classes = bench.borrow().class_tiles;
    println!("tiles of each class: {classes:?}");
    for (class, n) in TileClass::ALL.iter().zip(classes) {
        assert!(
            n > 0,
            "no case shaded a tile of class {class:?}: {classes:?}"
        );
    }
}

/// A light made invalid in one field: a NaN where a number goes, or a negative range.
#[derive(Debug, Clone, Copy)]
enum Flaw {
    NanPosition(usize),
    NanColor(usize),
    NanIntensity,
    NanRange,
    NegativeRange(f32),
}

#[test]
fn invalid_lights_are_refused_with_the_typed_error() {
    let bench = RefCell::new(Bench::new());
    let flaw = prop_oneof![
        (0..3usize).prop_map(Flaw::NanPosition),
        (0..3usize).prop_map(Flaw::NanColor),
        Just(Flaw::NanIntensity),
        Just(Flaw::NanRange),
        (-1e4..-1e-6f32).prop_map(Flaw::NegativeRange),
    ];
    let strategy = (
        prop::collection::vec(light_case(), 1..=20),
        any::<prop::sample::Index>(),
        flaw,
    );
    let sizes = Sizes {
        lights: 20,
        width: 32,
        height: 32,
        cases: 50,
    };
    let result = runner(sizes.cases, false).run(&strategy, |(lights, which, flaw)| {
        let case = Case {
            scene: "cubes",
            eye: Vec3::new(0.5, 0.6, 0.9),
            look: Some((4.7, 1.8)),
            fov_y: 1.0,
            width: sizes.width,
            height: sizes.height,
            tile: TileSize::Px16,
            culling: Culling::Binned,
            msaa: Msaa::X1,
            near: 0.1,
            far_ratio: 5000.0,
            ambient: Vec3::splat(0.05),
            shininess: 32.0,
            specular: 0.5,
            brdf: Brdf::Phong,
            classes: TileClasses::default(),
            fresh: false,
            lights,
        };
        let mut scene = case.scene();
        let index = which.index(scene.lights.len());
        let light = &mut scene.lights[index];
        // A directional light has no position or range: it takes a point light's place.
        if light.sphere().is_none() {
            *light = Light::point(Vec3::ZERO, 1.0, Vec3::ONE, 1.0);
        }
        let set_range = |light: &mut Light, value: f32| match &mut light.kind {
            tilelight::scene::LightKind::Point { range, .. }
            | tilelight::scene::LightKind::Spot { range, .. } => *range = value,
            tilelight::scene::LightKind::Directional { .. } => unreachable!(),
        };
        match flaw {
            Flaw::NanPosition(axis) => match &mut light.kind {
                tilelight::scene::LightKind::Point { position, .. }
                | tilelight::scene::LightKind::Spot { position, .. } => position[axis] = f32::NAN,
                tilelight::scene::LightKind::Directional { .. } => unreachable!(),
            },
            Flaw::NanColor(channel) => light.color[channel] = f32::NAN,
            Flaw::NanIntensity => light.intensity = f32::NAN,
            Flaw::NanRange => set_range(light, f32::NAN),
            Flaw::NegativeRange(r) => set_range(light, r),
        }
        let mut bench = bench.borrow_mut();
        match bench.render(&scene, &case, &RenderOptions::default(), false) {
            Err(Error::InvalidLight {
                index: refused,
                reason,
            }) => {
                prop_assert_eq!(refused, index, "the wrong light named: {}", reason);
                let expected = match flaw {
                    Flaw::NegativeRange(_) => {
                        matches!(reason, LightError::Negative { field: "range", .. })
                    }
                    _ => matches!(reason, LightError::NotFinite { .. }),
                };
                prop_assert!(expected, "{:?} refused for {:?}", reason, flaw);
            }
            Err(other) => return Err(TestCaseError::fail(format!("{flaw:?}: {other}"))),
            Ok(_) => return Err(TestCaseError::fail(format!("{flaw:?} was rendered"))),
        }
        // Refused before any GPU work: the device has nothing to report.
        prop_assert!(bench.gpu.finish().is_ok());
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}
