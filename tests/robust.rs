//! Robust training at tiny budgets: the default run is byte-for-byte what it was before the
//! extras existed, the nominal check observes without disturbing, the curriculum and pushes do
//! what their rules say and are deterministic.

use polebench::ppo::robust::{Curriculum, NominalCheck, Push};
use polebench::ppo::{self, checkpoint_bytes, Config};

fn sha256(bytes: &[u8]) -> String {
    // coreutils' sha256sum: an implementation independent of this crate
    let path = std::env::temp_dir().join(format!("polebench-robust-pin-{}", std::process::id()));
    std::fs::write(&path, bytes).unwrap();
    let out = std::process::Command::new("sha256sum").arg(&path).output().expect("sha256sum runs");
    std::fs::remove_file(&path).unwrap();
    String::from_utf8(out.stdout).unwrap().split_whitespace().next().unwrap().to_string()
}

/// `polebench train --seed 0 --budget 8192` on main before robust training was added
/// (commit 8695044): the safetensors file's sha256.
const PINNED_DEFAULT_8192_SEED0: &str = "ee6d42e015f589f1ccedd7bc69c03b301ab68e28d53355b930eb649de515c0a5";

#[test]
fn default_checkpoint_is_pinned_and_the_nominal_check_changes_no_weight() {
    let base = Config { budget: 8192, ..Config::default() };
    let a = ppo::train(&base, 0).unwrap();
    let bytes = checkpoint_bytes(a.policy.as_ref().unwrap()).unwrap();
    assert_eq!(sha256(&bytes), PINNED_DEFAULT_8192_SEED0);
    assert!(a.robust.is_none());
    assert!(!serde_json::to_string(&a.config).unwrap().contains("nominal_check"));

    let checked = Config { nominal_check: Some(NominalCheck::default()), ..base.clone() };
    let b = ppo::train(&checked, 0).unwrap();
    let t = b.robust.as_ref().unwrap();
    assert_eq!(t.nominal_check_means.len(), b.updates.min(t.nominal_check_means.len()));
    assert!(!t.nominal_check_means.is_empty() && t.nominal_check_env_steps > 0);
    // the same weights: only the config inside the checkpoint differs
    let mut p = b.policy.clone().unwrap();
    p.config.nominal_check = None;
    assert_eq!(checkpoint_bytes(&p).unwrap(), bytes);
    assert_eq!(a.steps_to_threshold, b.steps_to_threshold);
    assert_eq!(a.greedy_eval_returns, b.greedy_eval_returns);
}

#[test]
fn curriculum_and_pushes_follow_their_rules_and_are_deterministic() {
    let cfg = Config {
        budget: 12 * 1024,
        eval_episodes: 3,
        // a low bar, so that this short run exercises raises
        curriculum: Some(Curriculum { threshold: 20.0, min_episodes: 4, ..Curriculum::default() }),
        push: Some(Push { prob: 0.05, theta_dot: 0.5, x_dot: 0.2 }),
        nominal_check: Some(NominalCheck { episodes: 4, threshold: 475.0 }),
        ..Config::default()
    };
    let a = ppo::train(&cfg, 5).unwrap();
    let b = ppo::train(&cfg, 5).unwrap();
    assert_eq!(a.deterministic_json(), b.deterministic_json());
    let t = a.robust.as_ref().unwrap();
    assert_eq!(t.width.len(), a.updates);
    assert_eq!(t.width[0], 0.05);
    assert!(t.width.windows(2).all(|w| w[1] >= w[0]), "{:?}", t.width);
    assert!(!t.raises.is_empty(), "no raise at threshold 20: {:?}", t.width);
    for &(u, _, w) in &t.raises {
        // each raise is one step, in force from the next update's rollout on
        assert!((w - (t.width[u - 1] + 0.25)).abs() < 1e-12 || w == 2.0, "{:?}", t.raises);
        if u < t.width.len() {
            assert_eq!(t.width[u], w);
        }
    }
    // about prob × (non-terminal steps); every step but ≤ episodes terminal ones qualifies
    let expected = 0.05 * (a.env_steps - a.episodes) as f64;
    assert!(
        (t.pushes as f64 - expected).abs() < 5.0 * expected.sqrt(),
        "{} pushes, expected ≈ {expected}",
        t.pushes
    );
    // the default training log still runs, on the training distribution
    assert_eq!(a.metrics.len(), a.updates);
    let c = ppo::train(&Config { push: None, ..cfg.clone() }, 5).unwrap();
    assert_eq!(c.robust.as_ref().unwrap().pushes, 0);
    assert_ne!(c.deterministic_json(), a.deterministic_json());
}

#[test]
fn bad_robust_keys_are_refused_with_their_name() {
    for (text, needle) in [
        ("[push]\nprob = 1.5\ntheta_dot = 1.0\nx_dot = 0.0", "push.prob"),
        ("[curriculum]\nstart = 0.05\nstep = 0.0\ncap = 2.0\nthreshold = 475.0\nmin_episodes = 16\nwindow = 100", "curriculum.step"),
        ("[nominal_check]\nepisodes = 0\nthreshold = 475.0", "nominal_check.episodes"),
        ("[push]\nprob = 0.1\ntheta_dot = 1.0\nx_dot = 0.0\nforce = 3", "force"),
    ] {
        let e = Config::from_toml(text, "t").unwrap_err().to_string();
        assert!(e.contains(needle), "{text}: {e}");
    }
}
