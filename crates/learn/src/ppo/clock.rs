//! Where a run's wall time goes, measured by whoever starts the run: the training loop only
//! says which phase has just ended ([`Clock::lap`]) and never reads the time itself, so a front
//! end may time it, or not, without the loop changing. [`Stopwatch`] is the wall clock that
//! `ppo::train` uses; every figure it produces is a wall-clock field, left out of what
//! determinism compares.

use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The phases of a run, in the order the loop goes through them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Network forward passes, sampling and environment steps.
    Rollout,
    Advantages,
    Update,
    /// The bookkeeping after an update: metrics and the episodes' own `after_update`.
    Episodes,
    /// The greedy evaluation after training.
    Eval,
}

/// Where the wall time went (the `timing` of a run file).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Rollouts: network forward passes, sampling and environment steps.
    pub act_s: f64,
    pub gae_s: f64,
    pub update_s: f64,
    pub eval_s: f64,
}

/// What the training loop tells the time-keeper.
pub trait Clock {
    /// `phase` has just ended.
    fn lap(&mut self, phase: Phase);
    /// Seconds since the run started.
    fn elapsed_s(&self) -> f64;
    /// The time per phase so far.
    fn timing(&self) -> Timing;
}

/// The wall clock: each lap's time goes to the phase that ended.
pub struct Stopwatch {
    start: Instant,
    last: Instant,
    timing: Timing,
}

impl Stopwatch {
    pub fn start() -> Self {
        let now = Instant::now();
        Stopwatch { start: now, last: now, timing: Timing::default() }
    }
}

impl Clock for Stopwatch {
    fn lap(&mut self, phase: Phase) {
        let now = Instant::now();
        let s = (now - self.last).as_secs_f64();
        self.last = now;
        match phase {
            Phase::Rollout => self.timing.act_s += s,
            Phase::Advantages => self.timing.gae_s += s,
            Phase::Update => self.timing.update_s += s,
            Phase::Eval => self.timing.eval_s += s,
            Phase::Episodes => {}
        }
    }
    fn elapsed_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
    fn timing(&self) -> Timing {
        self.timing
    }
}
