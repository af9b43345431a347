//! The region of attraction of LQR and every policy on one grid ([`polebench_measure::roa`]),
//! with each policy's area as a ratio to LQR's and the median, smallest and largest ratio.

use super::Contender;
use polebench_control::Controller;
pub use polebench_measure::roa::{map, outcomes, starts, try_outcomes, Map, Roa, RoaOptions};
use polebench_plants::cartpole::{Integrator, Params};
use rayon::prelude::*;

/// LQR's map and every policy's, with the area ratios, each grid run here.
pub fn run<L: Controller + ?Sized, P: Contender>(
    lqr: &L,
    policies: &[(String, P)],
    p: &Params,
    integ: Integrator,
    opts: &RoaOptions,
) -> Roa {
    let vals = opts.values();
    let lqr_grid: Vec<bool> = outcomes(lqr, p, integ, &vals).concat();
    let ppo: Vec<Vec<bool>> =
        policies.par_iter().map(|(_, pol)| outcomes(pol, p, integ, &vals).concat()).collect();
    let ppo_grids: Vec<&[bool]> = ppo.iter().map(|g| g.as_slice()).collect();
    of_outcomes(&lqr.name(), policies, opts, &lqr_grid, &ppo_grids)
}

/// LQR's map and every policy's from their grids' outcomes (row-major on `opts.values()`, as
/// [`starts`] orders them), with the area ratios.
pub fn of_outcomes<P: Contender>(
    lqr: &str,
    policies: &[(String, P)],
    opts: &RoaOptions,
    lqr_grid: &[bool],
    ppo_grids: &[&[bool]],
) -> Roa {
    let vals = opts.values();
    let n = vals.len();
    let step = vals[1] - vals[0];
    let cell_area = step * step;
    let lqr_map = map(lqr.to_string(), None, lqr_grid, n, cell_area, None);
    let lp = Some(lqr_map.surviving_points);
    let ppo: Vec<Map> = policies
        .iter()
        .zip(ppo_grids)
        .map(|((label, pol), g)| map(label.clone(), pol.seed(), g, n, cell_area, lp))
        .collect();
    let ratios: Vec<f64> = ppo.iter().filter_map(|m| m.ratio_to_lqr).collect();
    let range = polebench_stats::quantile::median_range(&ratios);
    let (ratio_median, ratio_min, ratio_max) = (range.map(|r| r.0), range.map(|r| r.1), range.map(|r| r.2));
    Roa { xs: vals.clone(), ys: vals, cell_area, lqr: lqr_map, ppo, ratio_median, ratio_min, ratio_max }
}
