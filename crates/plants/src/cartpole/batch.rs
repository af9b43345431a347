//! Many CartPole-v1 episodes stepped as one batch, for vector environments (the Python
//! `VectorCartPole` steps a whole batch in one call, with its outputs written straight into numpy
//! buffers). Environment `i` of a [`Batch`] behaves exactly as an [`super::Env`] would — same
//! plant, reward, termination test and clock — and what happens after an episode ends follows
//! one of gymnasium 1.x's three [`Autoreset`] modes. Where a reset draws its start is the
//! caller's choice ([`Starts`]): the CLI's ChaCha streams ([`ChaChaStarts`]) or, in the Python
//! module, numpy's generator.

use super::{step, Integrator, Params, State};
use polebench_core::rng::{stream, Stream};
use polebench_core::{Error, Result};
use rand_chacha::ChaCha8Rng;

/// What a batch does with an environment whose episode ended (gymnasium's `AutoresetMode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Autoreset {
    /// The step after the end resets instead of stepping: it ignores its action and returns the
    /// new start with reward 0 and both flags false (gymnasium 1.x's default).
    #[default]
    NextStep,
    /// The ending step resets at once: it returns the new start, and the last state goes to
    /// [`StepOut::final_obs`].
    SameStep,
    /// Nothing resets by itself; stepping an ended episode is an error.
    Disabled,
}

/// Where each environment's next episode starts. Environment `i` draws only from its own
/// stream, so how often the others reset never shifts its starts.
pub trait Starts {
    /// The start of environment `env`'s next episode.
    fn start(&mut self, env: usize) -> State;
}

/// The CLI's draws: environment `i` from CartPole-v1's U(−0.05, 0.05)⁴ on `Stream::EnvReset(i)`
/// of one seed, the streams PPO's rollout resets its environments from.
#[derive(Clone, Debug)]
pub struct ChaChaStarts {
    pub init: super::InitDist,
    rngs: Vec<ChaCha8Rng>,
}

impl ChaChaStarts {
    /// `n` environments' streams under `seed`.
    pub fn new(n: usize, seed: u64) -> Self {
        let rngs = (0..n).map(|i| stream(seed, Stream::EnvReset(i as u32))).collect();
        ChaChaStarts { init: super::InitDist::default(), rngs }
    }
}

impl Starts for ChaChaStarts {
    fn start(&mut self, env: usize) -> State {
        self.init.sample(&mut self.rngs[env])
    }
}

/// The buffers one [`Batch::step`] writes, each with one entry (or one row of 4) per environment.
pub struct StepOut<'a> {
    /// The observations, one row per environment: `n × 4` here (the state cast to f32,
    /// CartPole-v1's order); a batch of another plant writes its `Plant::observe` width.
    pub obs: &'a mut [f32],
    pub reward: &'a mut [f64],
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
    /// [`Autoreset::SameStep`] only: row `i` is environment `i`'s last observation when its episode
    /// ended on this step, left untouched otherwise.
    pub final_obs: Option<&'a mut [f32]>,
}

/// `n` CartPole-v1 environments (explicit Euler, 500-step clock unless changed).
#[derive(Clone, Debug)]
pub struct Batch<S: Starts> {
    pub params: Params,
    pub integrator: Integrator,
    pub max_steps: u32,
    pub autoreset: Autoreset,
    starts: S,
    states: Vec<State>,
    steps: Vec<u32>,
    phase: Vec<Phase>,
}

/// Where an environment is in its episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Never reset: stepping it is an error, as stepping gymnasium's before `reset()` is.
    Fresh,
    Running,
    /// The episode ended on the environment's last step.
    Ended,
}

/// Write `s` as an f32 observation row.
#[inline]
fn write_obs(s: &State, row: &mut [f32]) {
    for (o, v) in row.iter_mut().zip(s) {
        *o = *v as f32;
    }
}

impl<S: Starts> Batch<S> {
    /// `n` environments drawing their starts from `starts`, none reset yet (nothing is drawn
    /// before the first reset, so the first start is each stream's first draw).
    pub fn new(n: usize, starts: S, autoreset: Autoreset) -> Self {
        Batch {
            params: Params::default(),
            integrator: Integrator::Explicit,
            max_steps: super::env::MAX_EPISODE_STEPS,
            autoreset,
            starts,
            states: vec![[0.0; 4]; n],
            steps: vec![0; n],
            phase: vec![Phase::Fresh; n],
        }
    }

    /// The number of environments.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// Every environment's current state.
    pub fn states(&self) -> &[State] {
        &self.states
    }

    /// The start source, to reseed it.
    pub fn starts_mut(&mut self) -> &mut S {
        &mut self.starts
    }

    /// Start environment `i`'s next episode from its own stream.
    pub fn reset(&mut self, i: usize) -> State {
        let s = self.starts.start(i);
        self.reset_to(i, s)
    }

    /// Start environment `i`'s next episode from exactly `s`.
    pub fn reset_to(&mut self, i: usize, s: State) -> State {
        self.states[i] = s;
        self.steps[i] = 0;
        self.phase[i] = Phase::Running;
        s
    }

    /// Every environment's current observation, `n × 4`.
    pub fn observe(&self, obs: &mut [f32]) {
        for (s, row) in self.states.iter().zip(obs.chunks_exact_mut(4)) {
            write_obs(s, row);
        }
    }

    /// Apply discrete actions (0 pushes −x, 1 pushes +x), one per environment. Checks every
    /// action (and, with [`Autoreset::Disabled`], that no episode has ended) before changing
    /// anything, so an error leaves the batch as it was.
    pub fn step(&mut self, actions: &[u8], out: StepOut<'_>) -> Result<()> {
        self.check(actions.len(), out.obs.len())?;
        if let Some(i) = actions.iter().position(|&a| a > 1) {
            return Err(Error::invalid(
                "action",
                format!("{} for environment {i} (expected 0 or 1)", actions[i]),
            ));
        }
        let p = self.params;
        self.step_with(|i| p.action_force(actions[i]), out);
        Ok(())
    }

    /// Apply horizontal forces in newtons, one per environment (the continuous-action path);
    /// checked as [`Batch::step`] checks, every force finite.
    pub fn step_forces(&mut self, forces: &[f64], out: StepOut<'_>) -> Result<()> {
        self.check(forces.len(), out.obs.len())?;
        if let Some(i) = forces.iter().position(|f| !f.is_finite()) {
            return Err(Error::invalid(
                "force",
                format!("{} for environment {i} (must be finite)", forces[i]),
            ));
        }
        self.step_with(|i| forces[i], out);
        Ok(())
    }

    fn check(&self, n_actions: usize, n_obs: usize) -> Result<()> {
        let n = self.len();
        if n_actions != n || n_obs != 4 * n {
            return Err(Error::invalid(
                "batch",
                format!("{n_actions} actions and {n_obs} observation floats for {n} environments"),
            ));
        }
        if let Some(i) = self.phase.iter().position(|&p| p == Phase::Fresh) {
            return Err(Error::invalid(
                "step",
                format!("environment {i} has not been reset; call reset() first"),
            ));
        }
        if self.autoreset == Autoreset::Disabled {
            if let Some(i) = self.phase.iter().position(|&p| p == Phase::Ended) {
                return Err(Error::invalid(
                    "step",
                    format!("environment {i}'s episode has ended and autoreset is disabled; reset it first"),
                ));
            }
        }
        Ok(())
    }

    fn step_with(&mut self, force: impl Fn(usize) -> f64, out: StepOut<'_>) {
        let StepOut { obs, reward, terminated, truncated, mut final_obs } = out;
        let next_step = self.autoreset == Autoreset::NextStep;
        let same_step = self.autoreset == Autoreset::SameStep;
        for (i, row) in obs.chunks_exact_mut(4).enumerate() {
            if next_step && self.phase[i] == Phase::Ended {
                write_obs(&self.reset(i), row);
                (reward[i], terminated[i], truncated[i]) = (0.0, false, false);
                continue;
            }
            let s = step(&self.params, self.integrator, &self.states[i], force(i));
            self.states[i] = s;
            self.steps[i] += 1;
            let term = self.params.is_terminal(&s);
            let trunc = self.steps[i] >= self.max_steps;
            (reward[i], terminated[i], truncated[i]) = (1.0, term, trunc);
            let ended = term || trunc;
            self.phase[i] = if ended { Phase::Ended } else { Phase::Running };
            if same_step && ended {
                if let Some(f) = final_obs.as_deref_mut() {
                    write_obs(&s, &mut f[4 * i..4 * i + 4]);
                }
                write_obs(&self.reset(i), row);
            } else {
                write_obs(&s, row);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cartpole::Env;
    use rand::RngCore;

    struct Buffers {
        obs: Vec<f32>,
        reward: Vec<f64>,
        terminated: Vec<bool>,
        truncated: Vec<bool>,
        final_obs: Vec<f32>,
    }

    impl Buffers {
        fn new(n: usize) -> Self {
            Buffers {
                obs: vec![0.0; 4 * n],
                reward: vec![0.0; n],
                terminated: vec![false; n],
                truncated: vec![false; n],
                final_obs: vec![f32::NAN; 4 * n],
            }
        }
        fn out(&mut self) -> StepOut<'_> {
            StepOut {
                obs: &mut self.obs,
                reward: &mut self.reward,
                terminated: &mut self.terminated,
                truncated: &mut self.truncated,
                final_obs: Some(&mut self.final_obs),
            }
        }
    }

    fn obs_of(s: &State) -> [f32; 4] {
        s.map(|v| v as f32)
    }

    /// `n` scalar `Env`s on the same streams as `ChaChaStarts::new(n, seed)`.
    fn scalar_envs(n: usize, seed: u64, max_steps: u32) -> Vec<Env> {
        (0..n)
            .map(|i| {
                let mut e = Env::new(stream(seed, Stream::EnvReset(i as u32)));
                e.max_steps = max_steps;
                e.reset();
                e
            })
            .collect()
    }

    /// Random actions; a short clock so that both truncation and termination happen often.
    fn run_against_scalar(mode: Autoreset, max_steps: u32) {
        let (n, seed) = (7, 11);
        let mut batch = Batch::new(n, ChaChaStarts::new(n, seed), mode);
        batch.max_steps = max_steps;
        (0..n).for_each(|i| {
            batch.reset(i);
        });
        let mut envs = scalar_envs(n, seed, max_steps);
        let mut pending = vec![false; n];
        let mut buf = Buffers::new(n);
        let mut rng = stream(3, Stream::Checks(900));
        let (mut terms, mut truncs) = (0, 0);
        for _ in 0..2000 {
            let actions: Vec<u8> = (0..n).map(|_| (rng.next_u32() & 1) as u8).collect();
            batch.step(&actions, buf.out()).unwrap();
            for (i, env) in envs.iter_mut().enumerate() {
                let row = &buf.obs[4 * i..4 * i + 4];
                if pending[i] {
                    // NEXT_STEP: this step resets, ignoring the action.
                    pending[i] = false;
                    let s = env.reset();
                    assert_eq!(row, obs_of(&s));
                    assert_eq!((buf.reward[i], buf.terminated[i], buf.truncated[i]), (0.0, false, false));
                    continue;
                }
                let st = env.step(actions[i]).unwrap();
                assert_eq!(
                    (buf.reward[i], buf.terminated[i], buf.truncated[i]),
                    (1.0, st.terminated, st.truncated)
                );
                terms += usize::from(st.terminated);
                truncs += usize::from(st.truncated);
                if st.episode_over() && mode == Autoreset::SameStep {
                    assert_eq!(&buf.final_obs[4 * i..4 * i + 4], obs_of(&st.obs));
                    assert_eq!(row, obs_of(&env.reset()));
                } else {
                    assert_eq!(row, obs_of(&st.obs));
                    pending[i] = st.episode_over();
                }
                // The batch's f64 state is the scalar env's, bit for bit.
                assert_eq!(batch.states()[i], env.state());
            }
        }
        assert!(terms > 100 && truncs > 10, "{terms} terminations, {truncs} truncations");
    }

    #[test]
    fn next_step_batch_equals_scalar_envs_bit_for_bit() {
        run_against_scalar(Autoreset::NextStep, 30);
    }

    #[test]
    fn same_step_batch_equals_scalar_envs_bit_for_bit() {
        run_against_scalar(Autoreset::SameStep, 30);
    }

    #[test]
    fn truncates_on_the_500th_step() {
        // Zero force from the exact origin stays at the origin: the 500th step truncates.
        let mut batch = Batch::new(2, ChaChaStarts::new(2, 0), Autoreset::NextStep);
        batch.reset_to(0, [0.0; 4]);
        batch.reset_to(1, [0.0; 4]);
        let mut buf = Buffers::new(2);
        for t in 1..=501u32 {
            batch.step_forces(&[0.0, 0.0], buf.out()).unwrap();
            let want = match t {
                500 => (1.0, false, true),
                501 => (0.0, false, false),
                _ => (1.0, false, false),
            };
            assert_eq!((buf.reward[0], buf.terminated[0], buf.truncated[0]), want, "step {t}");
        }
    }

    #[test]
    fn bad_input_changes_nothing() {
        let mut batch = Batch::new(3, ChaChaStarts::new(3, 5), Autoreset::Disabled);
        let mut buf = Buffers::new(3);
        batch.reset(0);
        let e = batch.step(&[0, 0, 0], buf.out()).unwrap_err().to_string();
        assert!(e.contains("environment 1 has not been reset"), "{e}");
        (1..3).for_each(|i| {
            batch.reset(i);
        });
        let before = batch.states().to_vec();
        let e = batch.step(&[0, 2, 1], buf.out()).unwrap_err().to_string();
        assert!(e.contains("2 for environment 1"), "{e}");
        let e = batch.step(&[0, 1], buf.out()).unwrap_err().to_string();
        assert!(e.contains("2 actions"), "{e}");
        let e = batch.step_forces(&[0.0, f64::NAN, 0.0], buf.out()).unwrap_err().to_string();
        assert!(e.contains("environment 1"), "{e}");
        assert_eq!(batch.states(), &before[..]);
        // Disabled: once an episode ends, stepping is refused until it is reset.
        batch.reset_to(2, [0.0, 0.0, 0.25, 0.0]);
        batch.step(&[0, 0, 0], buf.out()).unwrap();
        assert!(buf.terminated[2]);
        let after = batch.states().to_vec();
        let e = batch.step(&[0, 0, 0], buf.out()).unwrap_err().to_string();
        assert!(e.contains("environment 2"), "{e}");
        assert_eq!(batch.states(), &after[..]);
        batch.reset(2);
        batch.step(&[0, 0, 0], buf.out()).unwrap();
    }
}
