//! The checkpoints a comparison runs on: `seed<k>.safetensors` for each requested seed in one
//! directory (by default `runs/study/discrete/baseline`). Every missing file is named in one
//! error, so a partly finished study says exactly what is left; a file that does not load, or
//! whose stored seed disagrees with its name, or that is not a discrete-action policy, is an
//! error naming that file.

use crate::ppo::{load_checkpoint, Policy};
use crate::rundir::{seed_file, RunDir, RunFile};
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// The baseline directory under a run directory.
pub fn baseline_dir(runs: &Path) -> PathBuf {
    RunDir::new(runs).baseline_checkpoints()
}

/// The checkpoint path of `seed` in `dir`.
pub fn checkpoint_path(dir: &Path, seed: u64) -> PathBuf {
    dir.join(seed_file(seed, RunFile::Checkpoint))
}

/// Load `seeds` from `dir`, labelled "PPO seed k", in the order given.
pub fn checkpoints(dir: &Path, seeds: &[u64]) -> Result<Vec<(String, Policy)>> {
    if seeds.is_empty() {
        return Err(Error::invalid("seeds", "no seeds to compare"));
    }
    let missing: Vec<String> = seeds
        .iter()
        .filter(|&&s| !checkpoint_path(dir, s).is_file())
        .map(|&s| seed_file(s, RunFile::Checkpoint))
        .collect();
    if !missing.is_empty() {
        let detail = format!(
            "{} of {} checkpoints missing: {} (train them with `polebench study`, or choose seeds with --seeds)",
            missing.len(),
            seeds.len(),
            if missing.len() <= 8 { missing.join(", ") } else { format!("{}, … and {} more", missing[..8].join(", "), missing.len() - 8) }
        );
        return Err(Error::io(dir, std::io::Error::new(std::io::ErrorKind::NotFound, detail)));
    }
    seeds
        .iter()
        .map(|&s| {
            let path = checkpoint_path(dir, s);
            let policy = load_checkpoint(&path)?;
            // The comparison runs the discrete plant; a continuous policy would be evaluated on
            // the wrong plant (render refuses the same mismatch).
            if !matches!(policy.config.head, crate::ppo::HeadConfig::Categorical { .. }) {
                return Err(Error::invalid(
                    "checkpoint",
                    format!(
                        "{} is a continuous-action policy; compare runs the discrete seed study's checkpoints only",
                        path.display()
                    ),
                ));
            }
            if policy.seed != s {
                return Err(Error::Corrupt {
                    path,
                    detail: format!("checkpoint says seed {}, its name says seed {s}", policy.seed),
                });
            }
            Ok((format!("PPO seed {s}"), policy))
        })
        .collect()
}
