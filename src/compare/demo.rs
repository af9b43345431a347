//! The write-up's demonstration in three windows: one disturbance, θ̇₀ = 1.5 rad/s from the exact
//! origin (no random initialisation), given to LQR and to the worst and the best policy by
//! critical θ̇₀. Each row says whether the controller survives 500 steps or at which step it
//! falls, and how far the pole leaned, as a percentage of the termination angle.

use super::AxisRow;
use polebench_control::Controller;
use polebench_measure::basin::{self, Axis};
use polebench_plants::cartpole::env::MAX_EPISODE_STEPS;
use polebench_plants::cartpole::CartPole;
use polebench_plants::cartpole::{Integrator, Params};
use serde::{Deserialize, Serialize};

/// One controller's episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoRow {
    /// "LQR", "worst seed" or "best seed".
    pub role: String,
    pub label: String,
    pub survived: bool,
    pub steps: u32,
    /// Simulated time of the terminal step (`steps · τ`), when it fell.
    #[serde(with = "polebench_core::io::float")]
    pub fell_at_s: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub peak_abs_theta: f64,
    #[serde(with = "polebench_core::io::float")]
    pub peak_pct_of_limit: f64,
}

/// The three episodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Demo {
    #[serde(with = "polebench_core::io::float")]
    pub theta_dot0: f64,
    pub rows: Vec<DemoRow>,
}

fn row<C: Controller + ?Sized>(
    c: &C,
    role: &str,
    label: String,
    p: &Params,
    integ: Integrator,
    v: f64,
) -> DemoRow {
    let o = basin::episode(
        c,
        &CartPole::new(*p, integ),
        polebench_plants::cartpole::start(Axis::ThetaDot, v),
        MAX_EPISODE_STEPS,
    );
    DemoRow {
        role: role.into(),
        label,
        survived: o.survived,
        steps: o.steps,
        fell_at_s: (!o.survived).then_some(o.steps as f64 * p.tau),
        peak_abs_theta: o.peak_abs_theta,
        peak_pct_of_limit: 100.0 * o.peak_abs_theta / p.theta_threshold,
    }
}

/// LQR, then the worst and the best policy of `theta_dot` (the critical-θ̇₀ row).
pub fn run<L: Controller + ?Sized, P: super::Contender>(
    lqr: &L,
    policies: &[(String, P)],
    theta_dot: &AxisRow,
    p: &Params,
    integ: Integrator,
    v: f64,
) -> Demo {
    let find = |label: &str| policies.iter().find(|(l, _)| l == label).map(|(_, pol)| pol);
    let mut rows = vec![row(lqr, "LQR", lqr.name(), p, integ, v)];
    for (role, pick) in [("worst seed", &theta_dot.ppo_worst), ("best seed", &theta_dot.ppo_best)] {
        if let Some(pol) = find(&pick.label) {
            rows.push(row(pol, role, pick.label.clone(), p, integ, v));
        }
    }
    Demo { theta_dot0: v, rows }
}
