//! The plant's checks, asserted. (The golden fixture they compare with is written by
//! `cargo run --release --example write_golden_fixture`, never by a test run.)

use polebench::checks::env as env_checks;

#[test]
fn all_fourteen_env_checks_pass() {
    let checks = env_checks::run_all();
    assert_eq!(checks.len(), 14, "ids: {:?}", checks.iter().map(|c| &c.id).collect::<Vec<_>>());
    for c in &checks {
        assert!(c.pass, "check {} failed: {} measured {} (bound {})", c.id, c.what, c.measured, c.bound);
    }
}
