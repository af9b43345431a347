//! The episodic environment around any [`Plant`]: the plant's reset distribution (or another),
//! its reward, its termination test after each step and its step limit, with `terminated` and
//! `truncated` kept apart. Each `Env` owns its random generator, so nothing else in the process
//! can shift its resets. The cart-pole's constructors and its two-action `step` are
//! [`crate::cartpole`]'s.

pub use crate::plant::InitDist;
use crate::plant::{ActionSpace, Plant, StateVector};
use crate::Action;
use polebench_core::{Error, Result};
use rand_chacha::ChaCha8Rng;

/// One control step of some simulator of a plant with state `S` (the Rust plant, or MuJoCo's).
pub trait Dynamics<S> {
    /// The state after applying `input` for one control period from `s`.
    fn step(&mut self, s: &S, input: f64) -> Result<S>;
    /// The control period, s.
    fn tau(&self) -> f64;
    /// A short name for reports ("rust semi-implicit", "mujoco 2.2.2", …).
    fn name(&self) -> String;
}

/// What one step returns. There is deliberately no merged `done`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step<S> {
    /// The state after the step.
    pub obs: S,
    pub reward: f64,
    /// The plant's termination test holds after the step.
    pub terminated: bool,
    /// The clock ran out: this was the episode's `max_steps`-th step.
    pub truncated: bool,
}

impl<S> Step<S> {
    /// Whether the episode is over for either reason (for loop control, never for value targets).
    #[inline]
    pub fn episode_over(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// An episode runner over plant `P`, with its own RNG.
#[derive(Clone, Debug)]
pub struct Env<P: Plant> {
    pub plant: P,
    pub max_steps: u32,
    pub init: InitDist<P::State>,
    rng: ChaCha8Rng,
    state: P::State,
    steps: u32,
    finished: bool,
}

impl<P: Plant> Env<P> {
    /// Episodes of `plant` from its own reset distribution and step limit, drawing resets from
    /// `rng`.
    pub fn of(plant: P, rng: ChaCha8Rng) -> Self {
        Env {
            max_steps: plant.max_steps(),
            init: plant.reset_distribution(),
            plant,
            rng,
            state: P::State::zero(),
            steps: 0,
            // Not reset yet: stepping before the first reset is as wrong as stepping after the end.
            finished: true,
        }
    }

    /// Builder: use another initial-state distribution.
    pub fn with_init(mut self, init: InitDist<P::State>) -> Self {
        self.init = init;
        self
    }

    /// Start a new episode from the initial-state distribution.
    pub fn reset(&mut self) -> P::State {
        let s = self.init.sample(&mut self.rng);
        self.reset_to(s)
    }

    /// Start a new episode from exactly `s`.
    pub fn reset_to(&mut self, s: P::State) -> P::State {
        self.state = s;
        self.steps = 0;
        self.finished = false;
        s
    }

    /// The current state.
    #[inline]
    pub fn state(&self) -> P::State {
        self.state
    }

    /// Steps taken in the current episode.
    #[inline]
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Add `delta` to the current state — an impulsive disturbance (a push) between steps. Not a
    /// step: the clock and the termination test are untouched (the next step applies the test).
    pub fn push(&mut self, delta: P::State) -> Result<P::State> {
        if self.finished {
            return Err(Error::EpisodeFinished);
        }
        for (s, d) in self.state.as_mut().iter_mut().zip(delta.as_ref()) {
            *s += d;
        }
        Ok(self.state)
    }

    /// Apply action `a`, refused (with the allowed values) when the plant's action space has no
    /// such action.
    #[inline]
    pub fn step_action(&mut self, a: Action) -> Result<Step<P::State>> {
        match (self.plant.action_space(), a) {
            (ActionSpace::Discrete(n), Action::Discrete(k)) if k < n => {}
            (ActionSpace::Discrete(2), Action::Discrete(k)) => {
                return Err(Error::invalid("action", format!("{k} (expected 0 or 1)")))
            }
            (ActionSpace::Discrete(n), Action::Discrete(k)) => {
                return Err(Error::invalid("action", format!("{k} (expected 0 to {})", n - 1)))
            }
            (ActionSpace::Box { .. }, Action::Force(f)) if f.is_finite() => {}
            (space, a) => return Err(Error::invalid("action", format!("{a} (the plant takes {space})"))),
        }
        self.step_input(self.plant.input(a))
    }

    /// Apply the plant input `input` (a force, a torque) for one step.
    #[inline]
    pub fn step_input(&mut self, input: f64) -> Result<Step<P::State>> {
        if self.finished {
            return Err(Error::EpisodeFinished);
        }
        let prev = self.state;
        self.state = self.plant.step(&prev, input);
        Ok(self.finish_step(&prev, input))
    }

    /// Apply `input` with `engine` (e.g. MuJoCo) in place of the plant's own step, with the same
    /// termination, reward and clock. An engine error leaves the episode finished.
    pub fn step_input_with(
        &mut self,
        engine: &mut dyn Dynamics<P::State>,
        input: f64,
    ) -> Result<Step<P::State>> {
        if self.finished {
            return Err(Error::EpisodeFinished);
        }
        let prev = self.state;
        self.state = match engine.step(&prev, input) {
            Ok(s) => s,
            Err(e) => {
                self.finished = true;
                return Err(e);
            }
        };
        Ok(self.finish_step(&prev, input))
    }

    /// The clock, the termination test and the reward after the state has stepped.
    #[inline]
    fn finish_step(&mut self, prev: &P::State, input: f64) -> Step<P::State> {
        self.steps += 1;
        let terminated = self.plant.terminated(&self.state);
        let truncated = self.steps >= self.max_steps;
        self.finished = terminated || truncated;
        Step {
            obs: self.state,
            reward: self.plant.reward(prev, &self.state, input, terminated),
            terminated,
            truncated,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Env;
    use crate::{acrobot::Acrobot, pendulum::Pendulum, Action};

    fn refusal<P: crate::Plant>(plant: P, a: Action) -> String {
        let mut env =
            Env::of(plant, polebench_core::rng::stream(0, polebench_core::rng::Stream::Checks(330)));
        env.reset();
        env.step_action(a).map(|_| ()).expect_err("the action is outside the space").to_string()
    }

    #[test]
    fn an_action_of_the_wrong_kind_is_named_in_words() {
        let e = refusal(Pendulum::default(), Action::Discrete(1));
        assert_eq!(e, "invalid action: discrete action 1 (the plant takes an input in [-2, 2])");
        let e = refusal(Acrobot::default(), Action::Force(1e300));
        assert_eq!(e, "invalid action: input 1.000e300 (the plant takes actions 0 to 2)");
    }
}
