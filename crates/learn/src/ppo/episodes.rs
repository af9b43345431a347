//! The seam between PPO and the distribution it trains on: where each training episode starts
//! and what disturbs it on the way. The rollout asks an [`Episodes`] for every reset and after
//! every step; the loop tells it when an episode has ended and when an update is done, so a
//! schedule (a curriculum) or a measurement (a check on the nominal task) can follow the policy.
//!
//! `ppo` itself implements only CartPole-v1's distribution, [`CartPoleV1`]: every episode starts
//! from a draw of the configuration's `init`, and nothing disturbs it. The robust variants
//! (widened starts, curricula, pushes, later perturbed plants) implement the trait outside
//! `ppo`, in `crate::ppo::robust`.
//!
//! Their settings are data in the configuration ([`super::settings`]).

use super::agent::Policy;
use polebench_core::Result;
use polebench_plants::cartpole::CartPole;
use polebench_plants::{Env, Plant};

/// Where training episodes on plant `P` start and what happens to them. Every method has the
/// plant's own behaviour as its default, so an implementation overrides only what it changes.
pub trait Episodes<P: Plant = CartPole> {
    /// Start environment `k`'s next episode and return its first state (by default a draw
    /// from the environment's own `init` with its own reset stream).
    fn reset(&mut self, k: usize, env: &mut Env<P>) -> P::State {
        let _ = k;
        env.reset()
    }

    /// Environment `k` has just stepped to `state` without ending its episode: disturb it, or
    /// not. Returns the state the policy observes next.
    fn after_step(&mut self, k: usize, env: &mut Env<P>, state: P::State) -> Result<P::State> {
        let _ = (k, env);
        Ok(state)
    }

    /// Environment `k`'s episode ended with return `ret` (its reset comes next).
    fn finished(&mut self, k: usize, ret: f64) {
        let _ = (k, ret);
    }

    /// An update is done: the policy as it now stands, for schedules and checks.
    fn after_update(&mut self, progress: &Progress) -> Result<()> {
        let _ = progress;
        Ok(())
    }
}

/// What [`Episodes::after_update`] sees.
pub struct Progress<'a> {
    /// 1 for the first update.
    pub update: usize,
    /// Environment steps so far, all environments together.
    pub global_step: u64,
    pub policy: &'a Policy,
}

/// The plant's own episodes (CartPole-v1's for the cart-pole): starts from the environment's
/// `init`, no disturbance.
#[derive(Clone, Copy, Debug, Default)]
pub struct CartPoleV1;

impl<P: Plant> Episodes<P> for CartPoleV1 {}
