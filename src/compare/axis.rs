//! Critical disturbance along one axis, for LQR and every policy: the study's bisection from the
//! exact origin (bracket [0, 4], 60 halvings, 500 steps) and, because the survive set is not
//! monotone near its edge, the smallest failing value on a grid from 0 up to the bisection's
//! failing end (which bounds it: that end is known to fail).

use super::{spread, Contender, Pick};
use polebench_control::Controller;
use polebench_measure::basin::{self, Axis, Bisection, GridScan};
use polebench_plants::cartpole::env::MAX_EPISODE_STEPS;
use polebench_plants::cartpole::CartPole;
use polebench_plants::cartpole::{Integrator, Params};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One controller's critical value along one axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Critical {
    pub label: String,
    pub seed: Option<u64>,
    pub bisection: Bisection,
    /// The bisection's answer (`null` when the bracket was invalid).
    #[serde(with = "polebench_core::io::float")]
    pub critical: Option<f64>,
    pub grid: GridScan,
    #[serde(with = "polebench_core::io::float")]
    pub smallest_failing: Option<f64>,
}

/// One axis for LQR and every policy, with the summary the write-up's table shows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisRow {
    pub axis: Axis,
    pub lqr: Critical,
    pub ppo: Vec<Critical>,
    /// Median over policies of the bisection figure (an invalid bracket counts as 0: the
    /// policy does not even survive the origin).
    #[serde(with = "polebench_core::io::float")]
    pub ppo_median: f64,
    pub ppo_best: Pick,
    pub ppo_worst: Pick,
    #[serde(with = "polebench_core::io::float")]
    pub median_ratio_to_lqr: Option<f64>,
    /// Median over policies of the grid's smallest failing value.
    #[serde(with = "polebench_core::io::float")]
    pub grid_ppo_median: f64,
}

/// The bisection (`known`, or the study's bisection run here), then the grid over `[0, hi]`
/// where `hi` is the bisection's failing end.
#[allow(clippy::too_many_arguments)]
pub fn critical<C: Controller + ?Sized>(
    c: &C,
    label: String,
    seed: Option<u64>,
    p: &Params,
    integ: Integrator,
    axis: Axis,
    spacing: f64,
    known: Option<Bisection>,
) -> Critical {
    let bisection = known.unwrap_or_else(|| basin::bisect_study(c, &CartPole::new(*p, integ), axis));
    let top = bisection.hi.max(spacing);
    let points = ((top / spacing).ceil() as u32 + 1).max(2);
    let grid = basin::grid_scan(c, &CartPole::new(*p, integ), axis, (0.0, top), points, MAX_EPISODE_STEPS);
    Critical {
        label,
        seed,
        critical: bisection.critical,
        bisection,
        smallest_failing: grid.smallest_failing,
        grid,
    }
}

/// [`critical`] for LQR and every policy along `axis`; `known` holds the bisections when they
/// were measured already (LQR's, then each policy's: the profiles' θ̇₀ and ẋ₀ axes).
pub fn row<L: Controller + ?Sized, P: Contender>(
    lqr: &L,
    policies: &[(String, P)],
    p: &Params,
    integ: Integrator,
    axis: Axis,
    spacing: f64,
    known: Option<(Bisection, Vec<Bisection>)>,
) -> AxisRow {
    let (lqr_b, ppo_b) = match known {
        Some((l, ps)) => (Some(l), ps.into_iter().map(Some).collect()),
        None => (None, vec![None; policies.len()]),
    };
    let lqr_c = critical(lqr, lqr.name(), None, p, integ, axis, spacing, lqr_b);
    let ppo: Vec<Critical> = policies
        .par_iter()
        .zip(ppo_b)
        .map(|((label, pol), b)| critical(pol, label.clone(), pol.seed(), p, integ, axis, spacing, b))
        .collect();
    let values: Vec<f64> = ppo.iter().map(|c| c.critical.unwrap_or(0.0)).collect();
    let (ppo_median, ppo_best, ppo_worst) = spread(&values, policies, true);
    let grid: Vec<f64> = ppo.iter().map(|c| c.smallest_failing.unwrap_or(0.0)).collect();
    AxisRow {
        axis,
        median_ratio_to_lqr: lqr_c.critical.map(|l| ppo_median / l),
        lqr: lqr_c,
        ppo,
        ppo_median,
        ppo_best,
        ppo_worst,
        grid_ppo_median: polebench_stats::median(&grid),
    }
}
