//! Running a test on SwiftShader: the Vulkan loader picks its drivers when a process starts, so
//! a test runs itself again in a child process with `VK_ICD_FILENAMES` naming SwiftShader, and
//! the child renders.

use std::process::Command;

/// SwiftShader's Vulkan driver manifest, from Debian's `chromium-common`.
pub const SWIFTSHADER_ICD: &str = "/usr/lib/chromium/vk_swiftshader_icd.json";

/// Whether this process is the child, on SwiftShader.
pub fn in_child() -> bool {
    std::env::var_os("VK_ICD_FILENAMES").is_some_and(|v| v == SWIFTSHADER_ICD)
}

/// Runs test `name` of this test binary again on SwiftShader and fails with its log unless it
/// passed there; the child must print `adapter: ` and the adapter's summary.
pub fn run_in_child(name: &str) {
    run_child(&["--exact", name]);
}

/// Runs every test of this test binary but those in `skip` again on SwiftShader, and fails
/// with the log unless they passed there; one must print `adapter: ` and the adapter's summary.
pub fn run_all_in_child(skip: &[&str]) {
    let mut filter = vec!["--exact"];
    for name in skip {
        filter.extend(["--skip", name]);
    }
    run_child(&filter);
}

fn run_child(filter: &[&str]) {
    assert!(
        std::path::Path::new(SWIFTSHADER_ICD).exists(),
        "SwiftShader is missing: {SWIFTSHADER_ICD} (on Debian: apt-get install -y chromium-common)"
    );
    let output = Command::new(std::env::current_exe().expect("the test binary"))
        .args(filter)
        .args(["--nocapture", "--test-threads=1"])
        .env("VK_ICD_FILENAMES", SWIFTSHADER_ICD)
        .output()
        .expect("run the test again on SwiftShader");
    let log = String::from_utf8_lossy(&output.stdout) + String::from_utf8_lossy(&output.stderr);
    println!("{log}");
    assert!(output.status.success(), "on SwiftShader:\n{log}");
    assert!(
        log.contains("adapter: SwiftShader"),
        "the child did not run on SwiftShader:\n{log}"
    );
}
