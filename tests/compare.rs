//! `compare` mechanics on small budgets: untrained policies (they fall in a few steps, so the
//! tests are cheap) beside the real LQR, whose figures are checked against the write-up's.

use polebench::basin::{self, Axis};
use polebench::cartpole::env::MAX_EPISODE_STEPS;
use polebench::cartpole::CartPole;
use polebench::cartpole::{Integrator, Params, State};
use polebench::compare::{self, load, roa::RoaOptions, Options, StochasticOptions};
use polebench::control::{Action, Controller};
use polebench::lqr::BangBang;
use polebench::ppo::{checkpoint_bytes, Config, Policy};
use std::process::Command;
use std::sync::Mutex;

fn lqr() -> BangBang {
    polebench::lqr::reference_bang_bang()
}

fn policies(seeds: &[u64]) -> Vec<(String, Policy)> {
    seeds.iter().map(|&s| (format!("PPO seed {s}"), Policy::init(&Config::default(), s))).collect()
}

fn small() -> Options {
    Options {
        nominal_episodes: 8,
        widened_episodes: 24,
        widths: vec![0.5, 2.0],
        grid_spacing: 0.1,
        roa: RoaOptions::square(3.0, 9),
        stochastic: StochasticOptions { episodes: 4, iterations: 4 },
        ..Options::default()
    }
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-compare-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// LQR wrapped so that it remembers every state it was asked to act on.
struct Recorder {
    inner: BangBang,
    seen: Mutex<Vec<State>>,
}

impl Controller for Recorder {
    fn name(&self) -> String {
        "recorder".into()
    }
    fn act(&self, s: &State) -> Action {
        self.seen.lock().unwrap().push(*s);
        self.inner.act(s)
    }
}

#[test]
fn lqr_figures_match_the_write_up_and_the_basin_module() {
    let pols = policies(&[3]);
    let r = compare::run(&lqr(), &pols, &small());
    let td = r.critical.theta_dot.lqr.critical.unwrap();
    let xd = r.critical.x_dot.lqr.critical.unwrap();
    // The write-up's bisection on [0, 4]: 2.169320 rad/s and 2.435404 m/s.
    assert!((td - 2.169320).abs() < 5e-6, "critical θ̇₀ {td}");
    assert!((xd - 2.435404).abs() < 5e-6, "critical ẋ₀ {xd}");
    // The smallest failing grid value is a failing state no larger than the bisection's hi.
    let sf = r.critical.theta_dot.lqr.smallest_failing.unwrap();
    assert!(sf <= r.critical.theta_dot.lqr.bisection.hi + 1e-12);
    let p = Params::default();
    assert!(
        !basin::episode(
            &lqr(),
            &CartPole::new(p, Integrator::Explicit),
            polebench::cartpole::start(Axis::ThetaDot, sf),
            MAX_EPISODE_STEPS
        )
        .survived
    );
    // Nominal return and widened counts equal the basin module's own functions.
    assert_eq!(r.nominal.lqr, basin::nominal_return(&lqr(), &CartPole::new(p, Integrator::Explicit), 8, 0));
    for w in &r.widened {
        assert_eq!(
            w.lqr,
            basin::widened_sweep(&lqr(), &CartPole::new(p, Integrator::Explicit), w.width, 24, 0).failures
        );
    }
    assert_eq!(r.roa.lqr.mirror_mismatch, 0, "bang-bang LQR is mirror-symmetric");
    assert_eq!(r.demo.rows.len(), 3);
    assert!(r.demo.rows[0].survived && r.demo.rows[0].peak_pct_of_limit < 100.0);
}

#[test]
fn every_controller_faces_the_same_widened_states() {
    let rec = Recorder { inner: lqr(), seen: Mutex::new(Vec::new()) };
    let pols = policies(&[0, 1]);
    let p = Params::default();
    let rows = compare::widened::rows(&rec, &pols, &p, Integrator::Explicit, &small());
    let seen = rec.seen.into_inner().unwrap();
    for row in &rows {
        let states = basin::widened_states(row.width, 24, 0);
        assert_eq!(row.states_fnv, compare::widened::states_fnv(&states));
        // Each episode's first action is asked of its initial state, exactly.
        for s in &states {
            assert!(seen.contains(s), "width {}: LQR never saw {s:?}", row.width);
        }
        // The policies' counts equal a recount over those very states.
        for ((_, pol), &f) in pols.iter().zip(&row.ppo) {
            let recount = states
                .iter()
                .filter(|s| {
                    !basin::episode(pol, &CartPole::new(p, Integrator::Explicit), **s, MAX_EPISODE_STEPS)
                        .survived
                })
                .count() as u32;
            assert_eq!(f, recount);
        }
    }
}

#[test]
fn report_is_thread_count_independent_and_has_the_schema() {
    let pols = policies(&[0, 1]);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let a = one.install(|| compare::run(&lqr(), &pols, &small()));
    let b = compare::run(&lqr(), &pols, &small());
    assert_eq!(a.deterministic_json(), b.deterministic_json());
    let v: serde_json::Value = serde_json::from_str(&a.deterministic_json()).unwrap();
    assert_eq!(v["format"], "polebench-compare-1");
    for key in ["nominal", "critical", "widened", "demo", "roa", "stochastic", "timing", "options"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!(v["widened"][1]["width"].as_f64() == Some(2.0));
    assert!(v["widened"][0]["ppo_median"].is_number() && v["widened"][0]["ppo_worst"]["label"].is_string());
    let xs = v["roa"]["xs"].as_array().unwrap();
    assert_eq!(xs.len(), 9);
    assert_eq!(xs[0].as_f64(), Some(-3.0));
    let rows = v["roa"]["lqr"]["survive"].as_array().unwrap();
    assert_eq!(rows.len(), 9);
    assert!(rows.iter().all(|r| r.as_str().unwrap().len() == 9));
    assert_eq!(v["roa"]["ppo"].as_array().unwrap().len(), 2);
    assert!(v["critical"]["theta_dot"]["lqr"]["critical"].is_number());
    assert!(v["stochastic"]["ppo"][0]["theta_dot"].get("stochastic").is_some());
    // The grid string agrees with a direct episode at its centre (the exact origin).
    let centre = &rows[4].as_str().unwrap()[4..5];
    assert_eq!(centre, "1");
}

/// A trained checkpoint (seed 3 of a quick baseline study), whose sampled episodes survive from
/// some starts and fall from others.
fn trained() -> Policy {
    let f = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/quick_baseline_seed3.safetensors");
    polebench::ppo::load_checkpoint(&f).unwrap()
}

/// The stochastic basin batches every episode of a round through one forward per step; its
/// records must be the one-episode-at-a-time ones: `bisect_with` on `survivors` (each episode
/// through `Sampled::act`), and the survival fraction at the greedy critical value likewise.
#[test]
fn batched_stochastic_basin_equals_the_sequential_one() {
    let pol = trained();
    let (p, integ) = (Params::default(), Integrator::Explicit);
    let o = StochasticOptions { episodes: 5, iterations: 6 };
    let starts: Vec<State> =
        [0.0, 0.8, 1.6, 2.4].iter().map(|&v| polebench::cartpole::start(Axis::ThetaDot, v)).collect();
    let batched = compare::stochastic::survivors_each(&pol, &p, integ, &starts, o.episodes);
    let single: Vec<u32> =
        starts.iter().map(|&s| compare::stochastic::survivors(&pol, &p, integ, s, o.episodes)).collect();
    assert_eq!(batched, single);
    assert!(single.iter().any(|&k| k > 0) && single.iter().any(|&k| k < o.episodes), "{single:?}");

    let pols = vec![("trained".to_string(), pol.clone())];
    let greedy = compare::run(&lqr(), &pols, &Options { profile: None, ..small() }).critical;
    let st = compare::stochastic::run(&pols, &greedy, &p, integ, &o);
    let need = o.episodes.div_ceil(2);
    for (axis, got, g) in [
        (Axis::ThetaDot, &st.ppo[0].theta_dot, greedy.theta_dot.ppo[0].critical),
        (Axis::XDot, &st.ppo[0].x_dot, greedy.x_dot.ppo[0].critical),
    ] {
        let survivors = |v: f64| {
            compare::stochastic::survivors(&pol, &p, integ, polebench::cartpole::start(axis, v), o.episodes)
        };
        let own = basin::bisect_with(axis, basin::STUDY_BRACKET, o.iterations, |v| survivors(v) >= need);
        assert_eq!(got.bisection, own, "{axis:?}");
        assert_eq!(got.p_survive_at_greedy_critical, g.map(|g| survivors(g) as f64 / o.episodes as f64));
    }
}

/// Several bisections side by side give each one's sequential record (LQR's greedy episodes).
#[test]
fn side_by_side_bisections_equal_sequential_ones() {
    let (c, p) = (lqr(), Params::default());
    let searches = [(Axis::ThetaDot, (0.0, 4.0)), (Axis::XDot, (0.0, 4.0)), (Axis::Theta, (0.5, 0.6))];
    let ep = |a: Axis, v: f64| {
        basin::episode(
            &c,
            &CartPole::new(p, Integrator::Explicit),
            polebench::cartpole::start(a, v),
            MAX_EPISODE_STEPS,
        )
        .survived
    };
    let together =
        basin::bisect_side_by_side(&searches, 30, |tests| tests.iter().map(|&(a, v)| ep(a, v)).collect());
    for ((a, bracket), got) in searches.iter().zip(&together) {
        let (mut lo, mut hi) = *bracket;
        // The loop written out here: valid when the low end survives and the high end fails.
        let want = if ep(*a, lo) && !ep(*a, hi) {
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if ep(*a, mid) {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            (Some(lo), lo, hi, 30)
        } else {
            (None, bracket.0, bracket.1, 0)
        };
        assert_eq!((got.critical, got.lo, got.hi, got.iterations), want, "{a:?}");
    }
    assert!(together[0].critical.is_some() && together[2].critical.is_none());
}

/// With a profile, `compare` takes its critical bisections and its region of attraction from the
/// profiles' batches; without one it runs them itself. Both give the same sections.
#[test]
fn critical_and_roa_from_the_profiles_equal_their_own_measurement() {
    let pols = vec![
        ("trained".to_string(), trained()),
        ("untrained".to_string(), Policy::init(&Config::default(), 1)),
    ];
    let prof = polebench::profile::Options {
        noisy_episodes: 4,
        noisy_iterations: 2,
        iterations: 4,
        ..Default::default()
    };
    let with = compare::run(&lqr(), &pols, &Options { profile: Some(prof), ..small() });
    let without = compare::run(&lqr(), &pols, &Options { profile: None, ..small() });
    assert!(with.profile.is_some() && without.profile.is_none());
    assert_eq!(with.critical, without.critical);
    assert_eq!(with.roa, without.roa);
    assert_eq!(with.stochastic, without.stochastic);
    assert!(with.critical.theta_dot.ppo[0].critical.is_some(), "the trained policy survives the origin");
}

#[test]
fn stochastic_episodes_are_seeded_and_differ_from_greedy() {
    let pol = Policy::init(&Config::default(), 5);
    let p = Params::default();
    let s0 = polebench::cartpole::start(Axis::ThetaDot, 0.01);
    let a = compare::stochastic::survivors(&pol, &p, Integrator::Explicit, s0, 6);
    let b = compare::stochastic::survivors(&pol, &p, Integrator::Explicit, s0, 6);
    assert_eq!(a, b);
    // An untrained policy's logits are near equal, so its sampled actions are near coin flips:
    // over 400 steps both actions occur, unlike a greedy policy's (almost) constant choice.
    let sp = compare::stochastic::Sampled::new(&pol, 0);
    let ones = (0..400).filter(|_| sp.act(&[0.0; 4]) == Action::Discrete(1)).count();
    assert!((120..280).contains(&ones), "{ones} of 400");
}

fn polebench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_polebench")).args(args).output().unwrap()
}

#[test]
fn cli_writes_both_files_and_names_missing_or_corrupt_checkpoints() {
    let runs = tmp("cli");
    let dir = load::baseline_dir(&runs);
    std::fs::create_dir_all(&dir).unwrap();
    let r = runs.to_str().unwrap();
    let out = polebench(&["compare", "--runs", r, "--seeds", "0-2"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("3 of 3 checkpoints missing: seed0.safetensors, seed1.safetensors, seed2.safetensors"),
        "{err}"
    );
    for s in [0u64, 1] {
        let bytes = checkpoint_bytes(&Policy::init(&Config::default(), s)).unwrap();
        std::fs::write(load::checkpoint_path(&dir, s), bytes).unwrap();
    }
    std::fs::write(load::checkpoint_path(&dir, 2), b"not a checkpoint").unwrap();
    let out = polebench(&["compare", "--runs", r, "--seeds", "0-2"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: ") && err.contains("seed2.safetensors"), "{err}");
    assert!(!runs.join("compare.json").exists(), "nothing written on error");
    let out = polebench(&["compare", "--runs", r, "--seeds", "0,x"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: --seeds: 'x' is not a seed") && err.lines().count() == 1, "{err}");
    let out = polebench(&["compare", "--runs", r, "--seeds", "0,1", "--roa-points", "5"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("Failures out of 200 episodes"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(runs.join("compare.json")).unwrap()).unwrap();
    assert_eq!(v["controllers"].as_array().unwrap().len(), 3);
    assert!(std::fs::read_to_string(runs.join("compare.md")).unwrap().starts_with("# LQR against PPO"));
    // Issue 15: a continuous checkpoint among the discrete ones was evaluated on the discrete
    // plant and compare.json overwritten; it is refused, naming the file, and nothing changes.
    let before = std::fs::read(runs.join("compare.json")).unwrap();
    let continuous = checkpoint_bytes(&Policy::init(&Config::continuous(), 1)).unwrap();
    std::fs::write(load::checkpoint_path(&dir, 1), continuous).unwrap();
    let out = polebench(&["compare", "--runs", r, "--seeds", "0,1", "--roa-points", "5"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("seed1.safetensors is a continuous-action policy") && err.lines().count() == 1,
        "{err}"
    );
    assert_eq!(std::fs::read(runs.join("compare.json")).unwrap(), before, "compare.json changed");
    std::fs::remove_dir_all(&runs).unwrap();
}
