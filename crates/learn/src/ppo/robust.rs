//! Robust training: CartPole-v1's episodes with the configuration's robust sections, as an
//! implementation of PPO's episode seam ([`crate::ppo::episodes::Episodes`]). Each section is
//! absent by default, and a configuration with none trains exactly as `ppo::train` does.
//!
//! - Widened starts need no code here: `init = InitDist::widened_velocities(w)` in the config.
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
//!   `Stream::NominalCheck(u)` after update `u`), no pushes, and the nominal steps-to-threshold
//!   is the global step of the first update whose check has mean return ≥ `threshold`. Checking
//!   stops once it is reached. The check draws from its own streams only, so turning it on
//!   changes nothing about training.
//!
//! [`Variant`] names the robust study's kinds of training starts as a change to a PPO
//! configuration. [`train`] runs any configuration with these episodes and returns the run with
//! its [`Trace`]; the study's trainer runs the robust study through it
//! (`polebench_study::robust_trainer`).

pub use crate::ppo::settings::{Curriculum, NominalCheck, Push};

use crate::ppo::checkpoint::{write_run_as, RunPaths};
use crate::ppo::clock::Stopwatch;
use crate::ppo::episodes::{Episodes, Progress};
use crate::ppo::{eval, Config, RunResult};
use polebench_core::rng::{stream, Stream};
use polebench_core::Result;
use polebench_plants::cartpole::{Env, InitDist, State};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A robust-training variant as the study names it: how a run's training distribution differs
/// from the study's PPO configuration (implemented by [`RobustEpisodes`]). Every
/// variant turns on the [`NominalCheck`] (default settings), so every variant, the default one
/// included, is measured on the nominal task the same way.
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
    pub fn apply(&self, c: &mut crate::ppo::Config) {
        c.episodes.nominal_check = Some(NominalCheck::default());
        match self {
            Variant::Default => {}
            Variant::Widened { w } => c.init = InitDist::widened_velocities(*w),
            Variant::Curriculum(cur) => c.episodes.curriculum = Some(cur.clone()),
            Variant::Push(p) => c.episodes.push = Some(p.clone()),
        }
    }
}

/// What the robust sections did during a run (absent from a run that has none).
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

impl Trace {
    /// What a study run file keeps of the trace (`extra.robust`, read back by the robust table).
    pub fn run_file_extra(&self) -> serde_json::Value {
        serde_json::json!({
            "nominal_steps_to_threshold": self.nominal_steps_to_threshold,
            "nominal_check_env_steps": self.nominal_check_env_steps,
            "nominal_check_s": self.nominal_check_s,
            "pushes": self.pushes,
            "final_width": self.width.last(),
            "raises": self.raises,
        })
    }
}

/// CartPole-v1's episodes with the robust sections of a configuration (module doc).
pub struct RobustEpisodes {
    push: Option<(Push, Vec<ChaCha8Rng>)>,
    curriculum: Option<Curriculum>,
    /// Current curriculum level (`w = start + level · step`, capped).
    level: u32,
    /// Level each environment's current episode started at.
    ep_level: Vec<u32>,
    /// Returns of finished episodes started at the current level, in finishing order.
    at_level: Vec<f64>,
    pushes: u64,
    /// The check's settings and its fixed start states.
    nominal: Option<(NominalCheck, Vec<State>)>,
    /// Kept only when some section is set.
    trace: Option<Trace>,
}

impl RobustEpisodes {
    /// The episodes `config` asks for, drawing from the streams of `seed`.
    pub fn new(config: &Config, seed: u64) -> Self {
        let s = &config.episodes;
        let n = config.num_envs;
        let push =
            s.push.clone().map(|p| (p, (0..n).map(|k| stream(seed, Stream::Push(k as u32))).collect()));
        let nominal = s.nominal_check.clone().map(|c| {
            let starts = nominal_starts(&c, seed);
            (c, starts)
        });
        RobustEpisodes {
            push,
            curriculum: s.curriculum.clone(),
            level: 0,
            ep_level: vec![0; n],
            at_level: Vec::new(),
            pushes: 0,
            nominal,
            trace: (!s.is_cartpole_v1()).then(Trace::default),
        }
    }

    /// The curriculum's current width, if there is a curriculum.
    pub fn width(&self) -> Option<f64> {
        self.curriculum.as_ref().map(|c| (c.start + f64::from(self.level) * c.step).min(c.cap))
    }

    /// The training-start distribution now in force (None: the config's own `init`).
    pub fn init(&self) -> Option<InitDist> {
        self.width().map(InitDist::widened_velocities)
    }

    /// What the sections did so far (None when the configuration has none).
    pub fn into_trace(self) -> Option<Trace> {
        self.trace
    }

    /// After a non-terminal step of environment `k`: maybe push it. Returns the pushed state.
    fn maybe_push(&mut self, k: usize, env: &mut Env) -> Result<Option<State>> {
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

    /// Apply the curriculum rule; returns the new width when it was raised.
    fn maybe_raise(&mut self) -> Option<f64> {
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

    /// The nominal check after an update, until it has reached its threshold once.
    fn check_nominal(&mut self, progress: &Progress) -> Result<()> {
        let (Some((check, starts)), Some(t)) = (&self.nominal, &mut self.trace) else { return Ok(()) };
        if t.nominal_steps_to_threshold.is_some() {
            return Ok(());
        }
        let t0 = std::time::Instant::now();
        let p = progress.policy;
        let mut rng = stream(p.seed, Stream::NominalCheck(progress.update as u32));
        let (integrator, max_steps) = (p.config.integrator, p.config.max_episode_steps);
        let r = eval::sampled_from(&p.actor, &*p.head, integrator, max_steps, starts, &mut rng)?;
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        t.nominal_check_env_steps += r.iter().sum::<f64>() as u64;
        t.nominal_check_means.push(mean);
        if mean >= check.threshold {
            t.nominal_steps_to_threshold = Some(progress.global_step);
        }
        t.nominal_check_s += t0.elapsed().as_secs_f64();
        Ok(())
    }
}

impl Episodes for RobustEpisodes {
    fn reset(&mut self, _k: usize, env: &mut Env) -> State {
        if let Some(init) = self.init() {
            env.init = init;
        }
        env.reset()
    }

    fn after_step(&mut self, k: usize, env: &mut Env, state: State) -> Result<State> {
        Ok(self.maybe_push(k, env)?.unwrap_or(state))
    }

    fn finished(&mut self, k: usize, ret: f64) {
        if self.curriculum.is_some() && self.ep_level[k] == self.level {
            self.at_level.push(ret);
        }
        self.ep_level[k] = self.level;
    }

    fn after_update(&mut self, progress: &Progress) -> Result<()> {
        // the width recorded is the one this update's rollout ran at; a raise applies from the next
        let width = self.width();
        let raised = self.maybe_raise();
        let pushes = self.pushes;
        if let Some(t) = &mut self.trace {
            t.pushes = pushes;
            t.width.extend(width);
            t.raises.extend(raised.map(|w| (progress.update, progress.global_step, w)));
        }
        self.check_nominal(progress)
    }
}

/// The fixed start states of the nominal check.
pub fn nominal_starts(check: &NominalCheck, seed: u64) -> Vec<State> {
    let dist = InitDist::default();
    let mut rng = stream(seed, Stream::NominalCheck(0));
    (0..check.episodes).map(|_| dist.sample(&mut rng)).collect()
}

/// A run with what its robust sections did. Serialised as the run's own fields followed by
/// `robust` (when there is a trace), the layout of every run file `polebench train` writes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Trained {
    #[serde(flatten)]
    pub run: RunResult,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<Trace>,
}

impl std::ops::Deref for Trained {
    type Target = RunResult;
    fn deref(&self) -> &RunResult {
        &self.run
    }
}

impl Trained {
    /// The JSON with every wall-clock-dependent field zeroed: what determinism compares.
    pub fn deterministic_json(&self) -> String {
        let mut t = Trained { run: self.run.without_wall_clock(), robust: self.robust.clone() };
        if let Some(tr) = &mut t.robust {
            tr.nominal_check_s = 0.0;
        }
        serde_json::to_string(&t).expect("serialisable")
    }

    /// Write the run's three files into `dir` (`seed<N>.json` holding the trace too).
    pub fn write(&self, dir: &Path) -> Result<RunPaths> {
        write_run_as(dir, &self.run, self)
    }
}

/// Train one policy under `config` with `seed`, its episodes as the configuration's robust
/// sections say (CartPole-v1's when it has none), timed by the wall clock.
pub fn train(config: &Config, seed: u64) -> Result<Trained> {
    config.validate()?;
    let mut episodes = RobustEpisodes::new(config, seed);
    let run = crate::ppo::train_with(config, seed, &mut episodes, &mut Stopwatch::start())?;
    Ok(Trained { run, robust: episodes.into_trace() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ppo::settings::Settings;

    fn episodes(
        num_envs: usize,
        seed: u64,
        push: Option<Push>,
        curriculum: Option<Curriculum>,
    ) -> RobustEpisodes {
        let config = Config {
            num_envs,
            episodes: Settings { push, curriculum, nominal_check: None },
            ..Config::default()
        };
        RobustEpisodes::new(&config, seed)
    }

    #[test]
    fn curriculum_raises_only_on_episodes_started_at_the_current_width() {
        let c =
            Curriculum { start: 0.05, step: 0.5, cap: 1.05, threshold: 475.0, min_episodes: 2, window: 3 };
        let mut x = episodes(2, 0, None, Some(c));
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
        let mut x = episodes(1, 3, Some(p), None);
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

    #[test]
    fn without_robust_sections_the_episodes_are_cartpole_v1s() {
        // the same resets and states from the seam's default and from robust training's
        let config = Config { budget: 2048, eval_episodes: 2, ..Config::default() };
        let a = crate::ppo::train(&config, 4).unwrap();
        let b = train(&config, 4).unwrap();
        assert!(b.robust.is_none());
        assert_eq!(a.deterministic_json(), b.run.deterministic_json());
        assert!(crate::ppo::train(
            &Config {
                episodes: Settings {
                    push: Some(Push { prob: 0.1, theta_dot: 1.0, x_dot: 0.0 }),
                    ..Settings::default()
                },
                ..config
            },
            4
        )
        .unwrap_err()
        .to_string()
        .contains("ppo::robust::train"));
    }
}
