//! Throughput of the plant alone: raw environment steps per second on the calling thread, and
//! steps per second of any [`Dynamics`]. Speed is measured here, never asserted in tests.

use super::engine::Dynamics;
use super::{Env, Params, State, Step};
use polebench_core::rng::{stream, Stream};
use rand::{Rng, RngCore};
use std::time::Instant;

/// Result of [`env_throughput_against`].
#[derive(Clone, Debug, serde::Serialize)]
pub struct EnvThroughput {
    pub steps: u64,
    pub episodes: u64,
    pub seconds: f64,
    pub steps_per_s: f64,
    pub ratio_to_reference: f64,
}

/// Step one environment with uniformly random actions for at least `min_seconds`, resetting at
/// every episode end, on the calling thread; the ratio is to `reference_steps_per_s`.
pub fn env_throughput_against(min_seconds: f64, reference_steps_per_s: f64) -> EnvThroughput {
    let mut env = Env::seeded(0);
    let mut acts = stream(0, Stream::Actions);
    env.reset();
    let (mut steps, mut episodes) = (0u64, 0u64);
    let start = Instant::now();
    loop {
        // 64 actions per random word; check the clock once per 64 Ki steps.
        for _ in 0..1024 {
            let mut bits = acts.next_u64();
            for _ in 0..64 {
                let st: Step = env.step((bits & 1) as u8).expect("live episode");
                bits >>= 1;
                if st.episode_over() {
                    env.reset();
                    episodes += 1;
                }
            }
        }
        steps += 1024 * 64;
        let seconds = start.elapsed().as_secs_f64();
        if seconds >= min_seconds {
            let steps_per_s = steps as f64 / seconds;
            return EnvThroughput {
                steps,
                episodes,
                seconds,
                steps_per_s,
                ratio_to_reference: steps_per_s / reference_steps_per_s,
            };
        }
    }
}

/// Steps/s of a [`Dynamics`] driven along a random-force trajectory for at least `seconds`
/// (the state is restarted near upright whenever it leaves ±12°, so it never blows up).
pub fn dynamics_throughput(d: &mut dyn Dynamics<State>, seconds: f64) -> polebench_core::Result<f64> {
    let p = Params::default();
    let mut rng = stream(0, Stream::Checks(105));
    let forces: Vec<f64> = (0..4096).map(|_| rng.random_range(-10.0..=10.0)).collect();
    let start = std::time::Instant::now();
    let mut s: State = [0.0, 0.0, 0.01, 0.0];
    let mut steps = 0u64;
    loop {
        for f in &forces {
            s = d.step(&s, *f)?;
            if p.is_terminal(&s) {
                s = [0.0, 0.0, 0.01, 0.0];
            }
        }
        steps += forces.len() as u64;
        let el = start.elapsed().as_secs_f64();
        if el >= seconds {
            return Ok(steps as f64 / el);
        }
    }
}
