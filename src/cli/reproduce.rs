//! `polebench reproduce [--quick] [--runs DIR] [--jobs N] [--ignore-load]`: every stage of the
//! study in order — verify all → lqr → physical limit → discrete study → compare → continuous
//! study → robust study → demo renders → leaderboard → report — ending with the report's path. The limit comes
//! before `compare` so that the comparison's tables carry each figure as a fraction of it.
//!
//! Each command stage runs this same binary as a child process (so a stage is exactly the
//! command the README documents, with its output kept in `RUNS/logs/<stage>.log`), and the
//! last two stages call the library. Resuming is the stages' own business: the study skips
//! every run whose file is valid, and verify, lqr, demo and report are quick enough to redo.
//! A stage whose command this build does not have is skipped with a note, so the list can name
//! stages that other branches add. One progress line on a terminal; plain lines otherwise.
//!
//! Each stage's line gives its wall time and the CPU time it used (this process and its child
//! together) as a share of wall × cores, so a stage that leaves a core idle shows.
//!
//! SIGINT or SIGTERM stops the run: the signal is sent on to the running stage, `reproduce`
//! waits for it to exit, removes what it left half written (its temporaries, the verify
//! capture) and exits 1 naming the stage; nothing writes into the run directory after that.
//!
//! `--quick` writes to its own directory (default `runs/quick`) so its small study never mixes
//! with the full one: the seed study only (baseline, 16 seeds) and the robust study, both at a
//! 70 000-step budget.

use super::{CliError, CliResult};
use polebench::rundir::{self, RunDir, RunFile};
use polebench::study::plan::{self, Family, Mode};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The signal that asked `reproduce` to stop (0 while none has).
type Stop = Arc<AtomicUsize>;

/// Catch SIGINT and SIGTERM into `Stop` instead of dying at once, so the running stage can be
/// stopped too (a SIGTERM sent to `reproduce` alone would leave it running, orphaned).
fn catch_signals() -> Result<Stop, CliError> {
    let stop = Stop::default();
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_usize(sig, Arc::clone(&stop), sig as usize)
            .map_err(|e| CliError::Failed(format!("cannot catch signal {sig}: {e}")))?;
    }
    Ok(stop)
}

fn signal_name(sig: usize) -> &'static str {
    match sig as i32 {
        signal_hook::consts::SIGINT => "SIGINT",
        signal_hook::consts::SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}

/// Send `sig` to the stage, wait for it, and remove what it left half written under `runs`.
fn stop_stage(child: &mut std::process::Child, sig: usize, runs: &RunDir, capture: Option<&Path>) -> String {
    // SAFETY: kill(2) on the PID of a child this process has not yet waited for, so the PID
    // cannot have been reused by another process.
    unsafe {
        libc::kill(child.id() as libc::pid_t, sig as libc::c_int);
    }
    let _ = child.wait();
    if let Some(t) = capture {
        let _ = std::fs::remove_file(t);
    }
    let removed = polebench::io::remove_temporaries_of(runs.root(), child.id());
    format!("stopped it (pid {}) and removed {} temporary file(s)", child.id(), removed.len())
}

#[derive(clap::Args)]
pub struct Args {
    /// A small run (seed study only, 70 000 steps per run) in its own directory; under a minute.
    #[arg(long)]
    quick: bool,
    /// Run directory (default: runs, or runs/quick with --quick).
    #[arg(long)]
    runs: Option<PathBuf>,
    /// Training runs at once (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    #[command(flatten)]
    load: super::LoadArgs,
    /// Study stages use the synthetic stand-in that trains nothing (tests of this command only).
    #[arg(long, hide = true)]
    synthetic_trainer_not_ppo: bool,
}

/// How long `reproduce` waits for a busy machine to settle before refusing (a build that just
/// finished decays below the default limit within about a minute).
const LOAD_WAIT: Duration = Duration::from_secs(180);

/// Budget of a quick study run: enough for most seeds of the baseline to reach threshold.
const QUICK_BUDGET: u64 = 70_000;

/// What a stage does.
enum Work {
    /// Run `polebench ARGS…`; stdout to `capture` when given, else to the log.
    Command {
        args: Vec<String>,
        capture: Option<PathBuf>,
        study: Option<(Family, Mode)>,
    },
    /// Run `polebench ARGS…` unless `done` already holds a result this build reads.
    Resumable {
        args: Vec<String>,
        done: PathBuf,
    },
    Demo,
    Report,
}

struct Stage {
    name: &'static str,
    work: Work,
    /// Why it cannot run in this build, if it cannot.
    unavailable: Option<String>,
}

fn has_subcommand(name: &str) -> bool {
    use clap::CommandFactory;
    super::Cli::command().find_subcommand(name).is_some()
}

fn stages(a: &Args, rd: &RunDir) -> Vec<Stage> {
    let r = rd.root().display().to_string();
    let jobs = a.jobs.unwrap_or_else(polebench::study::sequence::default_jobs);
    let study = |family: Family, mode: &str| {
        let mut v: Vec<String> = ["study", "--family", family.as_str(), "--mode", mode, "--jobs"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        v.push(jobs.to_string());
        v.extend(["--runs".to_string(), r.clone()]);
        if a.quick {
            v.extend(["--budget".to_string(), QUICK_BUDGET.to_string()]);
        }
        // The machine was checked once before the first stage (see `run`); from then on the
        // load is this pipeline's own, which must not make its later stages refuse.
        v.push("--ignore-load".into());
        if a.synthetic_trainer_not_ppo {
            v.push("--synthetic-trainer-not-ppo".into());
        }
        v
    };
    let (mode_arg, mode) = if a.quick { ("seeds", Mode::Seeds) } else { ("all", Mode::All) };
    let missing = |cmd: &str| {
        (!has_subcommand(cmd)).then(|| format!("not available in this build: `polebench {cmd}` is missing"))
    };
    vec![
        Stage {
            name: "verify",
            work: Work::Command {
                args: vec!["verify".into(), "all".into(), "--json".into()],
                capture: Some(rd.file(&rundir::CHECKS)),
                study: None,
            },
            unavailable: None,
        },
        Stage {
            name: "lqr",
            work: Work::Command {
                args: vec!["lqr".into(), "--runs".into(), r.clone()],
                capture: None,
                study: None,
            },
            unavailable: None,
        },
        Stage {
            // Every axis and the full region-of-attraction grid: about 11 s on two loaded
            // cores (load average 10), so `--quick` runs it whole too.
            name: "limit",
            work: Work::Resumable {
                args: vec!["limit".into(), "--runs".into(), r.clone()],
                done: rd.file(&rundir::LIMIT),
            },
            unavailable: missing("limit"),
        },
        Stage {
            name: "discrete study",
            work: Work::Command {
                args: study(Family::Discrete, mode_arg),
                capture: None,
                study: Some((Family::Discrete, mode)),
            },
            unavailable: None,
        },
        Stage {
            name: "compare",
            // The compare branch's CLI decides its flags; `--runs DIR` is the report's convention.
            work: Work::Command {
                args: vec!["compare".into(), "--runs".into(), r.clone()],
                capture: None,
                study: None,
            },
            // The stand-in trainer writes no checkpoints, so there is nothing to compare.
            unavailable: if a.synthetic_trainer_not_ppo {
                Some("needs trained checkpoints (the synthetic stand-in writes none)".to_string())
            } else {
                missing("compare")
            },
        },
        Stage {
            name: "continuous study",
            work: Work::Command {
                args: study(Family::Continuous, mode_arg),
                capture: None,
                study: Some((Family::Continuous, mode)),
            },
            unavailable: None,
        },
        Stage {
            // Trains its own variants (seeds 100–103 for the search, 0–15 for the table) and
            // compares each checkpoint with LQR; `--quick` runs it at the quick budget.
            name: "robust study",
            work: Work::Command { args: study(Family::Discrete, "robust"), capture: None, study: None },
            unavailable: a
                .synthetic_trainer_not_ppo
                .then(|| "needs PPO training (the synthetic stand-in trains no robust variants)".to_string()),
        },
        Stage {
            // 16 PPO seeds on each of three plants, measured beside their classical
            // controllers; `--quick` runs it whole, as it is small beside the studies.
            name: "plants",
            work: Work::Command {
                args: vec!["plants".into(), "--runs".into(), r.clone(), "--ignore-load".into()],
                capture: None,
                study: None,
            },
            unavailable: if a.synthetic_trainer_not_ppo {
                Some("needs PPO training (the synthetic stand-in trains nothing)".to_string())
            } else {
                missing("plants")
            },
        },
        Stage { name: "demo renders", work: Work::Demo, unavailable: None },
        Stage {
            name: "leaderboard",
            work: Work::Command { args: leaderboard_args(a, &r), capture: None, study: None },
            unavailable: missing("leaderboard"),
        },
        Stage { name: "report", work: Work::Report, unavailable: None },
    ]
}

/// The zoo the leaderboard stage reads, relative to where `reproduce` runs (the repository).
const ZOO: &str = "zoo";

/// The leaderboard stage's command: the zoo's rows when `zoo/manifest.json` is here (the
/// leaderboard notes their absence otherwise; the stand-in trainer's test runs leave them out
/// too), and smaller searches with `--quick`.
fn leaderboard_args(a: &Args, runs: &str) -> Vec<String> {
    let mut v: Vec<String> = vec!["leaderboard".into(), "--runs".into(), runs.into()];
    if Path::new(ZOO).join("manifest.json").is_file() && !a.synthetic_trainer_not_ppo {
        v.extend(["--zoo".into(), ZOO.into()]);
    }
    if a.quick {
        v.extend(["--iterations", "12", "--noisy-episodes", "40", "--roa-points", "21"].map(String::from));
    }
    v
}

/// Valid-looking run files of a study so far (for the progress line only).
fn runs_done(dir: &Path) -> usize {
    let Ok(configs) = std::fs::read_dir(dir) else { return 0 };
    configs
        .flatten()
        .filter_map(|c| std::fs::read_dir(c.path()).ok())
        .flat_map(|f| f.flatten())
        .filter(|f| rundir::parse_seed_file(&f.file_name().to_string_lossy(), RunFile::Record).is_some())
        .count()
}

fn tail(path: &Path, n: usize) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(n)..].join(" | ")
}

/// What every stage shares: the run directory, the progress line, the stop signal.
#[derive(Clone, Copy)]
struct Pipeline<'a> {
    runs: &'a RunDir,
    /// The run directory's lock, handed to every stage's process (`polebench::lock`).
    lock: &'a str,
    bar: &'a indicatif::ProgressBar,
    stop: &'a Stop,
}

/// Run one command stage; returns its last output line (the stage's own summary).
fn run_command(
    args: &[String],
    capture: Option<&Path>,
    study: Option<(Family, Mode)>,
    log: &Path,
    name: &str,
    pipeline: &Pipeline,
) -> Result<String, CliError> {
    let Pipeline { runs, lock, bar, stop } = *pipeline;
    let exe =
        std::env::current_exe().map_err(|e| CliError::Failed(format!("cannot find this program: {e}")))?;
    let logf = std::fs::File::create(log).map_err(|e| CliError::Failed(format!("{}: {e}", log.display())))?;
    let errf = logf.try_clone().map_err(|e| CliError::Failed(format!("{}: {e}", log.display())))?;
    let tmp = capture.map(|c| c.with_extension("json.tmp"));
    let stdout = match &tmp {
        Some(t) => Stdio::from(
            std::fs::File::create(t).map_err(|e| CliError::Failed(format!("{}: {e}", t.display())))?,
        ),
        None => Stdio::from(logf),
    };
    let mut child = Command::new(exe)
        .args(args)
        .env(polebench::lock::INHERIT_ENV, lock)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(Stdio::from(errf))
        .spawn()
        .map_err(|e| CliError::Failed(format!("cannot start `polebench {}`: {e}", args.join(" "))))?;
    let planned = study.map(|(f, m)| (runs.family(f.as_str()), plan::plan(f, m).len()));
    let status = loop {
        if let Some(st) = child.try_wait().map_err(|e| CliError::Failed(e.to_string()))? {
            break st;
        }
        let sig = stop.load(Ordering::SeqCst);
        if sig != 0 {
            let what = stop_stage(&mut child, sig, runs, tmp.as_deref());
            return Err(CliError::Failed(format!(
                "interrupted by {} during stage {name} (`polebench {}`): {what}",
                signal_name(sig),
                args.join(" ")
            )));
        }
        if let Some((dir, n)) = &planned {
            bar.set_message(format!("{name}: {}/{n} runs", runs_done(dir).min(*n)));
        }
        std::thread::sleep(Duration::from_millis(250));
    };
    if let (Some(t), Some(c)) = (&tmp, capture) {
        // verify exits 1 when a check fails; its JSON is still the record of what was measured.
        if std::fs::metadata(t).map(|m| m.len() > 0).unwrap_or(false) {
            std::fs::rename(t, c).map_err(|e| CliError::Failed(format!("{}: {e}", c.display())))?;
        } else {
            let _ = std::fs::remove_file(t);
        }
    }
    if !status.success() {
        return Err(CliError::Failed(format!(
            "stage {name} (`polebench {}`) failed ({status}); log {}: {}",
            args.join(" "),
            log.display(),
            tail(log, 3)
        )));
    }
    Ok(match capture {
        Some(c) => format!("wrote {}", c.display()),
        None => tail(log, 1),
    })
}

pub fn run(a: Args) -> CliResult {
    if let Some(j) = a.jobs {
        polebench::study::sequence::check_jobs(j)?;
    }
    let root = a.runs.clone().unwrap_or_else(|| PathBuf::from(if a.quick { "runs/quick" } else { "runs" }));
    if root.exists() && !root.is_dir() {
        return Err(CliError::Usage(format!("--runs {}: not a directory", root.display())));
    }
    // Every flag checked before the run directory is created.
    let limit = polebench::guard::Limit::new(a.load.max_load)?;
    let runs = RunDir::new(&root);
    // The whole pipeline writes under one lock; its stages inherit it.
    let lock = super::lock_runs(&root)?;
    let lock_env = lock.inherit_value()?;
    let logs = runs.logs();
    std::fs::create_dir_all(&logs).map_err(|e| {
        CliError::Usage(format!("--runs {}: cannot create {}: {e}", root.display(), logs.display()))
    })?;
    polebench::guard::wait_then_guard(limit, a.load.ignore_load, LOAD_WAIT, |l| {
        eprintln!(
            "reproduce: 1-minute load average {l:.2} is above {:.2}; waiting up to {} s for it to fall \
             before training (--ignore-load to skip)",
            limit.max_load,
            LOAD_WAIT.as_secs()
        )
    })?;
    let stop = catch_signals()?;
    let list = stages(&a, &runs);
    let terminal = std::io::stderr().is_terminal();
    let bar = progress_bar(list.len(), terminal);
    let say = |line: String| {
        if terminal {
            bar.println(line);
        } else {
            println!("{line}");
        }
    };
    say(format!(
        "reproduce: {} stages into {}{}",
        list.len(),
        root.display(),
        if a.quick { " (quick)" } else { "" }
    ));
    let t0 = Instant::now();
    let mut failed = Vec::new();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    for (i, st) in list.iter().enumerate() {
        let t = Instant::now();
        let cpu0 = StageCpu::now();
        bar.set_message(st.name.to_string());
        let head = format!("[{}/{}] {}", i + 1, list.len(), st.name);
        if let Some(why) = &st.unavailable {
            say(format!("{head}: skipped, {why}"));
            bar.inc(1);
            continue;
        }
        let result = run_stage(st, &root, &Pipeline { runs: &runs, lock: &lock_env, bar: &bar, stop: &stop });
        let use_ = cpu0.since(t.elapsed().as_secs_f64(), cores);
        match result {
            Ok(note) => say(format!("{head}: done in {:.1} s{use_} — {note}", t.elapsed().as_secs_f64())),
            Err(e) => {
                say(format!("{head}: FAILED in {:.1} s{use_} — {e}", t.elapsed().as_secs_f64()));
                failed.push(st.name);
                // Without the study nothing downstream has data; the report still shows what exists.
            }
        }
        bar.inc(1);
        // A signal during a stage run in this process (demo, report) stops before the next.
        let sig = stop.load(Ordering::SeqCst);
        if sig != 0 {
            bar.finish_and_clear();
            return Err(CliError::Failed(format!(
                "interrupted by {} after stage {}; the run directory holds what the finished stages wrote",
                signal_name(sig),
                st.name
            )));
        }
    }
    bar.finish_and_clear();
    let report = runs.report();
    println!("reproduce finished in {:.0} s; report: {}", t0.elapsed().as_secs_f64(), report.display());
    if failed.is_empty() {
        Ok(())
    } else {
        Err(CliError::Failed(format!("stages failed: {} (see {})", failed.join(", "), logs.display())))
    }
}

/// The stage counter: drawn on a terminal, hidden otherwise (plain lines go to stdout).
fn progress_bar(stages: usize, terminal: bool) -> indicatif::ProgressBar {
    let b = polebench::progress::bar(terminal, stages, "{bar:20} stage {pos}/{len} · {elapsed} · {msg}");
    if terminal {
        b.enable_steady_tick(Duration::from_millis(200));
    }
    b
}

/// Do one available stage's work; its summary line on success.
fn run_stage(st: &Stage, root: &Path, pipeline: &Pipeline) -> Result<String, CliError> {
    let runs = pipeline.runs;
    let log = runs.log(st.name);
    match &st.work {
        Work::Command { args, capture, study } => {
            run_command(args, capture.as_deref(), *study, &log, st.name, pipeline)
        }
        Work::Resumable { args, done } => match rundir::read::<polebench::limit::LimitReport>(done) {
            rundir::Read::Found(_) => {
                Ok(format!("already done: {} (delete it to recompute)", done.display()))
            }
            _ => run_command(args, None, None, &log, st.name, pipeline),
        },
        Work::Demo => demo(runs),
        Work::Report => {
            let page = polebench::report::build_page(root);
            polebench::io::write_atomic(&runs.report(), page.html.as_bytes())?;
            let empty = &page.empty_sections;
            Ok(format!(
                "{} figures, {}",
                page.figures(),
                polebench::report::empty_summary(empty, page.sections)
            ))
        }
    }
}

/// CPU seconds (user + system) so far of this process and of every child it has waited for
/// (getrusage's RUSAGE_SELF and RUSAGE_CHILDREN): a stage's difference is the CPU it used,
/// whether it ran here (demo, report) or as a child, which `reproduce` waits for.
#[derive(Clone, Copy)]
struct StageCpu(Option<f64>);

impl StageCpu {
    fn now() -> StageCpu {
        use polebench::clock as cpu;
        StageCpu(cpu::process_seconds().zip(cpu::children_seconds()).map(|(a, b)| a + b))
    }

    /// ", CPU c s = p % of wall × cores" for a stage that began at `self` and lasted `wall_s`
    /// (nothing where getrusage failed): below 100 % a core sat idle for part of the stage.
    fn since(self, wall_s: f64, cores: usize) -> String {
        match (self.0, StageCpu::now().0) {
            (Some(a), Some(b)) if wall_s > 0.0 => {
                let cpu = b - a;
                format!(
                    ", CPU {cpu:.1} s = {:.0} % of {wall_s:.1} s × {cores} cores",
                    100.0 * cpu / (wall_s * cores as f64)
                )
            }
            _ => String::new(),
        }
    }
}

/// The demo stage: LQR always; the PPO pair when the study left checkpoints.
fn demo(runs: &RunDir) -> Result<String, CliError> {
    let lines = polebench::compare::animations::write(runs)?;
    Ok(lines.join("; "))
}
