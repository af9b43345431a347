//! Sharding across processes or machines, and merging the shards back. `--shard i/n` (0 ≤ i < n)
//! takes every n-th run of the plan starting at i; round-robin rather than contiguous blocks so
//! that slow configurations (no clipping runs to the full budget) spread over all shards.
//! Merging copies the run files byte for byte into one directory and summarises it, so a
//! sharded study merged is byte-identical to a one-process study.

use super::plan::{all_configs, run_path, Family, Job};
use super::trainer::RunRecord;
use crate::run_files::{run_files, RunFiles, ARTIFACTS};
use polebench_core::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Shard `index` of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = || Error::invalid("--shard", format!("expected i/n with 0 ≤ i < n, got `{s}`"));
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// The runs of `jobs` that belong to `shard`.
pub fn select(jobs: &[Job], shard: Shard) -> Vec<Job> {
    jobs.iter().enumerate().filter(|(k, _)| k % shard.count == shard.index).map(|(_, j)| j.clone()).collect()
}

/// One run's files: the run file's bytes and its artifacts' (extension → bytes), as found.
#[derive(Clone, Debug, PartialEq)]
struct RunUnit {
    json: Vec<u8>,
    artifacts: BTreeMap<String, Vec<u8>>,
}

fn read_unit(json_path: &Path, json: Vec<u8>) -> Result<RunUnit> {
    let mut artifacts = BTreeMap::new();
    for ext in ARTIFACTS {
        let p = json_path.with_extension(ext);
        match std::fs::read(&p) {
            Ok(b) => {
                artifacts.insert(ext.to_string(), b);
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(Error::io(&p, e)),
        }
    }
    Ok(RunUnit { json, artifacts })
}

/// Copy the runs of every shard directory (each a family directory) into `out`: each run file
/// with its checkpoint and metrics. Every run must be valid, all of one trainer and one budget;
/// the same run present in two shards must be byte-identical in every file. A different run
/// already in `out` is never overwritten unless `force`, and nothing is written before every
/// run has been checked. Returns the number of runs merged.
pub fn merge(shards: &[PathBuf], out: &Path, family: Family, force: bool) -> Result<usize> {
    let all = collect(shards, family)?;
    let (trainer, budget) = one_kind(all.values().map(|(p, r, _)| (p.as_path(), r)))?;
    // what is already in `out`: the same run is skipped, a different one is a conflict
    let mut todo = Vec::new();
    for ((config, seed), (_, _, unit)) in &all {
        let target = out.join(run_path(config, *seed));
        let existing = match std::fs::read(&target) {
            Ok(b) => Some(read_unit(&target, b)?),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(Error::io(&target, e)),
        };
        match existing {
            Some(e) if &e == unit => {}
            Some(e) if !force && !completes(&e, unit) => {
                return Err(Error::invalid(
                    "merge",
                    format!(
                        "{} already holds a different run (or different checkpoint or metrics); pass --force to overwrite it",
                        target.display()
                    ),
                ))
            }
            _ => todo.push((target, unit)),
        }
    }
    // runs in `out` that the merge does not replace must be of the same trainer and budget
    let replaced: std::collections::BTreeSet<_> = all.keys().collect();
    for (key, (path, bytes)) in if all.is_empty() { RunFiles::new() } else { run_files(out, family)? } {
        if replaced.contains(&key) {
            continue;
        }
        if let Ok(r) = serde_json::from_slice::<RunRecord>(&bytes) {
            if (r.trainer.as_str(), r.budget) != (trainer.as_str(), budget) {
                return Err(Error::invalid(
                    "merge",
                    format!(
                        "{} is a run of trainer `{}` at budget {}, the merged runs are `{trainer}` at {budget}: a study directory never mixes them (merge into another --out)",
                        path.display(),
                        r.trainer,
                        r.budget
                    ),
                ));
            }
        }
    }
    if !todo.is_empty() {
        polebench_core::io::check_writable(out)?;
    }
    for (target, unit) in todo {
        let artifacts: Vec<(&str, &[u8])> =
            unit.artifacts.iter().map(|(e, b)| (e.as_str(), b.as_slice())).collect();
        crate::run_files::write_unit(&target, &artifacts, &unit.json)?;
    }
    Ok(all.len())
}

/// `existing` is `unit` with some artifacts missing (a copy interrupted before): completing it
/// overwrites nothing.
fn completes(existing: &RunUnit, unit: &RunUnit) -> bool {
    existing.json == unit.json && existing.artifacts.iter().all(|(ext, b)| unit.artifacts.get(ext) == Some(b))
}

type Collected = BTreeMap<(String, u64), (PathBuf, RunRecord, RunUnit)>;

/// Every valid run of the shard directories with its files; the same run twice must agree.
fn collect(shards: &[PathBuf], family: Family) -> Result<Collected> {
    let specs: BTreeMap<String, _> = all_configs(family).into_iter().map(|c| (c.name.clone(), c)).collect();
    let mut all = Collected::new();
    for dir in shards {
        if !dir.is_dir() {
            return Err(Error::invalid("merge input", format!("{} is not a directory", dir.display())));
        }
        for (key, (path, bytes)) in run_files(dir, family)? {
            let record = RunRecord::parse(&bytes)
                .and_then(|r| {
                    r.check(family, &specs[&key.0], key.1)?;
                    r.check_artifacts(&path)?;
                    Ok(r)
                })
                .map_err(|why| Error::Corrupt { path: path.clone(), detail: why })?;
            let unit = read_unit(&path, bytes)?;
            if let Some((first, _, prev)) = all.get(&key) {
                if prev != &unit {
                    return Err(Error::invalid(
                        "merge input",
                        format!(
                            "{} and {} are the same run with different contents (run file, checkpoint or metrics)",
                            first.display(),
                            path.display()
                        ),
                    ));
                }
                continue;
            }
            all.insert(key, (path, record, unit));
        }
    }
    Ok(all)
}

/// The one (trainer, budget) of all runs, or an error naming two that differ.
fn one_kind<'a>(mut runs: impl Iterator<Item = (&'a Path, &'a RunRecord)>) -> Result<(String, u64)> {
    let Some((first_path, first)) = runs.next() else { return Ok((String::new(), 0)) };
    for (path, r) in runs {
        if (&r.trainer, r.budget) != (&first.trainer, first.budget) {
            return Err(Error::invalid(
                "merge input",
                format!(
                    "{} is trainer `{}` at budget {} but {} is `{}` at {}: shards of one study share both",
                    first_path.display(),
                    first.trainer,
                    first.budget,
                    path.display(),
                    r.trainer,
                    r.budget
                ),
            ));
        }
    }
    Ok((first.trainer.clone(), first.budget))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_parsing_and_partition() {
        assert_eq!("1/3".parse::<Shard>().unwrap(), Shard { index: 1, count: 3 });
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        let jobs = super::super::plan::plan(Family::Discrete, super::super::plan::Mode::All);
        let mut seen = Vec::new();
        for i in 0..5 {
            seen.extend(select(&jobs, Shard { index: i, count: 5 }));
        }
        assert_eq!(seen.len(), jobs.len());
        assert!(jobs.iter().all(|j| seen.contains(j)));
    }
}
