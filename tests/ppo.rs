//! PPO end to end at small budgets: it runs, it is deterministic, its files round-trip, and the
//! command line keeps its contract.

use polebench::control::Controller;
use polebench::ppo::{self, checkpoint, Ablations, Config};
mod common;
use common::polebench;

fn small(budget: u64) -> Config {
    Config { budget, eval_episodes: 5, ..Config::default() }
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-ppo-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn short_training_run_updates_and_clips() {
    let cfg = small(8 * 1024);
    let r = ppo::train(&cfg, 3).unwrap();
    assert_eq!(r.updates, 8);
    assert_eq!(r.env_steps, 8 * 1024);
    assert_eq!(r.metrics.len(), 8);
    assert!(r.episodes > 100, "episodes {}", r.episodes);
    assert_eq!(r.greedy_eval_returns.len(), 5);
    // The clip engages (the study's config is chosen so that it does) and learning starts:
    // entropy falls from ln 2 and returns grow beyond the random policy's ≈22.
    assert!(!r.clip_never_engaged);
    assert!(r.metrics.iter().any(|m| m.clip_frac > 0.01));
    let first = &r.metrics[0];
    let last = r.metrics.last().unwrap();
    assert!(first.entropy > 0.68 && last.entropy < first.entropy, "{} → {}", first.entropy, last.entropy);
    assert!(last.mean_return.unwrap() > 30.0, "mean return {:?}", last.mean_return);
    assert!((first.learning_rate - 2e-3).abs() < 1e-15);
    assert!(last.learning_rate < first.learning_rate);
}

#[test]
fn same_seed_same_json_and_bytes_different_seed_differs() {
    let cfg = Config { ablations: Ablations { no_gae: true, ..Ablations::default() }, ..small(4 * 1024) };
    let a = ppo::train(&cfg, 7).unwrap();
    let b = ppo::train(&cfg, 7).unwrap();
    let c = ppo::train(&cfg, 8).unwrap();
    assert_eq!(a.deterministic_json(), b.deterministic_json());
    let (da, db) = (tmp("det-a"), tmp("det-b"));
    let pa = ppo::write_run(&da, &a).unwrap();
    let pb = ppo::write_run(&db, &b).unwrap();
    assert_eq!(std::fs::read(&pa.checkpoint).unwrap(), std::fs::read(&pb.checkpoint).unwrap());
    // The CSV agrees in every column but the last (steps/s, the one wall-clock column).
    let strip = |p: &std::path::Path| -> Vec<String> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect()
    };
    assert_eq!(strip(&pa.csv), strip(&pb.csv));
    assert_ne!(a.deterministic_json(), c.deterministic_json());
    // The written JSON parses back; the checkpoint loads and acts like the trained policy.
    let back: ppo::RunResult = polebench::io::read_json(&pa.json).unwrap();
    assert_eq!(back.deterministic_json(), a.deterministic_json());
    let loaded = ppo::load_checkpoint(&pa.checkpoint).unwrap();
    let trained = a.policy.as_ref().unwrap();
    for s in [[0.0, 0.0, 0.01, 0.0], [0.5, -0.2, -0.1, 0.3]] {
        assert_eq!(loaded.act(&s), trained.act(&s));
    }
    assert_eq!(checkpoint::checkpoint_bytes(&loaded).unwrap(), std::fs::read(&pa.checkpoint).unwrap());
    std::fs::remove_dir_all(&da).unwrap();
    std::fs::remove_dir_all(&db).unwrap();
}

#[test]
fn concurrent_runs_equal_a_lone_run() {
    // Nothing is shared between runs: two threads training the same seed at once, and a third
    // training another, give exactly what one thread alone gives.
    let cfg = small(3 * 1024);
    let alone = ppo::train(&cfg, 11).unwrap().deterministic_json();
    let handles: Vec<_> = [11u64, 11, 12]
        .into_iter()
        .map(|s| {
            let c = cfg.clone();
            std::thread::spawn(move || ppo::train(&c, s).unwrap().deterministic_json())
        })
        .collect();
    let got: Vec<String> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    assert_eq!(got[0], alone);
    assert_eq!(got[1], alone);
    assert_ne!(got[2], alone);
}

#[test]
fn stop_at_threshold_and_switches_run() {
    // A threshold any policy reaches stops the run at its first rollout after the window fills.
    let cfg = Config { stop_at_threshold: true, threshold: 1.0, ..small(20 * 1024) };
    let r = ppo::train(&cfg, 1).unwrap();
    assert!(r.solved);
    assert!(r.env_steps < 20 * 1024);
    assert!(r.steps_to_threshold.unwrap() <= r.env_steps);
    for cfg in [
        Config { ablations: Ablations { no_clip: true, ..Ablations::default() }, ..small(2048) },
        Config { ablations: Ablations { no_adv_norm: true, ..Ablations::default() }, ..small(2048) },
        Config { ablations: Ablations { no_multi_epoch: true, ..Ablations::default() }, ..small(2048) },
        Config { integrator: polebench::cartpole::Integrator::SemiImplicit, ..small(2048) },
        Config { init: polebench::cartpole::InitDist::widened_velocities(0.5), ..small(2048) },
    ] {
        let r = ppo::train(&cfg, 2).unwrap();
        assert_eq!(r.env_steps, 2048);
    }
}

#[test]
fn cli_train_contract_and_usage_errors() {
    let dir = tmp("cli");
    let d = dir.to_str().unwrap();
    let (code, out, err) = polebench(&["train", "--seed", "4", "--budget", "2048", "--out", d, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for key in
        ["seed", "steps_to_threshold", "solved", "greedy_eval_mean", "env_steps", "wall_s", "checkpoint"]
    {
        assert!(v.get(key).is_some(), "missing {key} in {out}");
    }
    assert_eq!(v["env_steps"], 2048);
    assert!(std::path::Path::new(v["checkpoint"].as_str().unwrap()).exists());
    // A finished run is not overwritten without --force.
    let (code, _, err) = polebench(&["train", "--seed", "4", "--budget", "2048", "--out", d]);
    assert_eq!(code, 2);
    assert!(err.contains("--force"), "{err}");
    let bad = dir.join("bad.toml");
    for (text, needle) in
        [("lr = nan\n", "lr"), ("learning_rate = 1\n", "learning_rate"), ("epochs = 0\n", "epochs")]
    {
        std::fs::write(&bad, text).unwrap();
        let (code, _, err) = polebench(&["train", "--config", bad.to_str().unwrap(), "--out", d]);
        assert_eq!(code, 2, "{text}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{text}: {err}");
        assert!(err.starts_with("error: ") && err.contains(needle), "{text}: {err}");
    }
    let (code, _, err) = polebench(&["train", "--budget", "10", "--out", d]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.starts_with("error: ") && err.contains("'budget'") && err.trim().lines().count() == 1,
        "{err}"
    );
    for args in [&["train", "--bogus"][..], &["train", "--seed", "x"][..]] {
        let (code, _, err) = polebench(args);
        assert_eq!(code, 2, "{args:?}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// FNV-1a 64 over bytes (a fingerprint for the pin below, not a checksum anyone relies on).
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

type Pin = (u64, u64, f64, Option<u64>);

/// `polebench train --seed 3 --budget 20480`, per instruction set (`nn::isa::isa()`, which
/// decides the rounding): the parameters' FNV hash, the episode count, the greedy evaluation and
/// steps-to-threshold. Recorded by running this test, which prints what it got: `avx512f`
/// natively on the AVX-512 Xeon, `avx2+fma` on the same machine with `POLEBENCH_NO_AVX512=1`.
/// `avx2+fma` by the `perf` branch of issue 17 (main 379db70 plus its kernels); `avx512f`
/// re-recorded by the `head` branch (main 273cb90 plus its AVX-512 categorical loss terms and
/// Adam square root, which change AVX-512 rounding only).
const DISCRETE_PINS: [(&str, Pin); 2] = [
    ("avx512f", (0x963d_aa47_ed98_3401, 202, 464.94, None)),
    ("avx2+fma", (0x46e5_5e2c_e482_3284, 197, 463.5, None)),
];

/// `polebench train --family continuous --seed 3 --budget 20480`, clipped and tanh-squashed, per
/// instruction set, as [`DISCRETE_PINS`]. Recorded on main 09c0bde (the `cont` branch's AVX-512
/// Gaussian loss kernel); the `avx2+fma` pins are the bits main d4784e1 gave before that kernel
/// (its checkpoints' SHA-256 equal the new binary's under `POLEBENCH_NO_AVX512=1`).
const CONTINUOUS_PINS: [(&str, bool, Pin); 4] = [
    ("avx512f", false, (18_000_807_455_167_497_063, 212, 213.9, None)),
    ("avx512f", true, (951_216_105_041_750_456, 241, 383.56, None)),
    ("avx2+fma", false, (6_393_213_312_648_200_489, 219, 143.42, None)),
    ("avx2+fma", true, (5_719_938_765_147_569_255, 224, 500.0, None)),
];

/// Train `config` on seed 3 and return its pin and this CPU's instruction set.
fn pin_of(config: &Config) -> (Pin, &'static str) {
    let r = ppo::train(config, 3).unwrap();
    let p = r.policy.as_ref().unwrap();
    let bytes: Vec<u8> =
        p.actor.params().iter().chain(p.critic.params()).flat_map(|v| v.to_le_bytes()).collect();
    ((fnv(&bytes), r.episodes, r.greedy_eval_mean, r.steps_to_threshold), polebench::nn::isa::isa())
}

#[test]
fn discrete_path_is_pinned_bit_for_bit() {
    // Adding heads, engines and report fields must not move a single bit of the discrete run.
    let (got, isa) = pin_of(&Config { budget: 20 * 1024, ..Config::default() });
    println!("discrete seed 3, 20480 steps, isa {isa}: {got:?}");
    let want = DISCRETE_PINS.iter().find(|(i, _)| *i == isa).map(|p| p.1);
    let want =
        want.unwrap_or_else(|| panic!("no pin for instruction set {isa}: record {got:?} in DISCRETE_PINS"));
    assert_eq!(got, want, "isa {isa}");
}

#[test]
fn continuous_paths_are_pinned_bit_for_bit() {
    // The Gaussian heads' loss has its own kernels per instruction set: a change to either (or to
    // the shared surrogate code) that moves a bit shows here.
    let mut wrong = Vec::new();
    for tanh in [false, true] {
        let mut c = Config { budget: 20 * 1024, ..Config::continuous() };
        if let ppo::HeadConfig::Gaussian { tanh_squash, .. } = &mut c.head {
            *tanh_squash = tanh;
        }
        let (got, isa) = pin_of(&c);
        println!("continuous (tanh squash {tanh}) seed 3, 20480 steps, isa {isa}: {got:?}");
        let want = CONTINUOUS_PINS.iter().find(|(i, t, _)| *i == isa && *t == tanh).map(|p| p.2);
        if want != Some(got) {
            wrong.push(format!("isa {isa}, tanh squash {tanh}: got {got:?}, pinned {want:?}"));
        }
    }
    assert!(wrong.is_empty(), "record in CONTINUOUS_PINS what differs: {wrong:#?}");
}
