//! The checkpoints a comparison runs on: `seed<k>.safetensors` for each requested seed in one
//! directory (by default `runs/study/discrete/baseline`). Every missing file is named in one
//! error, so a partly finished study says exactly what is left; a file that does not load, or
//! whose stored seed disagrees with its name, or that is not a discrete-action policy, is an
//! error naming that file.

use polebench_core::rundir::{seed_file, RunDir, RunFile};
use polebench_core::{Error, Result};
use polebench_learn::policy::PolicyFile;
use std::path::{Path, PathBuf};

/// The baseline directory under a run directory.
pub fn baseline_dir(runs: &Path) -> PathBuf {
    RunDir::new(runs).baseline_checkpoints()
}

/// The checkpoint path of `seed` in `dir`.
pub fn checkpoint_path(dir: &Path, seed: u64) -> PathBuf {
    dir.join(seed_file(seed, RunFile::Checkpoint))
}

/// Load `seeds` from `dir` as policy files, labelled "PPO seed k", in the order given (each
/// file read once; its SHA-256 recorded, [`polebench_learn::policy::PolicyFile::sha256`]).
pub fn checkpoints(dir: &Path, seeds: &[u64]) -> Result<Vec<(String, PolicyFile)>> {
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
            let file = polebench_learn::policy::load(&path)?;
            // The comparison runs the discrete plant; a continuous policy would be evaluated on
            // the wrong plant (render refuses the same mismatch).
            let policy = file.checkpoint().filter(|p| matches!(p.config.head, polebench_learn::ppo::HeadConfig::Categorical { .. }));
            let Some(policy) = policy else {
                return Err(Error::invalid(
                    "checkpoint",
                    format!(
                        "{} is a continuous-action policy; compare runs the discrete seed study's checkpoints only",
                        path.display()
                    ),
                ));
            };
            if policy.seed != s {
                return Err(Error::Corrupt {
                    path,
                    detail: format!("checkpoint says seed {}, its name says seed {s}", policy.seed),
                });
            }
            let label = format!("PPO seed {s}");
            Ok((label.clone(), file.with_label(label)))
        })
        .collect()
}

/// The zoo manifest's format tag this build reads.
pub const ZOO_FORMAT: &str = "polebench-zoo/1";

/// The manifest of a policy zoo (`zoo/manifest.json`): the fields polebench reads; the file
/// holds more (hyperparameters, versions, timings), see `zoo/README.md`.
#[derive(Clone, Debug, serde::Deserialize)]
pub struct ZooManifest {
    pub format: String,
    pub fixed_starts: FixedStarts,
    pub policies: Vec<ZooPolicy>,
}

/// The start states the zoo script set into gymnasium's `env.unwrapped.state`.
#[derive(Clone, Debug, serde::Deserialize)]
pub struct FixedStarts {
    pub protocol: String,
    pub states: Vec<polebench_plants::cartpole::State>,
}

/// One trained policy of the zoo, with what the zoo script measured in gymnasium.
#[derive(Clone, Debug, serde::Deserialize)]
pub struct ZooPolicy {
    pub name: String,
    /// Relative to the zoo directory.
    pub file: String,
    pub sha256: String,
    pub algorithm: String,
    pub library: String,
    pub seed: u64,
    pub greedy_mean_return: f64,
    pub greedy_returns: Vec<f64>,
    pub fixed_start_returns: Vec<f64>,
}

impl ZooPolicy {
    /// The family a leaderboard row gathers seeds under: library and algorithm (`sb3 dqn`).
    pub fn family(&self) -> String {
        format!("{} {}", self.library, self.algorithm)
    }
}

/// Read `dir/manifest.json`, checking its format tag and that every file it names stays
/// inside `dir`.
pub fn zoo_manifest(dir: &Path) -> Result<ZooManifest> {
    let path = dir.join("manifest.json");
    let m: ZooManifest = polebench_core::io::read_json(&path)?;
    let corrupt = |detail: String| Error::Corrupt { path: path.clone(), detail };
    if m.format != ZOO_FORMAT {
        return Err(corrupt(format!("format '{}', expected '{ZOO_FORMAT}'", m.format)));
    }
    if m.policies.is_empty() {
        return Err(corrupt("lists no policies".into()));
    }
    for p in &m.policies {
        let rel = Path::new(&p.file);
        if rel.is_absolute() || rel.components().any(|c| !matches!(c, std::path::Component::Normal(_))) {
            return Err(corrupt(format!(
                "policy '{}': file '{}' is not a plain path inside {}",
                p.name,
                p.file,
                dir.display()
            )));
        }
    }
    let mut names: Vec<&str> = m.policies.iter().map(|p| p.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(corrupt(format!("policy name '{}' appears twice", w[0])));
    }
    Ok(m)
}

pub use polebench_core::io::sha256_hex;

/// Check every file's SHA-256 against the manifest, all before any is loaded: the first
/// mismatch (or unreadable file) is an error naming the file, the expected and the actual hash.
pub fn verify_zoo(dir: &Path, m: &ZooManifest) -> Result<()> {
    verified_bytes(dir, m).map(drop)
}

/// Every policy file's bytes, in manifest order, each checked against its SHA-256 (see
/// [`verify_zoo`]).
fn verified_bytes(dir: &Path, m: &ZooManifest) -> Result<Vec<Vec<u8>>> {
    m.policies
        .iter()
        .map(|p| {
            let path = dir.join(&p.file);
            let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
            let actual = sha256_hex(&bytes);
            if !actual.eq_ignore_ascii_case(&p.sha256) {
                return Err(Error::Corrupt {
                    path,
                    detail: format!("sha256 mismatch: manifest expects {}, file has {actual}", p.sha256),
                });
            }
            Ok(bytes)
        })
        .collect()
}

/// A zoo: the manifest, checked, and every policy loaded from the bytes whose digests were
/// checked (each file is read once), labelled by its manifest name.
pub fn zoo(dir: &Path) -> Result<(ZooManifest, Vec<(String, polebench_learn::policy::PolicyFile)>)> {
    let m = zoo_manifest(dir)?;
    let files = verified_bytes(dir, &m)?;
    let loaded = m
        .policies
        .iter()
        .zip(&files)
        .map(|(p, bytes)| {
            let file = polebench_learn::policy::from_file_bytes(bytes, &dir.join(&p.file))?;
            Ok((p.name.clone(), file.with_label(p.name.clone())))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((m, loaded))
}

/// The baseline checkpoints of `seeds` that exist in `dir`, as policy files (for comparisons
/// that bring their own policies and take whatever the study has finished besides).
pub fn present_checkpoints(dir: &Path, seeds: &[u64]) -> Result<Vec<(String, PolicyFile)>> {
    let here: Vec<u64> = seeds.iter().copied().filter(|&s| checkpoint_path(dir, s).is_file()).collect();
    if here.is_empty() {
        return Ok(Vec::new());
    }
    checkpoints(dir, &here)
}
