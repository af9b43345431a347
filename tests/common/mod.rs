//! Helpers shared by the integration tests that drive the `polebench` binary.

use std::process::Command;

/// Run the binary with `args`; returns (exit code, stdout, stderr).
pub fn polebench(args: &[&str]) -> (i32, String, String) {
    // The load guard is tested on its own; here a busy test machine must not refuse the run.
    let guard_off: &[&str] = if args.first() == Some(&"train") { &["--ignore-load"] } else { &[] };
    let out = Command::new(env!("CARGO_BIN_EXE_polebench")).args(args).args(guard_off).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
