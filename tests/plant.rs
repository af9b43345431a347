//! The plant's checks, asserted, and the golden fixture's writer.

use polebench::checks::env as env_checks;

/// Regenerates `tests/fixtures/golden_trajectory.json` when `POLEBENCH_WRITE_GOLDEN=1`; the
/// fixture is written once and committed, so this normally only reports that it did nothing.
#[test]
fn write_golden_fixture_on_request() {
    if std::env::var("POLEBENCH_WRITE_GOLDEN").as_deref() == Ok("1") {
        let file = env_checks::golden_file(2024);
        let text = serde_json::to_string_pretty(&file).unwrap();
        std::fs::write(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/golden_trajectory.json"), text)
            .unwrap();
    }
}

#[test]
fn all_fourteen_env_checks_pass() {
    let checks = env_checks::run_all();
    assert_eq!(checks.len(), 14, "ids: {:?}", checks.iter().map(|c| &c.id).collect::<Vec<_>>());
    for c in &checks {
        assert!(c.pass, "check {} failed: {} measured {} (bound {})", c.id, c.what, c.measured, c.bound);
    }
}
