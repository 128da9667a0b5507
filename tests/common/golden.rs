//! Golden-image comparison: one place for the limits, blessing and failure artefacts.
//!
//! `TILELIGHT_BLESS=1` (or `all`) rewrites every golden a test run renders;
//! `TILELIGHT_BLESS=name,name` only those; under CI (`CI` set) it is refused. Without it a
//! missing golden is a failure, never written silently. Each golden is held to the allowance
//! of the driver drawing it (`allowance`).

use std::path::{Path, PathBuf};

/// Pixels whose largest channel difference exceeds this many 8-bit steps count as different.
pub const STEP_TOLERANCE: u8 = 4;

/// How far an image may be from its golden: FLIP's mean, the share of pixels more than
/// `STEP_TOLERANCE` steps apart, and the largest step any pixel may be apart.
#[derive(Debug, Clone, Copy)]
pub struct Allowance {
    pub flip_mean: f32,
    pub differing_fraction: f64,
    pub max_step: u8,
}

impl Allowance {
    /// An image drawn again by the driver that drew its golden. The goldens are lavapipe's,
    /// which redraws every one of them bit for bit (FLIP mean 0, no pixel a step apart); the
    /// margin is for a CPU of another vector width (llvmpipe picks its width from the CPU).
    /// A lost light, a doubled shininess, a light moved by three pixels and a quarter-pixel
    /// shift each fail it (`tests/golden.rs`, `comparison_catches_*`).
    pub const SAME_DRIVER: Self = Self {
        flip_mean: 0.001,
        differing_fraction: 0.0005,
        max_step: 16,
    };
}

/// What each golden needs on SwiftShader, which rounds, rasterises and filters textures its
/// own way: its FLIP mean, share of pixels more than 4 steps apart and largest step as
/// measured on SwiftShader Device (Subzero), each with half as much again for margin. Measured
/// with `TILELIGHT_GOLDEN_REPORT=1 VK_ICD_FILENAMES=/usr/lib/chromium/vk_swiftshader_icd.json
/// cargo test --test golden -- --nocapture`.
const ON_SWIFTSHADER: &[(&str, Allowance)] = &[
    ("ambient_only", allow(0.0035, 0.00141, 113)),
    ("asset_colonnade", allow(0.018, 0.07, 255)),
    ("asset_showcase", allow(0.0107, 0.0043, 255)),
    ("colour_cubes", allow(0.0026, 0.00071, 255)),
    ("directional", allow(0.035, 0.00032, 168)),
    ("double_sided_back_face", allow(0.0068, 0.00054, 255)),
    ("heatmap", allow(0.0131, 0.015, 47)),
    ("light_markers", allow(0.0104, 0.002, 104)),
    ("msaa_classes", allow(0.0087, 0.00134, 44)),
    ("msaa_edges", allow(0.017, 0.0026, 255)),
    ("msaa_heatmap", allow(0.00126, 0.0001, 2)),
    ("msaa_lit", allow(0.0105, 0.0032, 65)),
    ("msaa_markers", allow(0.0113, 0.0046, 65)),
    ("odd_resolution", allow(0.0142, 0.0075, 150)),
    ("pbr_metal_and_dielectrics", allow(0.0129, 0.00086, 255)),
    ("point_range_edge", allow(0.0052, 0.00039, 24)),
    ("random_2000", allow(0.0099, 0.0034, 117)),
    ("smooth_vs_hard", allow(0.0059, 0.00063, 128)),
    ("specular_view_a", allow(0.0067, 0.00024, 117)),
    ("specular_view_b", allow(0.0073, 0.00117, 255)),
    ("spot_cones", allow(0.0046, 0.00054, 158)),
    ("three_lights", allow(0.0073, 0.0001, 2)),
    ("tonemap_aces", allow(0.0114, 0.0054, 255)),
    ("tonemap_none", allow(0.0091, 0.005, 255)),
    ("tonemap_reinhard", allow(0.017, 0.0044, 255)),
];

/// A table row's allowance: FLIP mean, share of pixels more than 4 steps apart, largest step.
const fn allow(flip_mean: f32, differing_fraction: f64, max_step: u8) -> Allowance {
    Allowance {
        flip_mean,
        differing_fraction,
        max_step,
    }
}

/// The allowance of golden `name` on the driver this process renders with: lavapipe's own
/// (`Allowance::SAME_DRIVER`) unless the process runs on SwiftShader (`common::swiftshader`).
pub fn allowance(name: &str) -> Allowance {
    if !super::swiftshader::in_child() {
        return Allowance::SAME_DRIVER;
    }
    ON_SWIFTSHADER
        .iter()
        .find(|(golden, _)| *golden == name)
        .map(|(_, allowance)| *allowance)
        .unwrap_or_else(|| panic!("golden {name} has no SwiftShader allowance: measure it"))
}

/// How two images compare.
#[derive(Debug, Clone, Copy)]
pub struct Comparison {
    pub flip_mean: f32,
    pub differing_fraction: f64,
    /// The largest channel difference of any pixel, in 8-bit steps.
    pub max_step: u8,
}

impl Comparison {
    pub fn passes(&self, allowance: &Allowance) -> bool {
        self.flip_mean <= allowance.flip_mean
            && self.differing_fraction <= allowance.differing_fraction
            && self.max_step <= allowance.max_step
    }
}

fn rgb(image: &image::RgbaImage) -> Vec<u8> {
    image
        .pixels()
        .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
        .collect()
}

/// Compares `actual` with `expected`; also returns FLIP's error map as an image.
pub fn compare(
    expected: &image::RgbaImage,
    actual: &image::RgbaImage,
) -> (Comparison, image::RgbImage) {
    assert_eq!(
        expected.dimensions(),
        actual.dimensions(),
        "image sizes differ"
    );
    let (w, h) = expected.dimensions();
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(expected)),
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(actual)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let flip_mean = nv_flip::FlipPool::from_image(&error).mean();
    let steps: Vec<u8> = expected
        .pixels()
        .zip(actual.pixels())
        .map(|(a, b)| (0..3).map(|c| a.0[c].abs_diff(b.0[c])).max().unwrap_or(0))
        .collect();
    let differing = steps.iter().filter(|&&step| step > STEP_TOLERANCE).count();
    let map =
        image::RgbImage::from_raw(w, h, error.apply_color_lut(&nv_flip::magma_lut()).to_vec())
            .expect("FLIP map size");
    (
        Comparison {
            flip_mean,
            differing_fraction: differing as f64 / f64::from(w * h),
            max_step: steps.iter().copied().max().unwrap_or(0),
        },
        map,
    )
}

/// Whether this run rewrites golden `name`. Refused under CI (the `CI` variable set), where a
/// blessing would make every golden pass.
fn blessing(name: &str) -> bool {
    let bless = std::env::var("TILELIGHT_BLESS");
    assert!(
        bless.is_err() || std::env::var_os("CI").is_none(),
        "TILELIGHT_BLESS is set under CI: goldens are blessed on a developer's machine, never in CI"
    );
    match bless {
        Ok(v) if v == "1" || v == "all" => true,
        Ok(v) => v.split(',').any(|n| n.trim() == name),
        Err(_) => false,
    }
}

pub fn golden_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"))
}

fn failure_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden");
    std::fs::create_dir_all(&dir).expect("create target/tmp/golden");
    dir
}

/// Checks `actual` against tests/golden/`name`.png, or writes it there when blessing.
pub fn check(name: &str, actual: &image::RgbaImage) {
    let path = golden_path(name);
    if blessing(name) {
        actual.save(&path).expect("write golden");
        println!("blessed {}", path.display());
        return;
    }
    let expected = match image::open(&path) {
        Ok(image) => image.to_rgba8(),
        Err(e) => {
            let actual_path = failure_dir().join(format!("{name}.actual.png"));
            actual.save(&actual_path).expect("write actual");
            panic!(
                "golden {} is missing or unreadable ({e}); the render is at {}. Look at it, then \
                 bless it with TILELIGHT_BLESS={name} cargo test",
                path.display(),
                actual_path.display()
            );
        }
    };
    let (comparison, map) = compare(&expected, actual);
    println!(
        "golden {name}: FLIP mean {:.5}, {:.3}% of pixels more than {STEP_TOLERANCE} steps apart, \
         {} steps at most",
        comparison.flip_mean,
        comparison.differing_fraction * 100.0,
        comparison.max_step
    );
    if reporting() {
        return;
    }
    let allowance = allowance(name);
    if !comparison.passes(&allowance) {
        let dir = failure_dir();
        let actual_path = dir.join(format!("{name}.actual.png"));
        let diff_path = dir.join(format!("{name}.diff.png"));
        actual.save(&actual_path).expect("write actual");
        map.save(&diff_path).expect("write diff");
        panic!(
            "{name} differs from its golden: {comparison:?}, allowed {allowance:?}; actual {}, \
             FLIP map {}",
            actual_path.display(),
            diff_path.display()
        );
    }
}

/// `TILELIGHT_GOLDEN_REPORT=1`: print every comparison and fail none, to measure what a
/// driver needs. Refused under CI, like blessing.
fn reporting() -> bool {
    let report = std::env::var_os("TILELIGHT_GOLDEN_REPORT").is_some();
    assert!(
        !report || std::env::var_os("CI").is_none(),
        "TILELIGHT_GOLDEN_REPORT is set under CI: it would make every golden pass"
    );
    report
}
