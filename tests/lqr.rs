//! The LQR baseline, asserted: the eight checks, the study's figures, agreement with an
//! independent DARE solution on weightings nobody tuned for, the basin, and the command line.

use polebench::basin::{self, Axis};
use polebench::cartpole::CartPole;
use polebench::cartpole::{Integrator, Params};
use polebench::lqr::{self, doubling, mat, riccati, Weights};
use polebench::rng::{stream, Stream};
use rand::Rng;
use std::process::Command;

#[test]
fn all_eight_lqr_checks_pass() {
    let checks = polebench::checks::lqr::run_all();
    let ids: Vec<&str> = checks.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids, ["L1", "L2", "L3", "L4", "L5", "L6", "L7", "L8"]);
    for c in &checks {
        assert!(c.pass, "check {} failed: {} measured {} (bound {})", c.id, c.what, c.measured, c.bound);
    }
}

#[test]
fn study_gain_spectral_radius_and_sweeps() {
    let l = lqr::design(&Params::default(), &Weights::identity());
    let want = [-0.910126, -2.132488, -30.594563, -7.841506];
    for (k, w) in l.k.iter().zip(want) {
        assert!((k - w).abs() < 5e-7, "K = {:?}", l.k);
    }
    assert!((l.rho - 0.983919).abs() < 5e-7, "ρ = {}", l.rho);
    assert!(l.converged);
    assert_eq!(l.sweeps, 866);
    let predicted = l.predicted_sweeps.unwrap();
    assert!((predicted - 923.0).abs() < 1.0, "predicted {predicted}");
    // Sum and product of the eigenvalues against trace and determinant (LU), a route to the
    // spectrum that does not go through the characteristic polynomial's coefficients.
    let sum: f64 = l.eigenvalues.iter().map(|z| z.re).sum();
    assert!((sum - mat::trace(&l.closed_loop)).abs() < 1e-13, "{sum} vs {}", mat::trace(&l.closed_loop));
    let (mut pr, mut pi) = (1.0, 0.0);
    for z in &l.eigenvalues {
        (pr, pi) = (pr * z.re - pi * z.im, pr * z.im + pi * z.re);
    }
    assert!((pr - mat::det(&l.closed_loop)).abs() < 1e-13 && pi.abs() < 1e-13);
}

#[test]
fn pole_only_weighting_is_marginal_and_terminates() {
    let l = lqr::design(&Params::default(), &Weights { q: [0.0, 0.0, 1.0, 1.0], r: 1.0 });
    assert!(l.converged, "stopped after {} sweeps", l.sweeps);
    assert!((l.rho - 1.0).abs() < 5e-5, "ρ = {}", l.rho);
    assert!(l.predicted_sweeps.is_none() || l.rho < 1.0);
}

#[test]
fn nonconvergence_is_reported_not_looped() {
    let (ad, bd) = lqr::linearise::discrete(&Params::default());
    let opts = riccati::RiccatiOptions { max_sweeps: 50, ..Default::default() };
    let r = riccati::iterate(&ad, &bd, &mat::identity(), 1.0, &opts);
    assert!(!r.converged);
    assert_eq!(r.sweeps, 50);
}

/// Random positive weightings over six decades: the recursion's gain against the gain from the
/// doubling solution.
#[test]
fn gain_agrees_with_doubling_on_random_weightings() {
    let p = Params::default();
    let mut rng = stream(99, Stream::Checks(300));
    let mut worst: f64 = 0.0;
    for _ in 0..12 {
        let q: [f64; 4] = std::array::from_fn(|_| 10f64.powf(rng.random_range(-3.0..3.0)));
        let r = 10f64.powf(rng.random_range(-2.0..2.0));
        let l = lqr::design(&p, &Weights { q, r });
        assert!(l.converged, "q {q:?} r {r}");
        let d = doubling::solve(&l.ad, &l.bd, &mat::diag(&q), r);
        assert!(d.converged, "doubling q {q:?} r {r}");
        let kd = riccati::gain(&l.ad, &l.bd, r, &d.p);
        let diff: [f64; 4] = std::array::from_fn(|i| l.k[i] - kd[i]);
        let rel = mat::max_abs_vec(&diff) / mat::max_abs_vec(&kd);
        assert!(rel <= 1e-8, "q {q:?} r {r}: K rel diff {rel:e}");
        worst = worst.max(rel);
    }
    eprintln!("worst K rel diff over 12 random weightings: {worst:e}");
}

#[test]
fn basin_figures_of_the_study() {
    let p = Params::default();
    let l = lqr::design(&p, &Weights::identity());
    let (bb, cl) = (l.bang_bang(), l.clipped());
    let ex = Integrator::Explicit;
    let crit = |c: &dyn polebench::control::Controller, a| {
        basin::bisect_study(c, &CartPole::new(p, ex), a).critical.unwrap()
    };
    assert!((crit(&bb, Axis::ThetaDot) - 2.169320).abs() < 5e-7);
    assert!((crit(&bb, Axis::XDot) - 2.435404).abs() < 5e-7);
    assert!((crit(&cl, Axis::ThetaDot) - 1.9632).abs() < 5e-5);
    assert!((crit(&cl, Axis::XDot) - 1.9593).abs() < 5e-5);
    assert_eq!(crit(&bb, Axis::Theta), p.theta_threshold);
}

#[test]
fn grid_scan_is_thread_count_independent() {
    let p = Params::default();
    let bb = lqr::design(&p, &Weights::identity()).bang_bang();
    let scan = || {
        basin::grid_scan(&bb, &CartPole::new(p, Integrator::Explicit), Axis::ThetaDot, (2.16, 2.19), 601, 500)
    };
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(scan);
    let many = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap().install(scan);
    assert_eq!(one, many);
    assert!(one.flips > 2, "the edge is not monotone: {one:?}");
    let w1 = basin::widened_sweep(&bb, &CartPole::new(p, Integrator::Explicit), 2.0, 100, 5);
    let w2 = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| basin::widened_sweep(&bb, &CartPole::new(p, Integrator::Explicit), 2.0, 100, 5));
    assert_eq!(w1, w2);
}

#[test]
fn widened_states_are_common_random_numbers() {
    let a = basin::widened_states(1.0, 50, 3);
    let b = basin::widened_states(2.0, 50, 3);
    assert_eq!(a.len(), 50);
    for (sa, sb) in a.iter().zip(&b) {
        assert_eq!(sa[0], sb[0]);
        assert_eq!(sa[2], sb[2]);
        assert!((2.0 * sa[1] - sb[1]).abs() < 1e-15 && (2.0 * sa[3] - sb[3]).abs() < 1e-15);
        assert!(sa[1].abs() <= 1.0 && sa[0].abs() <= 0.05);
    }
}

fn polebench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_polebench")).args(args).output().unwrap()
}

#[test]
fn cli_rejects_bad_weights_with_exit_2() {
    for bad in [
        vec!["lqr", "--q", "1,1,1"],
        vec!["lqr", "--q", "1,-1,1,1"],
        vec!["lqr", "--q", "1,NaN,1,1"],
        vec!["lqr", "--r", "0"],
        vec!["lqr", "--r", "-2"],
        vec!["lqr", "--r", "nan"],
    ] {
        let out = polebench(&bad);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: ") && err.trim().lines().count() == 1, "{bad:?}: {err}");
    }
}

#[test]
fn cli_json_has_the_contract_keys() {
    let dir = std::env::temp_dir().join(format!("polebench-lqr-test-{}", std::process::id()));
    let out = polebench(&["lqr", "--q", "2,1,5,1", "--r", "0.5", "--json", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["K"].as_array().unwrap().len(), 4);
    assert_eq!(v["P"].as_array().unwrap().len(), 4);
    assert!(v["rho"].as_f64().unwrap() < 1.0);
    assert!(v["sweeps"].as_u64().unwrap() > 0);
    assert_eq!(v["eigenvalues"].as_array().unwrap().len(), 4);
    assert_eq!(v["return"]["episodes"].as_u64(), Some(1000));
    for key in ["mean", "min", "max"] {
        assert!(v["return"][key].is_f64(), "{key}");
    }
    assert!(v["basin"]["bang_bang"]["theta_dot"]["bisection"]["critical"].is_f64());
    // √(g/D) beside the eigenvalues it is (the weighting does not change the open loop)
    let o = &v["open_loop"];
    let rate = (9.8f64 / (0.5 * (4.0 / 3.0 - 0.1 / 1.1))).sqrt();
    assert!((o["closed_form"].as_f64().unwrap() - rate).abs() < 1e-12, "{o}");
    assert!(
        o["continuous_diff"].as_f64().unwrap().abs() < 1e-9
            && o["discrete_diff"].as_f64().unwrap().abs() < 1e-9
    );
    let written = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(written, 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A weighting whose slowest closed-loop mode is an oscillating pair: the single-sweep rule is
/// first met at a zero crossing of the oscillating error (sweep 13 094, K then wrong by 3.6e−7).
/// The confirmation run must reject that stop.
#[test]
fn oscillating_convergence_does_not_stop_at_a_zero_crossing() {
    let p = Params::default();
    let q = [0.0022900673665210564, 1.6802624116147343e-5, 2.7586768612504057e-5, 137.42479764678217];
    let r = 2436.478603655256;
    let l = lqr::design(&p, &Weights { q, r });
    assert!(l.converged);
    let d = doubling::solve(&l.ad, &l.bd, &mat::diag(&q), r);
    let kd = riccati::gain(&l.ad, &l.bd, r, &d.p);
    let diff: [f64; 4] = std::array::from_fn(|i| l.k[i] - kd[i]);
    let rel = mat::max_abs_vec(&diff) / mat::max_abs_vec(&kd);
    assert!(rel <= 1e-8, "K rel diff {rel:e} after {} sweeps", l.sweeps);
    assert!(l.sweeps > 13_094, "stopped at {}", l.sweeps);
}
