//! Subcommand definitions and dispatch. Each subcommand's printing lives in its own file.

mod act;
mod bench;
mod bench_fastpath;
mod bench_import;
mod bench_onnx;
mod bench_ppo;
mod bench_scaling;
mod compare;
mod controllers;
mod export;
mod leaderboard;
mod limit;
mod lqr;
mod plants;
mod render;
mod report;
mod reproduce;
mod rollout;
mod serve;
mod study;
mod study_robust;
mod train;
mod verify;

use clap::{Parser, Subcommand};

/// A command failed: user error (exit 2) or a failed check / runtime error (exit 1).
pub enum CliError {
    Usage(String),
    Failed(String),
}

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Failed(_) => 1,
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CliError::Usage(m) | CliError::Failed(m) => f.write_str(m),
        }
    }
}

impl From<polebench::Error> for CliError {
    fn from(e: polebench::Error) -> Self {
        match e {
            polebench::Error::InvalidInput { .. } => CliError::Usage(e.to_string()),
            other => CliError::Failed(other.to_string()),
        }
    }
}

pub type CliResult = Result<(), CliError>;

/// Lock run directory `dir` for this command (`polebench::lock`), created if missing: held
/// until the value is dropped, so from before the command reads what it will replace to after
/// its last write. The holder's command line is what a refused writer is told.
pub fn lock_runs(dir: &std::path::Path) -> Result<polebench::lock::DirLock, CliError> {
    let words: Vec<String> = std::env::args().skip(1).collect();
    let mut line = words.join(" ").replace('\n', " ");
    if line.len() > 300 {
        let cut = (0..=300).rev().find(|&i| line.is_char_boundary(i)).unwrap_or(0);
        line.truncate(cut);
        line.push('…');
    }
    Ok(polebench::lock::lock(dir, &line)?)
}

/// `--plant NAME`'s parser: one of [`polebench::plants::PlantId`]'s names, refused by clap with the
/// list of allowed values (exit 2) otherwise.
pub fn plant_parser() -> impl clap::builder::TypedValueParser<Value = polebench::plants::PlantId> {
    use clap::builder::TypedValueParser;
    let names = polebench::plants::PlantId::names();
    clap::builder::PossibleValuesParser::new(names).map(|name| {
        let found = polebench::plants::PlantId::ALL.into_iter().find(|p| p.name() == name);
        // The parser only lets the listed names through.
        found.unwrap_or(polebench::plants::PlantId::CartPole)
    })
}

/// The load guard's flags, shared by every command that trains.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct LoadArgs {
    /// Refuse to start above this 1-minute load average (default: half the cores).
    #[arg(long, allow_negative_numbers = true)]
    pub max_load: Option<f64>,
    /// Start whatever the load.
    #[arg(long)]
    pub ignore_load: bool,
}

impl LoadArgs {
    /// Refuse (with the load and the busiest process) or return the load average at start.
    pub fn guard(&self) -> Result<Option<[f64; 3]>, CliError> {
        Ok(polebench::guard::guard(polebench::guard::Limit::new(self.max_load)?, self.ignore_load)?)
    }
}

#[derive(Parser)]
#[command(name = "polebench", version, about = "PPO against LQR on the cart-pole, measured")]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the verification checks and print them as tables (exit 1 if any fails).
    Verify(verify::Args),
    /// Step the plant from an exact state through a list of actions.
    Rollout(rollout::Args),
    /// Design the LQR baseline and measure it: gain, return, basin, sensitivity tables.
    Lqr(lqr::Args),
    /// Measure throughput.
    Bench(bench::Args),
    /// Run one episode and draw it as an animated GIF, SVG or HTML page.
    Render(render::Args),
    /// Build the self-contained HTML report from a run directory.
    Report(report::Args),
    /// Seed study and ablations: plan, train in parallel (resumable, shardable), summarise.
    Study(study::Args),
    /// Train one PPO policy and write its result, checkpoint and metrics.
    Train(train::Args),
    /// LQR against every baseline checkpoint on the basin of attraction (writes compare.json/.md).
    Compare(compare::Args),
    /// Every controller family on the robustness profile, as ratios to LQR (writes leaderboard.json/.md).
    Leaderboard(leaderboard::Args),
    /// The physical limit: the largest survivable disturbance, between a witness and a refutation.
    Limit(limit::Args),
    /// Pendulum-v1, Acrobot-v1 and the double cart-pole: classical controllers and PPO seeds, measured (writes plants.json/.md).
    Plants(plants::Args),
    /// Export a checkpoint's greedy policy as ONNX (checked by importing it back first).
    Export(export::Args),
    /// A policy file's raw outputs and actions on given states (ONNX or checkpoint, one batch).
    Act(act::Args),
    /// Run the whole study in order (verify, lqr, studies, compare, demos) and build the report.
    Reproduce(reproduce::Args),
    /// A local page: click a start on a region-of-attraction map, watch two controllers from it.
    Serve(serve::Args),
}

pub fn run(cli: Cli) -> CliResult {
    match cli.command {
        Command::Verify(a) => verify::run(a),
        Command::Rollout(a) => rollout::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Lqr(a) => lqr::run(a),
        Command::Render(a) => render::run(a),
        Command::Report(a) => report::run(a),
        Command::Study(a) => study::run(a),
        Command::Train(a) => train::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Limit(a) => limit::run(a),
        Command::Leaderboard(a) => leaderboard::run(a),
        Command::Plants(a) => plants::run(a),
        Command::Export(a) => export::run(a),
        Command::Act(a) => act::run(a),
        Command::Serve(a) => serve::run(a),
    }
}
