//! Throughput measurements. Speed is measured here, never asserted in tests.

use crate::plant::engine::Dynamics;
use crate::plant::{Env, Params, State, Step};
use crate::rng::{stream, Stream};
use rand::{Rng, RngCore};
use std::time::Instant;

pub mod cpu;
pub mod reference;
pub mod scaling;

/// The recorded reference CartPole-v1 (Python) figure, raw environment steps/s: where and when
/// it was measured is [`reference::RECORDED_SOURCE`]; `bench env` measures gymnasium itself
/// when it can ([`reference::reference`]).
pub const REFERENCE_ENV_STEPS_PER_S: f64 = reference::RECORDED_STEPS_PER_S;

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
/// every episode end, on the calling thread; the ratio is to [`REFERENCE_ENV_STEPS_PER_S`].
pub fn env_throughput(min_seconds: f64) -> EnvThroughput {
    env_throughput_against(min_seconds, REFERENCE_ENV_STEPS_PER_S)
}

/// [`env_throughput`] with the ratio taken to `reference_steps_per_s`.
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
pub fn dynamics_throughput(d: &mut dyn Dynamics, seconds: f64) -> crate::Result<f64> {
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

/// Where [`load_average`] reads from instead of /proc/loadavg when set: a file in the same format.
/// For tests, which must see a busy (or an idle) machine whatever the real load is.
pub const LOADAVG_FILE_VAR: &str = "POLEBENCH_LOADAVG_FILE";

/// The 1-, 5- and 15-minute load averages, when the system exposes them (from /proc/loadavg, or
/// the file [`LOADAVG_FILE_VAR`] names).
pub fn load_average() -> Option<[f64; 3]> {
    let path = std::env::var_os(LOADAVG_FILE_VAR).unwrap_or_else(|| "/proc/loadavg".into());
    let text = std::fs::read_to_string(path).ok()?;
    let mut it = text.split_whitespace().map(|v| v.parse::<f64>().ok());
    Some([it.next()??, it.next()??, it.next()??])
}
