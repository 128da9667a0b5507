//! An X server for the window tests: $DISPLAY if there is one, else a private Xvfb that stops
//! with the test.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};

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
        // -displayfd: Xvfb picks a free display itself (tests start several at once, and a
        // killed server's files are its own to clear) and writes its number once it listens.
        let mut child = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1024x768x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| {
                panic!(
                    "the window tests need an X server: set DISPLAY, or install Xvfb \
                     (apt-get install -y xvfb): {e}"
                )
            });
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let number = line.trim();
        assert!(
            !number.is_empty() && number.bytes().all(|b| b.is_ascii_digit()),
            "Xvfb did not say which display it took: '{line}'"
        );
        Self {
            display: format!(":{number}"),
            child: Some(child),
        }
    }
}

impl Drop for XServer {
    fn drop(&mut self) {
        if let Some(child) = self.child.as_mut() {
            // SIGTERM, so that Xvfb removes its socket and lock file.
            unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
            let _ = child.wait();
        }
    }
}
