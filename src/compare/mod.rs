//! LQR against every trained policy, on the one measurement that tells them apart once nominal
//! return has saturated: the basin of attraction. [`run`] takes one LQR controller and any list
//! of labelled [`Policy`]s (the sixteen baseline seeds, or the robust-training checkpoints) and
//! measures every one of them the same way on the same plant, with the same termination test
//! and the same random initial states. All episode mechanics come from [`polebench_measure::basin`]; this
//! module only chooses what to run and summarises it.
//!
//! - [`axis`]: critical θ̇₀ and ẋ₀ by the study's bisection from the exact origin, plus the
//!   smallest failing value on a grid below the bisection's failing end.
//! - [`widened`]: the widened-initial-condition sweep, the same states for every controller.
//! - [`demo`]: the write-up's three-controller demonstration at θ̇₀ = 1.5 rad/s.
//! - [`roa`]: the 2-D region of attraction over (θ̇₀, ẋ₀) from the origin, and its area.
//! - [`stochastic`]: the basin of the *sampling* policy, beside the greedy one.
//! - [`load`]: the checkpoints of a run directory, with errors that name the file.
//! - [`layout`]: the report as a document: what `polebench compare` prints, `compare.md` holds
//!   and the report's comparison section shows.
//!
//! The file's layout, key by key, is in `docs/file-formats.md`.

pub mod animations;
pub mod axis;
pub mod by_label;
pub mod demo;
pub mod layout;
pub mod load;
pub mod of_limit;
pub mod profile;
pub mod roa;
pub mod stochastic;
pub mod widened;

use polebench_control::Controller;
use polebench_learn::policy::PolicyFile;
use polebench_learn::ppo::Policy;
use polebench_measure::basin::{self, ReturnStats};
use polebench_plants::cartpole::{Integrator, Params};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

pub use axis::{AxisRow, Critical};
pub use demo::{Demo, DemoRow};
use polebench_plants::cartpole::CartPole;
pub use profile::{ProfileRow, ProfileSection};
pub use roa::{Map, Roa, RoaOptions};
pub use stochastic::{Stochastic, StochasticOptions};
pub use widened::WidenedRow;

/// What a comparison needs of a policy besides its actions: the seed it was trained with, when
/// polebench knows it, and the checkpoint whose head can sample, for the stochastic basin (an
/// imported ONNX file is greedy only). Every polebench [`Policy`] is one, and so is every
/// [`PolicyFile`] (a checkpoint or an ONNX graph).
pub trait Contender: Controller {
    fn seed(&self) -> Option<u64>;
    fn sampler(&self) -> Option<&Policy>;
    /// The SHA-256 of the bytes the policy was read from, if it was read from a file: it goes
    /// into `compare.json` beside the profile, so that a later stage can tell that it would
    /// measure the same thing.
    fn sha256(&self) -> Option<&str> {
        None
    }
}

impl Contender for Policy {
    fn seed(&self) -> Option<u64> {
        Some(self.seed)
    }
    fn sampler(&self) -> Option<&Policy> {
        Some(self)
    }
}

impl Contender for PolicyFile {
    fn seed(&self) -> Option<u64> {
        self.checkpoint().map(|p| p.seed)
    }
    fn sampler(&self) -> Option<&Policy> {
        self.checkpoint()
    }
    fn sha256(&self) -> Option<&str> {
        PolicyFile::sha256(self)
    }
}

/// The JSON's `format` value.
pub const FORMAT: &str = polebench_core::rundir::COMPARE.format;

/// What to measure, and how finely.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// Episodes of nominal return (the write-up: 100).
    pub nominal_episodes: usize,
    /// Seed of the nominal-return and widened-sweep initial states (the LQR baseline's: 0).
    pub state_seed: u64,
    /// Episodes per widened width (the write-up: 200).
    pub widened_episodes: usize,
    #[serde(with = "polebench_core::io::float")]
    pub widths: Vec<f64>,
    /// Spacing of the grid below each bisection's failing end.
    #[serde(with = "polebench_core::io::float")]
    pub grid_spacing: f64,
    #[serde(with = "polebench_core::io::float")]
    pub demo_theta_dot0: f64,
    pub roa: RoaOptions,
    pub stochastic: StochasticOptions,
    /// The robustness profile of every controller (`None`: not measured). Its grid is `roa`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<polebench_measure::profile::Options>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            nominal_episodes: 100,
            state_seed: 0,
            widened_episodes: 200,
            widths: polebench_measure::baseline::WIDENED_W.to_vec(),
            grid_spacing: 0.02,
            demo_theta_dot0: 1.5,
            roa: RoaOptions::default(),
            stochastic: StochasticOptions::default(),
            profile: Some(polebench_measure::profile::Options::default()),
        }
    }
}

/// The best or worst policy on one row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pick {
    pub label: String,
    pub seed: Option<u64>,
    #[serde(with = "polebench_core::io::float")]
    pub value: f64,
}

/// Median, best and worst of one figure over the policies (`higher_is_better` picks which end
/// is "best"). Ties go to the earlier policy, so the pick does not depend on scheduling.
pub fn spread<P: Contender>(
    values: &[f64],
    policies: &[(String, P)],
    higher_is_better: bool,
) -> (f64, Pick, Pick) {
    let pick = |want_high: bool| {
        let mut best = 0;
        for (i, v) in values.iter().enumerate() {
            let better = if want_high { *v > values[best] } else { *v < values[best] };
            if better {
                best = i;
            }
        }
        Pick { label: policies[best].0.clone(), seed: policies[best].1.seed(), value: values[best] }
    };
    (polebench_stats::median(values), pick(higher_is_better), pick(!higher_is_better))
}

/// One policy's nominal return.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NominalPolicy {
    pub label: String,
    /// `null` for an imported policy whose training seed polebench does not know.
    pub seed: Option<u64>,
    pub stats: ReturnStats,
}

/// Nominal return over CartPole-v1's reset distribution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Nominal {
    pub lqr: ReturnStats,
    pub ppo: Vec<NominalPolicy>,
    #[serde(with = "polebench_core::io::float")]
    pub ppo_median: f64,
    pub ppo_best: Pick,
    pub ppo_worst: Pick,
}

/// Both bisection axes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CriticalTable {
    pub theta_dot: AxisRow,
    pub x_dot: AxisRow,
}

/// Wall time of each part, in seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Phases {
    #[serde(with = "polebench_core::io::float")]
    pub nominal_s: f64,
    #[serde(with = "polebench_core::io::float")]
    pub critical_s: f64,
    #[serde(with = "polebench_core::io::float")]
    pub widened_s: f64,
    #[serde(with = "polebench_core::io::float")]
    pub demo_s: f64,
    #[serde(with = "polebench_core::io::float")]
    pub roa_s: f64,
    #[serde(with = "polebench_core::io::float")]
    pub stochastic_s: f64,
    #[serde(default, with = "polebench_core::io::float")]
    pub profile_s: f64,
}

/// Wall time of the whole comparison and the load it ran under.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    #[serde(with = "polebench_core::io::float")]
    pub wall_s: f64,
    pub phases: Phases,
    #[serde(with = "polebench_core::io::float")]
    pub loadavg: Option<[f64; 3]>,
    pub threads: usize,
}

/// Everything `polebench compare` reports (serialised as `compare.json`; see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CompareReport {
    pub format: String,
    pub crate_version: String,
    pub integrator: String,
    #[serde(with = "polebench_core::io::float")]
    pub theta_threshold: f64,
    pub options: Options,
    pub controllers: Vec<String>,
    pub nominal: Nominal,
    pub critical: CriticalTable,
    pub widened: Vec<WidenedRow>,
    pub demo: Demo,
    pub roa: Roa,
    pub stochastic: Stochastic,
    /// The robustness profile of every controller (absent from files written before it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<ProfileSection>,
    pub timing: Timing,
    /// Every figure as a fraction of the physical limit, when `limit.json` was there to read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit: Option<of_limit::OfLimit>,
    /// Each policy's figures under its label (absent from files written before it existed).
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub policies: std::collections::BTreeMap<String, by_label::Figures>,
}

impl polebench_core::rundir::Tagged for CompareReport {
    const SPEC: polebench_core::rundir::Spec = polebench_core::rundir::COMPARE;
    fn format_mut(&mut self) -> &mut String {
        &mut self.format
    }
}

impl CompareReport {
    /// Record what each policy's file was and how it was read (`inputs` by label).
    pub fn set_inputs(&mut self, inputs: &std::collections::BTreeMap<String, by_label::Input>) {
        for (label, f) in self.policies.iter_mut() {
            f.input = inputs.get(label).cloned();
        }
    }

    /// The JSON with the wall-clock fields cleared: what determinism compares.
    pub fn deterministic_json(&self) -> String {
        let mut r = self.clone();
        r.timing = Timing { wall_s: 0.0, phases: Phases::default(), loadavg: None, threads: 0 };
        if let Some(p) = &mut r.profile {
            for prof in std::iter::once(&mut p.lqr).chain(p.ppo.iter_mut()) {
                prof.cost.wall_s = 0.0;
            }
        }
        serde_json::to_string(&r).expect("serialisable")
    }
}

/// Compare `lqr` with every policy on CartPole-v1's explicit-Euler plant. Needs at least one
/// policy. Deterministic: every parallel loop collects in index order.
pub fn run<L: Controller + ?Sized, P: Contender>(
    lqr: &L,
    policies: &[(String, P)],
    opts: &Options,
) -> CompareReport {
    run_with_progress(lqr, policies, opts, &|_| {})
}

/// The phases [`run_with_progress`] reports, in order.
pub const PHASES: [&str; 7] = [
    "nominal return",
    "robustness profile",
    "critical values",
    "widened sweep",
    "demo",
    "region of attraction",
    "stochastic basin",
];

/// [`run`], calling `done(phase)` as each of [`PHASES`] finishes (for a progress bar).
pub fn run_with_progress<L: Controller + ?Sized, P: Contender>(
    lqr: &L,
    policies: &[(String, P)],
    opts: &Options,
    done: &dyn Fn(&str),
) -> CompareReport {
    assert!(!policies.is_empty(), "compare::run needs at least one policy");
    let start = Instant::now();
    let loadavg = polebench_core::clock::load_average();
    let p = Params::default();
    let integ = Integrator::Explicit;
    let mut phases = Phases::default();
    let mut lap = Instant::now();
    let mut phase = 0;
    let mut clock = |slot: &mut f64| {
        *slot = lap.elapsed().as_secs_f64();
        lap = Instant::now();
        done(PHASES[phase]);
        phase += 1;
    };

    // LQR's episodes beside the policies', not before them on one thread.
    let (lqr_nominal, ppo_nominal): (_, Vec<NominalPolicy>) = rayon::join(
        || basin::nominal_return(lqr, &CartPole::new(p, integ), opts.nominal_episodes, opts.state_seed),
        || {
            policies
                .par_iter()
                .map(|(label, pol)| NominalPolicy {
                    label: label.clone(),
                    seed: pol.seed(),
                    stats: basin::nominal_return(
                        pol,
                        &CartPole::new(p, integ),
                        opts.nominal_episodes,
                        opts.state_seed,
                    ),
                })
                .collect()
        },
    );
    let means: Vec<f64> = ppo_nominal.iter().map(|n| n.stats.mean).collect();
    let (ppo_median, ppo_best, ppo_worst) = spread(&means, policies, true);
    let nominal = Nominal { lqr: lqr_nominal, ppo: ppo_nominal, ppo_median, ppo_best, ppo_worst };
    clock(&mut phases.nominal_s);

    // The profiles first: their θ̇₀/ẋ₀ axes and grid are the critical bisections and the region
    // of attraction below, the same episodes run once (see `profile::measure`).
    let measured = opts.profile.as_ref().map(|po| profile::measure(lqr, policies, &opts.roa, po));
    clock(&mut phases.profile_s);
    let known = |id, axis| measured.as_ref().map(|m| m.bisections(id, axis));
    let (td, xd) = (basin::Axis::ThetaDot, basin::Axis::XDot);
    let critical = CriticalTable {
        theta_dot: axis::row(lqr, policies, &p, integ, td, opts.grid_spacing, known("theta_dot0", td)),
        x_dot: axis::row(lqr, policies, &p, integ, xd, opts.grid_spacing, known("x_dot0", xd)),
    };
    clock(&mut phases.critical_s);
    let widened = widened::rows(lqr, policies, &p, integ, opts);
    clock(&mut phases.widened_s);
    let demo = demo::run(lqr, policies, &critical.theta_dot, &p, integ, opts.demo_theta_dot0);
    clock(&mut phases.demo_s);
    let roa = match &measured {
        Some(m) => {
            let (lqr_grid, ppo_grids) = m.grids();
            roa::of_outcomes(&lqr.name(), policies, &opts.roa, lqr_grid, &ppo_grids)
        }
        None => roa::run(lqr, policies, &p, integ, &opts.roa),
    };
    clock(&mut phases.roa_s);
    let stochastic = stochastic::run(policies, &critical, &p, integ, &opts.stochastic);
    clock(&mut phases.stochastic_s);
    let profile = measured.map(|m| m.section(policies));

    let mut controllers = vec![lqr.name()];
    controllers.extend(policies.iter().map(|(l, _)| l.clone()));
    let mut report = CompareReport {
        format: FORMAT.into(),
        crate_version: env!("CARGO_PKG_VERSION").into(),
        integrator: integ.to_string(),
        theta_threshold: p.theta_threshold,
        options: opts.clone(),
        controllers,
        nominal,
        critical,
        widened,
        demo,
        roa,
        stochastic,
        profile,
        timing: Timing {
            wall_s: start.elapsed().as_secs_f64(),
            phases,
            loadavg,
            threads: rayon::current_num_threads(),
        },
        limit: None,
        policies: Default::default(),
    };
    report.policies = by_label::figures(&report, &Default::default());
    report
}
