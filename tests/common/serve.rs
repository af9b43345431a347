//! `polebench serve` started for a test: on a free port of the loopback, stopped when dropped.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};

/// A child process killed when dropped, so that a failing assertion leaves nothing running.
pub struct Killed(pub Child);
impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The server on a free port of the loopback; its URL from the first line it prints.
pub fn serve(runs: &Path) -> (Killed, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_polebench"))
        .args(["serve", "--port", "0", "--runs"])
        .arg(runs)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_else(|| panic!("no URL in {line:?}"));
    assert!(url.starts_with("http://127.0.0.1:"), "not on the loopback: {line}");
    (Killed(child), url.trim_end_matches('/').to_string())
}
