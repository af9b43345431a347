//! Plant-side half of `verify mujoco`, asserted in every build: the energy-drift table and the
//! one-step integrator gap on the Rust plant, the `Dynamics` trait, and the honest reporting of
//! MuJoCo checks in a build without MuJoCo.

use polebench::cartpole::engine::{Dynamics, RustPlant};
use polebench::cartpole::{explicit_euler, semi_implicit_euler, Env, Integrator, Params};
use polebench::checks::mujoco as mj_checks;
use polebench_plants::checks::mujoco as plant_checks;

#[test]
fn energy_table_on_the_rust_plant_reproduces_the_semi_implicit_row() {
    let ((s50, s500), (e50, e500)) = plant_checks::energy_table_rust();
    assert!((s50 - 6.69).abs() <= 0.01, "semi-implicit 50 steps: {s50}");
    assert!((s500 - 9.85).abs() <= 0.01, "semi-implicit 500 steps: {s500}");
    // Explicit Euler's drift grows without bound; semi-implicit's stays bounded.
    assert!(e500 > 10.0 * s500, "explicit {e500} vs semi-implicit {s500}");
    assert!(e500 > 5.0 * e50, "explicit drift grows: {e50} then {e500}");
    for c in plant_checks::energy_checks_rust() {
        assert!(c.pass, "check {} failed: {} measured {} (bound {})", c.id, c.what, c.measured, c.bound);
    }
}

#[test]
fn energy_drift_of_an_exact_integrator_is_zero() {
    // The drift measure itself: a "step" that returns its input conserves energy exactly.
    let p = Params::default();
    let (a, b) = plant_checks::energy_drift(|s| Ok(*s), |s| Ok(polebench::cartpole::energy(&p, s))).unwrap();
    assert_eq!((a, b), (0.0, 0.0));
}

#[test]
fn one_step_gap_on_visited_states_reproduces_the_study() {
    let states = plant_checks::visited_states(300);
    let c = plant_checks::gap_check_rust(&states);
    assert!(c.pass, "{}: {}", c.what, c.measured);
    // The gap is τ²·|θ̈| exactly in real arithmetic; check the median against that form.
    let p = Params::default();
    let mut alt: Vec<f64> = states
        .iter()
        .map(|(s, f)| p.tau * p.tau * polebench::cartpole::accelerations(&p, s, *f).1.abs())
        .collect();
    alt.sort_by(f64::total_cmp);
    let g = c.value.unwrap();
    let n = alt.len();
    let m = if n % 2 == 1 { alt[n / 2] } else { 0.5 * (alt[n / 2 - 1] + alt[n / 2]) };
    assert!((g - m).abs() <= 1e-15, "median gap {g} vs τ²|θ̈| {m}");
}

#[test]
fn rust_plant_dynamics_is_the_plant_and_refuses_non_finite_results() {
    let p = Params::default();
    let s = [0.1, -0.3, 0.05, 0.7];
    let mut semi = RustPlant::new(Integrator::SemiImplicit);
    let mut expl = RustPlant::new(Integrator::Explicit);
    assert_eq!(semi.step(&s, 4.0).unwrap(), semi_implicit_euler(&p, &s, 4.0));
    assert_eq!(expl.step(&s, 4.0).unwrap(), explicit_euler(&p, &s, 4.0));
    assert_eq!(semi.tau(), 0.02);
    let err = semi.step(&s, f64::NAN).unwrap_err();
    assert!(err.to_string().contains("non-finite"), "{err}");
}

#[cfg(not(feature = "mujoco"))]
#[test]
fn without_the_feature_mujoco_checks_are_not_run_never_passed() {
    let checks = mj_checks::run_all(0.02);
    for id in ["V1", "V2", "V3", "E5", "E6", "G2", "T2"] {
        let c = checks.iter().find(|c| c.id == id).unwrap();
        assert!(!c.pass && !c.failed(), "{id} must be 'not run'");
        assert!(c.measured.contains("--features mujoco"), "{id}: {}", c.measured);
    }
    for id in ["E1", "E2", "E3", "E4", "G1", "T1"] {
        let c = checks.iter().find(|c| c.id == id).unwrap();
        assert!(c.pass, "{id} runs on the Rust plant: {}", c.measured);
    }
}

#[test]
fn env_driven_by_an_engine_matches_the_built_in_integrator_bit_for_bit() {
    let mut a = Env::seeded(5).with_integrator(Integrator::SemiImplicit);
    let mut b = Env::seeded(5);
    let mut engine = RustPlant::new(Integrator::SemiImplicit);
    assert_eq!(a.reset(), b.reset());
    let mut t = 0;
    loop {
        let f = if (t / 3) % 2 == 0 { 10.0 } else { -10.0 };
        let (sa, sb) = (a.step_force(f).unwrap(), b.step_force_with(&mut engine, f).unwrap());
        assert_eq!(sa, sb, "step {t}");
        t += 1;
        if sa.episode_over() {
            break;
        }
    }
    assert!(b.step_force_with(&mut engine, 0.0).is_err(), "finished episodes refuse further steps");
}

#[test]
fn an_engine_error_ends_the_episode_with_that_error() {
    let mut env = Env::seeded(1);
    env.reset();
    let mut engine = RustPlant::new(Integrator::SemiImplicit);
    let err = env.step_force_with(&mut engine, f64::NAN).unwrap_err();
    assert!(err.to_string().contains("non-finite"), "{err}");
    assert!(matches!(env.step_force_with(&mut engine, 0.0), Err(polebench::Error::EpisodeFinished)));
}

/// T1 (and T2 with the feature) are throughputs on a shared machine: reported as measurements,
/// shown as "measured", and left out of the count of passed checks.
#[test]
fn throughput_is_a_measurement_not_a_passed_check() {
    let checks = mj_checks::run_all(0.02);
    let t1 = checks.iter().find(|c| c.id == "T1").unwrap();
    assert!(t1.is_measurement() && t1.value.is_some_and(|v| v > 0.0), "{t1:?}");
    let measured: Vec<&str> = checks.iter().filter(|c| c.is_measurement()).map(|c| c.id.as_str()).collect();
    let want: &[&str] = if cfg!(feature = "mujoco") { &["T1", "T2"] } else { &["T1"] };
    assert_eq!(measured, want);
    let group = std::collections::BTreeMap::from([("mujoco".to_string(), checks.clone())]);
    let table = polebench::doc::markdown::render(&polebench::checks::Checks::new(group).doc());
    let row = table.lines().find(|l| l.starts_with("| T1 |")).unwrap();
    assert!(row.ends_with("| measured |"), "{row}");
    let held = checks.len() - measured.len();
    let passed = checks.iter().filter(|c| c.pass && !c.is_measurement()).count();
    let ran = checks.iter().filter(|c| !c.is_measurement() && c.not_run.is_none()).count();
    assert!(held >= ran);
    let heading = format!("verify mujoco: {passed} of {ran} run passed");
    assert!(
        table.contains(&heading) && table.contains(&format!(", {} measurements", measured.len())),
        "{table}"
    );
}
