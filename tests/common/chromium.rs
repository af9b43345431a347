//! Debian's Chromium for the browser tests: where it is, or why the test does not run.

use std::path::PathBuf;
use std::process::Command;

/// Chromium's path; `None` (saying why) when it is not installed, and a failure when `CI` is set,
/// since `.ci/run` installs it.
pub fn or_skip(test: &str) -> Option<PathBuf> {
    let found = ["chromium", "chromium-browser"].iter().find_map(|name| {
        let out = Command::new("sh").arg("-c").arg(format!("command -v {name}")).output().ok()?;
        out.status.success().then(|| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
    });
    if found.is_none() {
        if std::env::var_os("CI").is_some() {
            panic!("chromium is not installed but CI is set: .ci/run must install Debian's chromium");
        }
        eprintln!("skipping {test}: no chromium on PATH (install Debian's chromium to run it)");
    }
    found
}
