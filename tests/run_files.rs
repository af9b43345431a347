//! Files written before the PPO core was reorganised (`polebench train --seed 2 --config
//! tests/fixtures/robust_run_seed2.toml`, commit 45fa963): a robust run with every robust
//! section, a widened start distribution and an ablation switch set. The checkpoint still loads
//! (its checksum covers the configuration's serialised form, so one key out of place would
//! refuse it) and the run file reads back to the same bytes. Training the same configuration
//! again gave those very bytes until issue 17's kernels changed the rounding of training; the
//! retrained run is now pinned per instruction set below instead (the old files still test
//! reading what an earlier version wrote, which is what they are for).

use polebench::ppo::robust::{self as training, Trained};
use polebench::ppo::{checkpoint_bytes, load_checkpoint, Config};
use sha2::{Digest, Sha256};
use std::path::Path;

/// Retraining `robust_run_seed2.toml` at seed 2: sha256 of the checkpoint bytes and of the
/// run's deterministic JSON, per instruction set (`nn::isa::isa()`), recorded by running this
/// test, which prints what it got: `avx512f` natively on the AVX-512 Xeon, `avx2+fma` there with
/// `POLEBENCH_NO_AVX512=1`. `avx2+fma` by the `perf` branch of issue 17 (main 379db70 plus its
/// kernels), `avx512f` re-recorded by the `head` branch (main 273cb90 plus its AVX-512
/// categorical loss and Adam).
const RETRAINED_SEED2: [(&str, (&str, &str)); 2] = [
    (
        "avx512f",
        (
            "63be6b178e61515e270456c9104eae2326097eedd69152981c23f4d05cbcfced",
            "73fd3e9f08014c3c184592814019d52949ae4fdd8a6c1a9af2bd35c79c1469c8",
        ),
    ),
    (
        "avx2+fma",
        (
            "2846d2ab4b820dea62bc0409877cee125263bf81f09c5b80bb0cc7b1501ed545",
            "796916cdbe20da95d38fec24a4c78325d15a171ae0e60731bbdf64bfa1b9ae88",
        ),
    ),
];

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
    let hex = |b: &[u8]| format!("{:x}", Sha256::digest(b));
    let got = (
        hex(&checkpoint_bytes(new.policy.as_ref().unwrap()).unwrap()),
        hex(new.deterministic_json().as_bytes()),
    );
    let isa = polebench::nn::isa::isa();
    println!("retrained robust_run_seed2, isa {isa}: {got:?}");
    let want = RETRAINED_SEED2.iter().find(|(i, _)| *i == isa).map(|p| p.1);
    let want =
        want.unwrap_or_else(|| panic!("no pin for instruction set {isa}: record {got:?} in RETRAINED_SEED2"));
    assert_eq!((got.0.as_str(), got.1.as_str()), want, "isa {isa}");
}
