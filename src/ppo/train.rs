//! One training run, start to finish, as pure computation: build the networks from
//! `Stream::Init`, alternate rollouts and updates for `budget / batch` updates (annealing the
//! learning rate linearly to zero), track steps-to-threshold, then evaluate the greedy policy.
//! Single-threaded, so the result depends on the seed alone.

use super::config::Config;
use super::engine::EngineSet;
use super::gae;
use super::head::{self, PolicyHead};
use super::metrics::{EpisodeLog, UpdateMetrics};
use super::rollout::{to_obs, Buffer, Collector, OBS_DIM};
use super::update::{Learner, UpdateSettings};
use crate::control::{Action, Controller};
use crate::nn::init::orthogonal_mlp;
use crate::nn::{linear_anneal, Mlp, Workspace};
use crate::plant::{Env, State};
use crate::rng::{stream, Stream};
use crate::Result;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// A trained (or loaded) policy: actor, critic and head. Acts greedily as a [`Controller`].
pub struct Policy {
    pub actor: Mlp<f32>,
    pub critic: Mlp<f32>,
    pub head: Box<dyn PolicyHead<f32>>,
    pub config: Config,
    pub seed: u64,
}

impl Clone for Policy {
    fn clone(&self) -> Self {
        let mut head = head::from_config(&self.config.head);
        head.params_mut().copy_from_slice(self.head.params());
        Policy {
            actor: self.actor.clone(),
            critic: self.critic.clone(),
            head,
            config: self.config.clone(),
            seed: self.seed,
        }
    }
}

impl std::fmt::Debug for Policy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Policy {{ seed: {}, actor: {:?}, head: {} }}",
            self.seed,
            self.actor.sizes(),
            self.head.spec()
        )
    }
}

impl Policy {
    /// Freshly initialised networks for `config` under `seed` (orthogonal, from `Stream::Init`):
    /// actor first (gain √2, head 0.01), then critic (gain √2, head 1.0).
    pub fn init(config: &Config, seed: u64) -> Self {
        let head = head::from_config(&config.head);
        let mut rng = stream(seed, Stream::Init);
        let mut sizes = vec![OBS_DIM];
        sizes.extend(&config.hidden);
        let mut actor_sizes = sizes.clone();
        actor_sizes.push(head.n_outputs());
        sizes.push(1);
        let g = std::f64::consts::SQRT_2;
        let actor = orthogonal_mlp(&actor_sizes, g, 0.01, &mut rng);
        let critic = orthogonal_mlp(&sizes, g, 1.0, &mut rng);
        Policy { actor, critic, head, config: config.clone(), seed }
    }

    /// The greedy action for a state, stored-action form.
    pub fn greedy(&self, s: &State, action: &mut [f32]) {
        let mut obs = [0.0f32; OBS_DIM];
        to_obs(s, &mut obs);
        let mut out = [0.0f32; 64];
        self.actor.forward_one(&obs, &mut out);
        self.head.greedy(&out[..self.head.n_outputs()], action);
    }

    /// The critic's value of a state.
    pub fn value(&self, s: &State) -> f32 {
        let mut obs = [0.0f32; OBS_DIM];
        to_obs(s, &mut obs);
        let mut v = [0.0f32];
        self.critic.forward_one(&obs, &mut v);
        v[0]
    }
}

impl Controller for Policy {
    fn name(&self) -> String {
        format!("PPO seed {}", self.seed)
    }
    fn act(&self, s: &State) -> Action {
        let mut a = [0.0f32; 8];
        let ad = self.head.action_dim();
        self.greedy(s, &mut a[..ad]);
        self.head.to_control(&a[..ad])
    }
}

/// Where the wall time went.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Rollouts: network forward passes, sampling and environment steps.
    pub act_s: f64,
    pub gae_s: f64,
    pub update_s: f64,
    pub eval_s: f64,
}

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
    /// What the robust-training extras did (absent from a default run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<super::robust::Trace>,
    /// The trained networks (in the checkpoint, not the JSON).
    #[serde(skip)]
    pub policy: Option<Policy>,
}

impl RunResult {
    /// The JSON with every wall-clock-dependent field zeroed: what determinism compares.
    pub fn deterministic_json(&self) -> String {
        let mut r = self.clone();
        r.wall_s = 0.0;
        r.timing = Timing::default();
        r.loadavg = None;
        for m in &mut r.metrics {
            m.steps_per_s = 0.0;
        }
        if let Some(t) = &mut r.robust {
            t.nominal_check_s = 0.0;
        }
        serde_json::to_string(&r).expect("serialisable")
    }
}

/// Train one policy under `config` with `seed`.
pub fn train(config: &Config, seed: u64) -> Result<RunResult> {
    config.validate()?;
    let loadavg = crate::bench::load_average();
    let start = Instant::now();
    let mut timing = Timing::default();
    let mut policy = Policy::init(config, seed);
    let (epochs, minibatches) = config.schedule();
    let batch = config.batch_size();
    let ad = policy.head.action_dim();
    let gaussian = matches!(config.head, super::config::HeadConfig::Gaussian { .. });
    let mut saturated = 0u64;
    let engine_set = EngineSet::new(config.engine)?;
    let mut engines = engine_set.make(config.num_envs)?;
    let mut buf = Buffer::new(config.num_envs, config.num_steps, ad);
    let robust_on = config.curriculum.is_some() || config.push.is_some() || config.nominal_check.is_some();
    let mut trace = robust_on.then(super::robust::Trace::default);
    let extras = (config.curriculum.is_some() || config.push.is_some()).then(|| {
        super::robust::Extras::new(config.num_envs, seed, config.push.clone(), config.curriculum.clone())
    });
    // the curriculum's first width replaces the configured starts from the very first reset
    let init = extras.as_ref().and_then(|x| x.init()).unwrap_or_else(|| config.init.clone());
    let nominal_starts = config.nominal_check.as_ref().map(|c| super::robust::nominal_starts(c, seed));
    let mut collector = Collector::new(
        config.num_envs,
        &init,
        config.integrator,
        config.max_episode_steps,
        seed,
        &policy.actor,
        &policy.critic,
        ad,
    );
    if let Some(x) = extras {
        collector = collector.with_extras(x);
    }
    let mut learner = Learner::new(
        &policy.actor,
        &policy.critic,
        &*policy.head,
        batch,
        batch / minibatches,
        config.adam_eps,
    );
    let mut shuffle = stream(seed, Stream::Minibatch);
    let mut log = EpisodeLog::new(config.window, config.threshold);
    let (mut adv, mut ret) = (vec![0.0f32; batch], vec![0.0f32; batch]);
    let mut metrics = Vec::with_capacity(config.num_updates());
    let lambda = config.lambda();
    for u in 0..config.num_updates() {
        let lr = if config.anneal_lr { linear_anneal(config.lr, u, config.num_updates()) } else { config.lr };
        let t0 = Instant::now();
        collector.collect_with(
            &policy.actor,
            &policy.critic,
            &*policy.head,
            config.gamma,
            config.truncation_bootstrap,
            &mut buf,
            &mut log,
            &mut engines,
        )?;
        if gaussian {
            saturated += buf.act.iter().filter(|a| a.abs() > 1.0).count() as u64;
        }
        let t1 = Instant::now();
        gae::compute(&buf, config.gamma, lambda, &mut adv, &mut ret);
        let t2 = Instant::now();
        timing.act_s += (t1 - t0).as_secs_f64();
        timing.gae_s += (t2 - t1).as_secs_f64();
        if config.stop_at_threshold && log.steps_to_threshold.is_some() {
            break;
        }
        let set = UpdateSettings {
            epochs,
            minibatches,
            clip: (!config.no_clip).then_some(config.clip_eps),
            adv_norm: !config.no_adv_norm,
            ent_coef: config.ent_coef,
            vf_coef: config.vf_coef,
            max_grad_norm: config.max_grad_norm,
            lr,
        };
        let st = learner.update(
            &mut policy.actor,
            &mut policy.critic,
            &mut *policy.head,
            &buf,
            &adv,
            &ret,
            &set,
            &mut shuffle,
        );
        timing.update_s += t2.elapsed().as_secs_f64();
        metrics.push(UpdateMetrics {
            update: u + 1,
            global_step: collector.global_step,
            learning_rate: lr,
            policy_loss: st.policy_loss,
            value_loss: st.value_loss,
            entropy: st.entropy,
            approx_kl: st.approx_kl,
            clip_frac: st.clip_frac,
            explained_variance: explained_variance(&buf.val, &ret),
            grad_norm: st.grad_norm,
            episodes: log.episodes,
            mean_return: log.mean(),
            steps_per_s: collector.global_step as f64 / start.elapsed().as_secs_f64(),
        });
        if let Some(t) = &mut trace {
            let step = collector.global_step;
            if let Some(x) = &mut collector.extras {
                t.pushes = x.pushes;
                if let Some(w) = x.width() {
                    t.width.push(w);
                }
                if let Some(w) = x.maybe_raise() {
                    t.raises.push((u + 1, step, w));
                    collector.set_init(&crate::plant::InitDist::widened_velocities(w));
                }
            }
            if let (Some(nc), Some(starts)) = (&config.nominal_check, &nominal_starts) {
                if t.nominal_steps_to_threshold.is_none() {
                    let t0 = Instant::now();
                    let mut rng = stream(seed, Stream::NominalCheck(1 + u as u32));
                    let r = super::robust::stochastic_returns(
                        &policy.actor,
                        &*policy.head,
                        config.integrator,
                        config.max_episode_steps,
                        starts,
                        &mut rng,
                    )?;
                    let mean = r.iter().sum::<f64>() / r.len() as f64;
                    t.nominal_check_env_steps += r.iter().sum::<f64>() as u64;
                    t.nominal_check_means.push(mean);
                    if mean >= nc.threshold {
                        t.nominal_steps_to_threshold = Some(step);
                    }
                    t.nominal_check_s += t0.elapsed().as_secs_f64();
                }
            }
        }
    }
    let t_eval = Instant::now();
    let returns = greedy_eval(&policy, config.eval_episodes, seed)?;
    timing.eval_s = t_eval.elapsed().as_secs_f64();
    let mean = if returns.is_empty() { f64::NAN } else { returns.iter().sum::<f64>() / returns.len() as f64 };
    Ok(RunResult {
        seed,
        steps_to_threshold: log.steps_to_threshold,
        solved: log.steps_to_threshold.is_some(),
        greedy_eval_mean: mean,
        greedy_eval_min: returns.iter().cloned().fold(f64::INFINITY, f64::min),
        greedy_eval_returns: returns,
        env_steps: collector.global_step,
        episodes: log.episodes,
        updates: metrics.len(),
        wall_s: start.elapsed().as_secs_f64(),
        timing,
        loadavg,
        crate_version: env!("CARGO_PKG_VERSION").to_string(),
        config: config.clone(),
        clip_never_engaged: super::metrics::clip_never_engaged(&metrics),
        final_sigma: gaussian.then(|| {
            let p = policy.head.params();
            p.iter().map(|&l| (l as f64).exp()).sum::<f64>() / p.len() as f64
        }),
        saturation: gaussian.then(|| saturated as f64 / (collector.global_step * ad as u64).max(1) as f64),
        metrics,
        robust: trace,
        policy: Some(policy),
    })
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

/// Returns of `episodes` greedy episodes, episode `i` starting from `Stream::Eval(i)`, on the
/// configuration's plant (and engine). All episodes advance in lockstep so the actor runs batched.
pub fn greedy_eval(policy: &Policy, episodes: usize, seed: u64) -> Result<Vec<f64>> {
    let cfg = &policy.config;
    let engine_set = EngineSet::new(cfg.engine)?;
    let mut engines = engine_set.make(episodes)?;
    let mut envs: Vec<Env> = (0..episodes)
        .map(|i| {
            let mut e = Env::new(stream(seed, Stream::Eval(i as u32)))
                .with_integrator(cfg.integrator)
                .with_init(cfg.init.clone());
            e.max_steps = cfg.max_episode_steps;
            e
        })
        .collect();
    let mut returns = vec![0.0; episodes];
    let mut live: Vec<usize> = (0..episodes).collect();
    let mut obs = vec![0.0f32; episodes * OBS_DIM];
    let mut states: Vec<State> = envs.iter_mut().map(|e| e.reset()).collect();
    let mut ws = Workspace::new(&policy.actor, episodes.max(1));
    let n_out = policy.head.n_outputs();
    let ad = policy.head.action_dim();
    let mut action = vec![0.0f32; ad];
    while !live.is_empty() {
        for (r, &i) in live.iter().enumerate() {
            to_obs(&states[i], &mut obs[r * OBS_DIM..]);
        }
        let out = policy.actor.forward(&obs, live.len(), &mut ws);
        let mut still = Vec::with_capacity(live.len());
        for (r, &i) in live.iter().enumerate() {
            policy.head.greedy(&out[r * n_out..(r + 1) * n_out], &mut action);
            let env = &mut envs[i];
            let force = policy.head.to_control(&action).force(&env.params);
            let st = match engines.get_mut(i) {
                Some(e) => env.step_force_with(&mut **e, force)?,
                None => env.step_force(force)?,
            };
            returns[i] += st.reward;
            states[i] = st.obs;
            if !st.episode_over() {
                still.push(i);
            }
        }
        live = still;
    }
    Ok(returns)
}
