//! The study as one library call, whatever the front end: plan, select the shard, find what is
//! already done, guard, train the rest, summarise ([`run`]); and the merge of shard directories
//! with its summary ([`merge`]). Everything the front end decides (the trainer, the load guard,
//! where messages go) comes in through [`Options`]; nothing here prints or reads the load.
//!
//! The robust study (`Mode::Robust`) interleaves training with comparisons against LQR, so it
//! is its own sequence, `polebench::robust::run`, built from the same steps.

use super::plan::{plan, Family, Mode};
use super::shard::{self, Shard};
use super::summary::{self, Summary};
use super::{runner, Trainer};
use polebench_core::{Error, Result};
use std::path::{Path, PathBuf};

/// A line of progress or a warning, for the front end to show.
pub type Say<'a> = &'a (dyn Fn(&str) + Sync);

/// How to run a study.
pub struct Options<'a> {
    /// Study root: runs go to `<root>/<family>/<config>/seed<k>.json`.
    pub root: PathBuf,
    pub family: Family,
    pub mode: Mode,
    /// Run only this slice of the plan (and do not summarise).
    pub shard: Option<Shard>,
    /// Runs trained at once (results do not depend on it).
    pub jobs: usize,
    /// Recompute runs whose files already exist.
    pub force: bool,
    /// Show a progress bar.
    pub progress: bool,
    /// Reads the load average recorded in each run file.
    pub load: &'a (dyn Fn() -> Option<[f64; 3]> + Sync),
    /// Called once before the first run trains (the load guard), never if nothing trains.
    pub before_training: &'a (dyn Fn() -> Result<()> + Sync),
    /// Progress lines (stdout for the command line).
    pub say: Say<'a>,
    /// Warnings and notes about work in progress (stderr for the command line).
    pub warn: Say<'a>,
}

/// What a study (or a merge) did.
#[derive(Debug)]
pub struct Outcome {
    /// The family directory.
    pub dir: PathBuf,
    pub trained: usize,
    /// The summary written into `dir` (None for a shard, which is summarised after its merge).
    pub summary: Option<Summary>,
}

/// Plan, resume, guard, train and summarise one family's study (module doc).
pub fn run(trainer: &dyn Trainer, o: &Options) -> Result<Outcome> {
    if o.mode == Mode::Robust {
        return Err(Error::invalid(
            "--mode robust",
            "is the robust study: run it with polebench::robust::run",
        ));
    }
    check_jobs(o.jobs)?;
    let dir = o.root.join(o.family.as_str());
    let mut jobs = plan(o.family, o.mode);
    if let Some(s) = o.shard {
        jobs = shard::select(&jobs, s);
    }
    let mut guard = || (o.before_training)();
    let prepared = runner::ready(&dir, o.family, &jobs, trainer, o.force, &mut guard, o.warn)?;
    polebench_core::io::check_writable(&dir)?;
    let shard_note = o.shard.map(|s| format!(" (shard {}/{})", s.index, s.count)).unwrap_or_default();
    (o.say)(&format!(
        "study {}{shard_note}: {} runs planned, {} already done, {} to train on {} thread(s) — trainer `{}`",
        o.family.as_str(),
        jobs.len(),
        prepared.done,
        prepared.todo.len(),
        o.jobs,
        trainer.name()
    ));
    let t0 = std::time::Instant::now();
    let ro = runner::Options { jobs: o.jobs, progress: o.progress, load: o.load };
    let trained = runner::execute(trainer, o.family, &dir, &prepared.todo, &ro)?;
    if trained > 0 {
        (o.say)(&format!("  trained {trained} runs in {:.1} s", t0.elapsed().as_secs_f64()));
    }
    if o.shard.is_some() {
        (o.say)(&format!(
            "  shard done; summarise all shards with `polebench study merge DIR… --family {}`",
            o.family.as_str()
        ));
        return Ok(Outcome { dir, trained, summary: None });
    }
    // The summary's own parallel pieces use as many threads as the runs did.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(o.jobs)
        .build()
        .map_err(|e| Error::Numerical(format!("cannot start {} worker threads: {e}", o.jobs)))?;
    let summary = pool.install(|| summarise(&dir, o.family, o.warn))?;
    Ok(Outcome { dir, trained, summary: Some(summary) })
}

/// The most worker threads a study runs at once: four per core this process may use. More
/// only queue on the same cores (and each holds a run's buffers).
pub fn max_jobs() -> usize {
    4 * default_jobs()
}

/// `--jobs` when it is not given: one per core this process may use (`study` and `reproduce`).
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// `--jobs` within 1 ..= [`max_jobs`].
pub fn check_jobs(jobs: usize) -> Result<()> {
    let max = max_jobs();
    if (1..=max).contains(&jobs) {
        Ok(())
    } else {
        Err(Error::invalid("--jobs", format!("{jobs} is outside 1..={max} (four per core of this machine)")))
    }
}

/// Copy the runs of every shard root in `shards` into the study root `root` and summarise. A
/// different run already in `root` is overwritten only when `force`.
pub fn merge(
    shards: &[PathBuf],
    root: &Path,
    family: Family,
    force: bool,
    say: Say,
    warn: Say,
) -> Result<Outcome> {
    let dir = root.join(family.as_str());
    let dirs: Vec<PathBuf> = shards.iter().map(|d| d.join(family.as_str())).collect();
    // Like a study on this directory: what a killed writer left is removed, never merged past.
    for spec in super::plan::all_configs(family) {
        for path in super::runner::remove_stale_temporaries(&dir.join(&spec.name)) {
            warn(&format!("note: removed {}, left by an interrupted write", path.display()));
        }
    }
    let n = shard::merge(&dirs, &dir, family, force)?;
    say(&format!("merged {n} runs from {} directories into {}", dirs.len(), dir.display()));
    let summary = summarise(&dir, family, warn)?;
    Ok(Outcome { dir, trained: 0, summary: Some(summary) })
}

/// Summarise the run files of the family directory `dir` into `summary.json` and `summary.md`.
pub fn summarise(dir: &Path, family: Family, warn: Say) -> Result<Summary> {
    warn("summarising (permutation tests, bootstrap, false-positive simulation)…");
    let s = summary::summarise(dir, family)?;
    summary::write(dir, &s)?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SyntheticTrainer;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn the_guard_is_called_once_only_when_something_trains_and_a_refusal_writes_nothing() {
        let root = std::env::temp_dir().join(format!("polebench-sequence-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let guards = AtomicUsize::new(0);
        let guard = || {
            guards.fetch_add(1, Ordering::SeqCst);
            Ok(())
        };
        let quiet = |_: &str| {};
        let o = Options {
            root: root.join("study"),
            family: Family::Discrete,
            mode: Mode::Aa,
            shard: None,
            jobs: 2,
            force: false,
            progress: false,
            load: &|| None,
            before_training: &guard,
            say: &quiet,
            warn: &quiet,
        };
        let t = SyntheticTrainer { budget: 150_000 };
        let a = run(&t, &o).unwrap();
        assert_eq!((a.trained, guards.load(Ordering::SeqCst)), (32, 1));
        assert!(a.summary.is_some() && a.dir.join("summary.json").is_file());
        let b = run(&t, &o).unwrap();
        assert_eq!((b.trained, guards.load(Ordering::SeqCst)), (0, 1), "nothing to train, no guard");
        let refuse = || Err(Error::invalid("--max-load", "the machine is busy"));
        let fresh = root.join("fresh");
        let refused = Options { root: fresh.clone(), before_training: &refuse, ..o };
        assert!(run(&t, &refused).unwrap_err().to_string().contains("busy"));
        assert!(!fresh.exists(), "a refusal creates nothing");
        let robust = Options { mode: Mode::Robust, ..refused };
        assert!(run(&t, &robust).unwrap_err().to_string().contains("robust::run"));
        std::fs::remove_dir_all(&root).unwrap();
    }
}
