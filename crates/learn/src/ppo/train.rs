//! One training run, start to finish, as pure computation, in the shape of CleanRL's
//! `ppo.py`: build the networks from `Stream::Init`, then for `budget / batch` updates a rollout,
//! the advantages, the update and one row of metrics, then the greedy evaluation. What the
//! episodes are comes in through [`super::episodes`]; what the wall time is, through
//! [`super::clock`]. The loop reads neither the clock nor the machine's load itself.

use super::agent::{Policy, MAX_OBS_DIM, OBS_DIM};
use super::clock::{Clock, Phase, Stopwatch, Timing};
use super::config::{Config, Engine, HeadConfig};
use super::engine::EngineSet;
use super::episodes::{CartPoleV1, Episodes, Progress};
use super::metrics::{EpisodeLog, UpdateMetrics};
use super::rollout::{Buffer, Collector};
use super::update::{Learner, UpdateSettings, UpdateStats};
use super::{eval, gae};
use crate::nn::linear_anneal;
use polebench_core::rng::{stream, Stream};
use polebench_core::{Error, Result};
use polebench_plants::cartpole::InitDist;
use polebench_plants::{ActionSpace, Dynamics, Env, Plant, PlantId};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Everything a run produced.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunResult {
    pub seed: u64,
    /// Global env step at which the last-100 mean return first reached the threshold.
    pub steps_to_threshold: Option<u64>,
    pub solved: bool,
    pub greedy_eval_mean: f64,
    pub greedy_eval_min: f64,
    pub greedy_eval_returns: Vec<f64>,
    pub env_steps: u64,
    pub episodes: u64,
    pub updates: usize,
    pub wall_s: f64,
    pub timing: Timing,
    /// The load average when the run started, as the front end read it (training never does).
    pub loadavg: Option<[f64; 3]>,
    pub crate_version: String,
    pub config: Config,
    /// True when every update's clip fraction printed as 0.000 (PPO degenerated to A2C).
    pub clip_never_engaged: bool,
    /// Gaussian head only: σ = exp(log σ) after training (mean over action dimensions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_sigma: Option<f64>,
    /// Gaussian head only: share of the sampled training actions (pre-squash draws u) outside
    /// [−1, 1], i.e. clipped at the actuator by the clipped head.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub saturation: Option<f64>,
    pub metrics: Vec<UpdateMetrics>,
    /// The trained networks (in the checkpoint, not the JSON).
    #[serde(skip)]
    pub policy: Option<Policy>,
}

impl RunResult {
    /// A copy with every wall-clock-dependent field zeroed.
    pub fn without_wall_clock(&self) -> RunResult {
        let mut r = self.clone();
        r.wall_s = 0.0;
        r.timing = Timing::default();
        r.loadavg = None;
        for m in &mut r.metrics {
            m.steps_per_s = 0.0;
        }
        r
    }

    /// The JSON with every wall-clock-dependent field zeroed: what determinism compares.
    pub fn deterministic_json(&self) -> String {
        serde_json::to_string(&self.without_wall_clock()).expect("serialisable")
    }
}

/// Train one policy under `config` with `seed` on CartPole-v1's own episodes, timed by the wall
/// clock. A configuration with robust-training sections is refused: those run through
/// `crate::ppo::robust::train`, which brings their implementation of the seam.
pub fn train(config: &Config, seed: u64) -> Result<RunResult> {
    if !config.episodes.is_cartpole_v1() {
        return Err(Error::invalid(
            "config",
            "sets curriculum, push or nominal_check: robust training runs through polebench::ppo::robust::train",
        ));
    }
    train_with(config, seed, &mut CartPoleV1, &mut Stopwatch::start())
}

/// Train one policy on the cart-pole the configuration describes (its integrator, starts and
/// engine): rollout → advantages → update → metrics, `num_updates` times (learning rate annealed
/// linearly to zero), then the greedy evaluation. Episodes start and are disturbed as `episodes`
/// says; `clock` is told where each phase ends. Single-threaded, so the result depends on the
/// seed (and what `episodes` does with it) alone.
pub fn train_with(
    config: &Config,
    seed: u64,
    episodes: &mut dyn Episodes,
    clock: &mut dyn Clock,
) -> Result<RunResult> {
    config.validate()?;
    if config.plant != PlantId::CartPole {
        return Err(Error::invalid(
            "config",
            format!("names the plant {}: train it through polebench::ppo::train_plant", config.plant),
        ));
    }
    let engine_set = EngineSet::new(config.engine)?;
    let setup = Setup {
        obs_dim: OBS_DIM,
        env: &|rng| config.env(rng),
        engines: engine_set.make(config.num_envs)?,
        eval_engines: engine_set.make(config.eval_episodes)?,
    };
    run_training(config, seed, setup, episodes, clock)
}

/// Train one policy on any `plant` with its own episodes (its reset distribution, the
/// configuration's episode cap), stepped by the plant itself. The configuration's head must fit
/// the plant's action space; its cart-pole-only settings (starts, integrator, engine) must be left
/// at their defaults, and are refused otherwise rather than ignored.
pub fn train_on<P: Plant>(plant: &P, config: &Config, seed: u64) -> Result<RunResult> {
    config.validate()?;
    let fits = match (&config.head, plant.action_space()) {
        (HeadConfig::Categorical { n }, ActionSpace::Discrete(k)) => *n == k as usize,
        (HeadConfig::Gaussian { .. }, ActionSpace::Box { .. }) => true,
        _ => false,
    };
    let scale = super::plant_io::force_scale(config.plant);
    let fits = fits
        && match plant.action_space() {
            ActionSpace::Box { low, high } => low == -scale && high == scale,
            ActionSpace::Discrete(_) => true,
        };
    if !fits {
        return Err(Error::invalid(
            "config",
            format!(
                "head {} does not fit {}'s actions {:?}",
                super::head::of(config).spec(),
                plant.describe(),
                plant.action_space()
            ),
        ));
    }
    if config.engine != Engine::Rust
        || config.init != InitDist::default()
        || config.integrator != Config::default().integrator
        || !config.episodes.is_cartpole_v1()
    {
        return Err(Error::invalid(
            "config",
            format!(
                "sets the cart-pole's starts, integrator, engine or robust sections, which {} does not have",
                plant.describe()
            ),
        ));
    }
    let obs_dim = plant.observation_dim();
    if obs_dim == 0 || obs_dim > MAX_OBS_DIM {
        return Err(Error::invalid(
            "plant",
            format!("observation width {obs_dim} (expected 1..={MAX_OBS_DIM})"),
        ));
    }
    let env = |rng| {
        let mut e = Env::of(plant.clone(), rng);
        e.max_steps = config.max_episode_steps;
        e
    };
    let setup = Setup { obs_dim, env: &env, engines: Vec::new(), eval_engines: Vec::new() };
    run_training(config, seed, setup, &mut CartPoleV1, &mut Stopwatch::start())
}

/// What a run needs of its plant: the observation's width, how to make an environment (drawing
/// its resets from the given generator), and the engines that step the training and evaluation
/// environments in place of the plant (none: the plant steps itself).
struct Setup<'e, P: Plant> {
    obs_dim: usize,
    env: &'e dyn Fn(ChaCha8Rng) -> Env<P>,
    engines: Vec<Box<dyn Dynamics<P::State> + 'e>>,
    eval_engines: Vec<Box<dyn Dynamics<P::State> + 'e>>,
}

/// The loop both entry points share.
fn run_training<P: Plant>(
    config: &Config,
    seed: u64,
    setup: Setup<'_, P>,
    episodes: &mut dyn Episodes<P>,
    clock: &mut dyn Clock,
) -> Result<RunResult> {
    let Setup { obs_dim, env, engines, mut eval_engines } = setup;
    let mut run = Training::new(config, seed, obs_dim, env, engines, episodes);
    for u in 0..config.num_updates() {
        let lr = if config.anneal_lr { linear_anneal(config.lr, u, config.num_updates()) } else { config.lr };
        run.rollout(episodes)?;
        clock.lap(Phase::Rollout);
        run.advantages();
        clock.lap(Phase::Advantages);
        if config.stop_at_threshold && run.log.steps_to_threshold.is_some() {
            break;
        }
        let stats = run.update(lr);
        clock.lap(Phase::Update);
        run.record(u + 1, lr, &stats, clock.elapsed_s());
        let global_step = run.collector.global_step;
        episodes.after_update(&Progress { update: u + 1, global_step, policy: &run.policy })?;
        clock.lap(Phase::Episodes);
    }
    let returns = eval::greedy(&run.policy, env, &mut eval_engines, config.eval_episodes, seed)?;
    clock.lap(Phase::Eval);
    Ok(run.finish(returns, clock))
}

/// The state of a run between its phases.
struct Training<'e, P: Plant> {
    config: &'e Config,
    policy: Policy,
    engines: Vec<Box<dyn Dynamics<P::State> + 'e>>,
    collector: Collector<P>,
    learner: Learner,
    buf: Buffer,
    adv: Vec<f32>,
    ret: Vec<f32>,
    shuffle: ChaCha8Rng,
    log: EpisodeLog,
    metrics: Vec<UpdateMetrics>,
    /// Gaussian head: sampled action components outside [−1, 1] so far.
    saturated: u64,
}

impl<'e, P: Plant> Training<'e, P> {
    fn new(
        config: &'e Config,
        seed: u64,
        obs_dim: usize,
        env: &dyn Fn(ChaCha8Rng) -> Env<P>,
        engines: Vec<Box<dyn Dynamics<P::State> + 'e>>,
        episodes: &mut dyn Episodes<P>,
    ) -> Self {
        let policy = Policy::init_for(config, seed, obs_dim);
        let (_, minibatches) = config.schedule();
        let batch = config.batch_size();
        let collector = Collector::new(config, seed, &policy, episodes, env);
        let learner = Learner::new(
            &policy.actor,
            &policy.critic,
            &*policy.head,
            batch,
            batch / minibatches,
            config.adam_eps,
        );
        Training {
            config,
            buf: Buffer::new(config.num_envs, config.num_steps, obs_dim, policy.head.action_dim()),
            policy,
            engines,
            collector,
            learner,
            adv: vec![0.0; batch],
            ret: vec![0.0; batch],
            shuffle: stream(seed, Stream::Minibatch),
            log: EpisodeLog::new(config.window, config.threshold),
            metrics: Vec::with_capacity(config.num_updates()),
            saturated: 0,
        }
    }

    fn gaussian(&self) -> bool {
        matches!(self.config.head, HeadConfig::Gaussian { .. })
    }

    fn rollout(&mut self, episodes: &mut dyn Episodes<P>) -> Result<()> {
        self.collector.collect(&self.policy, &mut self.buf, &mut self.log, &mut self.engines, episodes)?;
        if self.gaussian() {
            self.saturated += self.buf.act.iter().filter(|a| a.abs() > 1.0).count() as u64;
        }
        Ok(())
    }

    fn advantages(&mut self) {
        gae::compute(&self.buf, self.config.gamma, self.config.lambda(), &mut self.adv, &mut self.ret);
    }

    fn update(&mut self, lr: f64) -> UpdateStats {
        let p = &mut self.policy;
        self.learner.update(
            &mut p.actor,
            &mut p.critic,
            &mut *p.head,
            &self.buf,
            &self.adv,
            &self.ret,
            &UpdateSettings::new(self.config, lr),
            &mut self.shuffle,
        )
    }

    fn record(&mut self, update: usize, lr: f64, st: &UpdateStats, elapsed_s: f64) {
        let global_step = self.collector.global_step;
        self.metrics.push(UpdateMetrics {
            update,
            global_step,
            learning_rate: lr,
            policy_loss: st.policy_loss,
            value_loss: st.value_loss,
            entropy: st.entropy,
            approx_kl: st.approx_kl,
            clip_frac: st.clip_frac,
            explained_variance: explained_variance(&self.buf.val, &self.ret),
            grad_norm: st.grad_norm,
            episodes: self.log.episodes,
            mean_return: self.log.mean(),
            steps_per_s: global_step as f64 / elapsed_s,
        });
    }

    fn finish(self, returns: Vec<f64>, clock: &dyn Clock) -> RunResult {
        let gaussian = self.gaussian();
        let steps = self.collector.global_step;
        let ad = self.policy.head.action_dim() as u64;
        let mean =
            if returns.is_empty() { f64::NAN } else { returns.iter().sum::<f64>() / returns.len() as f64 };
        RunResult {
            seed: self.policy.seed,
            steps_to_threshold: self.log.steps_to_threshold,
            solved: self.log.steps_to_threshold.is_some(),
            greedy_eval_mean: mean,
            greedy_eval_min: returns.iter().cloned().fold(f64::INFINITY, f64::min),
            greedy_eval_returns: returns,
            env_steps: steps,
            episodes: self.log.episodes,
            updates: self.metrics.len(),
            wall_s: clock.elapsed_s(),
            timing: clock.timing(),
            loadavg: None,
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            config: self.config.clone(),
            clip_never_engaged: super::metrics::clip_never_engaged(&self.metrics),
            final_sigma: gaussian.then(|| {
                let p = self.policy.head.params();
                p.iter().map(|&l| (l as f64).exp()).sum::<f64>() / p.len() as f64
            }),
            saturation: gaussian.then(|| self.saturated as f64 / (steps * ad).max(1) as f64),
            metrics: self.metrics,
            policy: Some(self.policy),
        }
    }
}

/// `1 − Var(ret − val) / Var(ret)` (NaN when the returns are constant).
pub fn explained_variance(val: &[f32], ret: &[f32]) -> f64 {
    let n = ret.len() as f64;
    let mean = |it: &mut dyn Iterator<Item = f64>| it.sum::<f64>() / n;
    let mr = mean(&mut ret.iter().map(|&r| r as f64));
    let vr = mean(&mut ret.iter().map(|&r| (r as f64 - mr).powi(2)));
    let md = mean(&mut ret.iter().zip(val).map(|(&r, &v)| (r - v) as f64));
    let vd = mean(&mut ret.iter().zip(val).map(|(&r, &v)| ((r - v) as f64 - md).powi(2)));
    if vr == 0.0 {
        f64::NAN
    } else {
        1.0 - vd / vr
    }
}
