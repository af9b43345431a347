//! Pendulum-v1, the torque swing-up, bit for bit as gymnasium 1.4.0 computes it.
//!
//! **Equation source**: gymnasium 1.4.0, `gymnasium/envs/classic_control/pendulum.py`
//! (`PendulumEnv.step`, `_get_obs`, `angle_normalize`), run with numpy 2.4 (NEP 50 promotion).
//! θ is measured from the upright, counter-clockwise positive, and one step from `[θ, θ̇]` under
//! the action `a` is
//!
//! ```text
//! u     = clip(a, −max_torque, max_torque)                    float32
//! θ̇'    = clip(θ̇ + (3g/(2l)·sin θ + f32(3/(m·l²))·u)·dt, −max_speed, max_speed)
//! θ'    = θ + θ̇'·dt                                          (θ is never wrapped)
//! cost  = norm(θ)² + 0.1·θ̇² + f32(0.001)·u²,  reward = −cost   (of the state the step starts from)
//! obs   = f32([cos θ', sin θ', θ̇'])
//! norm(x) = ((x + π) mod 2π) − π, with Python's (numpy's) sign-of-divisor modulo
//! ```
//!
//! The integrator is semi-implicit Euler (velocity first, then the angle with the new
//! velocity), so the free swing's energy oscillates in a band of order `dt` rather than drifting.
//!
//! **What bit-exactness takes** (each checked against trajectories recorded from gymnasium,
//! `tests/fixtures/pendulum_v1_trajectories.json`):
//! - Gymnasium's action is a float32 array, and numpy keeps arithmetic between it and a Python
//!   float in float32 (NEP 50). So the clipped torque is a float32, and so are `3/(m·l²)·u` and
//!   `0.001·u²`, each constant first rounded from float64 to float32; the sums that add them to
//!   float64 terms widen them exactly. The plant's input is an `f64`: **it is rounded to float32
//!   first**, as gymnasium's float32 Box action would hold it, then clipped. Clipping and
//!   rounding commute (±max_torque is a float32), so an input outside the range is the limit.
//! - `x**2` on a numpy scalar is the C library's `pow(x, 2)` (`powf` for float32), which is not
//!   always the correctly rounded `x·x` (it differs on about 1 input in 1000). The cost calls the
//!   same `pow` and `powf` the reference does ([`square`], [`square_f32`]), so it matches on the
//!   C library the fixture was recorded with (glibc on x86-64); `sin`, `cos` and `fmod` are the
//!   C library's too. numpy's `%` calls `fmod`, and its float64 `sin` and `cos` agree with the C
//!   library's on every recorded angle (the recorder counts any that do not).
//! - `angle_normalize` is numpy's `%`: `fmod`, then the divisor added when the remainder's sign
//!   differs from the divisor's ([`angle_normalize`]).
//!
//! There is no termination; episodes are truncated at 200 steps, and start from
//! `U([−π, −1], [π, 1])`. A discrete action has no meaning here: [`crate::Env::step_action`]
//! refuses one, and [`plant::Pendulum`]'s `input` maps it to NaN so no other path can turn it
//! into a plausible torque.

pub mod plant;

pub use plant::{Pendulum, GOAL_ANGLE};

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::hint::black_box;

/// `[θ, θ̇]`: the angle from the upright (rad, never wrapped) and the angular speed (rad/s).
pub type State = [f64; 2];

/// The episode's step limit (gymnasium's `max_episode_steps` for Pendulum-v1).
pub const MAX_EPISODE_STEPS: u32 = 200;

/// The reset distribution's upper corner: `θ ∈ [−π, π]`, `θ̇ ∈ [−1, 1]`.
pub const RESET_HIGH: State = [PI, 1.0];

/// Pendulum-v1's constants, in one place. [`Params::default`] is gymnasium's `PendulumEnv()`
/// (its `g` argument defaults to 10.0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Gravity, m/s² (`g`).
    pub g: f64,
    /// The rod's mass, kg (`m`).
    pub m: f64,
    /// The rod's length, m (`l`); the pivot is at one end.
    pub l: f64,
    /// Control period, s (`dt`).
    pub dt: f64,
    /// The speed clip, rad/s (`max_speed`).
    pub max_speed: f64,
    /// The torque clip, N·m (`max_torque`; the action space is `[−max_torque, max_torque]`).
    pub max_torque: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params { g: 10.0, m: 1.0, l: 1.0, dt: 0.05, max_speed: 8.0, max_torque: 2.0 }
    }
}

/// `pow(x, 2)` from the C library, as a numpy float64 scalar's `x**2` computes it. The
/// exponent goes through `black_box` because the compiler would otherwise rewrite the call as
/// `x·x`, which rounds differently on about one input in a thousand.
#[inline]
pub fn square(x: f64) -> f64 {
    x.powf(black_box(2.0))
}

/// `powf(x, 2)` from the C library, as a numpy float32 scalar's `x**2` computes it (see
/// [`square`]).
#[inline]
pub fn square_f32(x: f32) -> f32 {
    x.powf(black_box(2.0))
}

/// numpy's (and Python's) float `a % b`: the remainder takes the divisor's sign. `fmod` first,
/// then `b` added when the signs differ; a zero remainder is a zero of `b`'s sign.
#[inline]
pub fn python_mod(a: f64, b: f64) -> f64 {
    let m = a % b;
    if m == 0.0 {
        0.0f64.copysign(b)
    } else if (b < 0.0) != (m < 0.0) {
        m + b
    } else {
        m
    }
}

/// gymnasium's `angle_normalize`: `((x + π) % (2π)) − π`, in `[−π, π)` up to rounding.
#[inline]
pub fn angle_normalize(x: f64) -> f64 {
    python_mod(x + PI, 2.0 * PI) - PI
}

/// `np.clip` on a float: NaN passes through, otherwise `min(max(x, lo), hi)` as numpy orders it.
#[inline]
fn clip64(x: f64, lo: f64, hi: f64) -> f64 {
    let y = if x.is_nan() || x > lo { x } else { lo };
    if y.is_nan() || y < hi {
        y
    } else {
        hi
    }
}

#[inline]
fn clip32(x: f32, lo: f32, hi: f32) -> f32 {
    let y = if x.is_nan() || x > lo { x } else { lo };
    if y.is_nan() || y < hi {
        y
    } else {
        hi
    }
}

/// The mechanical energy of a uniform rod of mass `m` and length `l` pivoted at one end (the
/// body gymnasium's dynamics describe: `θ̈ = 3g/(2l)·sin θ + 3/(m·l²)·u` is
/// `(m·l²/3)·θ̈ = m·g·(l/2)·sin θ + u`):
/// `E = ½·(m·l²/3)·θ̇² + m·g·(l/2)·cos θ`, zero with the rod horizontal, `m·g·l/2` at rest
/// upright.
pub fn energy(p: &Params, s: &State) -> f64 {
    let inertia = p.m * p.l * p.l / 3.0;
    0.5 * inertia * s[1] * s[1] + p.m * p.g * (p.l / 2.0) * s[0].cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Python's modulo on negative dividends, both zeros and the exact wraps (the fixture's
    /// table checks the same against gymnasium bit for bit).
    #[test]
    fn python_mod_takes_the_divisors_sign() {
        assert_eq!(python_mod(-1.0, 3.0), 2.0);
        assert_eq!(python_mod(1.0, -3.0), -2.0);
        assert_eq!(python_mod(-6.0, 3.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(python_mod(6.0, -3.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(angle_normalize(PI), -PI);
        assert_eq!(angle_normalize(-PI), -PI);
        // A tiny negative remainder plus 2π rounds to 2π itself: the result is π, not −π.
        assert_eq!(python_mod(-1e-300, 2.0 * PI), 2.0 * PI);
        assert!(python_mod(f64::NAN, 2.0).is_nan());
    }

    /// The clip passes NaN through and leaves values inside alone.
    #[test]
    fn clips_are_numpys() {
        assert_eq!(clip64(9.0, -8.0, 8.0), 8.0);
        assert_eq!(clip64(-9.0, -8.0, 8.0), -8.0);
        assert_eq!(clip64(-0.0, -8.0, 8.0).to_bits(), (-0.0f64).to_bits());
        assert!(clip64(f64::NAN, -8.0, 8.0).is_nan());
        assert_eq!(clip32(f32::INFINITY, -2.0, 2.0), 2.0);
        assert!(clip32(f32::NAN, -2.0, 2.0).is_nan());
    }

    /// `square` is the library's `pow`, not `x·x`: some inputs round differently. For this `x`,
    /// numpy's `np.float64(x)**2` on glibc x86-64 is the neighbour above the correctly rounded
    /// square (the exact square lies 0.0002 ulp from the midpoint between them).
    #[test]
    fn square_is_the_librarys_pow() {
        let x = -14.50798155696981f64;
        assert_eq!(square(x), 210.48152885737616);
        assert_eq!(x * x, 210.48152885737613);
        assert_eq!(square(3.0), 9.0);
    }
}
