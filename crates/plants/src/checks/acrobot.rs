//! Acrobot-v1's checks: bit-exactness against gymnasium 1.4.0's recorded trajectories, and the
//! book dynamics (`_dsdt`) against the links' own mechanics, written apart from it.
//!
//! - **A1** replays every recorded trajectory ([`crate::checks::acrobot_reference`]): every bit.
//! - **A2** integrates `_dsdt` with no torque by RK4 at a step of 1 ms for 10 s from random
//!   starts and holds the energy of [`crate::acrobot::energy`] (the links' kinetic and potential
//!   energy from their geometry) to its start: a term of `_dsdt` wrong or missing is a force the
//!   energy does not know, and the energy drifts. **A2m** measures the same drift under the
//!   plant's own step (gymnasium's 0.2 s RK4), held to no bound.
//! - **A3** compares `_dsdt`'s mass matrix `[[d₁, d₂], [d₂, m₂ l_c2² + I₂]]` with the Hessian of
//!   the kinetic energy in the speeds (exact by polarisation, `T` being quadratic in them).
//! - **A4** holds that matrix positive definite (its smaller eigenvalue above 0).
//! - **A5** compares `_dsdt`'s accelerations with the Euler–Lagrange equations
//!   `M(q) q̈ + Ṁ q̇ − ∂T/∂q + ∂V/∂q = (0, τ)`, every derivative a central difference of `T`, `V`
//!   and `M`, solved for `q̈`.
//!
//! A2–A5 run on Acrobot-v1 and on a plant with every constant different (masses, lengths,
//! centres, inertias), where a symbol taken for another would show; each figure is the worse of
//! the two.

use super::Check;
use crate::acrobot::{
    dsdt, energy, kinetic_energy, mass_matrix, potential_energy, rk4, Acrobot, Params, State,
};
use crate::checks::acrobot_reference::{reference_cases, replay};
use crate::plant::Plant;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// A2's integration: step, duration and starts.
pub const ENERGY_STEP: f64 = 1e-3;
pub const ENERGY_SECONDS: f64 = 10.0;
pub const ENERGY_STARTS: usize = 8;
/// A2's bound on `max |E(t) − E(0)|`, as a fraction of the plants' energy scale
/// ([`energy_scale`]). RK4's error at 1 ms is of order 1e−12 of it; a wrong term gives order 1.
pub const ENERGY_TOLERANCE: f64 = 1e-9;
/// A3's bound on the largest entry difference relative to the matrix's largest entry.
pub const MASS_TOLERANCE: f64 = 1e-12;
/// A5's states, the finite-difference step and the bound on `|Δq̈| / max(|q̈|, 1 rad/s²)`.
pub const ACCEL_STATES: usize = 200;
pub const FD_STEP: f64 = 1e-5;
pub const ACCEL_TOLERANCE: f64 = 1e-6;

/// Every constant different from the others and from Acrobot-v1's.
pub fn asymmetric() -> Params {
    Params {
        link_length_1: 1.2,
        link_length_2: 0.9,
        link_mass_1: 1.3,
        link_mass_2: 0.7,
        link_com_pos_1: 0.45,
        link_com_pos_2: 0.6,
        link_moi_1: 0.9,
        link_moi_2: 1.1,
        gravity: 9.81,
        ..Params::default()
    }
}

fn plants() -> [Acrobot; 2] {
    [Acrobot::default(), Acrobot::new(asymmetric())]
}

/// The energy the potential can trade: `g (m₁ l_c1 + m₂ (l₁ + l_c2))`, from hanging to upright.
pub fn energy_scale(p: &Params) -> f64 {
    p.gravity * (p.link_mass_1 * p.link_com_pos_1 + p.link_mass_2 * (p.link_length_1 + p.link_com_pos_2))
}

/// A state with both angles anywhere in `[−π, π)` and speeds in `[−w1, w1)`, `[−w2, w2)`.
fn random_state(rng: &mut ChaCha8Rng, w1: f64, w2: f64) -> State {
    let mut u = |half: f64| half * (2.0 * rng.random::<f64>() - 1.0);
    [u(PI), u(PI), u(w1), u(w2)]
}

/// Every check, in table order.
pub fn run_all() -> Vec<Check> {
    vec![
        reference(),
        energy_conservation(),
        energy_drift_of_the_step(),
        mass_matrix_check(),
        positive_definite(),
        accelerations(),
    ]
}

/// A1: every recorded trajectory, every bit.
pub fn reference() -> Check {
    let what = "Acrobot-v1 against gymnasium 1.4.0's recorded trajectories: state, float32 observation, reward, flags";
    let cases = match reference_cases() {
        Ok(c) => c,
        Err(e) => {
            return Check::new("A1", what, format!("fixture unreadable: {e}"), "every bit equal", false)
        }
    };
    let plant = Acrobot::default();
    let steps: usize = cases.iter().map(|c| c.actions.len()).sum();
    let failed: Vec<String> = cases
        .iter()
        .filter_map(|c| replay(&plant, c).map(|m| format!("{} at step {}", c.name, m.step)))
        .collect();
    let measured = if failed.is_empty() {
        format!("{} cases, {steps} steps, every bit equal", cases.len())
    } else {
        format!("{} of {} cases differ, first: {}", failed.len(), cases.len(), failed.join("; "))
    };
    Check::new("A1", what, measured, "every bit equal", failed.is_empty() && !cases.is_empty())
        .with_value(failed.len() as f64)
}

/// `max |E(t) − E(0)| / scale` over `steps` steps of `step` from `s`.
fn worst_drift(p: &Params, s: State, steps: usize, step: impl Fn(&State) -> State) -> f64 {
    let e0 = energy(p, &s);
    let scale = energy_scale(p);
    let mut s = s;
    let mut worst = 0.0f64;
    for _ in 0..steps {
        s = step(&s);
        worst = worst.max((energy(p, &s) - e0).abs() / scale);
    }
    worst
}

/// A2: no torque, `_dsdt` by RK4 at [`ENERGY_STEP`]; no wrap and no speed bound.
pub fn energy_conservation() -> Check {
    let mut rng = ChaCha8Rng::seed_from_u64(0xac20);
    let steps = (ENERGY_SECONDS / ENERGY_STEP).round() as usize;
    let mut worst = 0.0f64;
    for plant in plants() {
        let p = Params { dt: ENERGY_STEP, ..*plant.params() };
        for _ in 0..ENERGY_STARTS {
            let s = random_state(&mut rng, 3.0, 6.0);
            worst = worst.max(worst_drift(&p, s, steps, |s| rk4(&p, plant.coefficients(), s, 0.0)));
        }
    }
    Check::at_most(
        "A2",
        "energy conserved with no torque: _dsdt by RK4 at 1 ms for 10 s, 8 random starts on 2 plants, max |ΔE| / (g·(m₁l_c1 + m₂(l₁+l_c2)))",
        worst,
        ENERGY_TOLERANCE,
    )
}

/// A2m: the same drift under Acrobot-v1's own step (0.2 s) for 500 steps from θ₁ = 1 rad at
/// rest (the speeds stay well inside their bounds, and wrapping leaves the energy as it is).
pub fn energy_drift_of_the_step() -> Check {
    let plant = Acrobot::default();
    let worst = worst_drift(plant.params(), [1.0, 0.0, 0.0, 0.0], 500, |s| plant.step(s, 0.0));
    Check::measurement(
        "A2m",
        "energy drift of Acrobot-v1's own step (RK4 at 0.2 s, wrap, bounds), no torque, 500 steps from θ₁ = 1 rad",
        format!("max |ΔE| / scale {worst:.3e}"),
        worst,
    )
}

/// The mass matrix as the Hessian of `T` in the speeds at angles `(θ₁, θ₂)`: `T` is quadratic
/// in them, so `M₁₁ = 2T(e₁)`, `M₂₂ = 2T(e₂)`, `M₁₂ = T(e₁ + e₂) − T(e₁) − T(e₂)`.
pub fn mass_from_kinetic_energy(p: &Params, theta1: f64, theta2: f64) -> [[f64; 2]; 2] {
    let t = |w1: f64, w2: f64| kinetic_energy(p, &[theta1, theta2, w1, w2]);
    let (t1, t2) = (t(1.0, 0.0), t(0.0, 1.0));
    let m12 = t(1.0, 1.0) - t1 - t2;
    [[2.0 * t1, m12], [m12, 2.0 * t2]]
}

/// `_dsdt`'s mass matrix of `plant` at `θ₂`.
fn dsdt_mass(plant: &Acrobot, theta2: f64) -> [[f64; 2]; 2] {
    let (d1, d2, d22) = mass_matrix(plant.params(), plant.coefficients(), theta2);
    [[d1, d2], [d2, d22]]
}

/// A3: the worst relative entry difference over random angles.
pub fn mass_matrix_check() -> Check {
    let mut rng = ChaCha8Rng::seed_from_u64(0xac30);
    let mut worst = 0.0f64;
    for plant in plants() {
        for _ in 0..ACCEL_STATES {
            let s = random_state(&mut rng, 0.0, 0.0);
            let (a, b) = (dsdt_mass(&plant, s[1]), mass_from_kinetic_energy(plant.params(), s[0], s[1]));
            let big = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            let diff =
                a.iter().flatten().zip(b.iter().flatten()).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            worst = worst.max(diff / big);
        }
    }
    Check::at_most(
        "A3",
        "_dsdt's mass matrix against the Hessian of the links' kinetic energy, 200 random states on 2 plants (relative)",
        worst,
        MASS_TOLERANCE,
    )
}

/// The smaller eigenvalue of a symmetric 2×2 matrix.
fn min_eigenvalue(m: [[f64; 2]; 2]) -> f64 {
    let mean = 0.5 * (m[0][0] + m[1][1]);
    let half = 0.5 * (m[0][0] - m[1][1]);
    mean - (half * half + m[0][1] * m[0][1]).sqrt()
}

/// A4: the smaller eigenvalue of `_dsdt`'s mass matrix, over a sweep of θ₂ (it depends on
/// nothing else), positive.
pub fn positive_definite() -> Check {
    let mut lowest = f64::INFINITY;
    for plant in plants() {
        for i in 0..=720 {
            let theta2 = -PI + 2.0 * PI * i as f64 / 720.0;
            lowest = lowest.min(min_eigenvalue(dsdt_mass(&plant, theta2)));
        }
    }
    Check::new(
        "A4",
        "_dsdt's mass matrix symmetric positive definite: smallest eigenvalue over θ₂ ∈ [−π, π] on 2 plants",
        format!("{lowest:.4} kg·m²"),
        "> 0",
        lowest > 0.0,
    )
    .with_value(lowest)
}

/// `q̈` from the Euler–Lagrange equations of `T` and `V` alone, every derivative a central
/// difference of step [`FD_STEP`], under torque `tau` on the second joint.
pub fn lagrange_accelerations(p: &Params, s: &State, tau: f64) -> [f64; 2] {
    let h = FD_STEP;
    let at = |i: usize, d: f64| {
        let mut x = *s;
        x[i] += d;
        x
    };
    let central = |f: &dyn Fn(&State) -> f64, i: usize| (f(&at(i, h)) - f(&at(i, -h))) / (2.0 * h);
    let t = |x: &State| kinetic_energy(p, x);
    let v = |x: &State| potential_energy(p, x);
    let m = mass_from_kinetic_energy(p, s[0], s[1]);
    // Ṁ q̇ = Σₖ (∂M/∂qₖ) q̇ₖ q̇, each ∂M/∂qₖ a central difference.
    let mut mdot = [[0.0; 2]; 2];
    for k in 0..2 {
        let (up, down) = (at(k, h), at(k, -h));
        let (mu, md) =
            (mass_from_kinetic_energy(p, up[0], up[1]), mass_from_kinetic_energy(p, down[0], down[1]));
        for i in 0..2 {
            for j in 0..2 {
                mdot[i][j] += (mu[i][j] - md[i][j]) / (2.0 * h) * s[2 + k];
            }
        }
    }
    let qd = [s[2], s[3]];
    let rhs: Vec<f64> = (0..2)
        .map(|i| {
            let torque = if i == 1 { tau } else { 0.0 };
            torque - (mdot[i][0] * qd[0] + mdot[i][1] * qd[1]) + central(&t, i) - central(&v, i)
        })
        .collect();
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    [(m[1][1] * rhs[0] - m[0][1] * rhs[1]) / det, (m[0][0] * rhs[1] - m[1][0] * rhs[0]) / det]
}

/// A5: the worst `|Δq̈| / max(|q̈|, 1)` over random states (speeds up to the bounds) and the
/// three torques.
pub fn accelerations() -> Check {
    let mut rng = ChaCha8Rng::seed_from_u64(0xac50);
    let mut worst = 0.0f64;
    for plant in plants() {
        let p = plant.params();
        for _ in 0..ACCEL_STATES {
            let s = random_state(&mut rng, p.max_vel_1, p.max_vel_2);
            let tau = [-1.0, 0.0, 1.0][rng.random_range(0..3)];
            let fast = dsdt(p, plant.coefficients(), &s, tau);
            let slow = lagrange_accelerations(p, &s, tau);
            for (a, b) in [fast[2], fast[3]].iter().zip(slow) {
                worst = worst.max((a - b).abs() / a.abs().max(1.0));
            }
        }
    }
    Check::at_most(
        "A5",
        "_dsdt's accelerations against Euler–Lagrange by central differences of T and V, 200 random states on 2 plants (relative)",
        worst,
        ACCEL_TOLERANCE,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_check_passes_and_says_what_it_measured() {
        let checks = run_all();
        let ids: Vec<&str> = checks.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["A1", "A2", "A2m", "A3", "A4", "A5"]);
        for c in &checks {
            assert!(c.pass, "{} failed: {} (bound {})", c.id, c.measured, c.bound);
            eprintln!("{} {} | {}", c.id, c.measured, c.bound);
        }
    }

    /// The second formulations see a wrong term: the NIPS paper's θ̈₂ (the book's without
    /// `m₂ l₁ l_c2 θ̇₁² sin θ₂`) is far outside A5's bound, and a mass matrix without the first
    /// link's inertia far outside A3's.
    #[test]
    fn the_second_formulations_catch_a_wrong_term() {
        let p = Params::default();
        let k = crate::acrobot::Coefficients::of(&p);
        let mut worst_nips = f64::INFINITY;
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..50 {
            let s = random_state(&mut rng, 3.0, 6.0);
            if s[2].abs() < 1.0 || s[1].sin().abs() < 0.3 {
                continue;
            }
            let (d1, d2, d22) = mass_matrix(&p, &k, s[1]);
            let dropped = p.link_mass_2 * p.link_length_1 * p.link_com_pos_2 * s[2] * s[2] * s[1].sin();
            let book = dsdt(&p, &k, &s, 0.0)[3];
            let nips = book + dropped / (d22 - d2 * d2 / d1);
            let slow = lagrange_accelerations(&p, &s, 0.0)[1];
            assert!((book - slow).abs() / slow.abs().max(1.0) <= ACCEL_TOLERANCE);
            worst_nips = worst_nips.min((nips - slow).abs() / slow.abs().max(1.0));
        }
        assert!(worst_nips > 1e3 * ACCEL_TOLERANCE, "{worst_nips}");
        let no_i1 = Params { link_moi_1: 0.0, ..p };
        let m = mass_from_kinetic_energy(&no_i1, 0.4, -1.1);
        let (d1, _, _) = mass_matrix(&p, &k, -1.1);
        assert!((m[0][0] - d1).abs() / d1 > 1e6 * MASS_TOLERANCE);
    }
}
