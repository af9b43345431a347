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
    /// What the file's output is (`logits`, `q_values`, `action`, `tanh_mean`), checked
    /// against the graph when present.
    #[serde(default)]
    pub output: Option<String>,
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
    manifest_entries(&m.policies, dir).map_err(corrupt)?;
    Ok(m)
}

/// The checks every command that reads a zoo makes on its entries, before any file is read:
/// - every name, library and algorithm (the last two form the row a policy joins) is
///   non-empty, without leading or trailing whitespace or control characters: such names are
///   refused, not trimmed, so that one manifest never names a row two ways;
/// - names are unique, no file is listed twice (paths compared component by component), and no
///   family lists a seed twice: each entry is one more seed of its row.
pub fn manifest_entries(policies: &[ZooPolicy], dir: &Path) -> std::result::Result<(), String> {
    for (i, p) in policies.iter().enumerate() {
        for (what, text) in [("name", &p.name), ("library", &p.library), ("algorithm", &p.algorithm)] {
            if text.is_empty() {
                return Err(format!("policy #{i} ('{}'): empty {what}", p.file));
            }
            if text.trim() != text || text.chars().any(char::is_control) {
                return Err(format!(
                    "policy '{}': {what} {text:?} has leading or trailing whitespace or a control character",
                    p.name.escape_debug()
                ));
            }
        }
        let rel = Path::new(&p.file);
        if rel.is_absolute() || rel.components().any(|c| !matches!(c, std::path::Component::Normal(_))) {
            return Err(format!(
                "policy '{}': file '{}' is not a plain path inside {}",
                p.name,
                p.file,
                dir.display()
            ));
        }
    }
    let first_pair = |key: &dyn Fn(&ZooPolicy) -> String| {
        let mut seen: std::collections::BTreeMap<String, &ZooPolicy> = Default::default();
        policies.iter().find_map(|p| seen.insert(key(p), p).map(|q| (q, p)))
    };
    if let Some((a, _)) = first_pair(&|p| p.name.clone()) {
        return Err(format!("policy name '{}' appears twice", a.name));
    }
    let path = |p: &ZooPolicy| {
        Path::new(&p.file).components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
    };
    if let Some((a, b)) = first_pair(&|p| path(p)) {
        return Err(format!(
            "policies '{}' and '{}' both list {}: one file would count as two seeds",
            a.name,
            b.name,
            path(a)
        ));
    }
    if let Some((a, b)) = first_pair(&|p| format!("{} seed {}", p.family(), p.seed)) {
        return Err(format!(
            "policies '{}' and '{}' are both {} seed {}: a family lists seed {} twice",
            a.name,
            b.name,
            a.family(),
            a.seed,
            a.seed
        ));
    }
    Ok(())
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
    let corrupt = |detail: String| Error::Corrupt { path: dir.join("manifest.json"), detail };
    distinct_bytes(&m.policies, &files).map_err(corrupt)?;
    let loaded = m
        .policies
        .iter()
        .zip(&files)
        .map(|(p, bytes)| {
            let file = polebench_learn::policy::from_file_bytes(bytes, &dir.join(&p.file))?;
            declared_output(p, file.readout()).map_err(corrupt)?;
            Ok((p.name.clone(), file.with_label(p.name.clone())))
        })
        .collect::<Result<Vec<_>>>()?;
    one_output_per_family(&m.policies, &loaded).map_err(corrupt)?;
    Ok((m, loaded))
}

/// No two entries hold the same bytes (under two file names, one network would count as two
/// seeds).
fn distinct_bytes(policies: &[ZooPolicy], files: &[Vec<u8>]) -> std::result::Result<(), String> {
    let mut seen: std::collections::BTreeMap<String, &ZooPolicy> = Default::default();
    for (p, bytes) in policies.iter().zip(files) {
        let digest = sha256_hex(bytes);
        if let Some(q) = seen.insert(digest.clone(), p) {
            return Err(format!(
                "policies '{}' ({}) and '{}' ({}) hold the same bytes (sha256 {digest}): one network would count as two seeds",
                q.name, q.file, p.name, p.file
            ));
        }
    }
    Ok(())
}

/// The manifest's `output` of `p`, when given, agrees with the graph's readout: a discrete
/// output (`logits`, `q_values`: the same argmax) needs a two-column graph, a continuous one
/// (`action`, `tanh_mean`) exactly that readout.
fn declared_output(
    p: &ZooPolicy,
    readout: polebench_learn::policy::Readout,
) -> std::result::Result<(), String> {
    let Some(output) = &p.output else { return Ok(()) };
    let agrees = match output.as_str() {
        "logits" | "q_values" => readout.width() == 2,
        "action" | "tanh_mean" => readout.as_str() == output,
        other => {
            return Err(format!(
                "policy '{}': output '{other}', expected logits, q_values, action or tanh_mean",
                p.name
            ))
        }
    };
    if agrees {
        Ok(())
    } else {
        Err(format!(
            "policy '{}' ({}): the manifest says output {output}, the graph's is {}",
            p.name,
            p.file,
            readout.describe()
        ))
    }
}

/// Every seed of a family (one leaderboard row) reads its output the same way: a row does not
/// mix discrete and continuous policies.
fn one_output_per_family(
    policies: &[ZooPolicy],
    loaded: &[(String, PolicyFile)],
) -> std::result::Result<(), String> {
    let mut first: std::collections::BTreeMap<String, (&ZooPolicy, usize)> = Default::default();
    for (p, (_, file)) in policies.iter().zip(loaded) {
        let width = file.readout().width();
        let (q, w) = *first.entry(p.family()).or_insert((p, width));
        if w != width {
            return Err(format!(
                "family {}: '{}' has an output [batch, {w}] and '{}' an output [batch, {width}]; a row's seeds share one kind of action",
                p.family(),
                q.name,
                p.name
            ));
        }
    }
    Ok(())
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
