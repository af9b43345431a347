//! Regenerates the plant's golden-trajectory fixture (seed 2024's reset and 200 actions, every
//! state as exact bits), which check 7 of `polebench verify env` compares against. The fixture is
//! committed; rewrite it only after a deliberate change to the plant, and review the diff.
//! `cargo run --release --example write_golden_fixture [-- OUT]` (default
//! `tests/fixtures/golden_trajectory.json`).

use polebench::checks::env as env_checks;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/golden_trajectory.json").to_string()
    });
    let text = serde_json::to_string_pretty(&env_checks::golden_file(2024))?;
    std::fs::write(&out, text)?;
    println!("wrote {out}");
    Ok(())
}
