//! The episodic environment around the plant: CartPole-v1's reset distribution, reward, strict
//! termination test and 500-step cap, with `terminated` and `truncated` kept apart. Each `Env`
//! owns its random generator, so nothing else in the process can shift its resets.

use super::{step, Integrator, Params, State};
use polebench_core::{Error, Result};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// CartPole-v1's time limit.
pub const MAX_EPISODE_STEPS: u32 = 500;

/// Where episodes start.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitDist {
    /// Each component drawn independently from `U(low[i], high[i])`.
    Uniform { low: State, high: State },
    /// Always exactly this state (the basin measurements start from the origin).
    Fixed(State),
}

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

    /// Draw one initial state.
    pub fn sample(&self, rng: &mut ChaCha8Rng) -> State {
        match self {
            InitDist::Fixed(s) => *s,
            InitDist::Uniform { low, high } => {
                let mut s = [0.0; 4];
                for i in 0..4 {
                    let u: f64 = rng.random();
                    s[i] = low[i] + (high[i] - low[i]) * u;
                }
                s
            }
        }
    }
}

/// What one step returns. There is deliberately no merged `done`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The state after the step.
    pub obs: State,
    /// 1.0 on every step, the terminal one included.
    pub reward: f64,
    /// The pole fell or the cart left the track (`|x| > 2.4` or `|θ| > 12°`).
    pub terminated: bool,
    /// The clock ran out: this was the episode's `max_steps`-th step.
    pub truncated: bool,
}

impl Step {
    /// Whether the episode is over for either reason (for loop control, never for value targets).
    #[inline]
    pub fn episode_over(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// A cart-pole episode runner with its own RNG.
#[derive(Clone, Debug)]
pub struct Env {
    pub params: Params,
    pub integrator: Integrator,
    pub max_steps: u32,
    pub init: InitDist,
    rng: ChaCha8Rng,
    state: State,
    steps: u32,
    finished: bool,
}

impl Env {
    /// CartPole-v1 with explicit Euler, drawing its resets from `rng`.
    pub fn new(rng: ChaCha8Rng) -> Self {
        Env {
            params: Params::default(),
            integrator: Integrator::Explicit,
            max_steps: MAX_EPISODE_STEPS,
            init: InitDist::default(),
            rng,
            state: [0.0; 4],
            steps: 0,
            // Not reset yet: stepping before the first reset is as wrong as stepping after the end.
            finished: true,
        }
    }

    /// CartPole-v1 seeded with `seed` (reset stream 0 of that seed).
    pub fn seeded(seed: u64) -> Self {
        Env::new(polebench_core::rng::stream(seed, polebench_core::rng::Stream::EnvReset(0)))
    }

    /// Builder: use another integrator.
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }

    /// Builder: use another initial-state distribution.
    pub fn with_init(mut self, init: InitDist) -> Self {
        self.init = init;
        self
    }

    /// Start a new episode from the initial-state distribution.
    pub fn reset(&mut self) -> State {
        let s = self.init.sample(&mut self.rng);
        self.reset_to(s)
    }

    /// Start a new episode from exactly `s`.
    pub fn reset_to(&mut self, s: State) -> State {
        self.state = s;
        self.steps = 0;
        self.finished = false;
        s
    }

    /// The current state.
    #[inline]
    pub fn state(&self) -> State {
        self.state
    }

    /// Steps taken in the current episode.
    #[inline]
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Add `delta` to the current state — an impulsive disturbance (a push) between steps. Not a
    /// step: the clock and the termination test are untouched (the next step applies the test).
    pub fn push(&mut self, delta: State) -> Result<State> {
        if self.finished {
            return Err(Error::EpisodeFinished);
        }
        for (s, d) in self.state.iter_mut().zip(delta) {
            *s += d;
        }
        Ok(self.state)
    }

    /// Apply discrete action 0 (push −x) or 1 (push +x).
    #[inline]
    pub fn step(&mut self, action: u8) -> Result<Step> {
        if action > 1 {
            return Err(Error::invalid("action", format!("{action} (expected 0 or 1)")));
        }
        self.step_force(self.params.action_force(action))
    }

    /// Apply an arbitrary horizontal force in newtons (the continuous-action path).
    #[inline]
    pub fn step_force(&mut self, force: f64) -> Result<Step> {
        if self.finished {
            return Err(Error::EpisodeFinished);
        }
        self.state = step(&self.params, self.integrator, &self.state, force);
        self.steps += 1;
        let terminated = self.params.is_terminal(&self.state);
        let truncated = self.steps >= self.max_steps;
        self.finished = terminated || truncated;
        Ok(Step { obs: self.state, reward: 1.0, terminated, truncated })
    }

    /// Apply `force` with `engine` (e.g. MuJoCo) in place of the built-in integrator, with the
    /// same termination, reward and clock. An engine error leaves the episode finished.
    pub fn step_force_with(&mut self, engine: &mut dyn super::engine::Dynamics, force: f64) -> Result<Step> {
        if self.finished {
            return Err(Error::EpisodeFinished);
        }
        self.state = match engine.step(&self.state, force) {
            Ok(s) => s,
            Err(e) => {
                self.finished = true;
                return Err(e);
            }
        };
        self.steps += 1;
        let terminated = self.params.is_terminal(&self.state);
        let truncated = self.steps >= self.max_steps;
        self.finished = terminated || truncated;
        Ok(Step { obs: self.state, reward: 1.0, terminated, truncated })
    }
}
