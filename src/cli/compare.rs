//! `polebench compare [--runs DIR] [--seeds LIST] [--policy F [--label NAME]]… [--zoo DIR] [--json]`:
//! LQR (bang-bang, Q = I, R = 1) against the baseline checkpoints of the discrete seed study and
//! any policy files given (polebench checkpoints or ONNX from any framework; a zoo directory's
//! manifest, every sha256 checked first) on the basin of attraction; prints the comparison's
//! document (or the JSON) and writes `DIR/compare.json` and `DIR/compare.md` atomically.
//!
//! With no `--policy`/`--zoo`, the baseline seeds (`--seeds`, default 0–15) must all exist. With
//! them, `--seeds` given must exist too; left out, whichever of seeds 0–15 exist join in (none,
//! in an empty run directory: LQR against the given policies alone). Everything is loaded and
//! checked before anything runs, and a policy whose network gives a non-finite output on any
//! state the comparison visits fails the command before anything is written.

use super::{CliError, CliResult};
use polebench::compare::{self, by_label, load, Options};
use polebench::policy::PolicyFile;
use polebench::rundir::{self, RunDir};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Run directory: checkpoints are read from DIR/study/discrete/baseline, results written to DIR.
    #[arg(long, default_value = "runs")]
    runs: PathBuf,
    /// Seeds to compare: a list and/or ranges, e.g. `0-15` or `0,2,5-7` (at most 256 seeds;
    /// default 0-15, and with --policy/--zoo only those of 0-15 that exist).
    #[arg(long)]
    seeds: Option<String>,
    /// A policy file to compare as well: an ONNX graph (`.onnx`) or a polebench checkpoint;
    /// repeat for more.
    #[arg(long = "policy", value_name = "FILE")]
    policies: Vec<PathBuf>,
    /// The name of the `--policy` given in the same position (default: the file's stem).
    #[arg(long = "label", value_name = "NAME")]
    labels: Vec<String>,
    /// A zoo directory: DIR/manifest.json's policies, each file's sha256 checked, labelled by
    /// their manifest names.
    #[arg(long, value_name = "DIR")]
    zoo: Option<PathBuf>,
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

/// The default `--seeds`.
const DEFAULT_SEEDS: &str = "0-15";

/// Every policy the comparison runs, loaded and checked: baseline checkpoints, `--policy`
/// files, the zoo.
fn policies(args: &Args) -> Result<Vec<(String, PolicyFile)>, CliError> {
    if args.labels.len() > args.policies.len() {
        return Err(CliError::Usage(format!(
            "{} --label given for {} --policy: each --label names the --policy in its position",
            args.labels.len(),
            args.policies.len()
        )));
    }
    let dir = RunDir::new(&args.runs).baseline_checkpoints();
    let imported = !args.policies.is_empty() || args.zoo.is_some();
    let mut out = match (&args.seeds, imported) {
        (Some(text), _) => load::checkpoints(&dir, &parse_seeds(text)?)?,
        (None, false) => load::checkpoints(&dir, &parse_seeds(DEFAULT_SEEDS)?)?,
        (None, true) => load::present_checkpoints(&dir, &parse_seeds(DEFAULT_SEEDS)?)?,
    };
    for (i, path) in args.policies.iter().enumerate() {
        let mut p = polebench::policy::load(path)?;
        if let Some(l) = args.labels.get(i) {
            p = p.with_label(l.clone());
        }
        out.push((p.label().to_string(), p));
    }
    if let Some(z) = &args.zoo {
        out.extend(load::zoo(z)?.1);
    }
    let mut seen = std::collections::BTreeSet::new();
    for (label, p) in &out {
        if label.trim().is_empty() {
            return Err(CliError::Usage(format!(
                "{}: empty label (give one with --label)",
                p.path().display()
            )));
        }
        if !seen.insert(label.as_str()) {
            return Err(CliError::Usage(format!(
                "label '{label}' names two policies (the second: {}); give distinct --label values",
                p.path().display()
            )));
        }
        if p.family() != polebench::ppo::Family::Discrete {
            return Err(CliError::Usage(format!(
                "{}: {} — compare runs CartPole-v1's two discrete actions (argmax of logits or Q-values)",
                p.path().display(),
                p.readout().describe()
            )));
        }
    }
    if out.is_empty() {
        return Err(CliError::Usage("no policy to compare (give --policy, --zoo or train the study)".into()));
    }
    // A network that is non-finite on ordinary states fails here, in one call, not after the run.
    let probe = polebench::policy::probe_states(1024, 0);
    for (_, p) in &out {
        p.outputs(&probe)?;
    }
    Ok(out)
}

pub fn run(args: Args) -> CliResult {
    polebench::profile::bounds::ROA_POINTS.check_flag(args.roa_points).map_err(CliError::Usage)?;
    let rd = RunDir::new(&args.runs);
    if args.runs.exists() && !args.runs.is_dir() {
        return Err(CliError::Usage(format!("--runs {}: not a directory", args.runs.display())));
    }
    let policies = policies(&args)?;
    let inputs: BTreeMap<String, by_label::Input> =
        policies.iter().map(|(l, p)| (l.clone(), by_label::Input::of(p))).collect();
    if !args.json {
        for (label, p) in &policies {
            println!("{label}: {}", p.describe());
        }
    }
    // The comparison takes minutes: find out now, not after it, that the results cannot be written.
    let _lock = super::lock_runs(&args.runs)?;
    polebench::io::check_writable(&args.runs)?;
    let lqr = polebench::lqr::reference_bang_bang();
    let mut opts = Options::default();
    opts.roa.points = args.roa_points;
    let bar = progress_bar();
    let mut report = compare::run_with_progress(&lqr, &policies, &opts, &|finished| {
        bar.inc(1);
        let next =
            compare::PHASES.iter().position(|p| *p == finished).and_then(|i| compare::PHASES.get(i + 1));
        bar.set_message(next.copied().unwrap_or("writing"));
    });
    bar.finish_and_clear();
    // A single-state call that failed acted with a fallback; its results must not be written.
    for (_, p) in &policies {
        p.check()?;
    }
    report.set_inputs(&inputs);
    // With `DIR/limit.json` there (`polebench limit`), every figure also as a fraction of it.
    if let Some(problem) = polebench::compare::of_limit::attach(&mut report, &rd) {
        eprintln!("compare: fractions of the physical limit left out: {problem}");
    }
    let md = polebench::doc::markdown::render(&report.doc());
    let (json_path, md_path) = (rd.file(&rundir::COMPARE), rd.markdown_of(&rundir::COMPARE));
    let text = polebench::io::json_text(&json_path, &report)?;
    polebench::io::write_pair((&json_path, text.as_bytes()), (&md_path, md.as_bytes()))?;
    if args.json {
        println!("{}", serde_json::to_string(&report).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print!("{md}");
        println!("\nwrote {} and {}", json_path.display(), md_path.display());
    }
    Ok(())
}

/// A bar on a terminal only; piped output stays clean.
fn progress_bar() -> indicatif::ProgressBar {
    let show = std::io::stderr().is_terminal();
    let b = polebench::progress::bar(show, compare::PHASES.len(), "{bar:30} {pos}/{len} · {msg} · {elapsed}");
    b.set_message(compare::PHASES[0]);
    b
}
