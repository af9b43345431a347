//! `polebench plants [--plant P]… [--seeds N] [--episodes N] [--roa-points N] [--runs DIR]
//! [--json]`: train PPO seeds on each further plant, measure them beside the plant's classical
//! controllers, write each seed's run into `DIR/plants/<plant>/`, then `DIR/plants.json` and
//! `DIR/plants.md`, and print the tables (or the JSON).

use super::{CliError, CliResult, LoadArgs};
use polebench::plants::PlantId;
use polebench::plants_study::{self, bounds, Options};
use polebench::profile::Bound;
use polebench::rundir::RunDir;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A plant to measure (repeat for several; default: pendulum, acrobot and double-cartpole).
    #[arg(long, value_parser = super::plant_parser())]
    plant: Vec<PlantId>,
    /// PPO seeds per plant, 0 to N−1 (1..=64).
    #[arg(long, default_value_t = Options::default().seeds)]
    seeds: u32,
    /// Reset episodes of each controller's nominal return (1..=10 000).
    #[arg(long, default_value_t = Options::default().episodes)]
    episodes: u32,
    /// Points per axis of each region-of-attraction grid (3..=201).
    #[arg(long, default_value_t = Options::default().roa_points)]
    roa_points: u32,
    /// Run directory: writes DIR/plants.json, DIR/plants.md and DIR/plants/<plant>/seed<k>.*.
    #[arg(long, default_value = "runs")]
    runs: PathBuf,
    /// A profile axis to measure, by its id in the JSON (repeat for several; default: every
    /// axis each plant supports).
    #[arg(long)]
    axis: Vec<String>,
    /// Print the report as JSON instead of tables.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    load: LoadArgs,
}

fn in_range(b: &Bound, v: u32) -> Result<u32, CliError> {
    b.check_flag(v).map_err(CliError::Usage)
}

pub fn run(args: Args) -> CliResult {
    let ids = match args.plant.as_slice() {
        [] => vec![PlantId::Pendulum, PlantId::Acrobot, PlantId::DoubleCartPole],
        given => given.to_vec(),
    };
    if ids.contains(&PlantId::CartPole) {
        return Err(CliError::Usage(
            "--plant cartpole: the cart-pole is measured by `compare` and `leaderboard` (plants takes pendulum, acrobot, double-cartpole)".into(),
        ));
    }
    let opts = Options {
        seeds: in_range(&bounds::SEEDS, args.seeds)?,
        episodes: in_range(&bounds::EPISODES, args.episodes)?,
        roa_points: in_range(&bounds::ROA_POINTS, args.roa_points)?,
        axes: args.axis.clone(),
        ..Options::default()
    };
    // Every plant must have every axis asked for, checked before any training.
    for &id in &ids {
        if let Some(detail) = plants_study::unknown_axis(id, &opts)? {
            return Err(CliError::Usage(format!("--axis {detail}")));
        }
    }
    if args.runs.exists() && !args.runs.is_dir() {
        return Err(CliError::Usage(format!("--runs {} is not a directory", args.runs.display())));
    }
    let _lock = super::lock_runs(&args.runs)?;
    args.load.guard()?;
    let (report, runs) = plants_study::measure(&ids, &opts)?;
    let paths = plants_study::write(&RunDir::new(&args.runs), &report, &runs)?;
    if args.json {
        println!("{}", serde_json::to_string(&report).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print!("{}", polebench::doc::markdown::render(&report.doc()));
        let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        println!("\nwrote {}", names.join(", "));
    }
    Ok(())
}
