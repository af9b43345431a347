//! Can a learned policy earn LQR's basin, and what does it cost? `polebench study --mode
//! robust`: train PPO with widened, curriculum-widened or pushed training starts ([`plan`];
//! the variants themselves, as implementations of PPO's episode seam, in [`training`]), through
//! the study's resumable runner into
//! `<study root>/discrete/robust/<variant>/seed<k>.json`; measure every checkpoint with
//! [`crate::compare::run`] against bang-bang LQR; and tabulate medians, intervals and
//! permutation p-values against the default-trained variant, with the answer computed from the
//! table ([`table`], [`markdown`]).
//!
//! Outputs, all through [`polebench_core::rundir::RunDir`]: `<variant>/compare.json` per variant under
//! `RUNS/study/discrete/robust/`, and `RUNS/robust.json` and `RUNS/robust.md` (the report as its
//! own document, [`layout`]). Given only a study root (`study --out X`), both go inside `X`.

pub mod layout;
pub mod plan;
pub mod table;

use crate::compare::{self, CompareReport};
use polebench_core::rundir::{RunDir, RunFile};
use polebench_core::{Error, Result};
use polebench_learn::ppo::Policy;
use polebench_study::plan::{ConfigSpec, Family, Job, SEARCH_SEEDS, STUDY_SEEDS};
use polebench_study::runner::{self, Existing};
use polebench_study::{PpoTrainer, RunRecord, Trainer};
use serde::{Deserialize, Serialize};

/// `robust.json`'s format.
pub const FORMAT: &str = polebench_core::rundir::ROBUST.format;

/// Everything the robust study reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobustReport {
    pub format: String,
    pub trainer: String,
    pub budget: u64,
    pub definitions: Vec<String>,
    pub lqr: table::LqrFigures,
    pub search: Vec<plan::CandidateScore>,
    pub rows: Vec<table::Row>,
    pub answer: table::Answer,
    /// ROA grid points per axis, widened widths and episodes used by every comparison.
    pub roa_points: u32,
    #[serde(with = "polebench_core::io::float")]
    pub evaluation_wall_s: f64,
    pub threads: usize,
    #[serde(with = "polebench_core::io::float")]
    pub loadavg: Option<[f64; 3]>,
}

impl polebench_core::rundir::Tagged for RobustReport {
    const SPEC: polebench_core::rundir::Spec = polebench_core::rundir::ROBUST;
    fn format_mut(&mut self) -> &mut String {
        &mut self.format
    }
}

/// How to run.
pub struct Options<'a> {
    /// Where everything goes: runs under its `study/discrete/robust/`, the report at its root.
    pub runs: RunDir,
    pub jobs: usize,
    pub force: bool,
    pub progress: bool,
    pub load: &'a (dyn Fn() -> Option<[f64; 3]> + Sync),
    /// Called once, before the first run is trained (the load guard); never if nothing trains.
    pub before_training: &'a (dyn Fn() -> Result<()> + Sync),
    /// Reports progress lines.
    pub say: &'a (dyn Fn(&str) + Sync),
    /// The comparison's settings (the study uses [`compare_options`]).
    pub compare: compare::Options,
}

/// The comparison settings of the robust study: `compare`'s defaults with a coarser
/// region-of-attraction grid ([`plan::ROA_POINTS`]) and no robustness profile, whose other axes
/// (mass, length, noise, pushes, delay) the study's table does not read; the critical
/// velocities and the grid it does read are then measured directly, to the same figures.
pub fn compare_options() -> compare::Options {
    let mut o = compare::Options::default();
    o.roa.points = plan::ROA_POINTS;
    o.profile = None;
    o
}

fn train(trainer: &dyn Trainer, jobs: &[Job], o: &Options, guarded: &mut bool) -> Result<usize> {
    let d = o.runs.robust_runs();
    let mut guard = || {
        if !*guarded {
            (o.before_training)()?;
            *guarded = true;
        }
        Ok(())
    };
    let prepared = runner::ready(&d, Family::Discrete, jobs, trainer, o.force, &mut guard, o.say)?;
    if prepared.todo.is_empty() {
        return Ok(0);
    }
    polebench_core::io::check_writable(&d)?;
    (o.say)(&format!(
        "  {} runs planned, {} done, {} to train on {} thread(s)",
        jobs.len(),
        prepared.done,
        prepared.todo.len(),
        o.jobs
    ));
    let ro = runner::Options { jobs: o.jobs, progress: o.progress, load: o.load };
    runner::execute(trainer, Family::Discrete, &d, &prepared.todo, &ro)
}

/// One configuration's run records and its labelled checkpoints, both in seed order.
type Loaded = (Vec<RunRecord>, Vec<(String, Policy)>);

/// Records and checkpoints of one configuration on `seeds`, in seed order.
fn load(runs: &RunDir, spec: &ConfigSpec, seeds: std::ops::Range<u64>) -> Result<Loaded> {
    let d = runs.robust_runs();
    let mut records = Vec::new();
    let mut policies = Vec::new();
    for seed in seeds {
        let job = Job { config: spec.clone(), seed };
        let path = d.join(job.rel_path());
        match runner::existing(&d, Family::Discrete, &job) {
            Existing::Valid(r) => records.push(*r),
            Existing::Missing => {
                return Err(Error::invalid("robust study", format!("{} is missing", path.display())))
            }
            Existing::Corrupt(why) => return Err(Error::Corrupt { path, detail: why }),
        }
        let policy = polebench_learn::ppo::load_checkpoint(&path.with_extension(RunFile::Checkpoint.ext()))?;
        policies.push((format!("{} seed {seed}", spec.name), policy));
    }
    Ok((records, policies))
}

fn evaluate(
    lqr: &polebench_control::lqr::BangBang,
    policies: &[(String, Policy)],
    o: &Options,
    out: &std::path::Path,
) -> Result<CompareReport> {
    let rep = compare::run(lqr, policies, &o.compare);
    polebench_core::io::write_json(out, &rep)?;
    Ok(rep)
}

fn definitions(o: &compare::Options) -> Vec<String> {
    let n = polebench_learn::ppo::robust::NominalCheck::default();
    vec![
        format!("nominal steps-to-threshold: after every update, {} episodes of the current stochastic policy from fixed CartPole-v1 starts (U(−0.05, 0.05)⁴, the same {} states every time, no pushes); the global step of the first update whose mean return is ≥ {}. Unreached runs enter as budget + 1. 20 episodes keep the check's cost a small fraction of an update's (it stops once reached) while a mean ≥ 475 over 20 still requires nearly every episode to last the full 500 steps; the same check is run for the default variant, so every row is measured alike", n.episodes, n.episodes, n.threshold),
        "training-window steps-to-threshold: the study's figure (mean of the last 100 training episodes ≥ 475), on each variant's own training distribution".into(),
        format!("critical θ̇₀ / ẋ₀: the greedy policy's bisection from the exact origin, bracket [0, 4], 60 halvings, 500 steps (0 when even the origin fails); ROA area ratio: surviving points of a {0}×{0} grid over (θ̇₀, ẋ₀) ∈ [−{1}, {1}]² over LQR's on the same grid", o.roa.points, o.roa.extent),
        format!("widened failures: {} initial states per width, velocities from U(−w, w), positions from U(−0.05, 0.05), the same states (seed {}) for every controller", o.widened_episodes, o.state_seed),
        "intervals: 95% percentile bootstrap of the median over seeds, 10000 replicates; vs LQR: the median and the interval's ends divided by LQR's value".into(),
        "p: two-sided permutation test on the difference of medians against the default variant's seeds 0–15 (100000 Monte-Carlo relabellings)".into(),
        "reaches LQR's basin: no basin figure (θ̇₀, ẋ₀, ROA ratio, failures at w = 2.0) whose interval lies entirely on the worse side of LQR's value".into(),
        "curriculum: w starts at 0.05 (CartPole-v1's own starts) and is raised by the step, up to 2.5, after an update at which at least 8 training episodes started at the current w have finished with mean return (last ≤ 100 of them) ≥ 475".into(),
        "pushes: after every non-terminal training step, with probability 0.02, Δθ̇ and Δẋ each from U(−a, a) are added to the state (own seeded stream per environment); never in evaluation".into(),
    ]
}

/// What the search found.
struct Searched {
    scores: Vec<plan::CandidateScore>,
    /// (group, adopted candidate), in group order.
    adopted: Vec<(String, ConfigSpec)>,
}

/// Compare every search candidate's seeds 100–103 with LQR and adopt one per group; the
/// comparisons' wall time is added to `eval_s`.
fn search(lqr: &polebench_control::lqr::BangBang, o: &Options, eval_s: &mut f64) -> Result<Searched> {
    let mut search = Vec::new();
    let mut adopted = Vec::new();
    for g in plan::groups() {
        let mut scores = Vec::new();
        for c in &g.candidates {
            let (records, policies) = load(&o.runs, c, SEARCH_SEEDS)?;
            let t0 = std::time::Instant::now();
            let rep = evaluate(lqr, &policies, o, &o.runs.robust_compare(&c.name, true))?;
            *eval_s += t0.elapsed().as_secs_f64();
            scores.push(score(c, &table::seed_figures(&records, &rep)));
        }
        let k = plan::adopt(&scores);
        scores[k].adopted = true;
        (o.say)(&format!("  {}: adopted {}", g.name, scores[k].label));
        adopted.push((g.name.clone(), g.candidates[k].clone()));
        search.extend(scores);
    }
    Ok(Searched { scores: search, adopted })
}

/// A search candidate's figures over its seeds.
fn score(c: &ConfigSpec, seeds: &[table::SeedFigures]) -> plan::CandidateScore {
    let col = |f: &dyn Fn(&table::SeedFigures) -> f64| {
        polebench_stats::median(&seeds.iter().map(f).collect::<Vec<_>>())
    };
    plan::CandidateScore {
        config: c.name.clone(),
        label: c.label.clone(),
        seeds: seeds.len(),
        nominal_solved: seeds.iter().filter(|s| s.nominal_steps.is_some()).count(),
        roa_ratio_median: col(&|s| s.roa_ratio),
        theta_dot_median: col(&|s| s.theta_dot),
        x_dot_median: col(&|s| s.x_dot),
        adopted: false,
    }
}

/// Train (resuming) with `ppo` and robust training's episodes, evaluate and tabulate on a pool
/// of `o.jobs` threads; writes every output file.
pub fn run(ppo: &PpoTrainer, o: &Options) -> Result<RobustReport> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(o.jobs.max(1))
        .build()
        .map_err(|e| Error::Numerical(format!("cannot start {} threads: {e}", o.jobs)))?;
    pool.install(|| run_on_this_pool(&polebench_study::robust_trainer::StudyTrainer(ppo), o))
}

fn run_on_this_pool(trainer: &dyn Trainer, o: &Options) -> Result<RobustReport> {
    let lqr = polebench_control::lqr::reference_bang_bang();
    let mut guarded = false;
    let loadavg = (o.load)();

    (o.say)("robust search (seeds 100–103)");
    let trained = train(trainer, &plan::search_jobs(), o, &mut guarded)?;
    if trained > 0 {
        (o.say)(&format!("  trained {trained} search runs"));
    }
    let mut eval_s = 0.0;
    let Searched { scores: search, adopted } = search(&lqr, o, &mut eval_s)?;

    (o.say)("robust study (seeds 0–15)");
    let specs: Vec<_> = adopted.iter().map(|(_, c)| c.clone()).collect();
    let trained = train(trainer, &plan::study_jobs(&specs), o, &mut guarded)?;
    if trained > 0 {
        (o.say)(&format!("  trained {trained} runs"));
    }
    let mut variants: Vec<(ConfigSpec, Option<String>)> =
        plan::fixed_variants().into_iter().map(|c| (c, None)).collect();
    variants.extend(adopted.into_iter().map(|(g, c)| (c, Some(g))));
    let mut rows = Vec::new();
    let mut base: Option<Vec<table::SeedFigures>> = None;
    let mut lqr_fig = None;
    for (vi, (spec, searched)) in variants.iter().enumerate() {
        (o.say)(&format!("  comparing {} (16 checkpoints) with LQR", spec.name));
        let (records, policies) = load(&o.runs, spec, STUDY_SEEDS)?;
        let t0 = std::time::Instant::now();
        let rep = evaluate(&lqr, &policies, o, &o.runs.robust_compare(&spec.name, false))?;
        eval_s += t0.elapsed().as_secs_f64();
        let l = lqr_fig.get_or_insert_with(|| table::lqr_figures(&rep)).clone();
        let seeds = table::seed_figures(&records, &rep);
        let row = table::row(
            &spec.name,
            &spec.label,
            searched.clone(),
            seeds.clone(),
            base.as_deref(),
            &l,
            trainer.budget(),
            vi as u32,
        );
        if base.is_none() {
            base = Some(seeds);
        }
        rows.push(row);
    }
    let lqr_fig = lqr_fig.ok_or_else(|| Error::invalid("robust study", "no variants".to_string()))?;
    let answer = table::answer(&rows, &lqr_fig, trainer.budget());
    let report = RobustReport {
        format: FORMAT.into(),
        trainer: trainer.name().into(),
        budget: trainer.budget(),
        definitions: definitions(&o.compare),
        lqr: lqr_fig,
        search,
        rows,
        answer,
        roa_points: o.compare.roa.points,
        evaluation_wall_s: eval_s,
        threads: rayon::current_num_threads(),
        loadavg,
    };
    write(o, &report)?;
    Ok(report)
}

/// `robust.json` and `robust.md` (the report's own document), inside the run directory.
pub fn write(o: &Options, rep: &RobustReport) -> Result<()> {
    let json = o.runs.file(&polebench_core::rundir::ROBUST);
    let text = polebench_core::io::json_text(&json, rep)?;
    let mut doc = rep.doc();
    let limit = polebench_measure::limit::read_for_fractions(&o.runs);
    doc.append(layout::of_limit_doc(rep, limit.as_ref().map_err(String::as_str)));
    let md = polebench_doc::markdown::render(&doc);
    let md_path = o.runs.markdown_of(&polebench_core::rundir::ROBUST);
    polebench_core::io::write_pair((&json, text.as_bytes()), (&md_path, md.as_bytes()))
}
