//! The achievable region of attraction: every point of `compare`'s (θ̇₀, ẋ₀) grid classified as
//! survivable (a witness replayed on the plant), refuted (every sequence terminates, by
//! [`refute`]) or undecided within the budget, and its area — the ceiling any controller's
//! region on the same grid can be measured against ([`RoaLimit::fraction`]).
//!
//! Each point tries, cheapest first: LQR's episode, the receding-horizon controller's, the
//! refutation search, then a beam search. A controller's surviving episode *is* a witness, so
//! the achievable region contains every controller's.

use super::mpc::Mpc;
use super::refute::{refute, RefuteOptions};
use super::track::TrackBound;
use super::witness::{beam, controller_actions, lqr_law, BeamOptions};
use crate::roa::RoaOptions;
use polebench_core::{Error, Result};
use polebench_plants::cartpole::env::MAX_EPISODE_STEPS;
use polebench_plants::cartpole::State;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The grid and the per-point budgets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoaLimitOptions {
    /// Extent and points per axis; `compare`'s default is ±5 with 51 points.
    pub extent: f64,
    pub points: u32,
    pub mpc_horizon: u32,
    pub beam: BeamOptions,
    pub refute: RefuteOptions,
}

impl Default for RoaLimitOptions {
    fn default() -> Self {
        let g = RoaOptions::default();
        RoaLimitOptions {
            extent: g.extent,
            points: g.points,
            mpc_horizon: 7,
            beam: BeamOptions { width: 300, ..BeamOptions::default() },
            refute: RefuteOptions { max_depth: 30, max_states: 200_000, pole_bound: true, track_bound: true },
        }
    }
}

/// How one point was decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Outcome {
    Lqr,
    Mpc,
    Beam,
    Refuted,
    Undecided,
}

impl Outcome {
    fn symbol(self) -> char {
        match self {
            Outcome::Lqr | Outcome::Mpc | Outcome::Beam => 'W',
            Outcome::Refuted => 'R',
            Outcome::Undecided => '?',
        }
    }
}

/// Points decided by each method.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DecidedBy {
    pub lqr: u32,
    pub mpc: u32,
    pub beam: u32,
    pub search: u32,
}

/// The achievable region on the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoaLimit {
    /// θ̇₀ values (columns) and ẋ₀ values (rows), exactly `compare`'s.
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub cell_area: f64,
    /// Row `j` is ẋ₀ = `ys[j]`, character `i` is θ̇₀ = `xs[i]`: `W` survivable (witness), `R`
    /// refuted, `?` undecided.
    pub rows: Vec<String>,
    pub witnessed: u32,
    pub refuted: u32,
    pub undecided: u32,
    pub decided_by: DecidedBy,
    /// `witnessed · cell_area` and `(witnessed + undecided) · cell_area`: the achievable area lies
    /// between them, in (rad/s)·(m/s).
    pub area_low: f64,
    pub area_high: f64,
    /// LQR's points on the same grid and its fraction of the achievable area, bracketed.
    pub lqr_points: u32,
    pub lqr_fraction_low: Option<f64>,
    pub lqr_fraction_high: Option<f64>,
    pub wall_s: f64,
}

fn classify(s0: State, opts: &RoaLimitOptions, mpc: &Mpc, track: Option<&TrackBound>) -> Outcome {
    let (lqr, _) = lqr_law();
    if controller_actions(&lqr, s0, MAX_EPISODE_STEPS).is_some() {
        return Outcome::Lqr;
    }
    if controller_actions(mpc, s0, MAX_EPISODE_STEPS).is_some() {
        return Outcome::Mpc;
    }
    if refute(s0, &opts.refute, track, None).refuted {
        return Outcome::Refuted;
    }
    // A beam candidate counts only once it replays without termination.
    match beam(s0, &opts.beam, track, &lqr)
        .map(|a| super::witness::Witness::new("grid", 0.0, s0, a, String::new()))
    {
        Some(Ok(_)) => Outcome::Beam,
        _ => Outcome::Undecided,
    }
}

/// Classify every grid point.
pub fn run(opts: &RoaLimitOptions, track: Option<&TrackBound>) -> Result<RoaLimit> {
    let t0 = std::time::Instant::now();
    if !((3..=401).contains(&opts.points) && opts.extent.is_finite() && opts.extent > 0.0) {
        return Err(Error::invalid(
            "region-of-attraction grid",
            format!(
                "{} points over ±{} (need 3..=401 points, extent > 0)",
                opts.points,
                polebench_core::fmt::num(opts.extent)
            ),
        ));
    }
    let vals = RoaOptions::square(opts.extent, opts.points).values();
    let n = vals.len();
    let mpc = Mpc::new(opts.mpc_horizon)?;
    let outcomes: Vec<Outcome> = (0..n * n)
        .into_par_iter()
        .map(|k| classify([0.0, vals[k / n], 0.0, vals[k % n]], opts, &mpc, track))
        .collect();
    let count = |f: &dyn Fn(Outcome) -> bool| outcomes.iter().filter(|&&o| f(o)).count() as u32;
    let witnessed = count(&|o| o.symbol() == 'W');
    let undecided = count(&|o| o == Outcome::Undecided);
    let step = vals[1] - vals[0];
    let cell_area = step * step;
    let lqr_points = count(&|o| o == Outcome::Lqr);
    let frac = |den: u32| (den > 0).then(|| lqr_points as f64 / den as f64);
    Ok(RoaLimit {
        xs: vals.clone(),
        ys: vals,
        cell_area,
        rows: outcomes.chunks(n).map(|r| r.iter().map(|o| o.symbol()).collect()).collect(),
        witnessed,
        refuted: count(&|o| o == Outcome::Refuted),
        undecided,
        decided_by: DecidedBy {
            lqr: lqr_points,
            mpc: count(&|o| o == Outcome::Mpc),
            beam: count(&|o| o == Outcome::Beam),
            search: count(&|o| o == Outcome::Refuted),
        },
        area_low: witnessed as f64 * cell_area,
        area_high: (witnessed + undecided) as f64 * cell_area,
        lqr_points,
        lqr_fraction_low: frac(witnessed + undecided),
        lqr_fraction_high: frac(witnessed),
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

impl RoaLimit {
    /// A controller's map on the same grid (`compare`'s `Map::survive` rows, `'1'` = survives)
    /// as a fraction of the achievable area: `(points / (witnessed + undecided),
    /// points / witnessed)`. An error if the grids differ, or if the controller survives a point
    /// this region refutes — which would mean a bug in one of them.
    pub fn fraction(&self, survive: &[String]) -> Result<(f64, f64)> {
        let n = self.xs.len();
        if survive.len() != n || survive.iter().any(|r| r.chars().count() != n) {
            return Err(Error::invalid("region map", format!("not on the limit's {n}×{n} grid")));
        }
        let mut points = 0u32;
        for (j, (row, lim)) in survive.iter().zip(&self.rows).enumerate() {
            for (i, (c, l)) in row.chars().zip(lim.chars()).enumerate() {
                if c == '1' {
                    if l == 'R' {
                        return Err(Error::Numerical(format!(
                            "a controller survives (θ̇₀, ẋ₀) = ({}, {}), which the limit refutes",
                            self.xs[i], self.ys[j]
                        )));
                    }
                    points += 1;
                }
            }
        }
        let high = self.witnessed + self.undecided;
        if self.witnessed == 0 {
            return Err(Error::Numerical("the achievable region has no witnessed point".into()));
        }
        Ok((points as f64 / high as f64, points as f64 / self.witnessed as f64))
    }
}

#[cfg(test)]
mod tests {
    use super::{run, RoaLimitOptions};

    #[test]
    fn a_refused_extent_prints_in_a_few_characters() {
        let opts = RoaLimitOptions { extent: -1e300, ..Default::default() };
        let msg = run(&opts, None).expect_err("a negative extent is refused").to_string();
        assert!(msg.contains("±-1.000e300") && msg.len() < 120, "{msg}");
    }
}
