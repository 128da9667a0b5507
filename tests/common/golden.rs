//! Golden-image comparison: one place for the limits, blessing and failure artefacts.
//!
//! `TILELIGHT_BLESS=1` (or `all`) rewrites every golden a test run renders;
//! `TILELIGHT_BLESS=name,name` only those; under CI (`CI` set) it is refused. Without it a
//! missing golden is a failure, never written silently.

use std::path::{Path, PathBuf};

/// The limits, and what bounds them. Goldens are rendered on lavapipe, and CI renders on
/// lavapipe too, where the output is reproducible bit for bit; another GPU rounds floats and
/// rasterises edges a little differently, which moves isolated edge pixels by a few steps and
/// the FLIP mean by well under 0.001. A real change to the lighting (a moved light, a doubled
/// shininess, a lost light) moves hundreds of pixels by far more: see the perturbation tests
/// (`tests/golden.rs`, `comparison_catches_*`).
pub const FLIP_MEAN_LIMIT: f32 = 0.005;
/// Pixels whose largest channel difference exceeds this many 8-bit steps count as different...
pub const STEP_TOLERANCE: u8 = 4;
/// ...and at most this fraction of the image may differ.
pub const DIFFERING_FRACTION_LIMIT: f64 = 0.002;

/// How two images compare.
#[derive(Debug, Clone, Copy)]
pub struct Comparison {
    pub flip_mean: f32,
    pub differing_fraction: f64,
}

impl Comparison {
    pub fn passes(&self) -> bool {
        self.flip_mean <= FLIP_MEAN_LIMIT && self.differing_fraction <= DIFFERING_FRACTION_LIMIT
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
    let differing = expected
        .pixels()
        .zip(actual.pixels())
        .filter(|(a, b)| (0..3).any(|c| a.0[c].abs_diff(b.0[c]) > STEP_TOLERANCE))
        .count();
    let map =
        image::RgbImage::from_raw(w, h, error.apply_color_lut(&nv_flip::magma_lut()).to_vec())
            .expect("FLIP map size");
    (
        Comparison {
            flip_mean,
            differing_fraction: differing as f64 / f64::from(w * h),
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
        "golden {name}: FLIP mean {:.5}, {:.3}% of pixels more than {STEP_TOLERANCE} steps apart",
        comparison.flip_mean,
        comparison.differing_fraction * 100.0
    );
    if !comparison.passes() {
        let dir = failure_dir();
        let actual_path = dir.join(format!("{name}.actual.png"));
        let diff_path = dir.join(format!("{name}.diff.png"));
        actual.save(&actual_path).expect("write actual");
        map.save(&diff_path).expect("write diff");
        panic!(
            "{name} differs from its golden: FLIP mean {:.4} (limit {FLIP_MEAN_LIMIT}), {:.2}% of \
             pixels more than {STEP_TOLERANCE} steps apart (limit {:.2}%); actual {}, FLIP map {}",
            comparison.flip_mean,
            comparison.differing_fraction * 100.0,
            DIFFERING_FRACTION_LIMIT * 100.0,
            actual_path.display(),
            diff_path.display()
        );
    }
}
