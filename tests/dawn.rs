//! Every shader variant compiles with Tint, the WGSL compiler of Dawn and Chromium, which runs
//! WGSL's uniformity analysis (naga does not): a module naga accepts may still be refused by a
//! browser. Dawn runs through its Node bindings (npm `webgpu`, installed by `.ci/run` into
//! tests/web) on SwiftShader.

use std::path::Path;
use std::process::Command;

use tilelight::render::shaders::ShaderVariant;

const SWIFTSHADER_ICD: &str = "/usr/lib/chromium/vk_swiftshader_icd.json";

#[test]
fn every_shader_variant_compiles_with_tint() {
    let web = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/web");
    assert!(
        web.join("node_modules/webgpu").is_dir(),
        "Dawn's Node bindings are missing: run `npm ci --prefix tests/web` (Node.js 20 or later)"
    );
    assert!(
        Path::new(SWIFTSHADER_ICD).is_file(),
        "SwiftShader is missing ({SWIFTSHADER_ICD}): apt-get install -y chromium-common"
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("wgsl-for-tint");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let variants = ShaderVariant::all();
    for variant in &variants {
        let name: String = variant
            .label()
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        std::fs::write(dir.join(format!("{name}.wgsl")), variant.source()).unwrap();
    }
    let out = Command::new("node")
        .arg(web.join("compile_shaders.mjs"))
        .arg(&dir)
        .env("VK_ICD_FILENAMES", SWIFTSHADER_ICD)
        .output()
        .expect("running node (Node.js 20 or later is needed for the Tint check)");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "Tint refused a shader:\n{stdout}\n{stderr}"
    );
    // Every module was compiled, and none has an error.
    assert_eq!(
        stdout.matches(": 0 errors").count(),
        variants.len(),
        "{stdout}"
    );
}
