//! The physical limit (issue 19): the largest disturbance *any* controller could survive with
//! CartPole-v1's ±10 N actions, explicit-Euler plant and termination test, bracketed between two
//! certificates anyone can check.
//!
//! - **lower**: a witness — 500 actions that survive, replayed on the exact plant and written
//!   out for `polebench rollout` (or gymnasium) to replay ([`witness`]);
//! - **upper**: a refutation — every action sequence terminates, by exhaustive search whose
//!   branches close on the termination test or on a sound bound ([`refute`], with the
//!   [`pole`] bound and the [`track`] bound), covering every larger value too ([`axis`]).
//!
//! [`roa`] does the same on `compare`'s (θ̇₀, ẋ₀) grid, and [`mpc`] is the receding-horizon
//! controller that gets close to the limit. [`run`] strings them together into a
//! [`LimitReport`]; [`LimitReport::markdown`] prints it, [`layout`] lays it out as the report's
//! section, and [`fraction`] says how a figure is a fraction of it (the top crate's `compare::of_limit`
//! applies that to `compare`'s figures).
//!
//! [`swing_up`] is Pendulum-v1's: the minimum-time swing-up from hanging at rest, bracketed the
//! same way (a reachable-set bound below, a replayed witness above), and [`beam`] a witness
//! alone on one axis of a plant with discrete actions (the double cart-pole's θ̇₁₀); `polebench
//! plants` reports both.
//!
//! The file's layout, key by key, is in `docs/file-formats.md`.

pub mod axis;
pub mod beam;
pub mod fraction;
pub mod interval;
pub mod layout;
pub mod merge;
pub mod mpc;
pub mod pole;
pub mod refute;
pub mod roa;
pub mod search_tree;
pub mod swing_up;
pub mod track;
pub mod witness;

pub use axis::{AxisLimit, AxisOptions};
pub use fraction::fraction_of_limit;
pub use mpc::Mpc;
pub use roa::{RoaLimit, RoaLimitOptions};
pub use track::{TrackBound, TrackOptions};
pub use witness::Witness;

use crate::basin::Axis;
use polebench_control::Controller;
use polebench_core::rundir::{self, Read, RunDir};
use polebench_core::Result;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The JSON's `format` value.
pub const FORMAT: &str = polebench_core::rundir::LIMIT.format;

/// Every file name this module writes, relative to the run directory (the names themselves are
/// [`polebench_core::rundir`]'s).
pub mod files {
    use super::witness::axis_name;
    use crate::basin::Axis;
    use polebench_core::rundir::{RunDir, LIMIT};

    pub const JSON: &str = LIMIT.file;
    pub const MARKDOWN: &str = "limit.md";
    /// The witness of one axis.
    pub fn witness(axis: Axis) -> String {
        let p = RunDir::new("").limit_witness(axis_name(axis));
        p.display().to_string()
    }
}

/// What to compute.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LimitOptions {
    /// Axes to bracket, in order.
    pub axes: Vec<String>,
    /// Classify the region-of-attraction grid too.
    pub roa: bool,
    pub axis: AxisOptions,
    pub roa_grid: RoaLimitOptions,
    pub track: TrackOptions,
    /// Measure the receding-horizon controller's time per step against LQR's and a network's.
    pub mpc_cost: bool,
}

impl Default for LimitOptions {
    fn default() -> Self {
        LimitOptions {
            axes: ["theta_dot", "x_dot", "theta"].map(String::from).to_vec(),
            roa: true,
            axis: AxisOptions::default(),
            roa_grid: RoaLimitOptions::default(),
            track: TrackOptions::default(),
            mpc_cost: true,
        }
    }
}

/// Parse an axis name as the CLI and the files spell it.
pub fn parse_axis(name: &str) -> Option<Axis> {
    [Axis::ThetaDot, Axis::XDot, Axis::Theta].into_iter().find(|&a| witness::axis_name(a) == name)
}

/// The track bound's grid, as built.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackSummary {
    pub theta_cells: u32,
    pub rate_cells: u32,
    /// `|θ̇|` beyond which every state is pole-doomed (rad/s).
    pub rate_bound: f64,
    pub cells: u64,
    pub dead_cells: u64,
    pub build_s: f64,
}

/// Time per control step, wall clock on this machine (shared: see the load averages).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MpcCost {
    pub horizon: u32,
    /// Distinct states each controller acted on (those of one LQR episode).
    pub states: u32,
    pub mpc_us: f64,
    pub lqr_us: f64,
    /// The network the caller gave (`polebench limit`: a freshly initialised PPO network of the
    /// default architecture, greedy).
    pub policy_us: f64,
    pub mpc_over_lqr: f64,
    pub mpc_over_policy: f64,
}

/// Wall time and the machine's load around it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    pub wall_s: f64,
    pub threads: u32,
    pub loadavg_start: Option<[f64; 3]>,
    pub loadavg_end: Option<[f64; 3]>,
}

/// Everything `polebench limit` measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LimitReport {
    pub format: String,
    pub crate_version: String,
    pub plant: String,
    pub options: LimitOptions,
    pub track: Option<TrackSummary>,
    pub axes: Vec<AxisLimit>,
    pub roa: Option<RoaLimit>,
    pub mpc_cost: Option<MpcCost>,
    pub timing: Timing,
}

impl polebench_core::rundir::Tagged for LimitReport {
    const SPEC: polebench_core::rundir::Spec = polebench_core::rundir::LIMIT;
    fn format_mut(&mut self) -> &mut String {
        &mut self.format
    }
}

impl LimitReport {
    /// The limit on one axis, if it was computed.
    pub fn axis(&self, axis: Axis) -> Option<&AxisLimit> {
        self.axes.iter().find(|a| a.axis == witness::axis_name(axis))
    }

    /// `[witness, refutation]` on one axis, if it was computed.
    pub fn bracket(&self, axis: Axis) -> Option<[f64; 2]> {
        self.axis(axis).map(|a| [a.lower, a.upper])
    }

    /// The achievable area `[witnessed, witnessed + undecided]`, if the limit's grid is the
    /// one of `roa` (same points and extent).
    pub fn area_on(&self, roa: &crate::roa::RoaOptions) -> Option<[f64; 2]> {
        let g = self.roa.as_ref()?;
        let same = g.xs.len() == roa.points as usize && g.xs.first() == Some(&-roa.extent);
        same.then_some([g.area_low, g.area_high])
    }
}

/// Microseconds per `act` of `c` over `states`, repeated for at least `min_s` seconds.
fn us_per_step<C: Controller + ?Sized>(
    c: &C,
    states: &[polebench_plants::cartpole::State],
    min_s: f64,
) -> f64 {
    let t0 = Instant::now();
    let mut calls = 0u64;
    let mut sink = 0.0;
    while calls == 0 || t0.elapsed().as_secs_f64() < min_s {
        for s in states {
            sink += c.act(s).force(&polebench_plants::cartpole::Params::default());
            calls += 1;
        }
    }
    std::hint::black_box(sink);
    t0.elapsed().as_secs_f64() * 1e6 / calls as f64
}

/// Time per step of the receding-horizon controller, LQR and `network` on one LQR episode's
/// states (from θ̇₀ = 1 rad/s).
pub fn mpc_cost(horizon: u32, network: &dyn Controller) -> Result<MpcCost> {
    let (lqr, _) = witness::lqr_law();
    let mpc = Mpc::new(horizon)?;
    let p = polebench_plants::cartpole::Params::default();
    let mut s = polebench_plants::cartpole::start(Axis::ThetaDot, 1.0);
    let states: Vec<_> = (0..polebench_plants::cartpole::env::MAX_EPISODE_STEPS)
        .map(|_| {
            let here = s;
            s = polebench_plants::cartpole::explicit_euler(&p, &s, lqr.act(&s).force(&p));
            here
        })
        .collect();
    let (mpc_us, lqr_us, policy_us) = (
        us_per_step(&mpc, &states, 0.5),
        us_per_step(&lqr, &states, 0.2),
        us_per_step(network, &states, 0.2),
    );
    Ok(MpcCost {
        horizon,
        states: states.len() as u32,
        mpc_us,
        lqr_us,
        policy_us,
        mpc_over_lqr: mpc_us / lqr_us,
        mpc_over_policy: mpc_us / policy_us,
    })
}

/// Compute what `opts` asks for; `network` is the learned controller the receding-horizon
/// controller's cost per step is set against; `progress` hears the name of each part as it starts.
pub fn run(
    opts: &LimitOptions,
    network: &dyn Controller,
    progress: &dyn Fn(&str),
) -> Result<(LimitReport, Vec<(Axis, Witness)>)> {
    let t0 = Instant::now();
    let loadavg_start = polebench_core::clock::load_average();
    let axes: Vec<Axis> = opts
        .axes
        .iter()
        .map(|a| parse_axis(a).ok_or_else(|| polebench_core::Error::invalid("axis", format!("'{a}'"))))
        .collect::<Result<_>>()?;
    // Only the track's end needs the track bound: ẋ₀ and the grid.
    let track = if axes.contains(&Axis::XDot) || opts.roa {
        progress("track bound");
        let t = Instant::now();
        let tb = TrackBound::build(&opts.track)?;
        let (cells, dead) = tb.cells();
        let summary = TrackSummary {
            theta_cells: opts.track.theta_cells,
            rate_cells: opts.track.rate_cells,
            rate_bound: tb.rate_bound,
            cells: cells as u64,
            dead_cells: dead as u64,
            build_s: t.elapsed().as_secs_f64(),
        };
        Some((tb, summary))
    } else {
        None
    };
    let tb = track.as_ref().map(|t| &t.0);
    // The axes and the grid are independent, and the ẋ₀ axis's searches run one after another
    // (each bisection step needs the last): all of them at once keep every core busy. Each
    // collects in order, so the report is the same as computed one by one.
    let mut parts: Vec<&str> = axes.iter().map(|&a| witness::axis_name(a)).collect();
    if opts.roa {
        parts.push("roa");
    }
    progress(&parts.join(", "));
    let (per_axis, roa) = rayon::join(
        || {
            axes.par_iter()
                .map(|&axis| axis::axis_limit(axis, &opts.axis, if axis == Axis::XDot { tb } else { None }))
                .collect::<Vec<_>>()
        },
        || opts.roa.then(|| roa::run(&opts.roa_grid, tb)),
    );
    let mut limits = Vec::new();
    let mut witnesses = Vec::new();
    for (axis, r) in axes.iter().zip(per_axis) {
        let (limit, w) = r?;
        limits.push(limit);
        witnesses.push((*axis, w));
    }
    let roa = roa.transpose()?;
    let mpc_cost = if opts.mpc_cost {
        progress("mpc cost");
        Some(mpc_cost(opts.axis.mpc_horizon, network)?)
    } else {
        None
    };
    let report = LimitReport {
        format: FORMAT.into(),
        crate_version: env!("CARGO_PKG_VERSION").into(),
        plant: "CartPole-v1: ±10 N, explicit Euler, terminated when |x| > 2.4 or |θ| > 12°, 500 steps".into(),
        options: opts.clone(),
        track: track.map(|t| t.1),
        axes: limits,
        roa,
        mpc_cost,
        timing: Timing {
            wall_s: t0.elapsed().as_secs_f64(),
            threads: rayon::current_num_threads() as u32,
            loadavg_start,
            loadavg_end: polebench_core::clock::load_average(),
        },
    };
    Ok((report, witnesses))
}

/// Write `RUNS/limit.json`, `RUNS/limit.md` and each witness, every one atomically, after
/// checking that each witness replays. Returns the paths written.
pub fn write(runs: &Path, report: &LimitReport, witnesses: &[(Axis, Witness)]) -> Result<Vec<PathBuf>> {
    for (_, w) in witnesses {
        w.verify()?;
    }
    let rd = polebench_core::rundir::RunDir::new(runs);
    let mut paths = Vec::new();
    for (axis, w) in witnesses {
        let path = rd.limit_witness(witness::axis_name(*axis));
        polebench_core::io::write_json(&path, w)?;
        paths.push(path);
    }
    // The JSON last: once it is there, everything it names is there too.
    let md = rd.markdown_of(&polebench_core::rundir::LIMIT);
    let json = rd.file(&polebench_core::rundir::LIMIT);
    let text = polebench_core::io::json_text(&json, report)?;
    polebench_core::io::write_pair((&md, report.markdown().as_bytes()), (&json, text.as_bytes()))?;
    paths.extend([md, json]);
    Ok(paths)
}

/// Read `RUNS/limit.json` back through the run directory's reader, refusing another format.
pub fn read(runs: &Path) -> Result<LimitReport> {
    polebench_core::rundir::require(
        &polebench_core::rundir::RunDir::new(runs).file(&polebench_core::rundir::LIMIT),
    )
}

/// `rd`'s `limit.json`, or a sentence saying why there is none to divide a figure by.
pub fn read_for_fractions(rd: &RunDir) -> std::result::Result<LimitReport, String> {
    let path = rd.file(&rundir::LIMIT);
    match rundir::read::<LimitReport>(&path) {
        Read::Found(l) => Ok(l),
        Read::Missing => Err(format!(
            "no fraction of the physical limit: no {} (run `polebench limit --runs {}`)",
            path.display(),
            rd.root().display()
        )),
        Read::Outdated(tag) => Err(format!(
            "no fraction of the physical limit: {} has format {tag}, not one this build reads",
            path.display()
        )),
        Read::Unreadable(e) => Err(format!("no fraction of the physical limit: {e}")),
    }
}
