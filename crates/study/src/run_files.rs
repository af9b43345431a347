//! A study directory's run files: a run is `<config>/seed<k>.json` with its checkpoint and
//! metrics beside it ([`ARTIFACTS`]); [`run_files`] finds a family's, [`write_unit`] writes one
//! run's files so that a directory never holds a mixed run.

use crate::plan::{all_configs, Family};
use polebench_core::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The artifacts that may stand beside a run file `<config>/seed<k>.json`.
pub const ARTIFACTS: [&str; 2] = ["safetensors", "csv"];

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
            let Some(seed) =
                polebench_core::rundir::parse_seed_file(&name, polebench_core::rundir::RunFile::Record)
            else {
                continue;
            };
            let path = e.path();
            let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
            out.insert((spec.name.clone(), seed), (path, bytes));
        }
    }
    Ok(out)
}

/// Write one run's files so that a run file never stands beside another run's checkpoint or
/// metrics: an old run file is removed first, then each artifact (`ext`, bytes) is written
/// atomically and an old artifact the new run does not have is removed, then the run file
/// itself. Interrupted anywhere, the directory holds the old run whole, or no run file (the run
/// counts as not done and is recomputed or merged again).
pub fn write_unit(json_path: &Path, artifacts: &[(&str, &[u8])], json: &[u8]) -> Result<()> {
    remove_if_present(json_path)?;
    for ext in ARTIFACTS {
        let path = json_path.with_extension(ext);
        match artifacts.iter().find(|(e, _)| *e == ext) {
            Some((_, bytes)) => polebench_core::io::write_atomic(&path, bytes)?,
            None => remove_if_present(&path)?,
        }
    }
    polebench_core::io::write_atomic(json_path, json)
}

fn remove_if_present(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(Error::io(path, e)),
        _ => Ok(()),
    }
}
