//! The `tilelight` CLI's render command: a PNG of the asked size, and the adapter and pass
//! times on stdout; the shading model each scene gets; and the README's test command is the
//! one CI runs.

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

/// A built-in scene is shaded with Phong and a glTF file with metallic-roughness unless
/// `--brdf` says otherwise; an unknown model is refused by name.
#[test]
fn the_shading_model_follows_the_scene_unless_asked() {
    let out_path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-brdf.png");
    let out = out_path.to_str().unwrap();
    let showcase = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/showcase.glb");
    let small = ["--width", "48", "--height", "32", "--out", out];
    for (scene, brdf, want) in [
        (&["--lights", "8"][..], None, "tiled/binned phong"),
        (&["--lights", "8"][..], Some("pbr"), "tiled/binned pbr"),
        (&[showcase][..], None, "tiled/binned pbr"),
        (&[showcase][..], Some("phong"), "tiled/binned phong"),
    ] {
        let mut args = vec!["render"];
        args.extend(scene);
        args.extend(small);
        if let Some(brdf) = brdf {
            args.extend(["--brdf", brdf]);
        }
        let run = cli(&args);
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(
            run.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        assert!(
            stdout.contains(want),
            "{args:?}: expected '{want}' in {stdout}"
        );
    }
    let run = cli(&["render", "--brdf", "lambert", "--out", out]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(
        stderr.contains("brdf must be one of phong, pbr"),
        "{stderr}"
    );
}

#[test]
fn ci_runs_the_readme_test_command() {
    // CI runs .ci/run from a clean clone on a fresh machine: that is the test that the README's
    // command alone takes a clone to green tests. This holds the two to the same command.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let section = readme
        .split("## Run the tests")
        .nth(1)
        .expect("the README has a 'Run the tests' section");
    let command = section
        .split("```sh\n")
        .nth(1)
        .and_then(|block| block.lines().next())
        .expect("the section opens with a sh block")
        .trim();
    let ci = std::fs::read_to_string(root.join(".ci/run")).unwrap();
    // Its commands, without comments: the README's is the only one that runs cargo (the rest
    // set up the environment and check what the tests left behind).
    let runs: Vec<&str> = ci
        .lines()
        .map(str::trim)
        .filter(|l| !l.starts_with('#') && l.contains("cargo"))
        .collect();
    assert_eq!(
        runs,
        [command],
        ".ci/run runs {runs:?}, the README says '{command}'"
    );
}
