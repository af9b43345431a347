//! What the double cart-pole's own sines and cosines ([`super::trig`]) buy: raw RK4 steps per
//! second on the calling thread with them and with libm's, interleaved so that both sides see
//! the same machine load. `polebench bench env --plant double-cartpole` prints it.

use super::dynamics::{rk4_step_with, Trig};
use super::{trig, DoubleCartPole, Params, State};
use crate::Plant;
use polebench_core::rng::{stream, Stream};
use rand::Rng;
use std::time::Instant;

/// Steps per second of each side, and the polynomials' ratio to libm.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TrigRates {
    pub polynomial_steps_per_s: f64,
    pub libm_steps_per_s: f64,
    pub ratio: f64,
    /// Rounds each side ran, alternating.
    pub rounds: u32,
}

/// Steps of one round: episodes from the reset distribution under random ±F forces (drawn
/// beforehand), a new start at every termination or at 500 steps.
fn round(p: &Params, starts: &[State], forces: &[f64], sin_cos: impl Fn(f64) -> (f64, f64) + Copy) -> u64 {
    let mut steps = 0u64;
    for start in starts {
        let mut s = *start;
        for (t, &f) in forces.iter().enumerate() {
            s = rk4_step_with(p, &s, f, Trig::with(&s, sin_cos), sin_cos);
            steps += 1;
            if p.is_terminal(&s) || t + 1 == super::MAX_EPISODE_STEPS as usize {
                break;
            }
        }
    }
    std::hint::black_box(steps)
}

/// Alternate rounds of each side for at least `seconds` in all.
pub fn trig_rates(seconds: f64) -> TrigRates {
    let plant = DoubleCartPole::default();
    let p = plant.params;
    let mut rng = stream(0, Stream::Actions);
    let forces: Vec<f64> = (0..super::MAX_EPISODE_STEPS)
        .map(|_| if rng.random::<bool>() { p.force_mag } else { -p.force_mag })
        .collect();
    let dist = plant.reset_distribution();
    let mut reset = stream(0, Stream::EnvReset(0));
    let starts: Vec<State> = (0..20_000).map(|_| dist.sample(&mut reset)).collect();
    let (mut poly, mut libm) = ((0u64, 0.0f64), (0u64, 0.0f64));
    let mut rounds = 0;
    let start = Instant::now();
    while rounds == 0 || start.elapsed().as_secs_f64() < seconds {
        let t = Instant::now();
        poly.0 += round(&p, &starts, &forces, trig::sin_cos);
        poly.1 += t.elapsed().as_secs_f64();
        let t = Instant::now();
        libm.0 += round(&p, &starts, &forces, trig::libm_sin_cos);
        libm.1 += t.elapsed().as_secs_f64();
        rounds += 1;
    }
    let (a, b) = (poly.0 as f64 / poly.1, libm.0 as f64 / libm.1);
    TrigRates { polynomial_steps_per_s: a, libm_steps_per_s: b, ratio: a / b, rounds }
}
