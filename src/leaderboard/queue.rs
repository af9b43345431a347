//! The order the leaderboard measures its members in: longest expected first on one queue
//! ([`polebench_core::queue`], each worker with a one-thread pool of its own), the expected cost from a
//! probe of a few milliseconds. The order changes only when each profile is measured, never
//! what it holds: every profile is deterministic on its own, and results are returned in the
//! members' order.

use polebench_control::Controller;
use polebench_plants::cartpole::State;
use polebench_plants::Action;
use std::time::Instant;

/// A profile's controller calls and states, roughly (a full default profile of a discrete
/// policy: 18 524 calls carrying about 1.5 M states). Only the ratio matters: it weighs a
/// controller's per-call overhead against its per-state cost.
const CALLS: f64 = 18_500.0;
const STATES: f64 = 1.5e6;
/// States per call of the probe's batched calls (the profile's lockstep batches are of this order).
const BATCH: usize = 256;

/// The fastest of `reps` calls of `c` on `states` (seconds).
fn fastest_call(c: &dyn Controller, states: &[State], reps: usize) -> f64 {
    let mut out = vec![Action::Discrete(0); states.len()];
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            // A failing controller fails in its profile, where the error is reported.
            let _ = c.act_batch(states, &mut out);
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The expected wall time of `c`'s profile, from a probe of a few milliseconds: its fastest
/// single-state call and its fastest batched call, weighted by a profile's calls and states.
/// An estimate for ordering only; nothing it returns is reported as a measurement.
pub fn expected_cost(c: &dyn Controller, start: &[f64]) -> f64 {
    let at = |k: usize| start.get(k).copied().unwrap_or(0.0);
    let batch: Vec<State> = (0..BATCH)
        .map(|i| {
            let f = i as f64 / BATCH as f64;
            [at(0) * f, at(1) * (1.0 - f), at(2) * f, at(3)]
        })
        .collect();
    let one = fastest_call(c, &batch[..1], 5);
    let many = fastest_call(c, &batch, 3);
    CALLS * one + STATES * many / BATCH as f64
}
