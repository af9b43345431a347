//! Throughput measurements. Speed is measured here, never asserted in tests.

pub use polebench_plants::cartpole::throughput::{
    dynamics_throughput, env_throughput_against, EnvThroughput,
};

pub mod fastpath;
pub mod reference;
pub mod scaling;

/// The recorded reference CartPole-v1 (Python) figure, raw environment steps/s: where and when
/// it was measured is [`reference::RECORDED_SOURCE`]; `bench env` measures gymnasium itself
/// when it can ([`reference::reference`]).
pub const REFERENCE_ENV_STEPS_PER_S: f64 = reference::RECORDED_STEPS_PER_S;

/// Step one environment with uniformly random actions for at least `min_seconds`, resetting at
/// every episode end, on the calling thread; the ratio is to [`REFERENCE_ENV_STEPS_PER_S`].
pub fn env_throughput(min_seconds: f64) -> EnvThroughput {
    env_throughput_against(min_seconds, REFERENCE_ENV_STEPS_PER_S)
}
