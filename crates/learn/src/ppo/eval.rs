//! Evaluation episodes of a policy: one loop for greedy and sampled actions. Every episode
//! advances in lockstep with the others so the actor runs batched over the live ones; an
//! episode leaves the batch when it terminates or is truncated.
//!
//! - [`greedy`]: the run's final evaluation, episode `i` reset from `Stream::Eval(i)` with the
//!   configuration's starts, plant and engine.
//! - [`sampled_from`]: the stochastic policy from given start states on the Rust plant, actions
//!   drawn from one generator in (step, live episode) order (the nominal check of robust
//!   training).

use super::agent::Policy;
use super::head::PolicyHead;
use crate::nn::{Mlp, Workspace};
use polebench_core::rng::{stream, Stream};
use polebench_core::Result;
use polebench_plants::cartpole::{Integrator, State};
use polebench_plants::{Dynamics, Env, Plant};
use rand_chacha::ChaCha8Rng;

/// How the action is chosen from the actor's output.
pub enum Actions<'r> {
    /// The head's greedy action (argmax, or the Gaussian's mean).
    Greedy,
    /// A draw from the head's distribution.
    Sampled(&'r mut ChaCha8Rng),
}

/// Run one episode in each of `envs` from its current state `states[i]` to its end and return
/// the returns. Environment `i` is stepped by `engines[i]` when `engines` is not empty.
pub fn returns<P: Plant>(
    actor: &Mlp<f32>,
    head: &dyn PolicyHead<f32>,
    envs: &mut [Env<P>],
    mut states: Vec<P::State>,
    engines: &mut [Box<dyn Dynamics<P::State> + '_>],
    mut actions: Actions,
) -> Result<Vec<f64>> {
    let n = envs.len();
    let d = actor.sizes()[0];
    let mut returns = vec![0.0; n];
    let mut live: Vec<usize> = (0..n).collect();
    let mut obs = vec![0.0f32; n * d];
    let mut ws = Workspace::new(actor, n.max(1));
    let n_out = head.n_outputs();
    let mut action = vec![0.0f32; head.action_dim()];
    while !live.is_empty() {
        for (r, &i) in live.iter().enumerate() {
            envs[i].plant.observe(&states[i], &mut obs[r * d..(r + 1) * d]);
        }
        let out = actor.forward(&obs, live.len(), &mut ws);
        let mut still = Vec::with_capacity(live.len());
        for (r, &i) in live.iter().enumerate() {
            let o = &out[r * n_out..(r + 1) * n_out];
            match &mut actions {
                Actions::Greedy => head.greedy(o, &mut action),
                Actions::Sampled(rng) => {
                    head.sample(o, rng, &mut action);
                }
            }
            let env = &mut envs[i];
            let input = env.plant.input(head.to_control(&action));
            let st = match engines.get_mut(i) {
                Some(e) => env.step_input_with(&mut **e, input)?,
                None => env.step_input(input)?,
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

/// Returns of `episodes` greedy episodes, episode `i` in the environment `env` makes from
/// `Stream::Eval(i)`, stepped by `engines[i]` when there are engines.
pub fn greedy<P: Plant>(
    policy: &Policy,
    env: &dyn Fn(ChaCha8Rng) -> Env<P>,
    engines: &mut [Box<dyn Dynamics<P::State> + '_>],
    episodes: usize,
    seed: u64,
) -> Result<Vec<f64>> {
    let mut envs: Vec<Env<P>> = (0..episodes).map(|i| env(stream(seed, Stream::Eval(i as u32)))).collect();
    let states = envs.iter_mut().map(|e| e.reset()).collect();
    returns(&policy.actor, &*policy.head, &mut envs, states, engines, Actions::Greedy)
}

/// Returns of the stochastic policy (`actor`, `head`) from `starts` on the Rust plant with
/// `integrator`, no disturbance, actions drawn from `rng`.
pub fn sampled_from(
    actor: &Mlp<f32>,
    head: &dyn PolicyHead<f32>,
    integrator: Integrator,
    max_steps: u32,
    starts: &[State],
    rng: &mut ChaCha8Rng,
) -> Result<Vec<f64>> {
    let mut envs: Vec<polebench_plants::cartpole::Env> = starts
        .iter()
        .map(|&s| {
            // The reset stream is never drawn from: every episode starts with reset_to.
            let mut e = Env::new(stream(0, Stream::NominalCheck(0))).with_integrator(integrator);
            e.max_steps = max_steps;
            e.reset_to(s);
            e
        })
        .collect();
    returns(actor, head, &mut envs, starts.to_vec(), &mut [], Actions::Sampled(rng))
}
