//! `--trace` writes the GPU scopes of every rendered frame as a Chrome trace (JSON trace
//! events, the format Perfetto and chrome://tracing open): one complete event per GPU pass and
//! frame, named as the passes (the lighting pass's lists of classed tiles as its own), in
//! order.

use std::path::Path;
use std::process::Command;

use tilelight::render::timing::Pass;
use tilelight::render::{ClassList, Msaa};

fn events(path: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(path).unwrap();
    let trace: serde_json::Value = serde_json::from_str(&text).expect("the trace is JSON");
    trace["traceEvents"]
        .as_array()
        .expect("traceEvents")
        .clone()
}

/// Complete ("X") events with a name, a start, a duration and a process and thread id, the
/// passes of each frame one after the other: with the default (binned) culling and tile
/// classes, the binning pass first, the classification before the lighting, and the lighting
/// a GPU pass a list of classed tiles (four samples, no shadow views: one half of each).
fn check_frames(events: &[serde_json::Value], frames: usize) {
    let pass = |pass: Pass| pass.scope().to_string();
    let lists =
        ClassList::of(Msaa::X4).map(|list| format!("{}::{}", pass(Pass::Lighting), list.name()));
    let scopes: Vec<String> = [
        pass(Pass::Binning),
        pass(Pass::GBuffer),
        pass(Pass::Classify),
    ]
    .into_iter()
    .chain(lists)
    .chain([pass(Pass::Present)])
    .collect();
    assert_eq!(events.len(), frames * scopes.len(), "{events:?}");
    let mut last_end = f64::MIN;
    for (i, event) in events.iter().enumerate() {
        assert_eq!(event["ph"], "X", "{event}");
        assert_eq!(event["name"], scopes[i % scopes.len()].as_str(), "{event}");
        assert!(event["pid"].is_u64() && event["tid"].is_u64(), "{event}");
        let (ts, dur) = (
            event["ts"].as_f64().unwrap(),
            event["dur"].as_f64().unwrap(),
        );
        assert!(dur > 0.0, "{event}");
        // Passes run in order: each starts once the one before it has ended.
        assert!(
            ts >= last_end - 1.0,
            "{event} starts before the previous pass ended"
        );
        last_end = ts + dur;
    }
}

#[test]
fn render_and_stress_write_chrome_traces() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("trace");
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("render.json");
    let out = Command::new(env!("CARGO_BIN_EXE_tilelight"))
        .args([
            "render", "--width", "64", "--height", "48", "--lights", "32", "--out",
        ])
        .arg(dir.join("render.png"))
        .arg("--trace")
        .arg(&trace)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The render command draws two frames: one to warm up, one timed.
    check_frames(&events(&trace), 2);

    let trace = dir.join("stress.json");
    let out = Command::new(env!("CARGO_BIN_EXE_stress"))
        .args([
            "--headless",
            "--lights",
            "64",
            "--width",
            "64",
            "--height",
            "48",
        ])
        .args(["--frames", "5", "--trace"])
        .arg(&trace)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    check_frames(&events(&trace), 5);
}
