//! The cart-pole linearised about upright, and its exact discretisation.
//!
//! Dropping second-order terms about the origin, with `M` the *total* mass (as the reference
//! study does) and `D = l·(4/3 − m/M)`:
//!
//! ```text
//! θ̈ = (g/D)·θ − F/(M·D)
//! ẍ = F/M − (m·l/M)·θ̈
//! ```
//!
//! Every acceleration in [`polebench_plants::cartpole::explicit_euler`] is evaluated at the old state, so that
//! step is exactly `s' = s + τ·f(s, F)` and its linearisation is exactly `Ad = I + τ·Ac`,
//! `Bd = τ·Bc` — no matrix exponential, no approximation beyond the linearisation itself.

use super::mat::{Mat4, Vec4};
use polebench_plants::cartpole::Params;

/// `D = l·(4/3 − m/M)`, the effective length in the linearised pole equation.
pub fn effective_length(p: &Params) -> f64 {
    p.length * (4.0 / 3.0 - p.masspole / p.total_mass)
}

/// Continuous-time `(Ac, Bc)` of `ṡ = Ac·s + Bc·F` about upright, derived by hand.
pub fn continuous(p: &Params) -> (Mat4, Vec4) {
    let m_total = p.total_mass;
    let d = effective_length(p);
    let th_th = p.gravity / d; // ∂θ̈/∂θ
    let th_f = -1.0 / (m_total * d); // ∂θ̈/∂F
    let ml_over_m = p.polemass_length / m_total;
    let ac = [
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, -ml_over_m * th_th, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, th_th, 0.0],
    ];
    let bc = [0.0, 1.0 / m_total - ml_over_m * th_f, 0.0, th_f];
    (ac, bc)
}

/// Discrete-time `(Ad, Bd)` of one explicit-Euler control step: `Ad = I + τ·Ac`, `Bd = τ·Bc`.
pub fn discrete(p: &Params) -> (Mat4, Vec4) {
    let (ac, bc) = continuous(p);
    let mut ad = ac;
    for (i, row) in ad.iter_mut().enumerate() {
        for x in row.iter_mut() {
            *x *= p.tau;
        }
        row[i] += 1.0;
    }
    let bd = bc.map(|b| p.tau * b);
    (ad, bd)
}
