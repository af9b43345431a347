//! What the weights do on the plant, and what return does not show. [`q_table`] solves a list
//! of state weightings and measures each: sweeps, ρ, nominal return, critical θ̇₀ and how far
//! the cart wanders. [`r_sweep`] varies the input weight: the direction of `K` rotates
//! ([`polebench_control::lqr::sensitivity::rotation`]), alongside a return that does not move.

use crate::basin::{self, Axis, ReturnStats};
use polebench_control::lqr::mat::Vec4;
use polebench_control::lqr::sensitivity::{angle, rotation, unit};
use polebench_control::lqr::{design, Weights};
use polebench_plants::cartpole::CartPole;
use polebench_plants::cartpole::{Integrator, Params};
use serde::{Deserialize, Serialize};

/// One row of the Q table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QRow {
    pub name: String,
    pub weights: Weights,
    pub sweeps: u32,
    pub converged: bool,
    #[serde(with = "polebench_core::io::float")]
    pub rho: f64,
    #[serde(with = "polebench_core::io::float")]
    pub k: Vec4,
    #[serde(rename = "return")]
    pub ret: ReturnStats,
    /// Bang-bang critical θ̇₀ by the study's bisection.
    #[serde(with = "polebench_core::io::float")]
    pub critical_theta_dot: Option<f64>,
    /// Largest `|x|` over the return episodes.
    #[serde(with = "polebench_core::io::float")]
    pub max_abs_x: f64,
}

/// Solve and measure each weighting with the bang-bang law on the explicit-Euler plant.
pub fn q_table(p: &Params, rows: &[(&str, Weights)], episodes: usize, seed: u64) -> Vec<QRow> {
    rows.iter()
        .map(|(name, w)| {
            let lqr = design(p, w);
            let bb = lqr.bang_bang();
            let ret = basin::nominal_return(&bb, &CartPole::new(*p, Integrator::Explicit), episodes, seed);
            let crit =
                basin::bisect_study(&bb, &CartPole::new(*p, Integrator::Explicit), Axis::ThetaDot).critical;
            QRow {
                name: name.to_string(),
                weights: *w,
                sweeps: lqr.sweeps,
                converged: lqr.converged,
                rho: lqr.rho,
                k: lqr.k,
                ret,
                critical_theta_dot: crit,
                max_abs_x: ret.max_abs_x,
            }
        })
        .collect()
}

/// One row of the R sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RRow {
    #[serde(with = "polebench_core::io::float")]
    pub r: f64,
    #[serde(with = "polebench_core::io::float")]
    pub k: Vec4,
    /// `K / |K|`.
    #[serde(with = "polebench_core::io::float")]
    pub direction: Vec4,
    /// Angle (rad) between this direction and the first row's.
    #[serde(with = "polebench_core::io::float")]
    pub angle_from_first: f64,
    pub sweeps: u32,
    pub converged: bool,
    #[serde(with = "polebench_core::io::float")]
    pub rho: f64,
    #[serde(rename = "return")]
    pub ret: ReturnStats,
}

/// The R sweep and the total rotation of the gain direction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RSweep {
    #[serde(with = "polebench_core::io::float")]
    pub q: Vec4,
    pub rows: Vec<RRow>,
    /// `max_i |k̂_first[i] − k̂_last[i]|` for the unit gain directions at the first and last `R`.
    #[serde(with = "polebench_core::io::float")]
    pub rotation: f64,
    /// Angle (rad) between the unit gain directions at the first and last `R`.
    #[serde(with = "polebench_core::io::float")]
    pub rotation_angle: f64,
    /// The largest angle between any two rows' directions.
    #[serde(with = "polebench_core::io::float")]
    pub max_pairwise_angle: f64,
    /// Largest minus smallest mean return across the rows.
    #[serde(with = "polebench_core::io::float")]
    pub return_spread: f64,
}

/// Solve `Q = diag(q)` with each `R` in `rs` and measure the bang-bang return.
pub fn r_sweep(p: &Params, q: Vec4, rs: &[f64], episodes: usize, seed: u64) -> RSweep {
    let mut rows: Vec<RRow> = Vec::with_capacity(rs.len());
    for &r in rs {
        let lqr = design(p, &Weights { q, r });
        let direction = unit(&lqr.k);
        let angle_from_first = rows.first().map_or(0.0, |f| angle(&f.direction, &direction));
        let ret =
            basin::nominal_return(&lqr.bang_bang(), &CartPole::new(*p, Integrator::Explicit), episodes, seed);
        rows.push(RRow {
            r,
            k: lqr.k,
            direction,
            angle_from_first,
            sweeps: lqr.sweeps,
            converged: lqr.converged,
            rho: lqr.rho,
            ret,
        });
    }
    let dirs: Vec<Vec4> = rows.iter().map(|r| r.direction).collect();
    let (rotation, rotation_angle, max_pairwise_angle) = rotation(&dirs);
    let means = rows.iter().map(|r| r.ret.mean);
    let return_spread = means.clone().fold(f64::NEG_INFINITY, f64::max) - means.fold(f64::INFINITY, f64::min);
    RSweep { q, rows, rotation, rotation_angle, max_pairwise_angle, return_spread }
}
