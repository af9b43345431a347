//! Collecting experience: `num_envs` environments stepped in lockstep for `num_steps` steps,
//! the actor and critic evaluated on all of them at once. A truncated (but not terminated) step
//! gets γ·V(s_final) folded into its reward before the environment is reset, so GAE can treat
//! every episode end as a boundary without teaching the critic that the clock is a cliff.

use super::head::PolicyHead;
use super::metrics::EpisodeLog;
use crate::nn::{Mlp, Workspace};
use crate::plant::engine::Dynamics;
use crate::plant::{Env, Integrator};
use crate::rng::{stream, Stream};
use crate::Result;
use rand_chacha::ChaCha8Rng;

/// Observation width: the full state `[x, ẋ, θ, θ̇]`, cast to f32.
pub const OBS_DIM: usize = 4;

/// One rollout's transitions, indexed `[t · num_envs + k]`.
#[derive(Clone, Debug)]
pub struct Buffer {
    pub num_envs: usize,
    pub num_steps: usize,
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
    pub fn new(num_envs: usize, num_steps: usize, act_dim: usize) -> Self {
        let n = num_envs * num_steps;
        Buffer {
            num_envs,
            num_steps,
            act_dim,
            obs: vec![0.0; n * OBS_DIM],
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
pub struct Collector {
    envs: Vec<Env>,
    obs: Vec<f32>,
    ep_return: Vec<f64>,
    actor_ws: Workspace<f32>,
    critic_ws: Workspace<f32>,
    rng: ChaCha8Rng,
    action: Vec<f32>,
    /// Environment steps taken so far, all environments together.
    pub global_step: u64,
    /// Robust-training pushes and curriculum bookkeeping (None for a default run).
    pub extras: Option<super::robust::Extras>,
}

/// Cast a state to the network's input.
#[inline]
pub fn to_obs(s: &crate::plant::State, out: &mut [f32]) {
    for i in 0..OBS_DIM {
        out[i] = s[i] as f32;
    }
}

impl Collector {
    /// Environments `k = 0..n` reset from `Stream::EnvReset(k)`; actions from `Stream::Actions`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        num_envs: usize,
        init: &crate::plant::InitDist,
        integrator: Integrator,
        max_steps: u32,
        seed: u64,
        actor: &Mlp<f32>,
        critic: &Mlp<f32>,
        act_dim: usize,
    ) -> Self {
        let mut envs: Vec<Env> = (0..num_envs)
            .map(|k| {
                let mut e = Env::new(stream(seed, Stream::EnvReset(k as u32)))
                    .with_integrator(integrator)
                    .with_init(init.clone());
                e.max_steps = max_steps;
                e
            })
            .collect();
        let mut obs = vec![0.0; num_envs * OBS_DIM];
        for (k, e) in envs.iter_mut().enumerate() {
            let s = e.reset();
            to_obs(&s, &mut obs[k * OBS_DIM..]);
        }
        Collector {
            envs,
            obs,
            ep_return: vec![0.0; num_envs],
            actor_ws: Workspace::new(actor, num_envs),
            critic_ws: Workspace::new(critic, num_envs),
            rng: stream(seed, Stream::Actions),
            action: vec![0.0; act_dim],
            global_step: 0,
            extras: None,
        }
    }

    /// Builder: attach robust-training extras (pushes, curriculum) to every environment.
    pub fn with_extras(mut self, extras: super::robust::Extras) -> Self {
        self.extras = Some(extras);
        self
    }

    /// Draw every later reset from `init` (the curriculum widening the starts).
    pub fn set_init(&mut self, init: &crate::plant::InitDist) {
        for e in &mut self.envs {
            e.init = init.clone();
        }
    }

    /// Fill `buf` with one rollout, logging finished episodes into `log`.
    #[allow(clippy::too_many_arguments)]
    pub fn collect(
        &mut self,
        actor: &Mlp<f32>,
        critic: &Mlp<f32>,
        head: &dyn PolicyHead<f32>,
        gamma: f64,
        bootstrap: bool,
        buf: &mut Buffer,
        log: &mut EpisodeLog,
    ) -> Result<()> {
        self.collect_with(actor, critic, head, gamma, bootstrap, buf, log, &mut [])
    }

    /// [`Collector::collect`], environment `k` stepped by `engines[k]` when `engines` is not
    /// empty (one per environment) and by its own integrator otherwise.
    #[allow(clippy::too_many_arguments)]
    pub fn collect_with(
        &mut self,
        actor: &Mlp<f32>,
        critic: &Mlp<f32>,
        head: &dyn PolicyHead<f32>,
        gamma: f64,
        bootstrap: bool,
        buf: &mut Buffer,
        log: &mut EpisodeLog,
        engines: &mut [Box<dyn Dynamics + '_>],
    ) -> Result<()> {
        let n = self.envs.len();
        let n_out = head.n_outputs();
        let ad = head.action_dim();
        for t in 0..buf.num_steps {
            let base = t * n;
            buf.obs[base * OBS_DIM..(base + n) * OBS_DIM].copy_from_slice(&self.obs);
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
                let force = head.to_control(&self.action).force(&env.params);
                let st = match engines.get_mut(k) {
                    Some(e) => env.step_force_with(&mut **e, force)?,
                    None => env.step_force(force)?,
                };
                let mut r = st.reward;
                self.ep_return[k] += st.reward;
                let o = &mut self.obs[k * OBS_DIM..(k + 1) * OBS_DIM];
                if st.episode_over() {
                    if st.truncated && !st.terminated && bootstrap {
                        let mut fin = [0.0f32; OBS_DIM];
                        to_obs(&st.obs, &mut fin);
                        let mut v = [0.0f32];
                        critic.forward_one(&fin, &mut v);
                        r += gamma * v[0] as f64;
                    }
                    log.finish(self.ep_return[k], step_after);
                    if let Some(x) = &mut self.extras {
                        x.finished(k, self.ep_return[k]);
                    }
                    self.ep_return[k] = 0.0;
                    let s = env.reset();
                    to_obs(&s, o);
                } else {
                    let pushed = match &mut self.extras {
                        Some(x) => x.maybe_push(k, env)?,
                        None => None,
                    };
                    to_obs(&pushed.unwrap_or(st.obs), o);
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
