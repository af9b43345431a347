//! `polebench study …` and `polebench study merge DIR…`: flags, the load guard, printing. The
//! sequence is `polebench::study::run` (and `polebench::robust::run` for `--mode robust`); the
//! trainer is chosen in [`trainer_for`], the one place PPO plugs in.

use super::{CliError, CliResult};
use polebench::guard::Limit;
use polebench::ppo::Engine;
use polebench::study::{self, trainer, Family, Mode, PpoTrainer, Trainer};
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
    family: Family,
    #[arg(long, value_enum, default_value = "all")]
    mode: Mode,
    /// Continuous family: simulate with the Rust semi-implicit plant or MuJoCo (feature `mujoco`).
    #[arg(long, value_enum, default_value = "rust")]
    engine: Engine,
    /// Runs trained at once (a local thread pool; results do not depend on it): 1 to four per
    /// core (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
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
    /// Environment steps per run (default: the study's 150 000; one batch to 2^30). A study
    /// directory never mixes budgets: give a smaller one its own --out (as `reproduce --quick`
    /// does); a directory of another budget is refused (--force retrains it).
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
    family: Family,
    /// Study root to merge into (default: runs/study).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run directory to merge into: its RUNS/study.
    #[arg(long, conflicts_with = "out")]
    runs: Option<PathBuf>,
    /// Overwrite different runs already in the target (by default a merge never does).
    #[arg(long)]
    force: bool,
}

/// The trainer the study runs: PPO (on the chosen engine, with an optional budget override), or
/// the loudly named synthetic stand-in used only by the study's own tests.
fn trainer_for(a: &RunArgs) -> Result<Box<dyn Trainer>, CliError> {
    if a.synthetic_trainer_not_ppo {
        let budget = a.budget.unwrap_or(trainer::SYNTHETIC_BUDGET);
        let max = polebench::ppo::bounds::BUDGET;
        if !(1..=max).contains(&budget) {
            return Err(CliError::Usage(format!("--budget {budget} is outside 1..={max}")));
        }
        return Ok(Box::new(study::SyntheticTrainer { budget }));
    }
    Ok(Box::new(PpoTrainer::new(a.family, a.engine, a.budget)?))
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

/// The guard as the sequences call it: refuse, or print the load it read.
fn guard(limit: Limit, ignore_load: bool) -> impl Fn() -> polebench::Result<()> + Sync {
    move || {
        if let Some(l) = polebench::guard::guard(limit, ignore_load)? {
            println!(
                "  load average at start: {:.2} {:.2} {:.2} (recorded in every run file)",
                l[0], l[1], l[2]
            );
        }
        Ok(())
    }
}

fn say(s: &str) {
    println!("{s}");
}

fn warn(s: &str) {
    eprintln!("{s}");
}

fn run_study(a: RunArgs) -> CliResult {
    let jobs = a.jobs.unwrap_or_else(study::sequence::default_jobs);
    study::sequence::check_jobs(jobs)?;
    let shard: Option<study::Shard> = a.shard.as_deref().map(str::parse).transpose()?;
    trainer::check_engine(a.family, a.engine)?;
    let guard = guard(Limit::new(a.load.max_load)?, a.load.ignore_load);
    let _lock = super::lock_runs(run_dir(&a.runs, &a.out).root())?;
    if a.mode == Mode::Robust {
        if shard.is_some() || a.synthetic_trainer_not_ppo {
            return Err(CliError::Usage(
                "--mode robust trains and compares in one process with PPO: no --shard, no synthetic trainer"
                    .into(),
            ));
        }
        let ppo = PpoTrainer::new(a.family, a.engine, a.budget)?;
        return super::study_robust::run(&run_dir(&a.runs, &a.out), a.family, jobs, a.force, &guard, &ppo);
    }
    let trainer = trainer_for(&a)?;
    let opts = study::Options {
        root: run_dir(&a.runs, &a.out).study_root().to_path_buf(),
        family: a.family,
        mode: a.mode,
        shard,
        jobs,
        force: a.force,
        progress: std::io::stderr().is_terminal(),
        load: &polebench::clock::load_average,
        before_training: &guard,
        say: &say,
        warn: &warn,
    };
    print_summary(&study::run(trainer.as_ref(), &opts)?)
}

fn merge(m: MergeArgs) -> CliResult {
    let _lock = super::lock_runs(run_dir(&m.runs, &m.out).root())?;
    let outcome =
        study::merge(&m.dirs, run_dir(&m.runs, &m.out).study_root(), m.family, m.force, &say, &warn)?;
    print_summary(&outcome)
}

fn print_summary(outcome: &study::Outcome) -> CliResult {
    let Some(s) = &outcome.summary else { return Ok(()) };
    let dir: &Path = &outcome.dir;
    print!("{}", study::markdown::render(s));
    let json = dir.join(polebench::rundir::SUMMARY.file);
    println!("\nwrote {} and {}", json.display(), json.with_extension("md").display());
    Ok(())
}
