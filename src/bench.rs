//! Throughput measurements. Speed is measured here, never asserted in tests.

use crate::plant::{Env, Step};
use crate::rng::{stream, Stream};
use rand::RngCore;
use std::time::Instant;

/// The reference CartPole-v1 (Python) measured on this machine: raw environment steps/s.
pub const REFERENCE_ENV_STEPS_PER_S: f64 = 55_000.0;

/// Result of [`env_throughput`].
#[derive(Clone, Debug, serde::Serialize)]
pub struct EnvThroughput {
    pub steps: u64,
    pub episodes: u64,
    pub seconds: f64,
    pub steps_per_s: f64,
    pub ratio_to_reference: f64,
}

/// Step one environment with uniformly random actions for at least `min_seconds`, resetting at
/// every episode end, on the calling thread.
pub fn env_throughput(min_seconds: f64) -> EnvThroughput {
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
                ratio_to_reference: steps_per_s / REFERENCE_ENV_STEPS_PER_S,
            };
        }
    }
}

/// The 1-, 5- and 15-minute load averages, when the system exposes them.
pub fn load_average() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let mut it = text.split_whitespace().map(|v| v.parse::<f64>().ok());
    Some([it.next()??, it.next()??, it.next()??])
}
