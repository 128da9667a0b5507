//! Tile classes: a classed frame sorts its tiles into ambient-only, few-light and many-light
//! classes (the lit two split by edge pixels at four samples) and shades each class with a
//! pipeline of its own. Every class must appear in the test scene, every tile must be in the
//! class its contents call for (worked out here from the read-back G-buffer, HDR image and
//! binning masks, not from the shader's rules), and in a frame with shadow views in the half
//! of its class's list that has the shadow lookup exactly when a casting light may reach it;
//! the image must equal brute force bit for bit in every binned culling variant, at every
//! threshold, with classes off and with shadows; on lavapipe, then all again on SwiftShader in
//! a child process.

mod common;

use common::culling::{brute, compare, HEIGHT, WIDTH};
use common::{config, draw, gpu, read_frame, swiftshader, Frame};
use glam::Vec3;
use tilelight::gpu::GpuContext;
use tilelight::render::{
    BinningMasks, Culling, Msaa, RenderOptions, Renderer, TileClass, TileClasses, TileSize,
    CELL_SIZE, TILE_LIGHT_SLOTS,
};
use tilelight::scene::generated::{self, LightField};
use tilelight::scene::LightKind;
use tilelight::Scene;

/// Runs this file's other tests again on SwiftShader.
#[test]
fn tile_classes_hold_on_swiftshader() {
    if !swiftshader::in_child() {
        return swiftshader::run_all_in_child(&[]);
    }
    let adapter = gpu().adapter_summary();
    println!("adapter: {adapter}");
    assert!(adapter.starts_with("SwiftShader"), "got {adapter}");
}

/// The grid with sky above its far edge, a dense cluster of small lights in its back-left
/// corner (coarse tiles binning more lights than a tile's own list holds), a few lights at its
/// front right and none between: tiles of every class.
fn scene_of_every_class() -> Scene {
    let mut scene = generated::grid();
    let mut dense =
        LightField::for_bounds(Vec3::new(-22.0, 0.0, -22.0), Vec3::new(-8.0, 2.0, -8.0));
    dense.range = (2.0, 4.0);
    let mut sparse = LightField::for_bounds(Vec3::new(8.0, 0.0, 12.0), Vec3::new(16.0, 2.0, 18.0));
    sparse.range = (2.0, 3.0);
    scene.lights = dense.generate(300, 5);
    scene.lights.extend(sparse.generate(4, 6));
    scene
}

/// The same scene with its four sparse lights casting: the last in the scene's order, so the
/// lighting order (those without shadow views first) is the scene's, and the dense corner's
/// tiles are lit by lights without views only.
fn scene_with_casting_lights() -> Scene {
    let mut scene = scene_of_every_class();
    let first = scene.lights.len() - 4;
    for light in &mut scene.lights[first..] {
        light.casts_shadow = true;
    }
    scene
}

/// One frame of `scene` with 16-pixel tiles, read back with its binning masks.
fn classed_frame(
    gpu: &GpuContext,
    scene: &Scene,
    msaa: Msaa,
    culling: Culling,
    tile_classes: TileClasses,
) -> (Frame, BinningMasks) {
    let mut renderer =
        Renderer::new(&gpu.device, config(WIDTH, HEIGHT, TileSize::Px16, msaa)).expect("renderer");
    // The lights marked to cast do (`Shadows::Marked`).
    let options = RenderOptions {
        culling,
        tile_classes,
        ..Default::default()
    };
    let output = draw(gpu, &mut renderer, scene, &options).expect("draw");
    let frame = read_frame(gpu, &renderer, &output).expect("read back");
    // Lists without tiles dispatch nothing (the many-light ones at the highest threshold),
    // and must validate.
    gpu.finish().expect("no validation error");
    let masks = renderer
        .read_binning_masks(&gpu.device, &gpu.queue)
        .expect("read masks")
        .expect("a binned frame has masks");
    (frame, masks)
}

/// The class each tile's contents call for: ambient without geometry or without a light,
/// of those binned into its coarse tile, whose range sphere meets the world bounds of the
/// tile's points; few when at most `few` lights' spheres meet them; many otherwise; the lit
/// classes with edges when some pixel of the tile was shaded at every sample. With it, whether
/// a lit tile is shadowed: a casting light's sphere meets the bounds of one of its cells (a
/// few-light tile, whose list the classification culls per cell) or its own bounds (a
/// many-light tile); the scene's order must be the lighting order. The points are the read-back G-buffer samples, where the lighting
/// pass shades a one-surface pixel at its centre, so the spheres are taken at `reach` times
/// the lights' ranges: the tile's class at 0.95 and at 1.05 brackets the one its shading
/// points call for.
fn expected_classes(
    scene: &Scene,
    frame: &Frame,
    masks: &BinningMasks,
    few: u32,
    reach: f32,
) -> Vec<(TileClass, bool)> {
    let tile = TileSize::Px16.pixels();
    let tiles_y = HEIGHT.div_ceil(tile);
    let mut classes = Vec::new();
    for ty in 0..tiles_y {
        for tx in 0..frame.tiles_x {
            let bounds = point_bounds(frame, tx * tile, ty * tile, tile);
            let samples = frame.gbuffer.samples;
            let edges = (ty * tile..((ty + 1) * tile).min(HEIGHT)).any(|y| {
                (tx * tile..((tx + 1) * tile).min(WIDTH))
                    .any(|x| frame.hdr.pixel(x, y)[3] == samples as f32 && samples > 1)
            });
            let reaching = bounds.map_or(Vec::new(), |b| {
                lights_meeting(scene, masks, (tx * tile, ty * tile), b, reach)
            });
            let count = reaching.len() as u32;
            let class = match (bounds.is_some() && count > 0, count <= few, edges) {
                (false, _, _) => TileClass::Ambient,
                (true, true, false) => TileClass::Few,
                (true, true, true) => TileClass::FewEdges,
                (true, false, false) => TileClass::Many,
                (true, false, true) => TileClass::ManyEdges,
            };
            let casts = |i: &u32| scene.lights[*i as usize].casts_shadow;
            let casting = match class {
                // A tile with a list of its own: a casting light that may reach one of its
                // cells, as each cell culls (a spot's cone may leave it out, so at the nearer
                // reach only point lights count).
                TileClass::Few | TileClass::FewEdges => cells_of(tx, ty).any(|(_, (x0, y0))| {
                    point_bounds(frame, x0, y0, CELL_SIZE).is_some_and(|b| {
                        lights_meeting(scene, masks, (x0, y0), b, reach)
                            .iter()
                            .filter(|&&i| reach > 1.0 || !is_spot(scene, i))
                            .any(casts)
                    })
                }),
                // Otherwise a casting light whose sphere meets the tile's bounds.
                _ => reaching.iter().any(casts),
            };
            classes.push((class, bounds.is_some() && casting));
        }
    }
    classes
}

/// The cells of the 16-pixel tile (tx, ty), row-major, each with its top-left pixel.
fn cells_of(tx: u32, ty: u32) -> impl Iterator<Item = (u32, (u32, u32))> {
    let tile = TileSize::Px16.pixels();
    let side = tile / CELL_SIZE;
    (0..side * side).map(move |c| {
        let x0 = tx * tile + c % side * CELL_SIZE;
        (c, (x0, ty * tile + c / side * CELL_SIZE))
    })
}

fn is_spot(scene: &Scene, light: u32) -> bool {
    matches!(scene.lights[light as usize].kind, LightKind::Spot { .. })
}

/// The world bounds of the read-back G-buffer samples of the `side`-pixel square at (x0, y0),
/// `None` where it holds no geometry.
fn point_bounds(frame: &Frame, x0: u32, y0: u32, side: u32) -> Option<(Vec3, Vec3)> {
    let plane = (WIDTH * HEIGHT) as usize;
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for y in y0..(y0 + side).min(HEIGHT) {
        for x in x0..(x0 + side).min(WIDTH) {
            // Sample-major: sample s of every pixel, then sample s + 1.
            let pixel = (y * WIDTH + x) as usize;
            for s in 0..frame.gbuffer.samples as usize {
                let p = frame.gbuffer.position[s * plane + pixel];
                if p[3] > 0.0 {
                    let p = Vec3::new(p[0], p[1], p[2]);
                    (lo, hi) = (lo.min(p), hi.max(p));
                }
            }
        }
    }
    lo.cmple(hi).all().then_some((lo, hi))
}

/// The lights binned into the coarse tile of pixel `at` whose range sphere, at `reach` times
/// the range, meets the box `lo..hi` (directional lights always do).
fn lights_meeting(
    scene: &Scene,
    masks: &BinningMasks,
    at: (u32, u32),
    (lo, hi): (Vec3, Vec3),
    reach: f32,
) -> Vec<u32> {
    let coarse = masks.grid.coarse_size;
    masks
        .lights(at.0 / coarse, at.1 / coarse)
        .into_iter()
        .filter(|&i| match scene.lights[i as usize].kind {
            LightKind::Directional { .. } => true,
            LightKind::Point { position, range }
            | LightKind::Spot {
                position, range, ..
            } => position.clamp(lo, hi).distance(position) <= range * reach,
        })
        .collect()
}

/// Each few-light tile's pixels shade the lights of its list that may reach their 8x8 cell:
/// a cell's count lies between the point lights whose spheres meet the cell's points at 0.95
/// times their ranges (a spot's cone may leave it out) and the lights whose spheres meet them
/// at 1.05. Returns how many cells shaded fewer lights than their tile's busiest cell
/// (none where a tile's pixels all shade its whole list).
fn check_few_tiles_shade_their_cells(
    name: &str,
    scene: &Scene,
    frame: &Frame,
    masks: &BinningMasks,
) -> usize {
    let stats = &frame.tile_stats;
    let mut narrower = 0;
    for t in 0..stats.class.len() {
        if !matches!(stats.class[t], Some(TileClass::Few | TileClass::FewEdges)) {
            continue;
        }
        let (tx, ty) = (t as u32 % frame.tiles_x, t as u32 / frame.tiles_x);
        for (c, (x0, y0)) in cells_of(tx, ty) {
            let Some(bounds) = point_bounds(frame, x0, y0, CELL_SIZE) else {
                continue;
            };
            let meeting = |reach| lights_meeting(scene, masks, (x0, y0), bounds, reach);
            let shaded = stats.cell_lights[t * stats.cells as usize + c as usize];
            let least = meeting(0.95)
                .into_iter()
                .filter(|&i| !is_spot(scene, i))
                .count() as u32;
            let most = meeting(1.05).len() as u32;
            assert!(
                (least..=most).contains(&shaded),
                "{name}: cell {c} of few-light tile ({tx}, {ty}) shades {shaded} lights, \
                 {least} to {most} reach its points"
            );
            narrower += usize::from(shaded < stats.lights[t]);
        }
    }
    narrower
}

/// A threshold at which the test scene has tiles of every class at both sample counts: at the
/// default (the list's slots) the dense corner's many-light tiles all hold edges at four
/// samples. The rules do not depend on the threshold.
const EVERY_CLASS_FEW_LIGHTS: u32 = 16;

#[test]
fn every_tile_is_in_the_class_its_contents_need() {
    let gpu = gpu();
    let few = EVERY_CLASS_FEW_LIGHTS;
    for (scene, shadows) in [
        (scene_of_every_class(), false),
        (scene_with_casting_lights(), true),
    ] {
        for msaa in Msaa::ALL {
            let (frame, masks) = classed_frame(
                &gpu,
                &scene,
                msaa,
                Culling::Binned,
                TileClasses::FewLights(few),
            );
            let name = format!("msaa {}, shadows {shadows}", msaa.name());
            assert_eq!(frame.shadows.is_some(), shadows, "{name}");
            let nearer = expected_classes(&scene, &frame, &masks, few, 0.95);
            let farther = expected_classes(&scene, &frame, &masks, few, 1.05);
            let stats = &frame.tile_stats;
            let classed: Vec<(TileClass, bool)> = (0..stats.class.len())
                .map(|t| {
                    let class = stats.class[t].expect("a classed frame names every tile's class");
                    (class, stats.shadowed[t])
                })
                .collect();
            for (tile, got) in classed.iter().enumerate() {
                let want = [nearer[tile], farther[tile]];
                assert!(
                    want.contains(got),
                    "{name}: tile ({}, {}) shaded as {got:?}, its contents need {want:?}",
                    tile as u32 % frame.tiles_x,
                    tile as u32 / frame.tiles_x
                );
            }
            let narrower = check_few_tiles_shade_their_cells(&name, &scene, &frame, &masks);
            assert!(
                narrower > 0,
                "{name}: every few-light tile's cells shade as many lights as its busiest"
            );
            // The bracket decides almost every tile: the test checks classes, not its slack.
            let open = nearer.iter().zip(&farther).filter(|(a, b)| a != b).count();
            assert!(
                open * 20 <= classed.len(),
                "{name}: {open} of {} tiles between two classes",
                classed.len()
            );
            let counts = stats.class_counts();
            for class in TileClass::of(msaa) {
                assert!(
                    counts[class.shader_id() as usize] > 0,
                    "{name}: no tile in class {class:?} ({counts:?})"
                );
            }
            // With shadows, both halves of the lit lists have tiles.
            let lit = |shadowed: bool| {
                let half = classed
                    .iter()
                    .filter(|&&(c, s)| c != TileClass::Ambient && s == shadowed);
                half.count()
            };
            let halves = (lit(false), lit(true));
            assert!(
                halves.0 > 0 && (halves.1 > 0) == shadows,
                "{name}: lit tiles without and with casting lights {halves:?}"
            );
        }
    }
}

#[test]
fn every_class_equals_brute_force_in_every_binned_variant() {
    let gpu = gpu();
    // With shadows, the default threshold and one with tiles of every class in every variant,
    // and the highest (the binned walk past the slots, with lookups) in binned: both halves
    // of every lit list.
    for (scene, shadows) in [
        (scene_of_every_class(), false),
        (scene_with_casting_lights(), true),
    ] {
        for msaa in Msaa::ALL {
            every_case_equals_brute(&gpu, &scene, shadows, msaa);
        }
    }
}

fn every_case_equals_brute(gpu: &GpuContext, scene: &Scene, shadows: bool, msaa: Msaa) {
    let reference = brute(gpu, scene, msaa);
    let mut cases = vec![(Culling::Binned, TileClasses::FewLights(u32::MAX))];
    if !shadows {
        // Every lit tile in the many classes, then unclassed.
        cases.push((Culling::Binned, TileClasses::FewLights(0)));
        cases.push((Culling::Binned, TileClasses::Off));
    }
    // Each variant at the default and at the threshold with tiles of every class.
    for culling in [Culling::Binned, Culling::BinnedDepth, Culling::Clustered] {
        cases.push((culling, TileClasses::default()));
        cases.push((culling, TileClasses::FewLights(EVERY_CLASS_FEW_LIGHTS)));
    }
    for (culling, classes) in cases {
        let (frame, _) = classed_frame(gpu, scene, msaa, culling, classes);
        assert_eq!(frame.shadows.is_some(), shadows);
        let name = format!(
            "classes-{}-{}-msaa{}{}",
            classes.name(),
            culling.name(),
            msaa.name(),
            if shadows { "-shadows" } else { "" }
        );
        compare(&name, &frame, &reference);
        let classed = frame
            .tile_stats
            .class
            .iter()
            .filter(|c| c.is_some())
            .count();
        let want = match classes {
            TileClasses::Off => 0,
            TileClasses::FewLights(_) => frame.tile_stats.class.len(),
        };
        assert_eq!(classed, want, "{name}: tiles with a class");
        // Past its list's slots a few-light tile walks every light binned into its
        // coarse tile: the dense corner has such tiles at the highest threshold.
        if classes == TileClasses::FewLights(u32::MAX) {
            let stats = &frame.tile_stats;
            let walked = (0..stats.class.len()).filter(|&t| {
                matches!(stats.class[t], Some(TileClass::Few | TileClass::FewEdges))
                    && stats.lights[t] > TILE_LIGHT_SLOTS
            });
            assert!(
                walked.count() > 0,
                "{name}: no few-light tile past its slots"
            );
        }
    }
}
