//! Sharding across processes or machines, and merging the shards back. `--shard i/n` (0 ≤ i < n)
//! takes every n-th run of the plan starting at i; round-robin rather than contiguous blocks so
//! that slow configurations (no clipping runs to the full budget) spread over all shards.
//! Merging copies the run files byte for byte into one directory and summarises it, so a
//! sharded study merged is byte-identical to a one-process study.

use super::plan::{all_configs, run_path, Family, Job};
use super::trainer::RunRecord;
use crate::{Error, Result};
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

/// Run files keyed by (config, seed), with their path and bytes.
pub type RunFiles = BTreeMap<(String, u64), (PathBuf, Vec<u8>)>;

/// The run files of `family` found under the family directory `dir`, keyed by (config, seed),
/// with their bytes. Only names of the form `<known config>/seed<k>.json` are considered.
pub fn run_files(dir: &Path, family: Family) -> Result<RunFiles> {
    let mut out = BTreeMap::new();
    for spec in all_configs(family) {
        let cdir = dir.join(&spec.name);
        let Ok(entries) = std::fs::read_dir(&cdir) else { continue };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            let Some(seed) = crate::rundir::parse_seed_file(&name, crate::rundir::RunFile::Record) else {
                continue;
            };
            let path = e.path();
            let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
            out.insert((spec.name.clone(), seed), (path, bytes));
        }
    }
    Ok(out)
}

/// Copy the run files of every shard directory (each a family directory) into `out`. Every
/// file must be a valid run; the same run present in two shards must be byte-identical.
/// Returns the number of runs merged.
pub fn merge(shards: &[PathBuf], out: &Path, family: Family) -> Result<usize> {
    let specs: BTreeMap<String, _> = all_configs(family).into_iter().map(|c| (c.name.clone(), c)).collect();
    let mut all = RunFiles::new();
    for dir in shards {
        if !dir.is_dir() {
            return Err(Error::invalid("merge input", format!("{} is not a directory", dir.display())));
        }
        for (key, (path, bytes)) in run_files(dir, family)? {
            let record: RunRecord = serde_json::from_slice(&bytes).map_err(|e| Error::Corrupt {
                path: path.clone(),
                detail: format!("not a valid run file: {e}"),
            })?;
            record
                .check(family, &specs[&key.0], key.1)
                .map_err(|why| Error::Corrupt { path: path.clone(), detail: why })?;
            if let Some((first, prev)) = all.get(&key) {
                if prev != &bytes {
                    return Err(Error::invalid(
                        "merge input",
                        format!(
                            "{} and {} are the same run with different contents",
                            first.display(),
                            path.display()
                        ),
                    ));
                }
                continue;
            }
            all.insert(key, (path, bytes));
        }
    }
    for ((config, seed), (_, bytes)) in &all {
        let target = out.join(run_path(config, *seed));
        if std::fs::read(&target).ok().as_deref() != Some(bytes.as_slice()) {
            crate::io::write_atomic(&target, bytes)?;
        }
    }
    Ok(all.len())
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
