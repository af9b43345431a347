//! `polebench study …` and `polebench study merge DIR…`: flags, the load guard, printing. The
//! work is in `polebench::study`; the trainer is chosen in [`trainer_for`], the one place PPO
//! plugs in.

use super::{CliError, CliResult};
use polebench::study::{self, plan, runner, shard, summary, Family, Mode, Trainer};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    sub: Option<Sub>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(clap::Subcommand)]
enum Sub {
    /// Merge shard directories (each a study root, as given to --out) and summarise.
    Merge(MergeArgs),
}

#[derive(clap::Args)]
struct RunArgs {
    #[arg(long, value_enum, default_value = "discrete")]
    family: FamilyArg,
    #[arg(long, value_enum, default_value = "all")]
    mode: ModeArg,
    /// Continuous family: simulate with the Rust semi-implicit plant or MuJoCo (feature `mujoco`).
    #[arg(long, value_enum, default_value = "rust")]
    engine: EngineArg,
    /// Runs trained at once (a local thread pool; results do not depend on it).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Study root; runs go to DIR/<family>/<config>/seed<k>.json, and the robust study's
    /// robust.{json,md} into DIR itself (default: runs/study, with those in runs).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run directory: studies in RUNS/study/<family>, robust.{json,md} in RUNS (same as the
    /// default when RUNS is runs).
    #[arg(long, conflicts_with = "out")]
    runs: Option<PathBuf>,
    /// Run only slice i of n of the plan (0 ≤ i < n), e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT.
    #[arg(long)]
    shard: Option<String>,
    /// Recompute runs whose files already exist.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    load: super::LoadArgs,
    /// Environment steps per run (default: the study's 150 000). A study directory never mixes
    /// budgets: give a smaller one its own --out (as `reproduce --quick` does).
    #[arg(long)]
    budget: Option<u64>,
    /// Use a deterministic stand-in that trains NOTHING (for testing the study machinery; every
    /// file it writes is labelled SYNTHETIC-NOT-PPO).
    #[arg(long, hide = true)]
    synthetic_trainer_not_ppo: bool,
}

#[derive(clap::Args)]
struct MergeArgs {
    /// Shard study roots to merge.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    #[arg(long, value_enum, default_value = "discrete")]
    family: FamilyArg,
    /// Study root to merge into (default: runs/study).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run directory to merge into: its RUNS/study.
    #[arg(long, conflicts_with = "out")]
    runs: Option<PathBuf>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum FamilyArg {
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum EngineArg {
    Rust,
    Mujoco,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ModeArg {
    Search,
    Seeds,
    Ablations,
    Aa,
    All,
    /// Robust-training variants on seeds 0–15 (plus their searches), compared with LQR.
    Robust,
}

impl From<FamilyArg> for Family {
    fn from(f: FamilyArg) -> Self {
        match f {
            FamilyArg::Discrete => Family::Discrete,
            FamilyArg::Continuous => Family::Continuous,
        }
    }
}

impl From<ModeArg> for Mode {
    fn from(m: ModeArg) -> Self {
        match m {
            ModeArg::Search => Mode::Search,
            ModeArg::Seeds => Mode::Seeds,
            ModeArg::Ablations => Mode::Ablations,
            ModeArg::Aa => Mode::Aa,
            ModeArg::All => Mode::All,
            ModeArg::Robust => Mode::Robust,
        }
    }
}

/// Budget of the synthetic stand-in (the write-up's 150 k steps).
const SYNTHETIC_BUDGET: u64 = 150_000;

/// The trainer the study runs: PPO (on the chosen engine, with an optional budget override), or
/// the loudly named synthetic stand-in used only by the study's own tests.
fn trainer_for(
    family: Family,
    synthetic: bool,
    engine: EngineArg,
    budget: Option<u64>,
) -> Result<Box<dyn Trainer>, CliError> {
    if engine == EngineArg::Mujoco {
        if family != Family::Continuous {
            return Err(CliError::Usage("--engine mujoco is for --family continuous".into()));
        }
        if !polebench::ppo::engine::MUJOCO_AVAILABLE {
            return Err(CliError::Usage(polebench::ppo::engine::unavailable().to_string()));
        }
    }
    if synthetic {
        return Ok(Box::new(study::SyntheticTrainer { budget: budget.unwrap_or(SYNTHETIC_BUDGET) }));
    }
    let mut base = polebench::ppo::Config::default();
    if engine == EngineArg::Mujoco {
        base.engine = polebench::ppo::Engine::Mujoco;
        base.integrator = polebench::plant::Integrator::SemiImplicit;
    }
    if let Some(b) = budget {
        base.budget = b;
        base.validate()?;
    }
    Ok(Box::new(study::PpoTrainer { base }))
}

pub fn run(args: Args) -> CliResult {
    match args.sub {
        Some(Sub::Merge(m)) => merge(m),
        None => run_study(args.run),
    }
}

/// The run directory `--runs` or `--out` names (`--out X`: a study root on its own).
fn run_dir(runs: &Option<PathBuf>, out: &Option<PathBuf>) -> polebench::rundir::RunDir {
    match (runs, out) {
        (Some(r), _) => polebench::rundir::RunDir::new(r),
        (None, Some(x)) => polebench::rundir::RunDir::study_only(x),
        (None, None) => polebench::rundir::RunDir::new("runs"),
    }
}

fn run_study(a: RunArgs) -> CliResult {
    let family: Family = a.family.into();
    if a.jobs == 0 {
        return Err(CliError::Usage("--jobs must be at least 1".into()));
    }
    let shard: Option<study::Shard> = a.shard.as_deref().map(str::parse).transpose()?;
    let trainer = trainer_for(family, a.synthetic_trainer_not_ppo, a.engine, a.budget)?;
    let limit = polebench::guard::Limit::new(a.load.max_load)?;
    if matches!(a.mode, ModeArg::Robust) {
        if shard.is_some() || a.synthetic_trainer_not_ppo {
            return Err(CliError::Usage(
                "--mode robust trains and compares in one process with PPO: no --shard, no synthetic trainer"
                    .into(),
            ));
        }
        return super::study_robust::run(
            &run_dir(&a.runs, &a.out),
            family,
            a.jobs,
            a.force,
            a.load.ignore_load,
            limit,
            trainer.as_ref(),
        );
    }
    let dir = run_dir(&a.runs, &a.out).family(family);
    let mut jobs = plan::plan(family, a.mode.into());
    if let Some(s) = shard {
        jobs = shard::select(&jobs, s);
    }
    let prepared = runner::prepare(&dir, family, &jobs, trainer.name(), a.force)?;
    for (path, why) in &prepared.corrupt {
        eprintln!("warning: {}: {why}; recomputing", path.display());
    }
    // the guard only matters if something will train, and a refusal creates nothing on disk
    let start_load =
        if prepared.todo.is_empty() { None } else { polebench::guard::guard(limit, a.load.ignore_load)? };
    runner::check_writable(&dir)?;
    let shard_note = shard.map(|s| format!(" (shard {}/{})", s.index, s.count)).unwrap_or_default();
    println!(
        "study {}{shard_note}: {} runs planned, {} already done, {} to train on {} thread(s) — trainer `{}`",
        family.as_str(),
        jobs.len(),
        prepared.done,
        prepared.todo.len(),
        a.jobs,
        trainer.name()
    );
    if let Some(l) = start_load {
        println!("  load average at start: {:.2} {:.2} {:.2} (recorded in every run file)", l[0], l[1], l[2]);
    }
    let t0 = std::time::Instant::now();
    let opts = runner::Options {
        jobs: a.jobs,
        progress: std::io::stderr().is_terminal(),
        load: &polebench::bench::load_average,
    };
    let trained = runner::execute(trainer.as_ref(), family, &dir, &prepared.todo, &opts)?;
    if trained > 0 {
        println!("  trained {trained} runs in {:.1} s", t0.elapsed().as_secs_f64());
    }
    if shard.is_some() {
        println!(
            "  shard done; summarise all shards with `polebench study merge DIR… --family {}`",
            family.as_str()
        );
        return Ok(());
    }
    summarise_and_print(&dir, family)
}

fn merge(m: MergeArgs) -> CliResult {
    let family: Family = m.family.into();
    let out = run_dir(&m.runs, &m.out).family(family);
    runner::check_writable(&out)?;
    let dirs: Vec<PathBuf> = m.dirs.iter().map(|d| d.join(family.as_str())).collect();
    let n = shard::merge(&dirs, &out, family)?;
    println!("merged {n} runs from {} directories into {}", dirs.len(), out.display());
    summarise_and_print(&out, family)
}

fn summarise_and_print(dir: &Path, family: Family) -> CliResult {
    eprintln!("summarising (permutation tests, bootstrap, false-positive simulation)…");
    let s = summary::summarise(dir, family)?;
    summary::write(dir, &s)?;
    print!("{}", study::markdown::render(&s));
    let json = dir.join(polebench::rundir::SUMMARY.file);
    println!("\nwrote {} and {}", json.display(), json.with_extension("md").display());
    Ok(())
}
