//! `polebench compare [--runs DIR] [--seeds LIST] [--json]`: LQR (bang-bang, Q = I, R = 1)
//! against the baseline checkpoints of the discrete seed study on the basin of attraction; prints
//! the comparison's document (or the JSON) and writes `DIR/compare.json` and `DIR/compare.md`
//! atomically.

use super::{CliError, CliResult};
use polebench::compare::{self, load, Options};
use polebench::lqr::{design, Weights};
use polebench::plant::Params;
use polebench::rundir::{self, RunDir};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Run directory: checkpoints are read from DIR/study/discrete/baseline, results written to DIR.
    #[arg(long, default_value = "runs")]
    runs: PathBuf,
    /// Seeds to compare: a list and/or ranges, e.g. `0-15` or `0,2,5-7` (at most 256 seeds).
    #[arg(long, default_value = "0-15")]
    seeds: String,
    /// Points per axis of the region-of-attraction grid over [−5, 5]² (odd keeps 0 on the grid).
    #[arg(long, default_value_t = compare::RoaOptions::default().points)]
    roa_points: u32,
    /// Print the report as JSON instead of tables.
    #[arg(long)]
    json: bool,
}

/// The most seeds one comparison loads.
const MAX_SEEDS: u64 = 256;

/// Parse `0-15`, `3`, `0,2,5-7` into seeds in the order written, without repeats.
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, CliError> {
    let bad =
        |part: &str| CliError::Usage(format!("--seeds: '{part}' is not a seed or a range a-b (in '{text}')"));
    let mut seeds = Vec::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (
                a.trim().parse::<u64>().map_err(|_| bad(part))?,
                b.trim().parse::<u64>().map_err(|_| bad(part))?,
            ),
            None => {
                let v = part.parse::<u64>().map_err(|_| bad(part))?;
                (v, v)
            }
        };
        if a > b || b - a >= MAX_SEEDS || seeds.len() as u64 + (b - a) >= MAX_SEEDS {
            return Err(CliError::Usage(format!(
                "--seeds: '{part}' is not a range a-b with a ≤ b, or makes more than {MAX_SEEDS} seeds"
            )));
        }
        for s in a..=b {
            if !seeds.contains(&s) {
                seeds.push(s);
            }
        }
    }
    if seeds.is_empty() {
        return Err(CliError::Usage(format!("--seeds '{text}' names no seed")));
    }
    Ok(seeds)
}

pub fn run(args: Args) -> CliResult {
    let seeds = parse_seeds(&args.seeds)?;
    if !(3..=401).contains(&args.roa_points) {
        return Err(CliError::Usage(format!("--roa-points is {} (need 3..=401)", args.roa_points)));
    }
    let dir = RunDir::new(&args.runs).baseline_checkpoints();
    let policies = load::checkpoints(&dir, &seeds)?;
    // The comparison takes minutes: find out now, not after it, that the results cannot be written.
    polebench::study::runner::check_writable(&args.runs)?;
    let lqr = design(&Params::default(), &Weights::identity()).bang_bang();
    let mut opts = Options::default();
    opts.roa.points = args.roa_points;
    // A bar on a terminal only; piped output stays clean.
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(compare::PHASES.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} · {msg} · {elapsed}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_message(compare::PHASES[0]);
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let report = compare::run_with_progress(&lqr, &policies, &opts, &|finished| {
        bar.inc(1);
        let next =
            compare::PHASES.iter().position(|p| *p == finished).and_then(|i| compare::PHASES.get(i + 1));
        bar.set_message(next.copied().unwrap_or("writing"));
    });
    bar.finish_and_clear();
    let rd = RunDir::new(&args.runs);
    let mut report = report;
    // With `DIR/limit.json` there (`polebench limit`), every figure also as a fraction of it.
    if let Some(problem) = polebench::limit::fractions::attach(&mut report, &rd) {
        eprintln!("compare: fractions of the physical limit left out: {problem}");
    }
    let md = polebench::doc::markdown::render(&report.doc());
    let (json_path, md_path) = (rd.file(&rundir::COMPARE), rd.markdown_of(&rundir::COMPARE));
    polebench::io::write_json(&json_path, &report)?;
    polebench::io::write_atomic(&md_path, md.as_bytes())?;
    if args.json {
        println!("{}", serde_json::to_string(&report).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print!("{md}");
        println!("\nwrote {} and {}", json_path.display(), md_path.display());
    }
    Ok(())
}
