//! The double cart-pole's three verification checks, each measured in the run and held to a
//! stated bound:
//! - D1: with no force, RK4 at a small step conserves the mechanical energy (computed from the
//!   centres' velocities, not from the mass matrix);
//! - D2: the closed form agrees with a second, independent formulation, Newton–Euler on free
//!   bodies ([`newton_euler`]), at random states and forces;
//! - D3: as pole 2's mass tends to 0 the cart and pole 1 move as CartPole-v1's cart-pole
//!   ([`crate::cartpole`]'s own derivative), the difference shrinking in proportion to the mass.
//!
//! Each check is written over an acceleration function, so the tests can hand it a plant with
//! one term deliberately wrong and see it fail.

pub mod newton_euler;

use super::Check;
use crate::cartpole;
use crate::double_cartpole::dynamics::rk4;
use crate::double_cartpole::{accelerations, energy, Params, State};
use polebench_core::rng::{stream, Stream};
use rand::Rng;

/// `(ẍ, θ̈₁, θ̈₂)` at a state under a force: the formula a check checks.
type Accel = fn(&Params, &State, f64) -> [f64; 3];

/// Seed of the checks' random states (the same states every run).
const CHECK_SEED: u64 = 1983;
/// The check stream of the random states D2 and D3 draw.
const STATES_STREAM: u32 = 3110;
/// Random states D2 and D3 compare at.
pub const STATES: usize = 1000;

/// D1's integration step and duration, s.
pub const ENERGY_STEP: f64 = 1e-4;
pub const ENERGY_SECONDS: f64 = 3.0;
/// D1's bound on the largest relative energy drift: twenty times what RK4's h⁴ truncation
/// error leaves at this step (about 5e−12), and nine orders below the drift of the wrong
/// formulas the tests try (0.4 and more).
pub const ENERGY_BOUND: f64 = 1e-10;
/// D1's range for the drift at twice the step over the drift at the step: 2⁴ = 16 for RK4's
/// error, within a factor of 2.
pub const ENERGY_RATIO: (f64, f64) = (8.0, 32.0);
/// D2's bound on the largest absolute difference in any acceleration: about 2500 ulps of the
/// largest acceleration met (181 rad/s²); two float64 solves of the same well-conditioned
/// system by different routes agree to far fewer.
pub const NEWTON_EULER_BOUND: f64 = 1e-10;
/// D3's pole-2 masses, kg, and its bounds: on the difference per kilogram of pole 2, and on how
/// far that may wander from one mass to the next (relative). Pole 2's first-order effect on pole
/// 1 is its hinge force, m₂ (l₂θ̇₂² + g) ≤ 60 m₂ N at the states drawn, on an arm of 2l₁ = 1 m,
/// against pole 1's effective inertia m₁l₁²(4/3 − m₁/(M + m₁)) ≈ 0.031 kg·m²: about 2·10³ rad/s²
/// per kg, so 10⁴ per kg is that estimate with a margin of 5.
pub const REDUCTION_MASSES: [f64; 3] = [1e-3, 1e-6, 1e-9];
pub const SLOPE_BOUND: f64 = 1e4;
pub const PROPORTION_TOLERANCE: f64 = 0.1;

/// All three checks on the plant's closed form.
pub fn run_all() -> Vec<Check> {
    vec![check_energy(accelerations), check_newton_euler(accelerations), check_reduction(accelerations)]
}

/// D1's starts: far from the upright, with both poles swinging, tumbling and hanging.
fn energy_starts() -> [State; 5] {
    [
        [0.0, 0.0, 0.5, 0.0, -0.3, 0.0],
        [0.0, 1.0, 1.0, -2.0, 2.0, 3.0],
        [0.5, -0.5, 3.0, 1.0, -2.5, -1.0],
        [0.0, 0.0, 0.1, 5.0, 0.2, -5.0],
        [-1.0, 2.0, -1.5, 4.0, 1.5, -4.0],
    ]
}

/// The largest `|E(t) − E(0)| / |E(0)|` over `seconds` of RK4 at step `h` with no force, over
/// every start.
fn energy_drift(accel: Accel, h: f64, seconds: f64) -> f64 {
    let p = Params::default();
    let f = |s: &State| {
        let a = accel(&p, s, 0.0);
        [s[1], a[0], s[3], a[1], s[5], a[2]]
    };
    let steps = (seconds / h).round() as usize;
    let mut worst: f64 = 0.0;
    for s0 in energy_starts() {
        let e0 = energy(&p, &s0);
        let mut s = s0;
        for _ in 0..steps {
            s = rk4(f, &s, h);
            worst = worst.max((energy(&p, &s) - e0).abs() / e0.abs());
        }
    }
    worst
}

/// D1: the energy drift at [`ENERGY_STEP`], held to [`ENERGY_BOUND`], with the drift at twice
/// the step beside it: RK4's truncation error makes the ratio about 2⁴ = 16, while a wrong
/// formula's drift does not shrink with the step (ratio 1), so the ratio is held too.
fn check_energy(accel: Accel) -> Check {
    let drift = energy_drift(accel, ENERGY_STEP, ENERGY_SECONDS);
    let coarse = energy_drift(accel, 2.0 * ENERGY_STEP, ENERGY_SECONDS);
    let ratio = coarse / drift;
    let (lo, hi) = ENERGY_RATIO;
    Check::new(
        "D1",
        "energy with no force under RK4, dt = 1e−4 for 3 s from 5 starts far from upright (max |ΔE|/|E₀|)",
        format!("{drift:.3e} (at dt = 2e−4: {coarse:.3e}, ratio {ratio:.1})"),
        &format!("≤ {ENERGY_BOUND:.0e}, and the ratio in [{lo}, {hi}] (RK4's 2⁴)"),
        drift <= ENERGY_BOUND && (lo..=hi).contains(&ratio),
    )
    .with_value(drift)
}

/// D2 and D3's states and forces: anywhere on the track, both poles at any angle, speeds up to
/// 5 m/s and 10 rad/s, a force anywhere in [−F, F].
fn random_states() -> Vec<(State, f64)> {
    let mut rng = stream(CHECK_SEED, Stream::Checks(STATES_STREAM));
    let pi = std::f64::consts::PI;
    let f = Params::default().force_mag;
    (0..STATES)
        .map(|_| {
            let s = [
                rng.random_range(-2.4..2.4),
                rng.random_range(-5.0..5.0),
                rng.random_range(-pi..=pi),
                rng.random_range(-10.0..10.0),
                rng.random_range(-pi..=pi),
                rng.random_range(-10.0..10.0),
            ];
            (s, rng.random_range(-f..=f))
        })
        .collect()
}

/// The largest absolute difference between `accel` and Newton–Euler in any of the three
/// accelerations, and the largest acceleration met (the scale the difference is set against).
fn newton_euler_gap(accel: Accel) -> (f64, f64) {
    let p = Params::default();
    let (mut worst, mut scale): (f64, f64) = (0.0, 0.0);
    for (s, force) in random_states() {
        let a = accel(&p, &s, force);
        let b = newton_euler::accelerations(&p, &s, force);
        for i in 0..3 {
            worst = worst.max((a[i] - b[i]).abs());
            scale = scale.max(b[i].abs());
        }
    }
    (worst, scale)
}

/// D2: the closed form against Newton–Euler.
fn check_newton_euler(accel: Accel) -> Check {
    let (gap, scale) = newton_euler_gap(accel);
    let mut c = Check::at_most(
        "D2",
        "closed form vs Newton–Euler (free bodies, 7×7 Gaussian elimination), 1000 random states and forces, |θᵢ| ≤ π (max abs diff, m/s² or rad/s²)",
        gap,
        NEWTON_EULER_BOUND,
    );
    c.measured = format!("{gap:.3e} (largest acceleration {scale:.0})");
    c
}

/// The largest difference, at pole-2 mass `m2`, between the double cart-pole's cart and pole 1
/// and CartPole-v1's cart-pole at the same `[x, ẋ, θ₁, θ̇₁]`: in `(ẍ, θ̈₁)`, and in the state
/// after one control step (RK4 over τ of each plant's derivative).
fn reduction_gap(accel: Accel, m2: f64) -> (f64, f64) {
    let p = Params { masspole2: m2, ..Params::default() };
    let single = cartpole::Params::default();
    let (mut worst_acc, mut worst_step): (f64, f64) = (0.0, 0.0);
    for (s, force) in random_states() {
        let a = accel(&p, &s, force);
        let (xa, ta) = cartpole::accelerations(&single, &[s[0], s[1], s[2], s[3]], force);
        worst_acc = worst_acc.max((a[0] - xa).abs()).max((a[1] - ta).abs());
        let double = |s: &State| {
            let a = accel(&p, s, force);
            [s[1], a[0], s[3], a[1], s[5], a[2]]
        };
        let next = rk4(double, &s, p.tau);
        let next1 = rk4(
            |s: &cartpole::State| cartpole::derivative(&single, s, force),
            &[s[0], s[1], s[2], s[3]],
            p.tau,
        );
        for i in 0..4 {
            worst_step = worst_step.max((next[i] - next1[i]).abs());
        }
    }
    (worst_acc, worst_step)
}

/// D3: the reduction to CartPole-v1 as m₂ → 0. It passes when the difference per kilogram of
/// pole 2 is within [`SLOPE_BOUND`] at every mass and the same at every mass to within
/// [`PROPORTION_TOLERANCE`] of the smallest mass's (it shrinks in proportion to m₂), for the
/// accelerations and for the step alike. Its value is the acceleration difference at the
/// smallest mass.
fn check_reduction(accel: Accel) -> Check {
    let gaps: Vec<(f64, f64, f64)> = REDUCTION_MASSES
        .iter()
        .map(|&m| {
            let (a, s) = reduction_gap(accel, m);
            (m, a, s)
        })
        .collect();
    let proportional = |slope: fn(&(f64, f64, f64)) -> f64| {
        let last = slope(&gaps[gaps.len() - 1]);
        gaps.iter()
            .all(|g| slope(g) <= SLOPE_BOUND && ((slope(g) - last) / last).abs() <= PROPORTION_TOLERANCE)
    };
    let pass = proportional(|g| g.1 / g.0) && proportional(|g| g.2 / g.0);
    let each = gaps
        .iter()
        .map(|(m, a, s)| format!("m₂ {m:.0e} kg: {a:.3e} ({:.1}/kg), step {s:.3e} ({:.2}/kg)", a / m, s / m));
    let measured = each.collect::<Vec<_>>().join("; ");
    let bound = format!(
        "diff/m₂ ≤ {SLOPE_BOUND:.0e} per kg, and within {:.0} % of its value at 1e−9 kg",
        100.0 * PROPORTION_TOLERANCE
    );
    let mut c = Check::new(
        "D3",
        "reduction to CartPole-v1 as pole 2's mass → 0: (ẍ, θ̈₁) and one RK4 step vs cartpole's derivative, 1000 random states (max abs diff)",
        measured,
        &bound,
        pass,
    );
    c.value = Some(gaps[gaps.len() - 1].1);
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::double_cartpole::dynamics::{solve_sym3, system, Trig};

    /// The plant's closed form with one entry of `D q̈ = r` changed by `edit`.
    fn mutated(
        p: &Params,
        s: &State,
        force: f64,
        edit: fn(&Params, &State, &mut [f64; 6], &mut [f64; 3]),
    ) -> [f64; 3] {
        let (mut d, mut r) = system(p, s, force, Trig::of(s));
        edit(p, s, &mut d, &mut r);
        solve_sym3(&d, &r)
    }

    /// `k sin δ θ̇₁²` in pole 2's equation with its sign flipped (an m₂ term).
    fn flipped_coupling(p: &Params, s: &State, force: f64) -> [f64; 3] {
        mutated(p, s, force, |p, s, _, r| {
            let k = 2.0 * p.masspole2 * p.half_length1 * p.half_length2;
            r[2] -= 2.0 * k * (s[2] - s[4]).sin() * s[3] * s[3];
        })
    }

    /// Pole 1's inertia about the hinge as a point mass's, m₁l₁², not a rod's 4/3 m₁l₁² (an m₁
    /// term, which stays as m₂ → 0).
    fn point_mass_pole1(p: &Params, s: &State, force: f64) -> [f64; 3] {
        mutated(p, s, force, |p, _, d, _| d[3] -= p.masspole1 * p.half_length1 * p.half_length1 / 3.0)
    }

    /// Gravity's pull on pole 1 with its sign flipped.
    fn flipped_gravity(p: &Params, s: &State, force: f64) -> [f64; 3] {
        mutated(p, s, force, |p, s, _, r| {
            let a = (p.masspole1 + 2.0 * p.masspole2) * p.half_length1;
            r[1] -= 2.0 * a * p.gravity * s[2].sin();
        })
    }

    #[test]
    fn the_mutations_are_real_changes() {
        let p = Params::default();
        let s: State = [0.0, 0.3, 0.4, 2.0, -0.5, 1.5];
        let right = accelerations(&p, &s, 2.0);
        for wrong in [flipped_coupling as Accel, point_mass_pole1, flipped_gravity] {
            assert!(wrong(&p, &s, 2.0).iter().zip(right).any(|(a, b)| (a - b).abs() > 1e-3));
        }
    }

    #[test]
    fn all_three_pass_on_the_plant() {
        let checks = run_all();
        assert_eq!(checks.iter().map(|c| c.id.as_str()).collect::<Vec<_>>(), ["D1", "D2", "D3"]);
        for c in &checks {
            eprintln!("{} {} | {} | {}", c.id, c.what, c.measured, c.bound);
            assert!(c.pass, "{c:?}");
        }
    }

    #[test]
    fn energy_check_passes_and_shrinks_at_fourth_order() {
        let c = check_energy(accelerations);
        assert!(c.pass && c.value.unwrap() > 0.0, "{c:?}");
        // A relative drift means something only against an energy well away from zero.
        let p = Params::default();
        assert!(energy_starts().iter().all(|s| energy(&p, s).abs() > 0.5));
    }

    #[test]
    fn energy_check_catches_wrong_formulas() {
        for wrong in [flipped_coupling as Accel, point_mass_pole1, flipped_gravity] {
            let c = check_energy(wrong);
            assert!(!c.pass && c.value.unwrap() > 1e3 * ENERGY_BOUND, "{c:?}");
        }
    }

    #[test]
    fn newton_euler_check_passes_and_catches_wrong_formulas() {
        assert!(check_newton_euler(accelerations).pass);
        for wrong in [flipped_coupling as Accel, point_mass_pole1, flipped_gravity] {
            let c = check_newton_euler(wrong);
            assert!(!c.pass && c.value.unwrap() > 1e-3, "{c:?}");
        }
    }

    /// D3 fails on a wrong pole-1 term (it stays as m₂ → 0) and on a wrong m₂ term scaled up so
    /// that it no longer vanishes with m₂; a wrong m₂ term proper vanishes with m₂, which is
    /// D1's and D2's to catch.
    #[test]
    fn reduction_check_passes_and_catches_wrong_formulas() {
        let c = check_reduction(accelerations);
        assert!(c.pass, "{c:?}");
        for wrong in [point_mass_pole1 as Accel, flipped_gravity] {
            assert!(!check_reduction(wrong).pass, "{:?}", check_reduction(wrong));
        }
        fn stray_force(p: &Params, s: &State, force: f64) -> [f64; 3] {
            // A constant 1e−4 N on the cart whatever m₂ is: not proportional to m₂.
            mutated(p, s, force, |_, _, _, r| r[0] += 1e-4)
        }
        assert!(!check_reduction(stray_force).pass, "{:?}", check_reduction(stray_force));
        assert!(check_reduction(flipped_coupling).pass, "an m₂ term vanishes with m₂");
    }
}
