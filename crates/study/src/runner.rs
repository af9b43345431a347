//! Running a plan: decide which runs are already done, train the rest in parallel, write each
//! run file atomically the moment it finishes. A run file on disk is the only record of a run,
//! so a study killed mid-way loses only the runs in flight, and rerunning it resumes.
//!
//! Determinism: each run is a pure function of (family, config, seed), results are keyed by
//! (config, seed) rather than by completion order, and summaries are computed afterwards from
//! the files; `--jobs` changes only how long it takes.

use super::plan::{Family, Job};
use super::trainer::{RunRecord, Trainer};
use polebench_core::queue::{self, Nested};
use polebench_core::{Error, Result};
use std::path::{Path, PathBuf};

/// What is on disk for one planned run.
#[derive(Clone, Debug, PartialEq)]
pub enum Existing {
    Missing,
    Valid(Box<RunRecord>),
    /// Present but unusable: truncated, not JSON, or not this run. Recomputed.
    Corrupt(String),
}

/// Classify the file for `job` under the family directory `dir`.
pub fn existing(dir: &Path, family: Family, job: &Job) -> Existing {
    let path = dir.join(job.rel_path());
    if !path.exists() {
        return Existing::Missing;
    }
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) => return Existing::Corrupt(format!("cannot be read ({e})")),
    };
    // The record's own checksum, then what it says about its checkpoint and metrics.
    let checked = RunRecord::parse(&bytes).and_then(|r| {
        r.check(family, &job.config, job.seed)?;
        r.check_artifacts(&path)?;
        Ok(r)
    });
    match checked {
        Ok(r) => Existing::Valid(Box::new(r)),
        Err(why) => Existing::Corrupt(why),
    }
}

/// The runs still to do, and what was found on the way.
#[derive(Debug, Default)]
pub struct Prepared {
    pub todo: Vec<Job>,
    pub done: usize,
    /// (path, what is wrong): reported to the user and recomputed.
    pub corrupt: Vec<(PathBuf, String)>,
}

/// Scan the run files of `jobs`. A run counts as done only when its file is valid *and* was
/// written by this trainer at this budget: a valid file of another trainer or budget is an error
/// (a study never mixes, say, synthetic and PPO runs or two budgets, nor silently overwrites
/// finished work) unless `force`, which recomputes every planned run. Run files in the family
/// directory outside `jobs` are checked the same way, even under `force`, because they would
/// stay and mix with the recomputed ones.
pub fn prepare(
    dir: &Path,
    family: Family,
    jobs: &[Job],
    trainer: &dyn Trainer,
    force: bool,
) -> Result<Prepared> {
    let mut p = Prepared::default();
    for job in jobs {
        if force {
            p.todo.push(job.clone());
            continue;
        }
        match existing(dir, family, job) {
            Existing::Missing => p.todo.push(job.clone()),
            Existing::Valid(r) => match mismatch(&r, trainer) {
                None => p.done += 1,
                Some(why) => return Err(refusal(&dir.join(job.rel_path()), &why, "--force to retrain")),
            },
            Existing::Corrupt(why) => {
                p.corrupt.push((dir.join(job.rel_path()), why));
                p.todo.push(job.clone());
            }
        }
    }
    let planned: std::collections::BTreeSet<(String, u64)> =
        jobs.iter().map(|j| (j.config.name.clone(), j.seed)).collect();
    for (key, (path, bytes)) in crate::run_files::run_files(dir, family)? {
        if planned.contains(&key) {
            continue;
        }
        let Ok(r) = serde_json::from_slice::<RunRecord>(&bytes) else { continue };
        if let Some(why) = mismatch(&r, trainer) {
            return Err(refusal(
                &path,
                &why,
                "remove it (this study does not plan it, so --force would leave it mixed in)",
            ));
        }
    }
    Ok(p)
}

/// How a valid run file differs from what `trainer` would write, if it does.
pub fn mismatch(r: &RunRecord, trainer: &dyn Trainer) -> Option<String> {
    if r.trainer != trainer.name() {
        Some(format!("was written by trainer `{}`, this study uses `{}`", r.trainer, trainer.name()))
    } else if r.budget != trainer.budget() {
        Some(format!("was trained with a budget of {} steps, this study's is {}", r.budget, trainer.budget()))
    } else {
        None
    }
}

fn refusal(path: &Path, why: &str, fix: &str) -> Error {
    Error::invalid(
        "output directory",
        format!("{} {why}; a study directory never mixes them: use another --out, or {fix}", path.display()),
    )
}

/// [`prepare`], with what it found broken said through `warn`, and `guard` (the load guard)
/// called only when something will train, before anything is written.
pub fn ready(
    dir: &Path,
    family: Family,
    jobs: &[Job],
    trainer: &dyn Trainer,
    force: bool,
    guard: &mut dyn FnMut() -> Result<()>,
    warn: &dyn Fn(&str),
) -> Result<Prepared> {
    let prepared = prepare(dir, family, jobs, trainer, force)?;
    for (path, why) in &prepared.corrupt {
        warn(&format!("warning: {}: {why}; recomputing", path.display()));
    }
    let configs: std::collections::BTreeSet<&str> = jobs.iter().map(|j| j.config.name.as_str()).collect();
    for config in configs {
        for path in remove_stale_temporaries(&dir.join(config)) {
            warn(&format!("note: removed {}, left by an interrupted write", path.display()));
        }
    }
    if !prepared.todo.is_empty() {
        guard()?;
    }
    Ok(prepared)
}

/// How to run.
pub struct Options<'a> {
    /// Worker threads (a local rayon pool of this size).
    pub jobs: usize,
    /// Show an indicatif bar (runs done, ETA); the caller passes "stderr is a terminal".
    pub progress: bool,
    /// Reads the load average recorded in each run (injected in tests).
    pub load: &'a (dyn Fn() -> Option<[f64; 3]> + Sync),
}

/// Train every job in `todo` and write its file under `dir`. Returns the number trained. On the
/// first failure no new runs are started; runs already written stay written.
///
/// Scheduling: the jobs form one queue ([`polebench_core::queue`]), longest expected first
/// ([`longest_first`]), and each of the `opts.jobs` workers takes the next job whenever it
/// finishes one. The order changes only when each file is written, never what it holds.
pub fn execute(
    trainer: &dyn Trainer,
    family: Family,
    dir: &Path,
    todo: &[Job],
    opts: &Options,
) -> Result<usize> {
    let bar = progress_bar(opts.progress, todo.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| Error::Numerical(format!("cannot start {} worker threads: {e}", opts.jobs)))?;
    let work = |i: usize| {
        let r = train_and_write(trainer, family, dir, &todo[i], opts);
        if r.is_ok() {
            bar.inc(1);
        }
        r
    };
    // The workers are the pool's threads, so that a trainer's own rayon work runs on them too.
    let done = queue::run(&order(todo), opts.jobs, todo.len(), Nested::Shared(&pool), work, Result::is_err);
    bar.finish_and_clear();
    // The failure that finished first, as the one that stopped the queue.
    let first_failure = done
        .into_iter()
        .flatten()
        .filter_map(|(r, slot)| r.err().map(|e| (slot.start_s + slot.wall_s, e)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    match first_failure {
        None => Ok(todo.len()),
        Some((_, e)) => Err(e),
    }
}

/// The jobs in the order a study starts them: the most update passes per run first (so the
/// last runs, which leave a worker idle when they finish unevenly, are the short ones), the
/// plan's order among equals. Passes per run are the epochs (one without multi-epoch
/// minibatching); a tanh-squashed run costs about a tenth more (its log-density correction).
pub fn longest_first(todo: &[Job]) -> Vec<&Job> {
    order(todo).into_iter().map(|i| &todo[i]).collect()
}

/// [`longest_first`] as indices into `todo`.
fn order(todo: &[Job]) -> Vec<usize> {
    let cost = |j: &Job| {
        let a = &j.config.switches;
        let passes = if a.ablations.no_multi_epoch { 1.0 } else { f64::from(j.config.epochs) };
        passes * if a.tanh_squash { 1.1 } else { 1.0 }
    };
    queue::longest_first(&todo.iter().map(cost).collect::<Vec<f64>>())
}

fn progress_bar(show: bool, len: usize) -> indicatif::ProgressBar {
    polebench_core::progress::bar(show, len, "{bar:30} {pos}/{len} runs · {elapsed} elapsed · ETA {eta}")
}

/// Train one job and write its run file (with its checkpoint and metrics) under `dir`.
fn train_and_write(
    trainer: &dyn Trainer,
    family: Family,
    dir: &Path,
    job: &Job,
    opts: &Options,
) -> Result<()> {
    let loadavg = (opts.load)();
    let mut out = trainer.run(family, &job.config, job.seed)?;
    let run_file = dir.join(job.rel_path());
    let artifacts = std::mem::take(&mut out.artifacts);
    let record = RunRecord {
        format: super::trainer::RUN_FORMAT,
        trainer: trainer.name().to_string(),
        family,
        config: job.config.name.clone(),
        seed: job.seed,
        budget: trainer.budget(),
        steps_to_threshold: out.steps_to_threshold,
        solved: out.solved,
        greedy_eval_mean: out.greedy_eval_mean,
        env_steps: out.env_steps,
        wall_s: out.wall_s,
        loadavg,
        spec: job.config.clone(),
        extra: out.extra,
        artifacts: artifacts.iter().map(|(e, b)| (e.clone(), polebench_core::io::fnv1a_hex(b))).collect(),
        checksum: None,
    }
    .sealed();
    if let Err(why) = record.check(family, &job.config, job.seed) {
        return Err(Error::Numerical(format!(
            "trainer returned an inconsistent run for {}: {why}",
            job.rel_path().display()
        )));
    }
    let mut json = serde_json::to_vec_pretty(&record)
        .map_err(|e| Error::Numerical(format!("cannot serialise a run file: {e}")))?;
    json.push(b'\n');
    let artifacts: Vec<(&str, &[u8])> = artifacts.iter().map(|(e, b)| (e.as_str(), b.as_slice())).collect();
    crate::run_files::write_unit(&run_file, &artifacts, &json)
}

/// Remove the temporaries of run files that a killed process left in `dir`, and return them.
///
/// The rule: only names of the pattern `polebench_core::io::write_atomic` gives a run file's temporary,
/// `.seed<k>.<json|safetensors|csv>.<pid>[.<random>].tmp`, and of those only one last modified at least
/// [`STALE_AFTER_DEAD`] ago whose `<pid>` is not a live process on this host, or one last
/// modified at least [`STALE_AFTER`] ago whatever its PID (on a shared filesystem the writer may
/// be another host's; one atomic write takes seconds, not minutes).
pub fn remove_stale_temporaries(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut removed = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = temporary_pid(&name) else { continue };
        let Ok(age) = e.metadata().and_then(|m| m.modified()).map(|t| t.elapsed().unwrap_or_default()) else {
            continue;
        };
        let dead = !Path::new("/proc").join(pid.to_string()).exists();
        if (age >= STALE_AFTER || (dead && age >= STALE_AFTER_DEAD)) && std::fs::remove_file(e.path()).is_ok()
        {
            removed.push(e.path());
        }
    }
    removed
}

/// Age after which a run file's temporary is removed whatever its PID.
pub const STALE_AFTER: std::time::Duration = std::time::Duration::from_secs(3600);
/// Age after which a run file's temporary whose PID is not alive here is removed.
pub const STALE_AFTER_DEAD: std::time::Duration = std::time::Duration::from_secs(60);

/// The PID in a run file's temporary name, if it is one: `.seed<k>.<ext>.<pid>.<random>.tmp`
/// as `polebench_core::io::write_atomic` makes it, or `.seed<k>.<ext>.<pid>.tmp` as earlier builds did.
fn temporary_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix(".seed")?;
    let (seed, rest) = rest.split_once('.')?;
    let ext = rest.split_once('.')?.0;
    let known = ext == "json" || crate::run_files::ARTIFACTS.contains(&ext);
    (seed.parse::<u64>().is_ok() && known).then(|| polebench_core::io::temporary_pid(name)).flatten()
}
