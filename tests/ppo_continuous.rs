//! The continuous family end to end at small budgets: the Gaussian head learns on the
//! semi-implicit plant, reports σ and saturation, round-trips through checkpoints, keeps the
//! command-line contract, and (with MuJoCo) trains bit-identically on both engines for as long
//! as the engines' last-bit differences stay below f32 resolution.

use polebench::control::{Action, Controller};
use polebench::ppo::{self, Config, HeadConfig};
mod common;
use common::polebench;

fn small(budget: u64, tanh: bool) -> Config {
    let mut c = Config { budget, eval_episodes: 5, ..Config::continuous() };
    if let HeadConfig::Gaussian { tanh_squash, .. } = &mut c.head {
        *tanh_squash = tanh;
    }
    c
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-cont-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn continuous_defaults_are_the_write_ups() {
    let c = Config::continuous();
    assert_eq!(c.head, HeadConfig::Gaussian { dim: 1, init_log_std: -1.0, tanh_squash: false });
    assert_eq!(c.integrator, polebench::cartpole::Integrator::SemiImplicit);
    assert_eq!(c.ent_coef, 0.0);
    assert_eq!((c.lr, c.epochs, c.minibatches, c.budget), (2e-3, 10, 4, 150_000));
    c.validate().unwrap();
    // The engine key is absent from a Rust-engine config's serialised form (old files unchanged).
    assert!(!serde_json::to_string(&c).unwrap().contains("engine"));
    let m = Config { engine: ppo::Engine::Mujoco, ..c.clone() };
    assert!(serde_json::to_string(&m).unwrap().contains("\"engine\":\"mujoco\""));
    let e = Config { integrator: polebench::cartpole::Integrator::Explicit, ..m }.validate().unwrap_err();
    assert!(e.to_string().contains("engine"), "{e}");
    let e =
        Config { head: HeadConfig::Gaussian { dim: 2, init_log_std: -1.0, tanh_squash: false }, ..c.clone() }
            .validate()
            .unwrap_err();
    assert!(e.to_string().contains("one actuator"), "{e}");
    // A TOML file over the continuous defaults keeps the head unless it sets one.
    let t = Config::from_toml_over(&c, "lr = 1e-3\n", "t").unwrap();
    assert_eq!((t.lr, &t.head, t.ent_coef), (1e-3, &c.head, 0.0));
    assert!(Config::from_toml_over(&c, "lrr = 1\n", "t").is_err());
}

#[test]
fn short_continuous_runs_learn_and_report_sigma_and_saturation() {
    for tanh in [false, true] {
        let r = ppo::train(&small(12 * 1024, tanh), 5).unwrap();
        assert_eq!(r.env_steps, 12 * 1024);
        let (sigma, sat) = (r.final_sigma.unwrap(), r.saturation.unwrap());
        // σ moved from e^−1 and stayed positive; saturation is a fraction, and with σ ≈ 0.37 and
        // means near 0 some draws do leave [−1, 1].
        assert!(sigma > 0.0 && (sigma - (-1f64).exp()).abs() > 1e-4, "σ {sigma}");
        assert!(sat > 0.0 && sat < 0.5, "saturation {sat}");
        assert!(!r.clip_never_engaged);
        let first = r.metrics[0].mean_return.unwrap_or(0.0);
        let last = r.metrics.last().unwrap().mean_return.unwrap();
        assert!(last > 40.0 && last > first, "tanh {tanh}: mean return {first} → {last}");
        // Greedy actions are forces within ±10 N.
        let p = r.policy.as_ref().unwrap();
        for s in [[0.0, 0.0, 0.1, 0.5], [0.0, 0.0, -0.2, -2.0], [0.3, 0.1, 0.0, 0.0]] {
            match p.act(&s) {
                Action::Force(f) => assert!(f.abs() <= 10.0, "{f}"),
                a => panic!("continuous policy returned {a:?}"),
            }
        }
        // The run JSON carries both figures; the checkpoint restores log σ exactly.
        let v: serde_json::Value = serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
        assert_eq!(v["final_sigma"].as_f64(), Some(sigma));
        assert_eq!(v["saturation"].as_f64(), Some(sat));
        let bytes = ppo::checkpoint_bytes(p).unwrap();
        let q = ppo::checkpoint::policy_from_bytes(&bytes, std::path::Path::new("mem")).unwrap();
        assert_eq!(q.head.params(), p.head.params());
        assert_eq!(q.act(&[0.0, 0.0, 0.1, 0.5]), p.act(&[0.0, 0.0, 0.1, 0.5]));
    }
    // Discrete runs carry neither field.
    let d = ppo::train(&Config { budget: 1024, eval_episodes: 1, ..Config::default() }, 5).unwrap();
    assert!(d.final_sigma.is_none() && d.saturation.is_none());
    assert!(!serde_json::to_string(&d).unwrap().contains("final_sigma"));
}

#[test]
fn continuous_runs_are_deterministic() {
    let cfg = small(3 * 1024, false);
    let a = ppo::train(&cfg, 9).unwrap();
    let b = ppo::train(&cfg, 9).unwrap();
    assert_eq!(a.deterministic_json(), b.deterministic_json());
    let c = ppo::train(&small(3 * 1024, true), 9).unwrap();
    assert_ne!(a.deterministic_json(), c.deterministic_json());
}

#[test]
fn cli_continuous_contract_and_errors() {
    let dir = tmp("cli");
    let d = dir.to_str().unwrap();
    let (code, out, err) = polebench(&[
        "train",
        "--family",
        "continuous",
        "--tanh-squash",
        "--budget",
        "2048",
        "--out",
        d,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for key in [
        "seed",
        "steps_to_threshold",
        "solved",
        "greedy_eval_mean",
        "env_steps",
        "wall_s",
        "checkpoint",
        "final_sigma",
        "saturation",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {out}");
    }
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("seed0.json")).unwrap()).unwrap();
    assert_eq!(run["config"]["head"]["gaussian"]["tanh_squash"], true);
    assert_eq!(run["final_sigma"], v["final_sigma"]);
    // Continuous-only flags on the discrete family, and MuJoCo without the feature, are usage errors.
    let (code, _, err) = polebench(&["train", "--tanh-squash", "--out", d, "--force"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.starts_with("error: ") && err.contains("--family continuous"), "{err}");
    if !ppo::engine::MUJOCO_AVAILABLE {
        for args in [
            &["train", "--family", "continuous", "--engine", "mujoco", "--out", d, "--force"][..],
            &["study", "--family", "continuous", "--engine", "mujoco", "--out", d][..],
        ] {
            let (code, _, err) = polebench(args);
            assert_eq!(code, 2, "{args:?}: {err}");
            assert_eq!(err.trim().lines().count(), 1, "{err}");
            assert!(err.contains("mujoco") && err.contains("feature"), "{err}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// MuJoCo's `mj_step` and the Rust semi-implicit step differ in the last bits (≈1e−15), which
/// the f32 observation hides until one lands on an f32 rounding boundary. Until then training
/// on the two engines is bit-for-bit the same run; measured on seeds 0–3 the first differing
/// update was the 5th to 9th (see docs/mujoco.md), so four updates must agree exactly.
#[cfg(feature = "mujoco")]
#[test]
fn rust_and_mujoco_engines_train_identically_while_f32_hides_their_difference() {
    for seed in 0..4 {
        let rust = ppo::train(&small(4 * 1024, false), seed).unwrap();
        let mj = ppo::train(&Config { engine: ppo::Engine::Mujoco, ..small(4 * 1024, false) }, seed).unwrap();
        let strip = |r: &ppo::RunResult| {
            let mut m = r.metrics.clone();
            m.iter_mut().for_each(|u| u.steps_per_s = 0.0);
            m
        };
        assert_eq!(strip(&rust), strip(&mj), "seed {seed}");
        assert_eq!(
            rust.policy.as_ref().unwrap().actor.params(),
            mj.policy.as_ref().unwrap().actor.params(),
            "seed {seed}"
        );
    }
}

/// Why the two engines' runs eventually split: over the states a random-force policy visits,
/// how often one `mj_step` and one Rust semi-implicit step differ at all in f64, by how much,
/// and how often the f32 observation the networks see differs.
#[cfg(feature = "mujoco")]
#[test]
fn engines_differ_in_the_last_bits_and_rarely_in_f32() {
    use polebench::cartpole::{semi_implicit_euler, InitDist, Params};
    use polebench::mujoco::{cartpole::MjCartPole, Model};
    use rand::Rng;
    let model = Model::cartpole().unwrap();
    let mut mj = MjCartPole::new(&model).unwrap();
    let p = Params::default();
    let mut rng = polebench::rng::stream(0, polebench::rng::Stream::Checks(46));
    let init = InitDist::default();
    let (mut n, mut f64_differ, mut f32_differ, mut worst) = (0usize, 0usize, 0usize, 0.0f64);
    let mut s = init.sample(&mut rng);
    for _ in 0..20_000 {
        let force = 10.0 * rng.random_range(-1.0..1.0);
        let a = semi_implicit_euler(&p, &s, force);
        let b = polebench::cartpole::engine::Dynamics::step(&mut mj, &s, force).unwrap();
        n += 1;
        f64_differ += (a != b) as usize;
        f32_differ += a.iter().zip(&b).any(|(x, y)| (*x as f32) != (*y as f32)) as usize;
        worst = a.iter().zip(&b).fold(worst, |w, (x, y)| w.max((x - y).abs()));
        s = if p.is_terminal(&a) { init.sample(&mut rng) } else { a };
    }
    // The same forces applied along each engine's own trajectory, as in training: the last-bit
    // differences accumulate within an episode until an f32 observation differs.
    let (mut sa, mut sb) = (init.sample(&mut rng), [0.0; 4]);
    sb.copy_from_slice(&sa);
    let (mut steps, mut first_f32, mut traj_worst) = (0usize, None, 0.0f64);
    while steps < 200_000 && first_f32.is_none() {
        let force = 10.0 * rng.random_range(-1.0..1.0);
        sa = semi_implicit_euler(&p, &sa, force);
        sb = polebench::cartpole::engine::Dynamics::step(&mut mj, &sb, force).unwrap();
        steps += 1;
        traj_worst = sa.iter().zip(&sb).fold(traj_worst, |w, (x, y)| w.max((x - y).abs()));
        if sa.iter().zip(&sb).any(|(x, y)| (*x as f32) != (*y as f32)) {
            first_f32 = Some(steps);
        }
        if p.is_terminal(&sa) || p.is_terminal(&sb) {
            sa = init.sample(&mut rng);
            sb = sa;
        }
    }
    println!(
        "rust semi-implicit vs mj_step, {n} steps from common states: f64 results differ on {:.1} %, max |Δ| {worst:.1e}; f32 observations differ on {:.3} %; \
         along trajectories (same forces, each engine its own state) the first f32 observation differs after {first_f32:?} steps, max |Δ| {traj_worst:.1e}",
        100.0 * f64_differ as f64 / n as f64,
        100.0 * f32_differ as f64 / n as f64
    );
    assert!(worst <= 1e-13, "{worst}");
    assert!(f32_differ < n / 100, "{f32_differ} of {n}");
}
