//! `polebench limit [--axis theta_dot|x_dot|theta|roa|all] [--runs DIR] [--roa-points N]
//! [--x-dot-depth K] [--x-dot-states N] [--json]`:
//! bracket the physically achievable basin between a witness and a refutation, write
//! `DIR/limit.json`, `DIR/limit.md` and the witnesses atomically, and print the tables (or the
//! JSON). A run of some parts (one axis, or the grid) merges into the `limit.json` already there,
//! keeping every part it did not recompute.

use super::{CliError, CliResult};
use polebench::limit::{self, LimitOptions, LimitReport};
use polebench::rundir::{self, Read, RunDir};
use std::io::IsTerminal;
use std::path::Path;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// theta_dot, x_dot or theta (one axis from the origin), roa (the grid), or all.
    #[arg(long, default_value = "all")]
    axis: String,
    /// Run directory: writes DIR/limit.json, DIR/limit.md and DIR/limit/<axis>_witness.json.
    #[arg(long, default_value = "runs")]
    runs: PathBuf,
    /// Points per axis of the region-of-attraction grid over [−5, 5]² (compare's default: 51).
    #[arg(long, default_value_t = limit::RoaLimitOptions::default().points)]
    roa_points: u32,
    /// Depth K of the ẋ₀ refutation's exhaustive search (reproduce uses the default; 80 tightens
    /// the upper end further at minutes of search).
    #[arg(long)]
    x_dot_depth: Option<u32>,
    /// States the ẋ₀ refutation may expand per search before it gives up (at most 100 000 000,
    /// and refused when its widest layer would not fit in half the available memory).
    #[arg(long)]
    x_dot_states: Option<u64>,
    /// Print the report as JSON instead of tables.
    #[arg(long)]
    json: bool,
}

fn options(args: &Args) -> Result<LimitOptions, CliError> {
    let mut o = LimitOptions::default();
    match args.axis.as_str() {
        "all" => {}
        "roa" => o.axes.clear(),
        a if limit::parse_axis(a).is_some() => {
            o.axes = vec![a.to_string()];
            o.roa = false;
        }
        other => {
            return Err(CliError::Usage(format!(
                "--axis '{other}' (expected theta_dot, x_dot, theta, roa or all)"
            )))
        }
    }
    if !(3..=401).contains(&args.roa_points) {
        return Err(CliError::Usage(format!("--roa-points is {} (need 3..=401)", args.roa_points)));
    }
    o.roa_grid.points = args.roa_points;
    let x = o.axis.x_dot_refute.get_or_insert(o.axis.refute);
    if let Some(d) = args.x_dot_depth {
        if !(1..=400).contains(&d) {
            return Err(CliError::Usage(format!("--x-dot-depth is {d} (need 1..=400)")));
        }
        x.max_depth = d;
    }
    if let Some(n) = args.x_dot_states {
        if !(1..=MAX_X_DOT_STATES).contains(&n) {
            return Err(CliError::Usage(format!("--x-dot-states is {n} (need 1..={MAX_X_DOT_STATES})")));
        }
        x.max_states = n;
    }
    fits_in_memory(&o)?;
    Ok(o)
}

/// The most states `--x-dot-states` takes: one search of that many at about 100 ns each is
/// about ten seconds of two cores, per step of the refutation's bisection.
const MAX_X_DOT_STATES: u64 = 100_000_000;

/// Refuse, before any work, a search whose widest layer could need more memory than half of
/// what this machine has available (the grid's and the other axes' searches run beside it).
fn fits_in_memory(o: &LimitOptions) -> Result<(), CliError> {
    let x = o.axis.x_dot_refute.unwrap_or(o.axis.refute);
    let need = limit::refute::peak_bytes(&x);
    let Some(have) = polebench::guard::available_memory() else { return Ok(()) };
    if need > have / 2 {
        let gb = |b: u64| format!("{:.1} GB", b as f64 / 1e9);
        return Err(CliError::Usage(format!(
            "--x-dot-depth {} with --x-dot-states {} may hold {} at the search's widest layer, more than half of \
             the {} this machine has available; give fewer --x-dot-states",
            x.max_depth,
            x.max_states,
            gb(need),
            gb(have)
        )));
    }
    Ok(())
}

pub fn run(args: Args) -> CliResult {
    let opts = options(&args)?;
    if args.runs.exists() && !args.runs.is_dir() {
        return Err(CliError::Usage(format!("--runs {} is not a directory", args.runs.display())));
    }
    let _lock = super::lock_runs(&args.runs)?;
    let bar = std::io::stderr().is_terminal();
    let progress = |part: &str| {
        if bar {
            eprintln!("limit: {part} …");
        }
    };
    // The receding-horizon controller's cost per step is set against a freshly initialised PPO
    // network of the default architecture: what a trained policy costs per step.
    let network = polebench::ppo::Policy::init(&polebench::ppo::Config::default(), 0);
    let previous = previous(&args.runs, &opts)?;
    let (report, witnesses) = limit::run(&opts, &network, &progress)?;
    let report = match &previous {
        Some(old) => {
            let (merged, kept) = limit::merge::merge(old, report)?;
            if !kept.is_empty() {
                eprintln!(
                    "limit: kept from the limit.json already there (not recomputed): {}",
                    kept.join(", ")
                );
            }
            merged
        }
        None => report,
    };
    for f in limit::merge::missing_witnesses(&report, &args.runs) {
        eprintln!("warning: limit.json names the witness {f}, which is not in {}", args.runs.display());
    }
    let paths = limit::write(&args.runs, &report, &witnesses)?;
    if args.json {
        println!("{}", serde_json::to_string(&report).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print!("{}", report.markdown());
        let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        println!("\nwrote {}", names.join(", "));
    }
    Ok(())
}

/// The `limit.json` a partial run merges into (its settings checked before any work), or none.
/// One that cannot be read is replaced, and the user told so.
fn previous(runs: &Path, opts: &LimitOptions) -> Result<Option<LimitReport>, CliError> {
    let path = RunDir::new(runs).file(&rundir::LIMIT);
    let why = match rundir::read::<LimitReport>(&path) {
        Read::Found(old) => {
            limit::merge::merged_options(&old, opts)?;
            return Ok(Some(old));
        }
        Read::Missing => return Ok(None),
        Read::Outdated(tag) => format!("{}: format {tag}", path.display()),
        Read::Unreadable(e) => e,
    };
    // `why` names the file already.
    eprintln!("warning: {why}; not readable, so this run's result replaces it");
    Ok(None)
}
