//! Seeded random streams. polebench never touches a global RNG: every consumer of randomness
//! derives its own ChaCha8 stream from the run seed and a stream name, so drawing more numbers in
//! one place (or on another thread) can never shift the numbers drawn anywhere else.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The named purposes randomness is used for. Each maps to a distinct ChaCha stream id.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// Network parameter initialisation.
    Init,
    /// Initial-state draws of environment number `i` in a vectorised rollout.
    EnvReset(u32),
    /// Action sampling during rollouts.
    Actions,
    /// Minibatch shuffles during the update.
    Minibatch,
    /// Anything used only by verification checks and benchmarks.
    Checks(u32),
    /// Statistical resampling (permutation tests, bootstrap).
    Stats(u32),
    /// Initial states of evaluation episode `i` (greedy evaluation after training).
    Eval(u32),
    /// Action sampling in episode `i` of a stochastic-policy basin estimate (`compare`).
    BasinSampling(u32),
    /// Robust training's nominal check: `0` draws its fixed start states, `1 + u` samples the
    /// actions of the check after update `u`.
    NominalCheck(u32),
    /// Robust training's random pushes on environment `i` of a vectorised rollout.
    Push(u32),
    /// Episode `i` of a robustness-profile measurement under a perturbed plant: its sensor
    /// noise and the time and sign of its push (`polebench_plants::cartpole::perturbed`).
    Perturbed(u32),
}

impl Stream {
    fn id(self) -> u64 {
        match self {
            Stream::Init => 1,
            Stream::Actions => 2,
            Stream::Minibatch => 3,
            Stream::EnvReset(i) => (1 << 32) | u64::from(i),
            Stream::Checks(i) => (2 << 32) | u64::from(i),
            Stream::Stats(i) => (3 << 32) | u64::from(i),
            Stream::Eval(i) => (4 << 32) | u64::from(i),
            Stream::BasinSampling(i) => (5 << 32) | u64::from(i),
            Stream::NominalCheck(i) => (6 << 32) | u64::from(i),
            Stream::Push(i) => (7 << 32) | u64::from(i),
            Stream::Perturbed(i) => (8 << 32) | u64::from(i),
        }
    }
}

/// The ChaCha8 generator for `stream` under run seed `seed`.
pub fn stream(seed: u64, which: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(which.id());
    rng
}

/// One standard normal draw by Box–Muller from two uniforms, cosine branch only (the second
/// variate is dropped so that every draw consumes the stream identically).
#[inline]
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    use rand::Rng;
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]: ln is finite
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_are_distinct_and_reproducible() {
        let a: u64 = stream(7, Stream::Actions).random();
        let b: u64 = stream(7, Stream::Minibatch).random();
        let a2: u64 = stream(7, Stream::Actions).random();
        let c: u64 = stream(7, Stream::EnvReset(0)).random();
        let d: u64 = stream(7, Stream::EnvReset(1)).random();
        assert_eq!(a, a2);
        assert_ne!(a, b);
        assert_ne!(c, d);
    }
}
