//! The web build in a real browser: headless Chromium (Debian's) with WebGPU on SwiftShader
//! loads examples/web, renders the stress scene at a fixed size, light count, seed and time,
//! and its canvas matches the native renderer's frame of the same configuration on the same
//! driver, at one sample a pixel and at four (with 16 shadowed lights), both with Phong, and with
//! a dropped glTF file of alpha-blended glass at four (shadowed too), which both shade with the
//! metallic-roughness model (a file's default). The page must log no error, throw nothing, and
//! show the importer's message for each broken glTF file while it keeps rendering
//! (tests/web/browser_test.mjs drives it).

mod common;

use std::path::Path;
use std::process::Command;

use common::golden::{compare, Allowance};

const SWIFTSHADER_ICD: &str = "/usr/lib/chromium/vk_swiftshader_icd.json";

fn run(command: &mut Command, what: &str) -> String {
    let out = command
        .output()
        .unwrap_or_else(|e| panic!("{what}: could not start: {e}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{what} failed:\n{text}");
    text
}

#[test]
fn the_web_build_renders_in_chromium_as_natively() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let web_tests = root.join("tests/web");
    assert!(
        Path::new("/usr/bin/chromium").is_file(),
        "the browser test needs Chromium: apt-get install -y chromium"
    );
    assert!(
        web_tests.join("node_modules/puppeteer-core").is_dir(),
        "the browser test needs puppeteer-core: npm ci --prefix tests/web"
    );
    // The page's wasm module (wasm32 target and wasm-bindgen-cli, see examples/web/build.sh).
    run(
        Command::new("bash").arg(root.join("examples/web/build.sh")),
        "building the web page (rustup target add wasm32-unknown-unknown; cargo install \
         wasm-bindgen-cli --version 0.2.130)",
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("browser");
    std::fs::create_dir_all(&dir).unwrap();
    let web_png = dir.join("web.png");
    let log = run(
        Command::new("node")
            .arg(web_tests.join("browser_test.mjs"))
            .arg(root.join("examples/web"))
            .arg(&web_png)
            // Malformed JSON, and a file the gltf crate itself would panic on.
            .arg(format!(
                "{},{}",
                root.join("tests/fixtures/malformed.gltf").display(),
                root.join("tests/fixtures/image_without_source.gltf")
                    .display()
            ))
            .arg(root.join(GLASS)),
        "the browser test",
    );
    println!("{log}");
    // At four samples the page casts shadows from its 16 most important lights.
    for (msaa, shadows) in [("1", "marked"), ("4", "16")] {
        compare_with_native(&web_png, &dir, msaa, shadows, "builtin:boxes");
    }
    // The glass file is dropped on the four-sample page: its 16 most important lights cast.
    compare_with_native(&web_png, &dir, "4", "16", GLASS);
}

/// The glass scene the page is given: every alpha mode, blended panels over a checkered wall.
const GLASS: &str = "tests/fixtures/alpha_blend_modes.gltf";

/// The page's frame of `scene` at `msaa` samples with `shadows` against the native one of the
/// same configuration.
fn compare_with_native(web_png: &Path, dir: &Path, msaa: &str, shadows: &str, scene: &str) {
    let glass = scene == GLASS;
    let web_png = match (msaa, glass) {
        (_, true) => web_png.with_file_name("web-glass.png"),
        ("1", _) => web_png.to_path_buf(),
        _ => web_png.with_file_name(format!("web-msaa{msaa}.png")),
    };
    // The same frame natively, on the same driver: the scene, 256 lights of seed 3, the
    // animation at t = 0.
    let native_png = match glass {
        true => dir.join("native-glass.png"),
        false => dir.join(format!("native-msaa{msaa}.png")),
    };
    let scene = match glass {
        true => Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(scene)
            .display()
            .to_string(),
        false => scene.to_string(),
    };
    run(
        Command::new(env!("CARGO_BIN_EXE_stress"))
            .args([
                "--headless",
                "--lights",
                "256",
                "--seed",
                "3",
                "--width",
                "320",
            ])
            .args([
                "--height",
                "180",
                "--frames",
                "1",
                "--msaa",
                msaa,
                "--shadows",
                shadows,
                "--scene",
                &scene,
                "--screenshot",
            ])
            .arg(&native_png)
            .env("VK_ICD_FILENAMES", SWIFTSHADER_ICD),
        "the native frame",
    );
    let web = image::open(&web_png).unwrap().to_rgba8();
    // Something was drawn: the lit scene, not a blank canvas.
    let lit = web
        .pixels()
        .filter(|p| p.0[..3].iter().any(|&c| c > 40))
        .count();
    assert!(
        lit * 10 > (web.width() * web.height()) as usize,
        "the canvas is nearly blank"
    );
    let native = image::open(&native_png).unwrap().to_rgba8();
    let (comparison, _) = compare(&native, &web);
    // The browser's canvas is Bgra8Unorm, so the present shader encodes sRGB itself, where the
    // native image's Rgba8UnormSrgb target encodes in hardware: values may round to the
    // neighbouring 8-bit step. Nothing else differs, so the images agree as a golden redrawn
    // by its own driver must (`Allowance::SAME_DRIVER`).
    println!(
        "web against native, {scene} at {msaa} sample(s): FLIP mean {:.5}, {:.3}% of pixels more than 4 steps apart",
        comparison.flip_mean,
        comparison.differing_fraction * 100.0
    );
    assert!(
        comparison.passes(&Allowance::SAME_DRIVER),
        "the browser's frame at {msaa} sample(s) differs from the native one: FLIP mean {:.4}, \
         {:.2}% of pixels more than 4 steps apart; see {} and {}",
        comparison.flip_mean,
        comparison.differing_fraction * 100.0,
        web_png.display(),
        native_png.display()
    );
}
