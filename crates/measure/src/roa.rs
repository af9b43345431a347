//! The region of attraction in two dimensions: every (θ̇₀, ẋ₀) on a square grid, started from
//! the otherwise exact origin, run for 500 steps on the nonlinear plant. The bisections see one
//! ray of it each; the map shows its shape and its ragged edge.
//!
//! Both signs of both velocities are scanned. The plant is mirror-symmetric (x, θ → −x, −θ), and
//! so is the bang-bang LQR law, so for LQR the quadrants (−,−) and (−,+) repeat (+,+) and
//! (+,−). A trained network has no such constraint, and `mirror_mismatch` counts the grid points
//! whose outcome differs from their mirror image's — how asymmetric the learned basin is.
//! The grid is symmetric about 0 by construction (`xᵢ = e·(2i − (n−1))/(n−1)`, so `x₍ₙ₋₁₋ᵢ₎ = −xᵢ`
//! exactly), which makes that comparison exact.

use crate::basin;
use polebench_control::Controller;
use polebench_core::Result;
use polebench_doc::figures::grid::Grid;
use polebench_plants::cartpole;
use polebench_plants::cartpole::env::MAX_EPISODE_STEPS;
use polebench_plants::cartpole::{Integrator, Params};
use polebench_plants::{Axis, Plant, StateVector};
use serde::{Deserialize, Serialize};

/// The grid: `points` values per axis, the columns spanning `[−extent, extent]` and the rows
/// `[−row_extent, row_extent]` (the same span when it is not given: the cart-pole's square).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoaOptions {
    #[serde(with = "polebench_core::io::float")]
    pub extent: f64,
    pub points: u32,
    /// The rows' half-span, where the two axes have different units (Pendulum-v1's θ and θ̇).
    #[serde(default, skip_serializing_if = "Option::is_none", with = "polebench_core::io::float")]
    pub row_extent: Option<f64>,
}

impl Default for RoaOptions {
    fn default() -> Self {
        RoaOptions::square(5.0, 51)
    }
}

impl RoaOptions {
    /// `points` values per axis spanning `[−extent, extent]` on both axes.
    pub fn square(extent: f64, points: u32) -> Self {
        RoaOptions { extent, points, row_extent: None }
    }

    /// The column values, symmetric about 0 exactly.
    pub fn values(&self) -> Vec<f64> {
        symmetric(self.extent, self.points)
    }

    /// The row values, symmetric about 0 exactly.
    pub fn row_values(&self) -> Vec<f64> {
        symmetric(self.row_extent.unwrap_or(self.extent), self.points)
    }

    /// The area of one grid cell, in the columns' unit times the rows'.
    pub fn cell_area(&self) -> f64 {
        let (xs, ys) = (self.values(), self.row_values());
        (xs[1] - xs[0]) * (ys[1] - ys[0])
    }
}

/// `points` values spanning `[−extent, extent]`: `xᵢ = e·(2i − (n−1))/(n−1)`, so that
/// `x₍ₙ₋₁₋ᵢ₎ = −xᵢ` exactly.
fn symmetric(extent: f64, points: u32) -> Vec<f64> {
    let n = points.max(2) as usize;
    let d = (n - 1) as f64;
    (0..n).map(|i| extent * ((2 * i) as f64 - d) / d).collect()
}

/// One controller's map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Map {
    pub label: String,
    pub seed: Option<u64>,
    /// Row `j` is ẋ₀ = `ys[j]`; character `i` is θ̇₀ = `xs[i]`; '1' survives 500 steps.
    pub survive: Vec<String>,
    pub surviving_points: u32,
    /// `surviving_points · cell_area`, in (rad/s)·(m/s).
    #[serde(with = "polebench_core::io::float")]
    pub area: f64,
    /// `surviving_points` over LQR's.
    #[serde(with = "polebench_core::io::float")]
    pub ratio_to_lqr: Option<f64>,
    /// Points whose outcome differs from that at (−θ̇₀, −ẋ₀).
    pub mirror_mismatch: u32,
}

impl Map {
    /// The outcomes as booleans: `cells()[j][i]` is whether the start of row `j`, column `i`
    /// survives.
    pub fn cells(&self) -> Vec<Vec<bool>> {
        self.survive.iter().map(|row| row.chars().map(|c| c == '1').collect()).collect()
    }
}

/// Every controller's map on one grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Roa {
    /// θ̇₀ values (columns).
    #[serde(with = "polebench_core::io::float")]
    pub xs: Vec<f64>,
    /// ẋ₀ values (rows).
    #[serde(with = "polebench_core::io::float")]
    pub ys: Vec<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub cell_area: f64,
    pub lqr: Map,
    pub ppo: Vec<Map>,
    #[serde(with = "polebench_core::io::float")]
    pub ratio_median: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub ratio_min: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub ratio_max: Option<f64>,
}

/// Outcomes on the grid, row-major (`[j][i]` ↔ ẋ₀ = vals[j], θ̇₀ = vals[i]), run as batches.
pub fn outcomes<C: Controller + ?Sized>(
    c: &C,
    p: &Params,
    integ: Integrator,
    vals: &[f64],
) -> Vec<Vec<bool>> {
    let runner = basin::Runner::new(integ, MAX_EPISODE_STEPS).with_params(p);
    let flat: Vec<bool> = runner.run_or_single(c, &starts(vals)).iter().map(|o| o.survived).collect();
    flat.chunks(vals.len()).map(|r| r.to_vec()).collect()
}

/// [`outcomes`] with `runner`, failing if the controller's batched call fails.
pub fn try_outcomes<C: Controller + ?Sized>(
    c: &C,
    runner: &basin::Runner,
    vals: &[f64],
) -> Result<Vec<Vec<bool>>> {
    let flat = runner.survives(c, &starts(vals))?;
    Ok(flat.chunks(vals.len()).map(|r| r.to_vec()).collect())
}

/// The cart-pole grid's starts, row-major: ẋ₀ = `vals[j]` on row `j`, θ̇₀ = `vals[i]` in column `i`.
pub fn starts(vals: &[f64]) -> Vec<basin::EpisodeSpec> {
    let at = |axis| cartpole::index(axis).expect("θ̇ and ẋ are cart-pole components");
    grid_starts(at(Axis::ThetaDot), at(Axis::XDot), vals)
}

/// The grid's starts on any plant, row-major over its [`Plant::roa_axes`], each the origin with
/// those two components set.
pub fn starts_on<P: Plant>(plant: &P, grid: &RoaOptions) -> Result<Vec<basin::EpisodeSpec<P::State>>> {
    let (cols, rows) = plant.roa_axes();
    match (plant.component(cols), plant.component(rows)) {
        (Some(c), Some(r)) => {
            Ok(grid_starts_from(P::State::zero(), c, r, &grid.values(), &grid.row_values()))
        }
        _ => Err(polebench_core::Error::invalid(
            "region-of-attraction grid",
            format!("{} has no {} or no {} axis", plant.describe(), cols.name(), rows.name()),
        )),
    }
}

/// The origin with component `row` at `vals[k / n]` and `col` at `vals[k % n]`, for every `k`.
fn grid_starts<S: StateVector>(col: usize, row: usize, vals: &[f64]) -> Vec<basin::EpisodeSpec<S>> {
    grid_starts_from(S::zero(), col, row, vals, vals)
}

/// `base` with component `row` at `ys[k / n]` and `col` at `xs[k % n]`, for every `k`.
fn grid_starts_from<S: StateVector>(
    base: S,
    col: usize,
    row: usize,
    xs: &[f64],
    ys: &[f64],
) -> Vec<basin::EpisodeSpec<S>> {
    let n = xs.len();
    (0..n * ys.len())
        .map(|k| {
            let mut s = base;
            s[row] = ys[k / n];
            s[col] = xs[k % n];
            basin::EpisodeSpec::nominal(s)
        })
        .collect()
}

/// One map from the grid's outcomes, row-major (`n × n`). The mirror of point `k` is point
/// `n² − 1 − k` (both indices reflected).
pub fn map(
    label: String,
    seed: Option<u64>,
    grid: &[bool],
    n: usize,
    cell_area: f64,
    lqr_points: Option<u32>,
) -> Map {
    let surviving_points = grid.iter().filter(|&&b| b).count() as u32;
    let mirror_mismatch = grid.iter().zip(grid.iter().rev()).filter(|(a, b)| a != b).count() as u32;
    Map {
        label,
        seed,
        survive: grid.chunks(n).map(|r| r.iter().map(|&b| if b { '1' } else { '0' }).collect()).collect(),
        surviving_points,
        area: surviving_points as f64 * cell_area,
        ratio_to_lqr: lqr_points.filter(|&l| l > 0).map(|l| surviving_points as f64 / l as f64),
        mirror_mismatch,
    }
}

impl Roa {
    /// The maps the report draws: LQR's, then the policies with the fewest surviving points,
    /// the lower median and the most (ties: the earlier policy), with their roles.
    pub fn picks(&self) -> Vec<(&'static str, &Map)> {
        let mut order: Vec<usize> = (0..self.ppo.len()).collect();
        order.sort_by(|&a, &b| {
            self.ppo[a].surviving_points.cmp(&self.ppo[b].surviving_points).then(a.cmp(&b))
        });
        let mut out = vec![("LQR", &self.lqr)];
        if let (Some(&first), Some(&last)) = (order.first(), order.last()) {
            out.push(("worst seed", &self.ppo[first]));
            out.push(("median-area seed", &self.ppo[order[(order.len() - 1) / 2]]));
            out.push(("best seed", &self.ppo[last]));
        }
        out
    }

    /// One map as a figure kind.
    pub fn grid(&self, m: &Map, title: String) -> Grid {
        let survive = m.cells();
        Grid {
            title,
            x_desc: "θ̇₀ (rad/s)".into(),
            y_desc: "ẋ₀ (m/s)".into(),
            xs: self.xs.clone(),
            ys: self.ys.clone(),
            survive,
        }
    }
}
