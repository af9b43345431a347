//! The LQR baseline measured on the plant: everything `polebench lqr` reports, computed in one
//! call — the design for one weighting ([`polebench_control::lqr`]), the doubling cross-check, nominal
//! return, the basin of both control laws (bisection, coarse and fine grids), widened sweeps,
//! and, for the study's weighting, the Q table and the R sweep ([`sensitivity`]). It sits above
//! [`crate::basin`], which runs its episodes; [`polebench_control::lqr`] itself runs none.
//!
//! The result serialises to `RUNS/lqr_baseline.json` (format `polebench-lqr-baseline-1`); its
//! top-level keys `K`, `P`, `rho`, `sweeps`, `eigenvalues`, `return` and `basin` are a contract
//! other tools read. [`layout`] lays it out as a document.

pub mod layout;
pub mod sensitivity;

use crate::basin::{self, Axis, Bisection, GridScan, ReturnStats, WidenedSweep};
use polebench_control::lqr::{design, doubling, mat, riccati, Lqr, Weights};
use polebench_control::Controller;
use polebench_plants::cartpole::env::MAX_EPISODE_STEPS;
use polebench_plants::cartpole::CartPole;
use polebench_plants::cartpole::{Integrator, Params};
use sensitivity::{QRow, RSweep};
use serde::{Deserialize, Serialize};

/// What to compute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaselineConfig {
    pub weights: Weights,
    /// Episodes for the nominal return (the study: 1000).
    pub episodes: usize,
    /// Seed of the nominal-return and widened-sweep initial states.
    pub seed: u64,
    /// Points of the coarse grid over the whole bisection bracket [0, 4].
    pub coarse_points: u32,
    /// Spacing of the fine grid laid over the coarse grid's flip window.
    pub fine_spacing: f64,
    /// Also compute the Q table and the R sweep.
    pub sensitivity: bool,
    /// Episodes per row of the Q table and the R sweep (L7's 100: the rows only need to show
    /// that return does not move, and nine rows of 1000 would double the command's run time).
    pub sensitivity_episodes: usize,
}

impl BaselineConfig {
    /// The study's baseline: `Q = I₄`, `R = 1`, 1000 episodes, sensitivity tables included.
    pub fn study() -> Self {
        BaselineConfig {
            weights: Weights::identity(),
            episodes: 1000,
            seed: 0,
            coarse_points: 4001,
            fine_spacing: 1e-5,
            sensitivity: true,
            sensitivity_episodes: 100,
        }
    }
}

/// The doubling solution compared with the recursion's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrossCheck {
    pub method: String,
    pub iterations: u32,
    pub converged: bool,
    /// `max|P_recursion − P_doubling| / max|P_doubling|`.
    #[serde(with = "polebench_core::io::float")]
    pub p_rel_diff: f64,
    /// `max|K_recursion − K_doubling| / max|K_doubling|`.
    #[serde(with = "polebench_core::io::float")]
    pub k_rel_diff: f64,
}

/// Solve the same DARE by doubling and compare with `lqr`.
pub fn cross_check(lqr: &Lqr) -> CrossCheck {
    let d = doubling::solve(&lqr.ad, &lqr.bd, &lqr.weights.q_matrix(), lqr.weights.r);
    let kd = riccati::gain(&lqr.ad, &lqr.bd, lqr.weights.r, &d.p);
    let kdiff: mat::Vec4 = std::array::from_fn(|i| lqr.k[i] - kd[i]);
    CrossCheck {
        method: "structured doubling".into(),
        iterations: d.iterations,
        converged: d.converged,
        p_rel_diff: mat::max_abs_diff(&lqr.p, &d.p) / mat::max_abs(&d.p),
        k_rel_diff: mat::max_abs_vec(&kdiff) / mat::max_abs_vec(&kd),
    }
}

/// One axis of one controller's basin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisBasin {
    pub bisection: Bisection,
    /// The whole bracket on a coarse grid.
    pub coarse: GridScan,
    /// The coarse grid's edge window, widened by [`FINE_MARGIN`] coarse steps either side (the
    /// coarse grid misses narrow islands), on the fine grid.
    pub fine: GridScan,
}

/// The critical θ₀ against the termination limit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThetaBasin {
    pub bisection: Bisection,
    #[serde(with = "polebench_core::io::float")]
    pub theta_threshold: f64,
    /// `critical − theta_threshold`.
    #[serde(with = "polebench_core::io::float")]
    pub minus_threshold: Option<f64>,
}

/// One controller's basin on one plant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerBasin {
    pub controller: String,
    pub integrator: Integrator,
    pub theta_dot: AxisBasin,
    pub x_dot: AxisBasin,
    pub theta: ThetaBasin,
}

/// Coarse grid steps added either side of the coarse flip window before the fine scan.
pub const FINE_MARGIN: f64 = 10.0;

/// Bisection plus coarse and fine grids along `axis`.
pub fn axis_basin<C: Controller + ?Sized>(
    c: &C,
    p: &Params,
    integ: Integrator,
    axis: Axis,
    cfg: &BaselineConfig,
) -> AxisBasin {
    let bisection = basin::bisect_study(c, &CartPole::new(*p, integ), axis);
    let (lo, hi) = basin::STUDY_BRACKET;
    let coarse =
        basin::grid_scan(c, &CartPole::new(*p, integ), axis, (lo, hi), cfg.coarse_points, MAX_EPISODE_STEPS);
    let margin = FINE_MARGIN * coarse.spacing;
    let (from, to) = match coarse.flip_range {
        Some((a, b)) => ((a - margin).max(lo), (b + margin).min(hi)),
        None => (lo, hi),
    };
    let points = (((to - from) / cfg.fine_spacing).round() as u32 + 1).max(2);
    let fine = basin::grid_scan(c, &CartPole::new(*p, integ), axis, (from, to), points, MAX_EPISODE_STEPS);
    AxisBasin { bisection, coarse, fine }
}

/// The whole basin report for one controller and plant.
pub fn controller_basin<C: Controller + ?Sized>(
    c: &C,
    p: &Params,
    integ: Integrator,
    cfg: &BaselineConfig,
) -> ControllerBasin {
    let theta = basin::bisect_study(c, &CartPole::new(*p, integ), Axis::Theta);
    ControllerBasin {
        controller: c.name(),
        integrator: integ,
        theta_dot: axis_basin(c, p, integ, Axis::ThetaDot, cfg),
        x_dot: axis_basin(c, p, integ, Axis::XDot, cfg),
        theta: ThetaBasin {
            theta_threshold: p.theta_threshold,
            minus_threshold: theta.critical.map(|v| v - p.theta_threshold),
            bisection: theta,
        },
    }
}

/// The clipped law's bisections on the other plant, to show which plant the study's clipped
/// figures belong to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OtherPlant {
    pub controller: String,
    pub integrator: Integrator,
    pub theta_dot: Bisection,
    pub x_dot: Bisection,
    pub theta: Bisection,
}

/// The basin section of the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BasinReport {
    pub bang_bang: ControllerBasin,
    pub clipped: ControllerBasin,
    pub clipped_semi_implicit: OtherPlant,
    pub bang_bang_semi_implicit: OtherPlant,
}

/// Everything `polebench lqr` prints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// `polebench-lqr-baseline-1`; empty in files written before tags.
    #[serde(default)]
    pub format: String,
    pub weights: Weights,
    #[serde(rename = "K", with = "polebench_core::io::float")]
    pub k: mat::Vec4,
    #[serde(rename = "P", with = "polebench_core::io::float")]
    pub p: mat::Mat4,
    #[serde(with = "polebench_core::io::float")]
    pub rho: f64,
    pub sweeps: u32,
    pub converged: bool,
    #[serde(with = "polebench_core::io::float")]
    pub last_rel_change: f64,
    #[serde(with = "polebench_core::io::float")]
    pub predicted_sweeps: Option<f64>,
    /// `[re, im]` pairs, largest modulus first.
    #[serde(with = "polebench_core::io::float")]
    pub eigenvalues: Vec<[f64; 2]>,
    pub cross_check: CrossCheck,
    #[serde(rename = "return")]
    pub ret: ReturnStats,
    pub basin: BasinReport,
    pub widened: Vec<WidenedSweep>,
    /// The free cart-pole's divergence rate √(g/D) beside the linearisations' eigenvalues
    /// (absent from files written before it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub open_loop: Option<polebench_control::lqr::open_loop::OpenLoop>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_table: Option<Vec<QRow>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r_sweep: Option<RSweep>,
}

impl polebench_core::rundir::Tagged for Baseline {
    const SPEC: polebench_core::rundir::Spec = polebench_core::rundir::LQR_BASELINE;
    fn format_mut(&mut self) -> &mut String {
        &mut self.format
    }
}

/// The study's widened-velocity widths.
pub const WIDENED_W: [f64; 5] = [0.5, 1.0, 1.5, 2.0, 2.5];

fn other_plant<C: Controller + ?Sized>(c: &C, p: &Params, integ: Integrator) -> OtherPlant {
    OtherPlant {
        controller: c.name(),
        integrator: integ,
        theta_dot: basin::bisect_study(c, &CartPole::new(*p, integ), Axis::ThetaDot),
        x_dot: basin::bisect_study(c, &CartPole::new(*p, integ), Axis::XDot),
        theta: basin::bisect_study(c, &CartPole::new(*p, integ), Axis::Theta),
    }
}

/// Compute the report. Bang-bang runs on CartPole-v1's explicit-Euler plant; the clipped law is
/// measured on the same plant (which is where the study's clipped figures reproduce) and, by
/// bisection only, on the semi-implicit one.
pub fn run(p: &Params, cfg: &BaselineConfig) -> Baseline {
    let lqr = design(p, &cfg.weights);
    let bb = lqr.bang_bang();
    let cl = lqr.clipped();
    let ex = Integrator::Explicit;
    let basin = BasinReport {
        bang_bang: controller_basin(&bb, p, ex, cfg),
        clipped: controller_basin(&cl, p, ex, cfg),
        clipped_semi_implicit: other_plant(&cl, p, Integrator::SemiImplicit),
        bang_bang_semi_implicit: other_plant(&bb, p, Integrator::SemiImplicit),
    };
    let (q_table, r_sweep) = if cfg.sensitivity {
        (
            Some(sensitivity::q_table(
                p,
                &polebench_control::lqr::sensitivity::study_q_rows(),
                cfg.sensitivity_episodes,
                cfg.seed,
            )),
            Some(sensitivity::r_sweep(
                p,
                cfg.weights.q,
                &polebench_control::lqr::sensitivity::STUDY_R,
                cfg.sensitivity_episodes,
                cfg.seed,
            )),
        )
    } else {
        (None, None)
    };
    Baseline {
        format: polebench_core::rundir::LQR_BASELINE.format.into(),
        weights: cfg.weights,
        k: lqr.k,
        p: lqr.p,
        rho: lqr.rho,
        sweeps: lqr.sweeps,
        converged: lqr.converged,
        last_rel_change: lqr.last_rel_change,
        predicted_sweeps: lqr.predicted_sweeps,
        eigenvalues: lqr.eigenvalues.iter().map(|z| [z.re, z.im]).collect(),
        cross_check: cross_check(&lqr),
        ret: basin::nominal_return(&bb, &CartPole::new(*p, ex), cfg.episodes, cfg.seed),
        basin,
        widened: WIDENED_W
            .iter()
            .map(|&w| basin::widened_sweep(&bb, &CartPole::new(*p, ex), w, 200, cfg.seed))
            .collect(),
        open_loop: Some(polebench_control::lqr::open_loop::open_loop(p)),
        q_table,
        r_sweep,
    }
}
