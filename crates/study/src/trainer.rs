//! What the study needs from a training algorithm, and what it records about each run. The
//! study is generic over [`Trainer`], so the plan, the runner, sharding and the statistics are
//! written and tested without PPO; PPO plugs in as one `impl Trainer` (see the marked block at
//! the end of this file).

use super::plan::{ConfigSpec, Family};
use polebench_core::Result;
use serde::{Deserialize, Serialize};

/// What one training run reports back.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainOutcome {
    /// Environment steps when the threshold was first met, or None within the budget.
    pub steps_to_threshold: Option<u64>,
    pub solved: bool,
    /// Mean return of the greedy policy over the evaluation episodes.
    pub greedy_eval_mean: f64,
    /// Environment steps actually taken.
    pub env_steps: u64,
    pub wall_s: f64,
    /// Family-specific columns (final σ, saturation fraction, …): numeric keys of an object are
    /// summarised per configuration.
    pub extra: serde_json::Value,
    /// Files to keep beside the run file, as (extension, bytes): the checkpoint and the
    /// per-update metrics. The runner writes them before the run file, so a run file's presence
    /// means its artifacts are complete.
    #[serde(skip)]
    pub artifacts: Vec<(String, Vec<u8>)>,
}

/// A training algorithm the study can run. `run` must be a pure function of (family, spec,
/// seed) apart from `wall_s`: that is what makes results independent of `--jobs` and shards.
pub trait Trainer: Sync {
    /// Written into every run file; a study never mixes run files of two trainers.
    fn name(&self) -> &str;
    /// The environment-step budget of one run (a censored run counts as budget + 1).
    fn budget(&self) -> u64;
    /// Train once.
    fn run(&self, family: Family, spec: &ConfigSpec, seed: u64) -> Result<TrainOutcome>;
}

/// Version of the run-file layout. Format 2 adds `artifacts` and `checksum` and writes a
/// non-finite number as a string; format 1 files (no checksum) are still read.
pub const RUN_FORMAT: u32 = 2;

/// The run-file format before checksums.
pub const RUN_FORMAT_UNCHECKED: u32 = 1;

/// The per-run file `runs/study/<family>/<config>/seed<k>.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub format: u32,
    pub trainer: String,
    pub family: Family,
    pub config: String,
    pub seed: u64,
    pub budget: u64,
    pub steps_to_threshold: Option<u64>,
    pub solved: bool,
    #[serde(with = "polebench_core::io::float")]
    pub greedy_eval_mean: f64,
    pub env_steps: u64,
    #[serde(with = "polebench_core::io::float")]
    pub wall_s: f64,
    /// /proc/loadavg (1, 5, 15 min) when this run started.
    #[serde(with = "polebench_core::io::float")]
    pub loadavg: Option<[f64; 3]>,
    /// The full configuration the run was trained with.
    pub spec: ConfigSpec,
    pub extra: serde_json::Value,
    /// FNV-1a 64 (hex) of each file beside the run file, by extension (`safetensors`, `csv`),
    /// so a damaged or swapped checkpoint is found on resume (format 2).
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub artifacts: std::collections::BTreeMap<String, String>,
    /// FNV-1a 64 (hex) of this record as compact JSON without `checksum` (format 2): a digit
    /// changed in the file is found before it reaches a summary.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checksum: Option<String>,
}

impl RunRecord {
    /// This record's checksum, computed (whatever `checksum` holds now).
    pub fn computed_checksum(&self) -> String {
        let bare = RunRecord { checksum: None, ..self.clone() };
        polebench_core::io::fnv1a_hex(&serde_json::to_vec(&bare).expect("a run record serialises"))
    }

    /// The record with its checksum set (what the runner writes).
    pub fn sealed(mut self) -> Self {
        self.checksum = Some(self.computed_checksum());
        self
    }

    /// Parse a run file's bytes and, for format 2, verify its checksum; `Err` says what is wrong.
    pub fn parse(bytes: &[u8]) -> std::result::Result<RunRecord, String> {
        let r: RunRecord =
            serde_json::from_slice(bytes).map_err(|e| format!("not a valid run file ({e})"))?;
        if r.format == RUN_FORMAT {
            match &r.checksum {
                None => return Err("has no checksum (format 2 run files carry one)".into()),
                Some(c) if *c != r.computed_checksum() => {
                    return Err(format!(
                        "does not match its checksum {c}: the file was changed after it was written"
                    ))
                }
                Some(_) => {}
            }
        }
        Ok(r)
    }

    /// Whether the files beside the run file `json_path` are the ones its checksums name.
    pub fn check_artifacts(&self, json_path: &std::path::Path) -> std::result::Result<(), String> {
        for (ext, want) in &self.artifacts {
            let path = json_path.with_extension(ext);
            let name = path.file_name().unwrap_or_default().to_string_lossy().into_owned();
            let bytes = std::fs::read(&path).map_err(|e| format!("its {name} cannot be read ({e})"))?;
            if polebench_core::io::fnv1a_hex(&bytes) != *want {
                return Err(format!(
                    "its {name} does not match the checksum the run file holds (damaged or replaced)"
                ));
            }
        }
        Ok(())
    }

    /// Whether this record is internally consistent and is the run `(family, spec, seed)`;
    /// `Err` says what is wrong.
    pub fn check(&self, family: Family, spec: &ConfigSpec, seed: u64) -> std::result::Result<(), String> {
        if self.format != RUN_FORMAT && self.format != RUN_FORMAT_UNCHECKED {
            return Err(format!(
                "run-file format {} (this build reads {RUN_FORMAT_UNCHECKED} and {RUN_FORMAT})",
                self.format
            ));
        }
        if self.family != family || self.config != spec.name || self.seed != seed {
            return Err(format!(
                "holds {}/{}/seed {} where {}/{}/seed {seed} was expected",
                self.family.as_str(),
                self.config,
                self.seed,
                family.as_str(),
                spec.name
            ));
        }
        if &self.spec != spec {
            return Err("was trained with a different configuration than the plan's".into());
        }
        if self.solved != self.steps_to_threshold.is_some() {
            return Err("`solved` disagrees with `steps_to_threshold`".into());
        }
        if self.steps_to_threshold.is_some_and(|s| s > self.budget) {
            return Err("steps_to_threshold exceeds the budget".into());
        }
        Ok(())
    }
}

/// A deterministic stand-in that trains nothing: it draws plausible-looking steps-to-threshold
/// from the seed so that the plan, runner, sharding and summaries can be exercised end to end in
/// milliseconds. Its name is written into every run file and every summary; its numbers mean
/// nothing about PPO.
pub struct SyntheticTrainer {
    pub budget: u64,
}

/// The name a synthetic run carries everywhere.
pub const SYNTHETIC_NAME: &str = "SYNTHETIC-NOT-PPO";

/// The synthetic stand-in's default budget (the write-up's 150 k steps).
pub const SYNTHETIC_BUDGET: u64 = 150_000;

impl Trainer for SyntheticTrainer {
    fn name(&self) -> &str {
        SYNTHETIC_NAME
    }

    fn budget(&self) -> u64 {
        self.budget
    }

    fn run(&self, family: Family, spec: &ConfigSpec, seed: u64) -> Result<TrainOutcome> {
        use rand::Rng;
        // Slower with a smaller step size and fewer epochs, each ablation a fixed factor: only
        // so that the tables have something to show.
        let mut factor = (2e-3 / spec.lr).powf(0.3) * (10.0 / f64::from(spec.epochs)).powf(0.4);
        let a = spec.switches.ablations;
        for (on, f) in [
            (a.no_adv_norm, 1.04),
            (a.no_gae, 1.11),
            (a.no_clip, 2.3),
            (a.no_multi_epoch, 1.8),
            (a.no_bootstrap, 1.2),
        ] {
            if on {
                factor *= f;
            }
        }
        let mut rng =
            polebench_core::rng::stream(seed, polebench_core::rng::Stream::Checks(9000 + family as u32));
        let noise: f64 = (0..12).map(|_| rng.random::<f64>()).sum::<f64>() - 6.0; // ≈ N(0, 1)
        let steps = (62_000.0 * factor * (0.05 * noise * factor).exp()).round() as u64;
        // Like PPO, it trains in whole 1024-step updates, so an unsolved run stops short of the
        // budget (149 504 of 150 000): the censoring the statistics must use.
        let ran = if self.budget >= 1024 { self.budget / 1024 * 1024 } else { self.budget };
        let reached = (steps <= ran).then_some(steps);
        Ok(TrainOutcome {
            steps_to_threshold: reached,
            solved: reached.is_some(),
            greedy_eval_mean: if reached.is_some() { 500.0 } else { 200.0 + 10.0 * noise },
            env_steps: reached.unwrap_or(ran),
            wall_s: 0.0,
            extra: synthetic_extra(family, factor, steps, reached.unwrap_or(ran)),
            artifacts: Vec::new(),
        })
    }
}

/// The synthetic run's extra columns: the continuous family's σ, and a nominal check that
/// passes at 30 % of the window's steps (in whole 1024-step updates), censored where the run
/// stopped, as PPO's is.
fn synthetic_extra(family: Family, factor: f64, steps: u64, stopped: u64) -> serde_json::Value {
    let nominal = (steps as f64 * 0.3 / 1024.0).ceil() as u64 * 1024;
    let record = NominalCheckRecord {
        steps_to_threshold: (nominal <= stopped).then_some(nominal),
        env_steps: 20 * 200 * (nominal / 1024),
        wall_s: 0.0,
    };
    let mut extra = serde_json::json!({ NOMINAL_CHECK_KEY: record });
    if family == Family::Continuous {
        extra["final_sigma"] = (0.13 / factor).into();
    }
    extra
}

/// The real trainer: [`polebench_learn::ppo::train`] with the plan's configuration applied on top of a
/// base configuration. The continuous family starts from [`polebench_learn::ppo::Config::continuous_from`]
/// the base (Gaussian head, semi-implicit plant, no entropy bonus) and the base's engine. A
/// configuration with a robust-training variant is refused here (it needs robust training's
/// episodes): [`crate::robust_trainer::StudyTrainer`] wraps this trainer for those.
pub struct PpoTrainer {
    pub base: polebench_learn::ppo::Config,
}

impl PpoTrainer {
    /// The study's PPO on `engine` (MuJoCo for the continuous family only, and only in a build
    /// with it), with an optional budget override.
    pub fn new(family: Family, engine: polebench_learn::ppo::Engine, budget: Option<u64>) -> Result<Self> {
        check_engine(family, engine)?;
        let mut base = polebench_learn::ppo::Config::default();
        if engine == polebench_learn::ppo::Engine::Mujoco {
            base.engine = engine;
            base.integrator = polebench_plants::cartpole::Integrator::SemiImplicit;
        }
        if let Some(b) = budget {
            base.budget = b;
            base.validate()?;
        }
        Ok(PpoTrainer { base })
    }

    /// The PPO configuration one plan entry of `family` stands for.
    pub fn config_for_family(&self, family: Family, spec: &ConfigSpec) -> polebench_learn::ppo::Config {
        match family {
            Family::Discrete => self.config_for(spec),
            Family::Continuous => {
                let mut c = polebench_learn::ppo::Config::continuous_from(&self.config_for(spec));
                if let polebench_learn::ppo::HeadConfig::Gaussian { init_log_std, tanh_squash, .. } =
                    &mut c.head
                {
                    *init_log_std = spec.init_log_std.unwrap_or(-1.0);
                    *tanh_squash = spec.switches.tanh_squash;
                }
                c
            }
        }
    }

    /// The PPO configuration one plan entry stands for (discrete family).
    pub fn config_for(&self, spec: &ConfigSpec) -> polebench_learn::ppo::Config {
        let mut c = self.base.clone();
        c.lr = spec.lr;
        c.epochs = spec.epochs as usize;
        c.minibatches = spec.minibatches as usize;
        c.ablations = spec.switches.ablations;
        if let Some(v) = &spec.robust {
            v.apply(&mut c);
        }
        c
    }

    /// What the study records of a finished run: the checkpoint and metrics as artifacts, the
    /// family's extra columns, and `extra.robust` when the run has a robust-training trace.
    pub fn outcome(
        r: &polebench_learn::ppo::RunResult,
        robust: Option<serde_json::Value>,
    ) -> Result<TrainOutcome> {
        let policy = r
            .policy
            .as_ref()
            .ok_or_else(|| polebench_core::Error::Numerical("training returned no policy".into()))?;
        let artifacts = vec![
            (
                polebench_core::rundir::RunFile::Checkpoint.ext().to_string(),
                polebench_learn::ppo::checkpoint_bytes(policy)?,
            ),
            (
                polebench_core::rundir::RunFile::Metrics.ext().to_string(),
                polebench_learn::ppo::metrics::to_csv(&r.metrics).into_bytes(),
            ),
        ];
        let mut extra = serde_json::json!({
            "greedy_eval_min": r.greedy_eval_min,
            "clip_never_engaged": r.clip_never_engaged,
        });
        if let (Some(s), Some(f)) = (r.final_sigma, r.saturation) {
            extra["final_sigma"] = s.into();
            extra["saturation"] = f.into();
        }
        if let Some(t) = robust {
            // what the robust study reads back; absent from every other run file
            extra["robust"] = t;
        }
        Ok(TrainOutcome {
            steps_to_threshold: r.steps_to_threshold,
            solved: r.solved,
            greedy_eval_mean: r.greedy_eval_mean,
            env_steps: r.env_steps,
            wall_s: r.wall_s,
            extra,
            artifacts,
        })
    }
}

/// Refuse an engine the family cannot train on or this build cannot step: MuJoCo is for the
/// continuous family and needs the `mujoco` feature.
pub fn check_engine(family: Family, engine: polebench_learn::ppo::Engine) -> Result<()> {
    if engine == polebench_learn::ppo::Engine::Mujoco {
        if family != Family::Continuous {
            return Err(polebench_core::Error::invalid("--engine", "mujoco is for --family continuous"));
        }
        if !polebench_learn::ppo::engine::MUJOCO_AVAILABLE {
            return Err(polebench_learn::ppo::engine::unavailable());
        }
    }
    Ok(())
}

impl Trainer for PpoTrainer {
    fn name(&self) -> &str {
        // A study directory never mixes trainers, so it never mixes engines either.
        match self.base.engine {
            polebench_learn::ppo::Engine::Rust => "ppo",
            polebench_learn::ppo::Engine::Mujoco => "ppo-mujoco",
        }
    }
    fn budget(&self) -> u64 {
        self.base.budget
    }
    fn run(&self, family: Family, spec: &ConfigSpec, seed: u64) -> Result<TrainOutcome> {
        let (r, check) = train_with_nominal_check(&self.config_for_family(family, spec), seed)?;
        let mut out = PpoTrainer::outcome(&r, None)?;
        out.extra[NOMINAL_CHECK_KEY] = serde_json::to_value(check).expect("serialisable");
        Ok(out)
    }
}

/// The key of a run file's `extra` that holds its [`NominalCheckRecord`].
pub const NOMINAL_CHECK_KEY: &str = "nominal_check";

/// The second endpoint of a study run: the first update after which robust training's nominal
/// check ([`polebench_learn::ppo::settings::NominalCheck`], default settings: 20 episodes of the current
/// stochastic policy from fixed CartPole-v1 starts, mean return ≥ 475) passed, and what the
/// check cost. The check is made after every update until it first passes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NominalCheckRecord {
    /// Global step of the first update whose check passed (None: never, within the run).
    pub steps_to_threshold: Option<u64>,
    /// Environment steps the checks took (not counted in the training budget).
    pub env_steps: u64,
    /// Wall time of the checks.
    #[serde(with = "polebench_core::io::float")]
    pub wall_s: f64,
}

impl NominalCheckRecord {
    /// The record a run file holds, if it has one (run files written before the check have none).
    pub fn of(r: &RunRecord) -> Option<NominalCheckRecord> {
        serde_json::from_value(r.extra.get(NOMINAL_CHECK_KEY)?.clone()).ok()
    }
}

/// Train `config` exactly as [`polebench_learn::ppo::train`] does, measuring the nominal check after every
/// update. The check is switched on in the episodes only, never in the configuration the policy
/// (and so its checkpoint) carries, and it draws from its own streams: the trained weights and
/// the checkpoint's bytes are those of the run without it.
pub fn train_with_nominal_check(
    config: &polebench_learn::ppo::Config,
    seed: u64,
) -> Result<(polebench_learn::ppo::RunResult, NominalCheckRecord)> {
    use polebench_learn::ppo::robust::{NominalCheck, RobustEpisodes};
    if !config.episodes.is_cartpole_v1() {
        return Err(polebench_core::Error::invalid(
            "config",
            "the seed study's runs have no robust-training sections",
        ));
    }
    let mut checked = config.clone();
    checked.episodes.nominal_check = Some(NominalCheck::default());
    let mut episodes = RobustEpisodes::new(&checked, seed);
    let mut clock = polebench_learn::ppo::clock::Stopwatch::start();
    let run = polebench_learn::ppo::train_with(config, seed, &mut episodes, &mut clock)?;
    let t = episodes.into_trace().unwrap_or_default();
    let record = NominalCheckRecord {
        steps_to_threshold: t.nominal_steps_to_threshold,
        env_steps: t.nominal_check_env_steps,
        wall_s: t.nominal_check_s,
    };
    Ok((run, record))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The invariant the second endpoint rests on: a run with the nominal check gives the same
    /// checkpoint bytes and the same training metrics as one without, while the check did run.
    #[test]
    fn the_nominal_check_leaves_the_trained_weights_unchanged() {
        let config =
            polebench_learn::ppo::Config { budget: 3 * 1024, eval_episodes: 2, ..Default::default() };
        let plain = polebench_learn::ppo::train(&config, 5).unwrap();
        let (checked, record) = train_with_nominal_check(&config, 5).unwrap();
        let bytes = |r: &polebench_learn::ppo::RunResult| {
            polebench_learn::ppo::checkpoint_bytes(r.policy.as_ref().unwrap()).unwrap()
        };
        assert!(bytes(&plain) == bytes(&checked), "checkpoint bytes differ with the check on");
        let json = |r: &polebench_learn::ppo::RunResult| {
            serde_json::to_string(&r.without_wall_clock().metrics).unwrap()
        };
        assert_eq!(json(&plain), json(&checked));
        // three updates, 20 episodes after each (none can pass 475 this early)
        assert!(record.steps_to_threshold.is_none() && record.env_steps >= 3 * 20 * 8, "{record:?}");
        let out = PpoTrainer::outcome(&checked, None).unwrap();
        assert!(out.extra.get(NOMINAL_CHECK_KEY).is_none(), "outcome alone adds no check");
    }
}
