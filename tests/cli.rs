//! The `tilelight` CLI's render command: a PNG of the asked size, and the adapter and pass
//! times on stdout.

fn cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_tilelight"))
        .args(args)
        .output()
        .expect("run tilelight")
}

#[test]
fn cli_renders_a_png() {
    let out_path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-render.png");
    let _ = std::fs::remove_file(&out_path);
    let out = cli(&[
        "render",
        "--lights",
        "64",
        "--width",
        "100",
        "--height",
        "60",
        "--mode",
        "brute",
        "--tonemap",
        "reinhard",
        "--ambient",
        "0.1,0.1,0.1",
        "--out",
        out_path.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "stdout: {stdout}\nstderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("adapter: ") && stdout.contains("ms"),
        "{stdout}"
    );
    let image = image::open(&out_path).unwrap();
    assert_eq!((image.width(), image.height()), (100, 60));
}
