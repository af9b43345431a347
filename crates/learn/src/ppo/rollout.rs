//! Collecting experience: `num_envs` environments stepped in lockstep for `num_steps` steps,
//! the actor and critic evaluated on all of them at once. A truncated (but not terminated) step
//! gets γ·V(s_final) folded into its reward before the environment is reset, so GAE can treat
//! every episode end as a boundary without teaching the critic that the clock is a cliff.
//! Where episodes start and what disturbs them is asked of an [`Episodes`] (the seam in
//! [`super::episodes`]).

use super::agent::Policy;
use super::config::Config;
use super::episodes::Episodes;
use super::metrics::EpisodeLog;
use crate::nn::Workspace;
use polebench_core::rng::{stream, Stream};
use polebench_core::Result;
use polebench_plants::cartpole::CartPole;
use polebench_plants::{Dynamics, Env, Plant};
use rand_chacha::ChaCha8Rng;

/// One rollout's transitions, indexed `[t · num_envs + k]`.
#[derive(Clone, Debug)]
pub struct Buffer {
    pub num_envs: usize,
    pub num_steps: usize,
    pub obs_dim: usize,
    pub act_dim: usize,
    pub obs: Vec<f32>,
    pub act: Vec<f32>,
    pub logp: Vec<f32>,
    pub val: Vec<f32>,
    /// Rewards, with the truncation bootstrap already added.
    pub rew: Vec<f32>,
    /// The episode ended at this step (terminated or truncated): GAE does not look past it.
    pub done: Vec<bool>,
    /// V of each environment's observation after the last step.
    pub last_val: Vec<f32>,
}

impl Buffer {
    pub fn new(num_envs: usize, num_steps: usize, obs_dim: usize, act_dim: usize) -> Self {
        let n = num_envs * num_steps;
        Buffer {
            num_envs,
            num_steps,
            obs_dim,
            act_dim,
            obs: vec![0.0; n * obs_dim],
            act: vec![0.0; n * act_dim],
            logp: vec![0.0; n],
            val: vec![0.0; n],
            rew: vec![0.0; n],
            done: vec![false; n],
            last_val: vec![0.0; num_envs],
        }
    }
    pub fn len(&self) -> usize {
        self.num_envs * self.num_steps
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The environments and everything that persists between rollouts.
pub struct Collector<P: Plant = CartPole> {
    envs: Vec<Env<P>>,
    obs_dim: usize,
    obs: Vec<f32>,
    ep_return: Vec<f64>,
    actor_ws: Workspace<f32>,
    critic_ws: Workspace<f32>,
    rng: ChaCha8Rng,
    action: Vec<f32>,
    gamma: f64,
    bootstrap: bool,
    /// Environment steps taken so far, all environments together.
    pub global_step: u64,
}

impl<P: Plant> Collector<P> {
    /// `config.num_envs` environments made by `env` (environment `k` drawing its resets from
    /// `Stream::EnvReset(k)`), each started by `episodes`; actions from `Stream::Actions`.
    pub fn new(
        config: &Config,
        seed: u64,
        policy: &Policy,
        episodes: &mut dyn Episodes<P>,
        env: &dyn Fn(ChaCha8Rng) -> Env<P>,
    ) -> Self {
        let n = config.num_envs;
        let mut envs: Vec<Env<P>> = (0..n).map(|k| env(stream(seed, Stream::EnvReset(k as u32)))).collect();
        let obs_dim = policy.obs_dim();
        let mut obs = vec![0.0; n * obs_dim];
        for (k, e) in envs.iter_mut().enumerate() {
            let s = episodes.reset(k, e);
            e.plant.observe(&s, &mut obs[k * obs_dim..(k + 1) * obs_dim]);
        }
        Collector {
            envs,
            obs_dim,
            obs,
            ep_return: vec![0.0; n],
            actor_ws: Workspace::new(&policy.actor, n),
            critic_ws: Workspace::new(&policy.critic, n),
            rng: stream(seed, Stream::Actions),
            action: vec![0.0; policy.head.action_dim()],
            gamma: config.gamma,
            bootstrap: config.bootstraps_truncation(),
            global_step: 0,
        }
    }

    /// Fill `buf` with one rollout of `policy`, logging finished episodes into `log`.
    /// Environment `k` is stepped by `engines[k]` when `engines` is not empty (one per
    /// environment) and by its own integrator otherwise; `episodes` starts and disturbs them.
    pub fn collect(
        &mut self,
        policy: &Policy,
        buf: &mut Buffer,
        log: &mut EpisodeLog,
        engines: &mut [Box<dyn Dynamics<P::State> + '_>],
        episodes: &mut dyn Episodes<P>,
    ) -> Result<()> {
        let (actor, critic, head) = (&policy.actor, &policy.critic, &*policy.head);
        let n = self.envs.len();
        let d = self.obs_dim;
        let n_out = head.n_outputs();
        let ad = head.action_dim();
        for t in 0..buf.num_steps {
            let base = t * n;
            buf.obs[base * d..(base + n) * d].copy_from_slice(&self.obs);
            let values = critic.forward(&self.obs, n, &mut self.critic_ws);
            buf.val[base..base + n].copy_from_slice(values);
            let outs = actor.forward(&self.obs, n, &mut self.actor_ws);
            let step_after = self.global_step + n as u64;
            for k in 0..n {
                let i = base + k;
                let logp = head.sample(&outs[k * n_out..(k + 1) * n_out], &mut self.rng, &mut self.action);
                buf.logp[i] = logp;
                buf.act[i * ad..(i + 1) * ad].copy_from_slice(&self.action);
                let env = &mut self.envs[k];
                let input = env.plant.input(head.to_control(&self.action));
                let st = match engines.get_mut(k) {
                    Some(e) => env.step_input_with(&mut **e, input)?,
                    None => env.step_input(input)?,
                };
                let mut r = st.reward;
                self.ep_return[k] += st.reward;
                let o = &mut self.obs[k * d..(k + 1) * d];
                if st.episode_over() {
                    if st.truncated && !st.terminated && self.bootstrap {
                        let mut fin = [0.0f32; super::agent::MAX_OBS_DIM];
                        env.plant.observe(&st.obs, &mut fin[..d]);
                        let mut v = [0.0f32];
                        critic.forward_one(&fin[..d], &mut v);
                        r += self.gamma * v[0] as f64;
                    }
                    log.finish(self.ep_return[k], step_after);
                    episodes.finished(k, self.ep_return[k]);
                    self.ep_return[k] = 0.0;
                    let s = episodes.reset(k, env);
                    env.plant.observe(&s, o);
                } else {
                    let s = episodes.after_step(k, env, st.obs)?;
                    env.plant.observe(&s, o);
                }
                buf.rew[i] = r as f32;
                buf.done[i] = st.episode_over();
            }
            self.global_step = step_after;
        }
        let last = critic.forward(&self.obs, n, &mut self.critic_ws);
        buf.last_val.copy_from_slice(last);
        Ok(())
    }
}
