//! The further plants measured as the cart-pole is: for Pendulum-v1, Acrobot-v1 and the double
//! cart-pole, the classical controllers by hand and 16 PPO seeds trained here, each on the
//! same measurements — nominal return over 100 reset episodes, the time to the goal with
//! Kaplan–Meier where some episodes never reach it, the region of attraction on the plant's
//! own slice with its area and mirror check, and the robustness profile on the axes the plant
//! supports. A measurement asks each plant's own goal ([`polebench_plants::Goal`]): the
//! double cart-pole's episodes succeed by lasting, Acrobot-v1's by reaching the goal, and
//! Pendulum-v1's by reaching the top and staying there.
//!
//! The seeds train with RL Zoo's settings where the zoo has them and, for the double cart-pole,
//! which the zoo lacks, with the winner of a search of its own (`configs/`); their steps to the
//! plant's threshold get the seed study's censored statistics.

pub mod bounds;
pub mod layout;
pub mod limit;
mod plan;

pub use bounds::unknown_axis;
pub use plan::{axis_ids, plan_for, PlantPlan};

use polebench_control::Controller;
use polebench_core::rundir::{self, Spec, Tagged};
use polebench_core::Result;
use polebench_learn::ppo::agent::Observing;
use polebench_learn::ppo::{self, train::RunResult};
use polebench_measure::basin::Runner;
use polebench_measure::profile::{self, Known, Profile};
use polebench_measure::roa::{self, Map, RoaOptions};
use polebench_plants::{Axis, Goal, Plant, PlantId};
use polebench_stats::Observation;
use polebench_stats::{CensoredSample, KmMedian};
use polebench_study::summary::effects::{group_figures, GroupFigures};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// What one `plants` run measures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// PPO seeds `0..seeds` per plant.
    pub seeds: u32,
    /// Reset episodes of every controller's nominal return.
    pub episodes: u32,
    /// Seed of the reset draws (the `EnvReset(0)` stream) and of the profile's noise and pushes.
    pub seed: u64,
    /// Points per axis of each region-of-attraction grid.
    pub roa_points: u32,
    /// Episodes per test of the profile's noisy axes (sensor noise, pushes).
    pub noisy_episodes: u32,
    /// The profile axes to measure, by id; every axis each plant supports when empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub axes: Vec<String>,
}

impl Default for Options {
    fn default() -> Self {
        Options { seeds: 16, episodes: 100, seed: 0, roa_points: 41, noisy_episodes: 64, axes: Vec::new() }
    }
}

/// Every measured plant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantsReport {
    pub format: String,
    pub options: Options,
    pub plants: Vec<PlantReport>,
}

impl Tagged for PlantsReport {
    const SPEC: Spec = rundir::PLANTS;
    fn format_mut(&mut self) -> &mut String {
        &mut self.format
    }
}

/// One plant's measurements.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantReport {
    /// The plant's name on the command line (`pendulum`).
    pub plant: String,
    pub describe: String,
    pub goal: Goal,
    /// The episode's step limit.
    pub max_steps: u32,
    /// The goal in words, as every figure below means it.
    pub goal_words: String,
    /// Where the PPO settings come from.
    pub settings: String,
    pub threshold: f64,
    /// The region-of-attraction grid: its columns' and rows' axes, and its spans.
    pub roa_axes: (Axis, Axis),
    pub roa: RoaOptions,
    /// The profile's start (the swing-ups' bottom at rest; the upright otherwise).
    pub profile_start: Vec<f64>,
    /// The controllers by hand, the first being the one PPO is compared with.
    pub classical: Vec<Row>,
    /// Every PPO seed, in seed order.
    pub ppo: Vec<Row>,
    pub seeds: SeedStudy,
    /// The physical limit, where a certificate is within reach (Pendulum-v1's swing-up time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit: Option<limit::PlantLimit>,
}

/// One controller's figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub label: String,
    pub seed: Option<u64>,
    pub nominal: Nominal,
    pub map: Map,
    pub profile: Profile,
}

/// Nominal return over the reset distribution, and the time to the goal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Nominal {
    pub episodes: u32,
    #[serde(with = "polebench_core::io::float")]
    pub mean: f64,
    #[serde(with = "polebench_core::io::float")]
    pub min: f64,
    #[serde(with = "polebench_core::io::float")]
    pub max: f64,
    /// Episodes that met the goal.
    pub successes: u32,
    /// For a goal that is reached: the step of each successful arrival, others censored at the
    /// step limit, as Kaplan–Meier's median with its 95 % band.
    pub time_to_goal: Option<KmMedian>,
    /// For a goal that is reached: each episode's arrival step, in episode order (`None`: it
    /// never met the goal, censored at the step limit).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub arrivals: Vec<Option<u32>>,
}

/// The PPO seeds' training: steps to the threshold, censored where a seed never reached it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedStudy {
    pub runs: Vec<SeedRun>,
    pub figures: GroupFigures,
}

/// One seed's training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedRun {
    pub seed: u64,
    pub steps_to_threshold: Option<u64>,
    pub env_steps: u64,
    #[serde(with = "polebench_core::io::float")]
    pub greedy_eval_mean: f64,
}

impl Row {
    /// This row's figure on profile axis `id`.
    pub fn axis_value(&self, id: &str) -> Option<f64> {
        self.profile.value(id)
    }
}

/// How a row's episodes are batched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Batching {
    /// Groups of episodes in parallel, as `plants` measures its controllers.
    Parallel,
    /// Every round as one batch on one thread: one controller call per time step with every
    /// live episode (what a Python policy is promised).
    OneBatch,
}

impl Batching {
    fn runner<P: Plant>(self, plant: &P) -> Runner<P> {
        let r = Runner::on(plant.clone(), plant.max_steps());
        match self {
            Batching::Parallel => r,
            Batching::OneBatch => Runner { chunk: None, ..r },
        }
    }
}

/// The nominal figures of `c`: `episodes` episodes from the plant's reset distribution, drawn in
/// order from the `EnvReset(0)` stream of `seed`, run to the plant's goal.
pub fn nominal<P: Plant, C: Controller<P::State> + ?Sized>(
    c: &C,
    plant: &P,
    episodes: u32,
    seed: u64,
) -> Nominal {
    nominal_in(Batching::Parallel, c, plant, episodes, seed)
}

fn nominal_in<P: Plant, C: Controller<P::State> + ?Sized>(
    batching: Batching,
    c: &C,
    plant: &P,
    episodes: u32,
    seed: u64,
) -> Nominal {
    let specs = polebench_measure::basin::reset_specs(plant, episodes as usize, seed);
    let out = batching.runner(plant).run_or_single(c, &specs);
    let returns = polebench_measure::basin::return_stats(&out);
    let reached = plant.goal() != Goal::Survive;
    let arrivals: Vec<Option<u32>> = match reached {
        true => out.iter().map(|o| o.reached.filter(|_| o.survived)).collect(),
        false => Vec::new(),
    };
    let time_to_goal = reached.then(|| {
        let obs: Vec<Observation> = arrivals
            .iter()
            .map(|a| match a {
                Some(t) => Observation { time: *t as f64, event: true },
                None => Observation { time: plant.max_steps() as f64, event: false },
            })
            .collect();
        polebench_stats::km_median(&obs, 0.95)
    });
    Nominal {
        episodes,
        mean: returns.mean,
        min: returns.min,
        max: returns.max,
        successes: returns.episodes - returns.failures,
        time_to_goal,
        arrivals,
    }
}

/// One controller's row: nominal figures, then the profile and the grid in one batch.
fn row<P: Plant, C: Controller<P::State> + ?Sized>(
    c: &C,
    seed: Option<u64>,
    plant: &P,
    plan: &PlantPlan,
    opts: &Options,
) -> Result<Row> {
    row_in(Batching::Parallel, c, seed, plant, plan, opts)
}

fn row_in<P: Plant, C: Controller<P::State> + ?Sized>(
    batching: Batching,
    c: &C,
    seed: Option<u64>,
    plant: &P,
    plan: &PlantPlan,
    opts: &Options,
) -> Result<Row> {
    let nominal = nominal_in(batching, c, plant, opts.episodes, opts.seed);
    let mut popts = plan.profile_options(opts);
    if batching == Batching::OneBatch {
        popts.chunk = None;
    }
    let (profile, grid) = profile::measure_plant(c, plant, &popts, Known::default())?;
    let n = popts.roa.points as usize;
    let map = roa::map(c.name(), seed, &grid, n, popts.roa.cell_area(), None);
    Ok(Row { label: c.name(), seed, nominal, map, profile })
}

/// One controller's row on plant `id` (whose state `plant` is), measured exactly as `plants`
/// measures each of its controllers.
pub fn measure_row<P: Plant, C: Controller<P::State> + ?Sized>(
    c: &C,
    seed: Option<u64>,
    plant: &P,
    id: PlantId,
    opts: &Options,
) -> Result<Row> {
    row(c, seed, plant, &plan_for(id, opts)?, opts)
}

/// [`measure_row`] with every round of episodes as one batch on the calling thread, so `c` is
/// called once per time step with every live episode: what the Python module's
/// `profile(policy, plant=…)` runs for a Python callable. The figures are [`measure_row`]'s;
/// only the profile's recorded `chunk` and call count differ.
pub fn measure_row_one_batch<P: Plant, C: Controller<P::State> + ?Sized>(
    c: &C,
    seed: Option<u64>,
    plant: &P,
    id: PlantId,
    opts: &Options,
) -> Result<Row> {
    row_in(Batching::OneBatch, c, seed, plant, &plan_for(id, opts)?, opts)
}

/// A trained policy's row on plant `id` (a checkpoint `plants` wrote gives its seed's row of
/// `plants.json` again).
pub fn measure_policy(id: PlantId, policy: &ppo::Policy, opts: &Options) -> Result<Row> {
    use polebench_plants::{acrobot::Acrobot, double_cartpole::DoubleCartPole, pendulum::Pendulum};
    let seed = Some(policy.seed);
    match id {
        PlantId::Pendulum => {
            let p = Pendulum::default();
            measure_row(&Observing { policy, plant: &p }, seed, &p, id, opts)
        }
        PlantId::Acrobot => {
            let p = Acrobot::default();
            measure_row(&Observing { policy, plant: &p }, seed, &p, id, opts)
        }
        PlantId::DoubleCartPole => {
            // A Gaussian head drives the continuous plant, a categorical one the discrete.
            let p = match policy.config.head {
                ppo::HeadConfig::Gaussian { .. } => DoubleCartPole::continuous(),
                ppo::HeadConfig::Categorical { .. } => DoubleCartPole::default(),
            };
            measure_row(&Observing { policy, plant: &p }, seed, &p, id, opts)
        }
        PlantId::CartPole => {
            Err(polebench_core::Error::invalid("plant", "the cart-pole is measured by `compare`"))
        }
    }
}

/// Train seeds `0..opts.seeds` of `plan`'s settings in parallel (each run's figures do not
/// depend on it).
fn train_seeds(plan: &PlantPlan, opts: &Options) -> Result<Vec<RunResult>> {
    let runs: Vec<Result<RunResult>> =
        (0..opts.seeds as u64).into_par_iter().map(|s| ppo::plant::train_plant(&plan.config, s)).collect();
    runs.into_iter().collect()
}

fn seed_study(runs: &[RunResult]) -> SeedStudy {
    let sample = CensoredSample::from_runs(runs.iter().map(|r| (r.steps_to_threshold, r.env_steps)));
    let tau = runs.iter().map(|r| r.env_steps).max().unwrap_or(0) as f64;
    SeedStudy {
        runs: runs
            .iter()
            .map(|r| SeedRun {
                seed: r.seed,
                steps_to_threshold: r.steps_to_threshold,
                env_steps: r.env_steps,
                greedy_eval_mean: r.greedy_eval_mean,
            })
            .collect(),
        figures: group_figures(&sample, tau, 0),
    }
}

/// Measure one plant: its classical controllers and its PPO seeds, trained here and returned
/// beside the report.
pub fn measure_plant<P: Plant>(
    plant: &P,
    classical: &[&dyn Controller<P::State>],
    plan: &PlantPlan,
    opts: &Options,
) -> Result<(PlantReport, Vec<RunResult>)> {
    let runs = train_seeds(plan, opts)?;
    let mut rows = Vec::with_capacity(classical.len());
    for c in classical {
        rows.push(row(*c, None, plant, plan, opts)?);
    }
    let ppo: Vec<Result<Row>> = runs
        .par_iter()
        .map(|r| {
            let policy = r.policy.as_ref().expect("a finished run has its policy");
            row(&Observing { policy, plant }, Some(r.seed), plant, plan, opts)
        })
        .collect();
    let ppo: Vec<Row> = ppo.into_iter().collect::<Result<_>>()?;
    let seeds = seed_study(&runs);
    let report = PlantReport {
        plant: plan.id.name().into(),
        describe: plant.describe(),
        goal: plant.goal(),
        max_steps: plant.max_steps(),
        goal_words: plan.goal_words.clone(),
        settings: plan.settings.clone(),
        threshold: plan.config.threshold,
        roa_axes: plant.roa_axes(),
        roa: plan.roa,
        profile_start: plan.start.clone(),
        classical: rows,
        ppo,
        seeds,
        limit: None,
    };
    Ok((report, runs))
}

/// Every plant of `ids` (the further plants, in the order given), with each plant's PPO runs.
pub fn measure(ids: &[PlantId], opts: &Options) -> Result<(PlantsReport, Vec<Vec<RunResult>>)> {
    let mut plants = Vec::new();
    let mut runs = Vec::new();
    for &id in ids {
        let (report, r) = plan::measure_named(id, opts)?;
        plants.push(report);
        runs.push(r);
    }
    Ok((PlantsReport { format: rundir::PLANTS.format.into(), options: opts.clone(), plants }, runs))
}

/// Write every plant's PPO runs into `RUNS/plants/<plant>/` (each run's JSON, checkpoint and
/// metrics), then `RUNS/plants.json` and `RUNS/plants.md`: the report last, so a report on disk
/// always has its runs beside it. Returns the report's two paths.
pub fn write(
    runs_dir: &rundir::RunDir,
    report: &PlantsReport,
    runs: &[Vec<RunResult>],
) -> Result<[PathBuf; 2]> {
    for (p, rs) in report.plants.iter().zip(runs) {
        let dir = runs_dir.plant_runs().join(&p.plant);
        for r in rs {
            ppo::checkpoint::write_run(&dir, r)?;
        }
    }
    let json = runs_dir.file(&rundir::PLANTS);
    polebench_core::io::write_json(&json, report)?;
    let md = runs_dir.markdown_of(&rundir::PLANTS);
    polebench_core::io::write_atomic(&md, polebench_doc::markdown::render(&report.doc()).as_bytes())?;
    Ok([json, md])
}
