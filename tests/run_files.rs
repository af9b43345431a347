//! Files written before the PPO core was reorganised (`polebench train --seed 2 --config
//! tests/fixtures/robust_run_seed2.toml`, commit 45fa963): a robust run with every robust
//! section, a widened start distribution and an ablation switch set. The checkpoint still loads
//! (its checksum covers the configuration's serialised form, so one key out of place would
//! refuse it), the run file reads back to the same bytes, and training the same configuration
//! again gives the same checkpoint bytes and the same run but for its wall-clock fields.

use polebench::ppo::{checkpoint_bytes, load_checkpoint, Config};
use polebench::robust::training::{self, Trained};
use std::path::Path;

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

#[test]
fn a_robust_run_written_before_loads_reads_back_and_retrains_to_the_same_bytes() {
    let ckpt = std::fs::read(fixture("robust_run_seed2.safetensors")).unwrap();
    let policy = load_checkpoint(&fixture("robust_run_seed2.safetensors")).unwrap();
    assert_eq!(checkpoint_bytes(&policy).unwrap(), ckpt);
    let c = &policy.config;
    assert!(c.ablations.no_clip && c.episodes.curriculum.is_some() && c.episodes.push.is_some());

    let json = std::fs::read_to_string(fixture("robust_run_seed2.json")).unwrap();
    let old: Trained = serde_json::from_str(&json).unwrap();
    assert_eq!(serde_json::to_string_pretty(&old).unwrap() + "\n", json);
    assert!(old.robust.as_ref().is_some_and(|t| !t.raises.is_empty() && t.pushes > 0));

    let toml = fixture("robust_run_seed2.toml");
    let config = Config::from_toml_file(&toml).unwrap();
    assert_eq!(&config, c);
    let new = training::train(&config, 2).unwrap();
    assert_eq!(checkpoint_bytes(new.policy.as_ref().unwrap()).unwrap(), ckpt);
    assert_eq!(new.deterministic_json(), old.deterministic_json());
}
