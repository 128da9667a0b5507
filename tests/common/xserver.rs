//! An X server for the window tests: $DISPLAY if there is one, else a private Xvfb that stops
//! with the test.

use std::path::Path;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// $DISPLAY if there is one, else a private Xvfb.
pub struct XServer {
    pub display: String,
    child: Option<Child>,
}

impl XServer {
    pub fn start() -> Self {
        if let Some(display) = std::env::var("DISPLAY").ok().filter(|d| !d.is_empty()) {
            return Self {
                display,
                child: None,
            };
        }
        for n in 90..110 {
            if Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() {
                continue;
            }
            let mut child = Command::new("Xvfb")
                .args([format!(":{n}"), "-screen".into(), "0".into(), "1024x768x24".into(), "-nolisten".into(), "tcp".into()])
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn()
                .unwrap_or_else(|e| panic!("the window test needs an X server: set DISPLAY, or install Xvfb (apt-get install -y xvfb): {e}"));
            let started = Instant::now();
            while started.elapsed() < Duration::from_secs(10) {
                if Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() {
                    return Self {
                        display: format!(":{n}"),
                        child: Some(child),
                    };
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            // This one never came up: stop it and try the next display.
            let _ = child.kill();
            let _ = child.wait();
        }
        panic!("could not start Xvfb on any of displays :90 to :109");
    }
}

impl Drop for XServer {
    fn drop(&mut self) {
        if let Some(child) = self.child.as_mut() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}
