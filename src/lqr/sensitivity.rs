//! How the LQR design responds to its weights, and what return does not show.
//!
//! [`q_table`] solves a list of state weightings and measures each on the plant: sweeps, ρ,
//! nominal return, critical θ̇₀ and how far the cart wanders. [`r_sweep`] varies the input
//! weight: the Riccati equation is not linear in `R`, so the *direction* of `K` rotates, and the
//! sweep reports by how much — alongside a return that does not move.

use super::mat::{dot, Vec4};
use super::{design, Weights};
use crate::basin::{self, Axis, ReturnStats};
use crate::plant::{Integrator, Params};
use serde::Serialize;

/// The study's four state weightings, with their names.
pub fn study_q_rows() -> Vec<(&'static str, Weights)> {
    vec![
        ("I4", Weights { q: [1.0, 1.0, 1.0, 1.0], r: 1.0 }),
        ("diag(1,1,10,10) pole-weighted", Weights { q: [1.0, 1.0, 10.0, 10.0], r: 1.0 }),
        ("diag(10,10,1,1) cart-weighted", Weights { q: [10.0, 10.0, 1.0, 1.0], r: 1.0 }),
        ("diag(0,0,1,1) pole only", Weights { q: [0.0, 0.0, 1.0, 1.0], r: 1.0 }),
    ]
}

/// The study's input weights, 0.01 → 100.
pub const STUDY_R: [f64; 5] = [0.01, 0.1, 1.0, 10.0, 100.0];

/// One row of the Q table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QRow {
    pub name: String,
    pub weights: Weights,
    pub sweeps: u32,
    pub converged: bool,
    pub rho: f64,
    pub k: Vec4,
    #[serde(rename = "return")]
    pub ret: ReturnStats,
    /// Bang-bang critical θ̇₀ by the study's bisection.
    pub critical_theta_dot: Option<f64>,
    /// Largest `|x|` over the return episodes.
    pub max_abs_x: f64,
}

/// Solve and measure each weighting with the bang-bang law on the explicit-Euler plant.
pub fn q_table(p: &Params, rows: &[(&str, Weights)], episodes: usize, seed: u64) -> Vec<QRow> {
    rows.iter()
        .map(|(name, w)| {
            let lqr = design(p, w);
            let bb = lqr.bang_bang();
            let ret = basin::nominal_return(&bb, p, Integrator::Explicit, episodes, seed);
            let crit = basin::bisect_study(&bb, p, Integrator::Explicit, Axis::ThetaDot).critical;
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
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RRow {
    pub r: f64,
    pub k: Vec4,
    /// `K / |K|`.
    pub direction: Vec4,
    /// Angle (rad) between this direction and the first row's.
    pub angle_from_first: f64,
    pub sweeps: u32,
    pub converged: bool,
    pub rho: f64,
    #[serde(rename = "return")]
    pub ret: ReturnStats,
}

/// The R sweep and the total rotation of the gain direction.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RSweep {
    pub q: Vec4,
    pub rows: Vec<RRow>,
    /// `max_i |k̂_first[i] − k̂_last[i]|` for the unit gain directions at the first and last `R`
    /// (the measure the write-up's 0.130 is in).
    pub rotation: f64,
    /// Angle (rad) between the unit gain directions at the first and last `R`.
    pub rotation_angle: f64,
    /// The largest angle between any two rows' directions.
    pub max_pairwise_angle: f64,
    /// Largest minus smallest mean return across the rows.
    pub return_spread: f64,
}

fn unit(k: &Vec4) -> Vec4 {
    let n = dot(k, k).sqrt();
    k.map(|v| v / n)
}

/// Angle between two unit vectors, computed from the chord so it stays accurate when small.
fn angle(u: &Vec4, v: &Vec4) -> f64 {
    let d: Vec4 = std::array::from_fn(|i| u[i] - v[i]);
    2.0 * (0.5 * dot(&d, &d).sqrt()).min(1.0).asin()
}

/// Solve `Q = diag(q)` with each `R` in `rs` and measure the bang-bang return.
pub fn r_sweep(p: &Params, q: Vec4, rs: &[f64], episodes: usize, seed: u64) -> RSweep {
    let mut rows: Vec<RRow> = Vec::with_capacity(rs.len());
    for &r in rs {
        let lqr = design(p, &Weights { q, r });
        let direction = unit(&lqr.k);
        let angle_from_first = rows.first().map_or(0.0, |f| angle(&f.direction, &direction));
        let ret = basin::nominal_return(&lqr.bang_bang(), p, Integrator::Explicit, episodes, seed);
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
    let rotation_angle = rows.last().map_or(0.0, |l| l.angle_from_first);
    let rotation = match (rows.first(), rows.last()) {
        (Some(f), Some(l)) => (0..4).map(|i| (f.direction[i] - l.direction[i]).abs()).fold(0.0, f64::max),
        _ => 0.0,
    };
    let mut max_pairwise_angle: f64 = 0.0;
    for a in &rows {
        for b in &rows {
            max_pairwise_angle = max_pairwise_angle.max(angle(&a.direction, &b.direction));
        }
    }
    let means = rows.iter().map(|r| r.ret.mean);
    let return_spread = means.clone().fold(f64::NEG_INFINITY, f64::max) - means.fold(f64::INFINITY, f64::min);
    RSweep { q, rows, rotation, rotation_angle, max_pairwise_angle, return_spread }
}
