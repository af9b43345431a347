//! The cart-pole's episodes: CartPole-v1's reset distribution, reward, strict termination test
//! and 500-step cap ([`crate::env::Env`] over [`CartPole`]), with its two-action `step`, a force
//! in newtons, and the simulators that can step it in place of the Rust plant.

use super::{CartPole, Integrator, State};
use crate::env::Dynamics;
use crate::Action;
use polebench_core::Result;
use rand_chacha::ChaCha8Rng;

/// CartPole-v1's time limit.
pub const MAX_EPISODE_STEPS: u32 = 500;

/// Where cart-pole episodes start.
pub type InitDist = crate::env::InitDist<State>;

/// What one cart-pole step returns.
pub type Step = crate::env::Step<State>;

/// A cart-pole episode runner with its own RNG.
pub type Env = crate::env::Env<CartPole>;

impl Default for InitDist {
    /// CartPole-v1: every component from U(−0.05, 0.05).
    fn default() -> Self {
        InitDist::Uniform { low: [-0.05; 4], high: [0.05; 4] }
    }
}

impl InitDist {
    /// Positions from U(−0.05, 0.05), both velocities from U(−w, w).
    pub fn widened_velocities(w: f64) -> Self {
        InitDist::Uniform { low: [-0.05, -w, -0.05, -w], high: [0.05, w, 0.05, w] }
    }
}

impl Env {
    /// CartPole-v1 with explicit Euler, drawing its resets from `rng`.
    pub fn new(rng: ChaCha8Rng) -> Self {
        Env::of(CartPole::default(), rng)
    }

    /// CartPole-v1 seeded with `seed` (reset stream 0 of that seed).
    pub fn seeded(seed: u64) -> Self {
        Env::new(polebench_core::rng::stream(seed, polebench_core::rng::Stream::EnvReset(0)))
    }

    /// Builder: use another integrator.
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.plant.integrator = integrator;
        self
    }

    /// Apply discrete action 0 (push −x) or 1 (push +x).
    #[inline]
    pub fn step(&mut self, action: u8) -> Result<Step> {
        self.step_action(Action::Discrete(action))
    }

    /// Apply an arbitrary horizontal force in newtons (the continuous-action path).
    #[inline]
    pub fn step_force(&mut self, force: f64) -> Result<Step> {
        self.step_input(force)
    }

    /// Apply `force` with `engine` (e.g. MuJoCo) in place of the built-in integrator, with the
    /// same termination, reward and clock. An engine error leaves the episode finished.
    pub fn step_force_with(&mut self, engine: &mut dyn Dynamics<State>, force: f64) -> Result<Step> {
        self.step_input_with(engine, force)
    }
}
