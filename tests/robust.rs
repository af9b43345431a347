//! Robust training at tiny budgets: the default run is byte-for-byte what it was before the
//! extras existed, the nominal check observes without disturbing, the curriculum and pushes do
//! what their rules say and are deterministic.

use polebench::cartpole::CartPole;
use polebench::ppo::robust::{self as training, Curriculum, NominalCheck, Push};
use polebench::ppo::settings::Settings;
use polebench::ppo::{checkpoint_bytes, Config};

fn sha256(bytes: &[u8]) -> String {
    // coreutils' sha256sum: an implementation independent of this crate
    let path = std::env::temp_dir().join(format!("polebench-robust-pin-{}", std::process::id()));
    std::fs::write(&path, bytes).unwrap();
    let out = std::process::Command::new("sha256sum").arg(&path).output().expect("sha256sum runs");
    std::fs::remove_file(&path).unwrap();
    String::from_utf8(out.stdout).unwrap().split_whitespace().next().unwrap().to_string()
}

/// `polebench train --seed 0 --budget 8192`: the safetensors file's sha256, per instruction set
/// (`nn::isa::isa()`), recorded by running this test, which prints the sum it got: `avx512f`
/// natively on the AVX-512 Xeon, `avx2+fma` on the same machine with `POLEBENCH_NO_AVX512=1`.
/// `avx2+fma` by the `perf` branch of issue 17 (main 379db70 plus its kernels), `avx512f`
/// re-recorded by the `head` branch (main 273cb90 plus its AVX-512 categorical loss and Adam).
const PINNED_DEFAULT_8192_SEED0: [(&str, &str); 2] = [
    ("avx512f", "7214e372e4d907597f40910ed57e8dd729a999f6c3113d6ec7e3a710acd45899"),
    ("avx2+fma", "7931e71fd438344fbf3b715be8868fdc8e3dbcff3756de9d181999cfbe3e17fb"),
];

/// This instruction set's pin, or a failure saying what to record.
fn pinned_sha256(got: &str) -> &'static str {
    let isa = polebench::nn::isa::isa();
    let pin = PINNED_DEFAULT_8192_SEED0.iter().find(|(i, _)| *i == isa).map(|p| p.1);
    pin.unwrap_or_else(|| {
        panic!("no pin for instruction set {isa}: record {got} in PINNED_DEFAULT_8192_SEED0")
    })
}

#[test]
fn default_checkpoint_is_pinned_and_the_nominal_check_changes_no_weight() {
    let base = Config { budget: 8192, ..Config::default() };
    let a = training::train(&base, 0).unwrap();
    let bytes = checkpoint_bytes(a.policy.as_ref().unwrap()).unwrap();
    let sum = sha256(&bytes);
    println!("default run, seed 0, 8192 steps, isa {}: checkpoint sha256 {sum}", polebench::nn::isa::isa());
    assert_eq!(sum, pinned_sha256(&sum));
    assert!(a.robust.is_none());
    assert!(!serde_json::to_string(&a.config).unwrap().contains("nominal_check"));

    let checked = Config {
        episodes: Settings { nominal_check: Some(NominalCheck::default()), ..Settings::default() },
        ..base.clone()
    };
    let b = training::train(&checked, 0).unwrap();
    let t = b.robust.as_ref().unwrap();
    assert_eq!(t.nominal_check_means.len(), b.updates.min(t.nominal_check_means.len()));
    assert!(!t.nominal_check_means.is_empty() && t.nominal_check_env_steps > 0);
    // the same weights: only the config inside the checkpoint differs
    let mut p = b.policy.clone().unwrap();
    p.config.episodes.nominal_check = None;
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
        episodes: Settings {
            curriculum: Some(Curriculum { threshold: 20.0, min_episodes: 4, ..Curriculum::default() }),
            push: Some(Push { prob: 0.05, theta_dot: 0.5, x_dot: 0.2 }),
            nominal_check: Some(NominalCheck { episodes: 4, threshold: 475.0 }),
        },
        ..Config::default()
    };
    let a = training::train(&cfg, 5).unwrap();
    let b = training::train(&cfg, 5).unwrap();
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
    let c = training::train(
        &Config { episodes: Settings { push: None, ..cfg.episodes.clone() }, ..cfg.clone() },
        5,
    )
    .unwrap();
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

#[test]
fn robust_study_end_to_end_at_a_tiny_budget_resumes_and_tabulates_what_it_measured() {
    use polebench::robust;
    use polebench::study::PpoTrainer;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let base = std::env::temp_dir().join(format!("polebench-robust-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let runs = polebench::rundir::RunDir::new(&base);
    let trainer = PpoTrainer { base: Config { budget: 1024, eval_episodes: 3, ..Config::default() } };
    let mut compare = robust::compare_options();
    compare.nominal_episodes = 4;
    compare.widened_episodes = 6;
    compare.grid_spacing = 0.5;
    compare.roa.points = 5;
    compare.stochastic.episodes = 2;
    compare.stochastic.iterations = 3;
    let guards = AtomicUsize::new(0);
    let guard = || {
        guards.fetch_add(1, Ordering::SeqCst);
        Ok(())
    };
    let opts = robust::Options {
        runs: runs.clone(),
        jobs: 2,
        force: false,
        progress: false,
        load: &|| None,
        before_training: &guard,
        say: &|_| {},
        compare,
    };
    let a = robust::run(&trainer, &opts).unwrap();
    assert_eq!(guards.load(Ordering::SeqCst), 1, "the guard runs once, before the first training");
    assert_eq!(a.rows.len(), 6);
    assert_eq!(a.rows[0].config, "default");
    assert!(a.rows[0].theta_dot.vs_default.is_none());
    assert!(a.rows[1..].iter().all(|r| r.theta_dot.vs_default.is_some() && r.seeds.len() == 16));
    assert_eq!(a.search.len(), 6);
    assert_eq!(a.search.iter().filter(|c| c.adopted).count(), 2);
    // LQR's figures here are the bisection's, independent of any policy
    let lqr =
        polebench::lqr::design(&polebench::cartpole::Params::default(), &polebench::lqr::Weights::identity())
            .bang_bang();
    let p = polebench::cartpole::Params::default();
    let ex = polebench::cartpole::Integrator::Explicit;
    let lb = polebench::basin::bisect_study(&lqr, &CartPole::new(p, ex), polebench::basin::Axis::ThetaDot);
    assert_eq!(Some(a.lqr.theta_dot), lb.critical);
    // a table value re-measured on the checkpoint file directly
    let dir = runs.robust_runs();
    let ck = polebench::ppo::load_checkpoint(&dir.join("widened_w1").join("seed3.safetensors")).unwrap();
    let b = polebench::basin::bisect_study(&ck, &CartPole::new(p, ex), polebench::basin::Axis::XDot);
    assert_eq!(a.rows[2].x_dot.values[3], b.critical.unwrap_or(0.0));
    let w = polebench::basin::widened_sweep(&ck, &CartPole::new(p, ex), 2.0, 6, 0);
    let j = robust::table::headline_index(&a.lqr.widths).unwrap();
    assert_eq!(a.rows[2].failures[j].values[3], w.failures as f64);
    // files: per-variant comparisons, robust.json/md in the run directory, the robust report
    // its own document (nothing spliced into the study's summary.md)
    assert!(dir.join("default").join("compare.json").is_file());
    let md = std::fs::read_to_string(base.join("robust.md")).unwrap();
    assert!(
        md.starts_with("# Robust policies") && md.contains("**Answer.**") && md.contains(&a.answer.statement)
    );
    assert!(!runs.summary_markdown(polebench::study::Family::Discrete.as_str()).exists());
    // The report's robustness section reads what the study wrote: each variant's row carries
    // its own critical θ̇₀ interval, as measured above.
    let page = polebench::report::build(&base);
    let at = page.find("<section id=\"robust\"").expect("a robustness section");
    let section = &page[at..at + page[at..].find("</section>").unwrap()];
    assert!(!section.contains("class=\"nodata\""), "{section}");
    for r in &a.rows {
        let m = &r.theta_dot.ci;
        let cell = format!("<td>{:.3} [{:.3}, {:.3}]</td>", m.median, m.low, m.high);
        let row =
            section.split("<tr>").find(|row| row.contains(&format!("<td>{}", r.label))).expect("the row");
        assert!(row.contains(&cell), "{}: {cell} not in {row}", r.label);
    }
    // resume: nothing trains, the same table
    let again = robust::run(&trainer, &opts).unwrap();
    assert_eq!(guards.load(Ordering::SeqCst), 1);
    assert_eq!(js(&again.rows), js(&a.rows));
    assert_eq!(again.answer, a.answer);
    // robust.json reads back (no NaN turned into null), through the run directory's reader
    let spec = polebench::rundir::ROBUST;
    let back: robust::RobustReport = polebench::rundir::require(&runs.file(&spec)).unwrap();
    assert_eq!(js(&back.rows), js(&a.rows));
    std::fs::remove_dir_all(&base).unwrap();
}

/// JSON text of a value, to compare tables exactly.
fn js<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap()
}

#[test]
fn robust_mode_refuses_the_continuous_family_as_a_usage_error() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_polebench"))
        .args(["study", "--mode", "robust", "--family", "continuous", "--out", "/nonexistent/never-created"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: ") && err.contains("--mode robust") && err.trim().lines().count() == 1,
        "{err}"
    );
    assert!(!std::path::Path::new("/nonexistent/never-created").exists());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_polebench"))
        .args(["study", "--mode", "robust", "--shard", "0/2", "--out", "/nonexistent/never-created"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--shard"), "{err}");
}
