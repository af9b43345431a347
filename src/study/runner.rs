//! Running a plan: decide which runs are already done, train the rest in parallel, write each
//! run file atomically the moment it finishes. A run file on disk is the only record of a run,
//! so a study killed mid-way loses only the runs in flight, and rerunning it resumes.
//!
//! Determinism: each run is a pure function of (family, config, seed), results are keyed by
//! (config, seed) rather than by completion order, and summaries are computed afterwards from
//! the files; `--jobs` changes only how long it takes.

use super::plan::{Family, Job};
use super::trainer::{RunRecord, Trainer};
use crate::{Error, Result};
use rayon::prelude::*;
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
    match crate::io::read_json::<RunRecord>(&path) {
        Ok(r) => match r.check(family, &job.config, job.seed) {
            Ok(()) => Existing::Valid(Box::new(r)),
            Err(why) => Existing::Corrupt(why),
        },
        Err(Error::Corrupt { detail, .. }) => Existing::Corrupt(detail),
        Err(e) => Existing::Corrupt(e.to_string()),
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

/// Scan the run files of `jobs`. A valid file written by another trainer is an error (a study
/// must never mix, say, synthetic and PPO runs, nor silently overwrite finished work) unless
/// `force`, which recomputes everything.
pub fn prepare(dir: &Path, family: Family, jobs: &[Job], trainer: &str, force: bool) -> Result<Prepared> {
    let mut p = Prepared::default();
    for job in jobs {
        if force {
            p.todo.push(job.clone());
            continue;
        }
        match existing(dir, family, job) {
            Existing::Missing => p.todo.push(job.clone()),
            Existing::Valid(r) if r.trainer == trainer => p.done += 1,
            Existing::Valid(r) => {
                return Err(Error::invalid(
                    "output directory",
                    format!(
                        "{} was written by trainer `{}`, this study uses `{trainer}`; use another --out, or --force to recompute",
                        dir.join(job.rel_path()).display(),
                        r.trainer
                    ),
                ))
            }
            Existing::Corrupt(why) => {
                p.corrupt.push((dir.join(job.rel_path()), why));
                p.todo.push(job.clone());
            }
        }
    }
    Ok(p)
}

/// [`prepare`], with what it found broken said through `warn`, and `guard` (the load guard)
/// called only when something will train, before anything is written.
pub fn ready(
    dir: &Path,
    family: Family,
    jobs: &[Job],
    trainer: &str,
    force: bool,
    guard: &mut dyn FnMut() -> Result<()>,
    warn: &dyn Fn(&str),
) -> Result<Prepared> {
    let prepared = prepare(dir, family, jobs, trainer, force)?;
    for (path, why) in &prepared.corrupt {
        warn(&format!("warning: {}: {why}; recomputing", path.display()));
    }
    if !prepared.todo.is_empty() {
        guard()?;
    }
    Ok(prepared)
}

/// Fail early, with the directory named, if `dir` cannot be created or written.
pub fn check_writable(dir: &Path) -> Result<()> {
    let probe = dir.join(".polebench-write-test");
    let r = std::fs::create_dir_all(dir)
        .and_then(|()| std::fs::write(&probe, b"ok"))
        .and_then(|()| std::fs::remove_file(&probe));
    r.map_err(|e| Error::invalid("output directory", format!("{} is not writable: {e}", dir.display())))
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
pub fn execute(
    trainer: &dyn Trainer,
    family: Family,
    dir: &Path,
    todo: &[Job],
    opts: &Options,
) -> Result<usize> {
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new(todo.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {pos}/{len} runs · {elapsed} elapsed · ETA {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| Error::Numerical(format!("cannot start {} worker threads: {e}", opts.jobs)))?;
    let result = pool.install(|| {
        todo.par_iter().try_for_each(|job| {
            let loadavg = (opts.load)();
            let mut out = trainer.run(family, &job.config, job.seed)?;
            let run_file = dir.join(job.rel_path());
            for (ext, bytes) in std::mem::take(&mut out.artifacts) {
                crate::io::write_atomic(&run_file.with_extension(ext), &bytes)?;
            }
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
            };
            if let Err(why) = record.check(family, &job.config, job.seed) {
                return Err(Error::Numerical(format!(
                    "trainer returned an inconsistent run for {}: {why}",
                    job.rel_path().display()
                )));
            }
            crate::io::write_json(&run_file, &record)?;
            bar.inc(1);
            Ok(())
        })
    });
    bar.finish_and_clear();
    result.map(|()| todo.len())
}
