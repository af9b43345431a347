//! Robust-training extras, each an optional config section that is absent by default (so a
//! default run serialises, trains and hashes exactly as before):
//!
//! - [`Curriculum`]: training starts are `InitDist::widened_velocities(w)` with `w` raised by
//!   `step` (up to `cap`) whenever the policy has mastered the current width. The rule, checked
//!   after every update: among training episodes that *started* at the current width, at least
//!   `min_episodes` have finished and the mean return of the last `window` of them (or all, if
//!   fewer) is ≥ `threshold`. Counting only episodes started at the current width keeps a raise
//!   from being triggered by returns earned on the narrower distribution.
//! - [`Push`]: after every non-terminal training step, with probability `prob`, an impulse
//!   Δθ̇ ~ U(−theta_dot, theta_dot) and Δẋ ~ U(−x_dot, x_dot) is added to the state, drawn from
//!   `Stream::Push(k)` of environment `k` (one uniform per step, two more per push, so the
//!   draws of one environment never depend on another's).
//! - [`NominalCheck`]: with widened or pushed training the training returns stop measuring the
//!   nominal task, so after every update `episodes` episodes of the current *stochastic* policy
//!   are run from fixed CartPole-v1 starts (`Stream::NominalCheck(0)`, the same states every
//!   time, so successive checks differ only by the policy and the action draws of
//!   `Stream::NominalCheck(1 + u)`), no pushes, and the nominal steps-to-threshold is the global
//!   step of the first update whose check has mean return ≥ `threshold`. Checking stops once it
//!   is reached. The check draws from its own streams only, so turning it on changes nothing
//!   about training.

use super::head::PolicyHead;
use super::rollout::{to_obs, OBS_DIM};
use crate::nn::{Mlp, Workspace};
use crate::plant::{Env, InitDist, Integrator, State};
use crate::rng::{stream, Stream};
use crate::{Error, Result};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Widen the training starts as the policy succeeds (rule in the module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curriculum {
    /// First width (0.05 is CartPole-v1's own distribution exactly).
    pub start: f64,
    pub step: f64,
    pub cap: f64,
    pub threshold: f64,
    pub min_episodes: usize,
    pub window: usize,
}

impl Default for Curriculum {
    fn default() -> Self {
        Curriculum { start: 0.05, step: 0.25, cap: 2.0, threshold: 475.0, min_episodes: 16, window: 100 }
    }
}

/// Random impulsive pushes during training episodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Push {
    /// Probability per step.
    pub prob: f64,
    /// Largest |Δθ̇| (rad/s).
    pub theta_dot: f64,
    /// Largest |Δẋ| (m/s).
    pub x_dot: f64,
}

/// The nominal steps-to-threshold measurement (module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalCheck {
    pub episodes: usize,
    pub threshold: f64,
}

impl Default for NominalCheck {
    fn default() -> Self {
        NominalCheck { episodes: 20, threshold: 475.0 }
    }
}

fn bad(key: &str, detail: String) -> Error {
    Error::invalid(format!("config key '{key}'"), detail)
}

fn finite_pos(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(key, format!("{v} must be finite and > 0")))
    }
}

impl Curriculum {
    pub fn validate(&self) -> Result<()> {
        finite_pos("curriculum.start", self.start)?;
        finite_pos("curriculum.step", self.step)?;
        if !(self.cap.is_finite() && self.cap >= self.start) {
            return Err(bad(
                "curriculum.cap",
                format!("{} must be finite and ≥ start {}", self.cap, self.start),
            ));
        }
        if !self.threshold.is_finite() {
            return Err(bad("curriculum.threshold", format!("{} is not finite", self.threshold)));
        }
        if self.min_episodes == 0 || self.window == 0 {
            return Err(bad("curriculum.min_episodes", "min_episodes and window must be at least 1".into()));
        }
        Ok(())
    }
}

impl Push {
    pub fn validate(&self) -> Result<()> {
        if !(self.prob.is_finite() && (0.0..=1.0).contains(&self.prob)) {
            return Err(bad("push.prob", format!("{} is outside [0, 1]", self.prob)));
        }
        for (k, v) in [("push.theta_dot", self.theta_dot), ("push.x_dot", self.x_dot)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(k, format!("{v} must be finite and ≥ 0")));
            }
        }
        Ok(())
    }
}

impl NominalCheck {
    pub fn validate(&self) -> Result<()> {
        if self.episodes == 0 || self.episodes > 4096 {
            return Err(bad("nominal_check.episodes", format!("{} (expected 1..=4096)", self.episodes)));
        }
        if !self.threshold.is_finite() {
            return Err(bad("nominal_check.threshold", format!("{} is not finite", self.threshold)));
        }
        Ok(())
    }
}

/// A robust-training variant as the study names it: which extra a run uses on top of the
/// study's PPO configuration. Every variant turns on the [`NominalCheck`] (default settings),
/// so every variant, the default one included, is measured on the nominal task the same way.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Variant {
    /// CartPole-v1's starts, no extras.
    Default,
    /// Training starts from `InitDist::widened_velocities(w)`.
    Widened {
        w: f64,
    },
    Curriculum(Curriculum),
    Push(Push),
}

impl Variant {
    /// Apply this variant to a PPO configuration.
    pub fn apply(&self, c: &mut super::Config) {
        c.nominal_check = Some(NominalCheck::default());
        match self {
            Variant::Default => {}
            Variant::Widened { w } => c.init = InitDist::widened_velocities(*w),
            Variant::Curriculum(cur) => c.curriculum = Some(cur.clone()),
            Variant::Push(p) => c.push = Some(p.clone()),
        }
    }
}

/// Per-environment state of the extras during a rollout.
pub struct Extras {
    push: Option<(Push, Vec<ChaCha8Rng>)>,
    curriculum: Option<Curriculum>,
    /// Current curriculum level (`w = start + level · step`, capped).
    level: u32,
    /// Level each environment's current episode started at.
    ep_level: Vec<u32>,
    /// Returns of finished episodes started at the current level, in finishing order.
    at_level: Vec<f64>,
    pub pushes: u64,
}

impl Extras {
    pub fn new(num_envs: usize, seed: u64, push: Option<Push>, curriculum: Option<Curriculum>) -> Self {
        let push = push.map(|p| (p, (0..num_envs).map(|k| stream(seed, Stream::Push(k as u32))).collect()));
        Extras { push, curriculum, level: 0, ep_level: vec![0; num_envs], at_level: Vec::new(), pushes: 0 }
    }

    /// The curriculum's current width, if there is a curriculum.
    pub fn width(&self) -> Option<f64> {
        self.curriculum.as_ref().map(|c| (c.start + f64::from(self.level) * c.step).min(c.cap))
    }

    /// The training-start distribution now in force (None: the config's own).
    pub fn init(&self) -> Option<InitDist> {
        self.width().map(InitDist::widened_velocities)
    }

    /// After a non-terminal step of environment `k`: maybe push it. Returns the pushed state.
    pub fn maybe_push(&mut self, k: usize, env: &mut Env) -> Result<Option<State>> {
        let Some((p, rngs)) = &mut self.push else { return Ok(None) };
        let rng = &mut rngs[k];
        let u: f64 = rng.random();
        if u >= p.prob {
            return Ok(None);
        }
        let a: f64 = rng.random();
        let b: f64 = rng.random();
        let delta = [0.0, p.x_dot * (2.0 * b - 1.0), 0.0, p.theta_dot * (2.0 * a - 1.0)];
        self.pushes += 1;
        env.push(delta).map(Some)
    }

    /// Environment `k` finished an episode with return `ret` (and is about to reset).
    pub fn finished(&mut self, k: usize, ret: f64) {
        if self.curriculum.is_some() && self.ep_level[k] == self.level {
            self.at_level.push(ret);
        }
        self.ep_level[k] = self.level;
    }

    /// Apply the curriculum rule; returns the new width when it was raised.
    pub fn maybe_raise(&mut self) -> Option<f64> {
        let c = self.curriculum.as_ref()?;
        let w = self.width()?;
        if w >= c.cap || self.at_level.len() < c.min_episodes {
            return None;
        }
        let recent = &self.at_level[self.at_level.len().saturating_sub(c.window)..];
        let mean = recent.iter().sum::<f64>() / recent.len() as f64;
        if mean < c.threshold {
            return None;
        }
        self.level += 1;
        self.at_level.clear();
        self.width()
    }
}

/// The fixed start states of the nominal check.
pub fn nominal_starts(check: &NominalCheck, seed: u64) -> Vec<State> {
    let dist = InitDist::default();
    let mut rng = stream(seed, Stream::NominalCheck(0));
    (0..check.episodes).map(|_| dist.sample(&mut rng)).collect()
}

/// Returns of the stochastic policy from `starts` (in lockstep, batched), no pushes, actions
/// drawn from `rng`.
pub fn stochastic_returns(
    actor: &Mlp<f32>,
    head: &dyn PolicyHead<f32>,
    integrator: Integrator,
    max_steps: u32,
    starts: &[State],
    rng: &mut ChaCha8Rng,
) -> Result<Vec<f64>> {
    let n = starts.len();
    let mut envs: Vec<Env> = starts
        .iter()
        .map(|&s| {
            // The reset stream is never drawn from: every episode starts with reset_to.
            let mut e = Env::new(stream(0, Stream::NominalCheck(0))).with_integrator(integrator);
            e.max_steps = max_steps;
            e.reset_to(s);
            e
        })
        .collect();
    let mut states: Vec<State> = starts.to_vec();
    let mut returns = vec![0.0; n];
    let mut live: Vec<usize> = (0..n).collect();
    let mut obs = vec![0.0f32; n * OBS_DIM];
    let mut ws = Workspace::new(actor, n.max(1));
    let n_out = head.n_outputs();
    let mut action = vec![0.0f32; head.action_dim()];
    while !live.is_empty() {
        for (r, &i) in live.iter().enumerate() {
            to_obs(&states[i], &mut obs[r * OBS_DIM..]);
        }
        let out = actor.forward(&obs, live.len(), &mut ws);
        let mut still = Vec::with_capacity(live.len());
        for (r, &i) in live.iter().enumerate() {
            head.sample(&out[r * n_out..(r + 1) * n_out], rng, &mut action);
            let env = &mut envs[i];
            let st = env.step_force(head.to_control(&action).force(&env.params))?;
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

/// What the extras did during a run (absent from a default run's JSON).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Curriculum width in force during each update's rollout.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub width: Vec<f64>,
    /// (update, global step, new width) of each raise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub raises: Vec<(usize, u64, f64)>,
    pub pushes: u64,
    /// Mean return of each nominal check, in update order, until the threshold was reached.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub nominal_check_means: Vec<f64>,
    /// Global step of the first update whose nominal check reached the threshold.
    pub nominal_steps_to_threshold: Option<u64>,
    /// Environment steps the nominal checks took (not counted in the training budget).
    pub nominal_check_env_steps: u64,
    /// Wall time of the checks (the only wall-clock field).
    pub nominal_check_s: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curriculum_raises_only_on_episodes_started_at_the_current_width() {
        let c =
            Curriculum { start: 0.05, step: 0.5, cap: 1.05, threshold: 475.0, min_episodes: 2, window: 3 };
        let mut x = Extras::new(2, 0, None, Some(c));
        assert_eq!(x.width(), Some(0.05));
        assert_eq!(x.init(), Some(InitDist::default()));
        x.finished(0, 500.0);
        assert_eq!(x.maybe_raise(), None, "one episode is below min_episodes");
        x.finished(1, 500.0);
        assert_eq!(x.maybe_raise(), Some(0.55));
        // env 0's and env 1's next episodes started at level 0: they do not count at level 1
        x.finished(0, 500.0);
        x.finished(1, 500.0);
        assert_eq!(x.maybe_raise(), None);
        // episodes started at level 1: a low one in the window blocks, the window then slides
        x.finished(0, 100.0);
        x.finished(1, 500.0);
        assert_eq!(x.maybe_raise(), None);
        x.finished(0, 500.0);
        assert_eq!(x.maybe_raise(), None, "window of 3 still holds the 100");
        x.finished(1, 500.0);
        assert_eq!(x.maybe_raise(), Some(1.05));
        x.finished(0, 500.0);
        x.finished(0, 500.0);
        x.finished(0, 500.0);
        assert_eq!(x.maybe_raise(), None, "capped");
    }

    #[test]
    fn pushes_happen_at_the_rate_and_within_bounds() {
        let p = Push { prob: 0.1, theta_dot: 0.5, x_dot: 0.0 };
        let mut x = Extras::new(1, 3, Some(p), None);
        let mut env = Env::seeded(0);
        let mut n = 0;
        for _ in 0..20_000 {
            env.reset_to([0.0; 4]);
            if let Some(s) = x.maybe_push(0, &mut env).unwrap() {
                n += 1;
                assert!(s[3].abs() <= 0.5 && s[3] != 0.0 && s[1] == 0.0 && s[0] == 0.0 && s[2] == 0.0);
            }
        }
        // binomial(20000, 0.1): sd ≈ 42
        assert!((1800..=2200).contains(&n), "{n} pushes");
        assert_eq!(x.pushes, n);
    }
}
