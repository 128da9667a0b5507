//! The stress binary: a short headless run whose JSON figures must be sane, light counts up to
//! 65,536 and a clear error beyond the device's limit, and a real window under X that survives
//! a resize and a lost device, takes its control panel's changes, and ends when it is
//! destroyed from outside.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use common::xserver::XServer;

fn stress(args: &[&str], display: Option<&str>) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_stress"));
    command.args(args);
    if let Some(display) = display {
        command.env("DISPLAY", display);
    }
    command.output().expect("run stress")
}

fn tmp(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(name)
}

#[test]
fn headless_run_reports_sane_figures() {
    let (json, shot) = (tmp("stress.json"), tmp("stress.png"));
    let _ = (std::fs::remove_file(&json), std::fs::remove_file(&shot));
    let out = stress(
        &[
            "--headless",
            "--lights",
            "512",
            "--frames",
            "6",
            "--width",
            "200",
            "--height",
            "120",
            "--json",
            json.to_str().unwrap(),
            "--screenshot",
            shot.to_str().unwrap(),
        ],
        None,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("lighting (GPU)") && stdout.contains("lights per tile"),
        "{stdout}"
    );
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(report["frames"], 6);
    assert_eq!(report["lights"], 512);
    assert_eq!(
        report["timing_source"], "gpu timestamps",
        "lavapipe has timestamp queries"
    );
    for pass in [
        "gbuffer_ms",
        "lighting_ms",
        "present_ms",
        "frame_ms",
        "light_update_ms",
    ] {
        let (median, p95) = (
            report[pass]["median"].as_f64().unwrap(),
            report[pass]["p95"].as_f64().unwrap(),
        );
        assert!(
            median.is_finite() && median >= 0.0 && p95 >= median,
            "{pass}: {median} / {p95}"
        );
        assert!(
            median < 60_000.0,
            "{pass}: {median} ms is not a plausible figure"
        );
    }
    let lighting = report["lighting_ms"]["median"].as_f64().unwrap();
    assert!(lighting > 0.0);
    // The default frame classes its tiles (binned, four samples): each list's time, a GPU pass
    // of its own, is part of the lighting pass's in every frame, so its median is no more.
    for list in tilelight::render::ClassList::ALL {
        let median = report[format!("{}_list_ms", list.name())]["median"].as_f64();
        assert!(
            median.is_some_and(|ms| ms >= 0.0 && ms <= lighting),
            "{}: {median:?} against lighting {lighting}",
            list.name()
        );
        assert!(
            stdout.contains(&format!("  {} list (GPU)", list.name())),
            "{stdout}"
        );
    }
    let (mean, max) = (
        report["lights_per_tile_mean"].as_f64().unwrap(),
        report["lights_per_tile_max"].as_u64().unwrap(),
    );
    assert!(
        mean > 0.0 && mean <= max as f64 && max <= 512,
        "lights per tile: mean {mean}, max {max}"
    );
    let image = image::open(&shot).unwrap();
    assert_eq!((image.width(), image.height()), (200, 120));
}

#[test]
fn stress_measures_wall_time_for_a_few_frames() {
    let json = tmp("stress-wall-time.json");
    let out = stress(
        &[
            "--headless",
            "--lights",
            "64",
            "--width",
            "64",
            "--height",
            "48",
            "--frames",
            "2",
            "--json",
            json.to_str().unwrap(),
        ],
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let median = report["frame_ms"]["median"].as_f64().unwrap();
    assert!(median > 0.0, "frame time of two frames: {median}");
    assert_eq!(report["frames"], 2);
}

#[test]
fn sixty_five_thousand_lights_work_and_more_than_the_device_holds_is_an_error() {
    let out = stress(
        &[
            "--headless",
            "--lights",
            "65536",
            "--frames",
            "2",
            "--width",
            "64",
            "--height",
            "48",
            "--view",
            "heatmap",
        ],
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("65536 lights"));

    let out = stress(
        &["--headless", "--lights", "200000000", "--frames", "1"],
        None,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("200000000 lights need")
            && stderr.contains("above this device's storage buffer limit")
            && stderr.contains("lights)"),
        "{stderr}"
    );
}

#[test]
fn bad_arguments_exit_1() {
    for args in [
        &["--tile", "12"][..],
        &["--mode", "fast"],
        &["--view", "depth"],
        &["--lights", "-1"],
    ] {
        let out = stress(args, None);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    }
}

#[test]
fn window_presents_frames_to_a_real_surface_and_survives_a_resize() {
    let x = XServer::start();
    let out = stress(
        &[
            "--lights",
            "256",
            "--width",
            "320",
            "--height",
            "240",
            "--frames",
            "40",
            "--resize-at",
            "10",
        ],
        Some(&x.display),
    );
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(
        out.status.success(),
        "stress in a window failed:\n{stdout}\n{stderr}"
    );
    assert!(stdout.contains("presented 40 frames"), "{stdout}");
    assert!(
        stdout.contains("resized to 240x180"),
        "the window did not resize: {stdout}"
    );
    assert!(!stderr.contains("alidation"), "{stderr}");
}

#[test]
fn the_window_recovers_from_a_lost_device() {
    let x = XServer::start();
    let out = stress(
        &[
            "--lights",
            "128",
            "--width",
            "160",
            "--height",
            "120",
            "--frames",
            "30",
            "--lose-device-at",
            "5",
        ],
        Some(&x.display),
    );
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("recovered from a lost device (Destroyed)"),
        "{stdout}"
    );
    // A second adapter line: a new device was made, and frames went on after it.
    assert_eq!(stdout.matches("adapter: ").count(), 2, "{stdout}");
    assert!(stdout.contains("presented 30 frames"), "{stdout}");
}

#[test]
fn a_window_destroyed_from_outside_ends_the_process() {
    let x = XServer::start();
    // Its stderr goes to a file, so that a failure says why the process ended.
    let log = Path::new(env!("CARGO_TARGET_TMPDIR")).join("stress-destroyed-window.log");
    let mut child = Command::new(env!("CARGO_BIN_EXE_stress"))
        .args(["--lights", "64", "--width", "160", "--height", "120"])
        .env("DISPLAY", &x.display)
        .stdout(std::process::Stdio::null())
        .stderr(std::fs::File::create(&log).unwrap())
        .spawn()
        .unwrap();
    let xdotool = |args: &[&str]| {
        Command::new("xdotool")
            .args(args)
            .env("DISPLAY", &x.display)
            .output()
            .unwrap_or_else(|e| panic!("this test needs xdotool (apt-get install -y xdotool): {e}"))
    };
    // The window, once it is mapped.
    let started = Instant::now();
    let window = loop {
        let found = xdotool(&["search", "--name", "tilelight stress"]);
        let id = String::from_utf8_lossy(&found.stdout).trim().to_owned();
        if !id.is_empty() {
            break id.lines().next().unwrap().to_owned();
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the window never appeared"
        );
        std::thread::sleep(Duration::from_millis(200));
    };
    std::thread::sleep(Duration::from_secs(1));
    // XDestroyWindow, not a close request.
    assert!(xdotool(&["windowclose", &window]).status.success());
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("stress still runs 30 s after its window was destroyed");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(
        status.success(),
        "{status}: {}",
        std::fs::read_to_string(&log).unwrap_or_default()
    );
}

#[test]
fn a_short_soak_changes_everything_and_memory_holds() {
    // Four cycles of the schedule: every light count from 0 to 65,536, sizes from 1x1 to
    // 1920x1080, every shading, the built-in scene and a glTF file, two frames a step; the
    // third and fourth are each held to the second.
    let out = stress(&["--headless", "--soak", "4", "--frames", "2"], None);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stdout}\n{stderr}");
    for cycle in 1..=4 {
        assert!(
            stdout.contains(&format!("cycle {cycle}/4: 16 frames")),
            "{stdout}"
        );
    }
    assert!(stdout.contains("soak passed: 4 cycles"), "{stdout}");
}

#[test]
fn the_panel_changes_the_light_count_the_culling_the_classes_the_shadows_and_the_model_and_the_frame_follows(
) {
    let x = XServer::start();
    // The panel's changes go through the window's one path for them, whoever asks: the panel's
    // widgets, the keys, or --panel-action.
    let out = stress(
        &[
            "--lights",
            "256",
            "--width",
            "480",
            "--height",
            "300",
            "--frames",
            "30",
            "--panel-action",
            "10:lights=1024",
            "--panel-action",
            "15:classes=off",
            "--panel-action",
            "20:culling=flat",
            "--panel-action",
            "25:shadows=16",
            "--panel-action",
            "28:brdf=pbr",
        ],
        Some(&x.display),
    );
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stdout}\n{stderr}");
    // What each frame drew, printed when it changes.
    let drawn: Vec<&str> = stdout.lines().filter(|l| l.starts_with("frame ")).collect();
    assert_eq!(
        drawn,
        [
            "frame 0: 256 lights, tiled/binned phong, classes 64, shadows marked",
            "frame 10: 1024 lights, tiled/binned phong, classes 64, shadows marked",
            "frame 15: 1024 lights, tiled/binned phong, classes off, shadows marked",
            "frame 20: 1024 lights, tiled/flat phong, classes off, shadows marked",
            "frame 25: 1024 lights, tiled/flat phong, classes off, shadows 16",
            "frame 28: 1024 lights, tiled/flat pbr, classes off, shadows 16",
        ],
        "{stdout}"
    );
    assert!(
        !stderr.contains("alidation") && !stderr.contains("panicked"),
        "{stderr}"
    );
}
