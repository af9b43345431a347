//! Pendulum-v1's checks: bit-exactness against gymnasium's recorded trajectories and its
//! `angle_normalize`, then the dynamics checked on their own terms — the linearisation against
//! a finite difference of the step, the free swing's energy against what semi-implicit Euler
//! implies, the clips, and the cost's extremes against gymnasium's documentation.

use super::pendulum_reference::{angle_mismatches, first_mismatch, reference, Replay};
use super::Check;
use crate::pendulum::{energy, Params, Pendulum, State};
use crate::plant::Plant;
use polebench_core::rng::{stream, Stream};
use rand::Rng;

/// Every Pendulum-v1 check.
pub fn run_all() -> Vec<Check> {
    let mut out = bit_exact();
    out.push(linearisation());
    out.extend(energy_checks());
    out.push(torque_clip());
    out.push(speed_clip());
    out.push(cost_extremes());
    out
}

/// P1 and P2: every recorded step, and gymnasium's `angle_normalize` table.
fn bit_exact() -> Vec<Check> {
    let what = "every state, float32 observation and reward equal gymnasium 1.4.0's Pendulum-v1, bit for bit";
    let r = match reference() {
        Ok(r) => r,
        Err(e) => {
            let failed = |id, what| Check::new(id, what, e.to_string(), "0 differing", false);
            return vec![failed("P1", what), failed("P2", "angle_normalize")];
        }
    };
    let plant = Pendulum::default();
    let replay = Replay::of(&plant);
    let steps: usize = r.cases.iter().map(|c| c.actions.len()).sum();
    let missed: Vec<_> = r.cases.iter().filter_map(|c| first_mismatch(&replay, c)).collect();
    let measured = match missed.first() {
        None => format!("{} cases, {steps} steps: 0 differing", r.cases.len()),
        Some(m) => format!("{} of {} cases differ; first: {m}", missed.len(), r.cases.len()),
    };
    let p1 =
        Check::new("P1", what, measured, "0 differing", missed.is_empty()).with_value(missed.len() as f64);
    let angles = angle_mismatches(&r);
    let p2 = Check::new(
        "P2",
        "angle_normalize (Python's sign-of-divisor %) equals gymnasium's on inputs either side of ±π, ±3π, negatives",
        format!("{} inputs: {} differing", r.angle_normalize.len(), angles.len()),
        "0 differing",
        angles.is_empty(),
    )
    .with_value(angles.len() as f64);
    vec![p1, p2]
}

/// The step's Jacobians at a state, `(A, B)`.
pub type Jacobian = ([[f64; 2]; 2], [f64; 2]);

/// The largest relative error of a central finite difference of `plant`'s step against
/// `jacobian`, at the upright and at two states away from it.
pub fn jacobian_error(plant: &Pendulum, jacobian: impl Fn(&State) -> Jacobian) -> f64 {
    // ε = 1e-6 in the state: truncation O(ε²) ≈ 1e-13, rounding ≈ 2e-16/ε ≈ 2e-10 relative to
    // the entries. The torque enters linearly and 2⁻¹⁰ is exact in float32 (as is 3·2⁻¹⁰), so
    // its difference has rounding only.
    let (eps, eps_u) = (1e-6, 2f64.powi(-10));
    let rel = |fd: f64, exact: f64| (fd - exact).abs() / exact.abs();
    let mut worst = 0f64;
    for s in [[0.0, 0.0], [2.0, 1.0], [-0.7, -3.0]] {
        let (a, b) = jacobian(&s);
        for j in 0..2 {
            let (mut hi, mut lo) = (s, s);
            hi[j] += eps;
            lo[j] -= eps;
            let (sh, sl) = (plant.step(&hi, 0.0), plant.step(&lo, 0.0));
            for (i, row) in a.iter().enumerate() {
                worst = worst.max(rel((sh[i] - sl[i]) / (2.0 * eps), row[j]));
            }
        }
        let (uh, ul) = (plant.step(&s, eps_u), plant.step(&s, -eps_u));
        for (i, &bi) in b.iter().enumerate() {
            worst = worst.max(rel((uh[i] - ul[i]) / (2.0 * eps_u), bi));
        }
    }
    worst
}

/// P3: the linearisation LQR will use, against the step itself.
fn linearisation() -> Check {
    Check::at_most(
        "P3",
        "step Jacobians (A, B) from the equations vs a central finite difference of the step \
         (upright and two other states), max relative error",
        jacobian_error(&Pendulum::default(), |s| Pendulum::default().jacobian(s)),
        1e-7,
    )
}

/// The free swing from rest at `theta0` for `seconds` under no torque with period `dt`:
/// `(max |ΔE|, max |ΔẼ|, max |θ̇|, max |ΔE| over the second half / over the first)`, where
/// `Ẽ = E + (dt/2)·θ̇·τ_g` (τ_g = m·g·(l/2)·sin θ, the gravity torque) is semi-implicit Euler's
/// modified energy, conserved to O(dt²) where `E` is conserved to O(dt).
pub fn free_swing(theta0: f64, dt: f64, seconds: f64) -> (f64, f64, f64, f64) {
    let params = Params { dt, ..Params::default() };
    let plant = Pendulum::new(params);
    let modified = |s: &State| {
        energy(&params, s) + dt / 2.0 * s[1] * params.m * params.g * (params.l / 2.0) * s[0].sin()
    };
    let mut s: State = [theta0, 0.0];
    let (e0, m0) = (energy(&params, &s), modified(&s));
    let n = (seconds / dt).round() as usize;
    let (mut de, mut dm, mut vmax) = (0f64, 0f64, 0f64);
    let (mut first_half, mut second_half) = (0f64, 0f64);
    for t in 0..n {
        s = plant.step(&s, 0.0);
        let d = (energy(&params, &s) - e0).abs();
        de = de.max(d);
        dm = dm.max((modified(&s) - m0).abs());
        vmax = vmax.max(s[1].abs());
        if t < n / 2 {
            first_half = first_half.max(d);
        } else {
            second_half = second_half.max(d);
        }
    }
    (de, dm, vmax, second_half / first_half)
}

/// The starts of the free-swing checks: near the top (the largest swing, 7.7 rad/s at the
/// bottom, under the 8 rad/s clip), horizontal, and near the bottom.
const SWING_STARTS: [f64; 3] = [0.3, std::f64::consts::FRAC_PI_2, std::f64::consts::PI - 0.3];

/// P4–P6: the energy of the free swing, bounded and of the integrator's orders.
fn energy_checks() -> Vec<Check> {
    let dt = Params::default().dt;
    let seconds = 100.0;
    let (mut order_e, mut order_m, mut growth, mut vmax) = (Vec::new(), Vec::new(), 0f64, 0f64);
    for th in SWING_STARTS {
        let full = free_swing(th, dt, seconds);
        let half = free_swing(th, dt / 2.0, seconds);
        order_e.push((full.0 / half.0).log2());
        order_m.push((full.1 / half.1).log2());
        growth = growth.max(full.3);
        vmax = vmax.max(full.2);
    }
    let range = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let (e_lo, e_hi) = range(&order_e);
    let (m_lo, m_hi) = range(&order_m);
    let clip_free = vmax < Params::default().max_speed;
    vec![
        Check::new(
            "P4",
            "free swing (3 starts from rest, 100 s, u = 0): no drift — max |ΔE| over the second half \
             / over the first (semi-implicit Euler's energy error is a bounded oscillation)",
            format!("{growth:.3}"),
            "≤ 1.10",
            growth <= 1.10,
        )
        .with_value(growth),
        Check::new(
            "P5",
            "free swing: observed order of max |ΔE| between dt = 0.05 and 0.025 (first order: the \
             error term is (dt/2)·θ̇·τ_g)",
            format!("{e_lo:.3} to {e_hi:.3}"),
            "0.9 to 1.2",
            e_lo >= 0.9 && e_hi <= 1.2,
        )
        .with_value(e_lo),
        Check::new(
            "P6",
            "free swing: observed order of the modified energy E + (dt/2)·θ̇·τ_g (second order), the \
             speed clip never engaged",
            format!("{m_lo:.3} to {m_hi:.3}, max |θ̇| {vmax:.3}"),
            "1.9 to 2.2, |θ̇| < 8",
            m_lo >= 1.9 && m_hi <= 2.2 && clip_free,
        )
        .with_value(m_lo),
    ]
}

fn same(a: &State, b: &State) -> bool {
    a.map(f64::to_bits) == b.map(f64::to_bits)
}

/// P7: torques beyond the limit act as the limit, and those within it do not.
fn torque_clip() -> Check {
    let plant = Pendulum::default();
    let mut rng = stream(31, Stream::Checks(0));
    let (mut n, mut bad) = (0, 0);
    for _ in 0..1000 {
        let s: State = [rng.random_range(-4.0..4.0), rng.random_range(-6.0..6.0)];
        let (top, bottom) = (plant.step(&s, 2.0), plant.step(&s, -2.0));
        for u in [3.0, 1e6, 1e300, f64::INFINITY, 2.0000001] {
            n += 2;
            bad += usize::from(!same(&plant.step(&s, u), &top))
                + usize::from(!same(&plant.step(&s, -u), &bottom));
        }
        let inside = rng.random_range(-1.99..1.99);
        n += 1;
        bad += usize::from(same(&plant.step(&s, inside), &top) || same(&plant.step(&s, inside), &bottom));
    }
    Check::new(
        "P7",
        "torque clip: |u| > 2 (3, 1e6, 1e300, ∞) steps as ±2 bit for bit; |u| < 2 steps otherwise",
        format!("{bad} of {n} steps wrong"),
        "0 wrong",
        bad == 0,
    )
    .with_value(bad as f64)
}

/// P8: the speed never leaves ±8, and a step that would leave it ends exactly on it.
fn speed_clip() -> Check {
    let plant = Pendulum::default();
    let p = *plant.params();
    let mut rng = stream(31, Stream::Checks(1));
    let (mut clipped, mut bad) = (0, 0);
    for _ in 0..10_000 {
        let s: State = [rng.random_range(-4.0..4.0), rng.random_range(-8.0..=8.0)];
        let u = rng.random_range(-2.0..=2.0);
        let next = plant.step(&s, u);
        let free = s[1] + (1.5 * p.g / p.l * s[0].sin() + 3.0 * u) * p.dt;
        if free.abs() > p.max_speed + 1e-9 {
            clipped += 1;
            bad += usize::from(next[1] != p.max_speed.copysign(free) || next[0] != s[0] + next[1] * p.dt);
        }
        bad += usize::from(next[1].abs() > p.max_speed);
    }
    Check::new(
        "P8",
        "speed clip: 10 000 random steps never leave |θ̇| ≤ 8; a step whose unclipped θ̇ exceeds 8 ends \
         on ±8, with θ advanced by ±8·dt",
        format!("{bad} wrong, {clipped} steps clipped"),
        "0 wrong, some clipped",
        bad == 0 && clipped > 100,
    )
    .with_value(bad as f64)
}

/// P9: gymnasium documents the reward's range as [−16.2736044, 0].
fn cost_extremes() -> Check {
    let plant = Pendulum::default();
    let pi = std::f64::consts::PI;
    let worst = plant.reward(&[pi, 8.0], &[pi, 8.0], 2.0, false);
    let best = plant.reward(&[0.0, 0.0], &[0.0, 0.0], 0.0, false);
    let err = (worst + 16.2736044).abs().max(best.abs());
    Check::at_most(
        "P9",
        "reward at (π, 8 rad/s, 2 N·m) vs gymnasium's documented minimum −16.2736044 (7 decimals), and 0 at rest upright",
        err,
        1e-7,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_check_passes() {
        let checks = run_all();
        assert_eq!(checks.len(), 9);
        for c in &checks {
            assert!(c.pass, "{} {}: {} (bound {})", c.id, c.what, c.measured, c.bound);
        }
    }

    /// The energy checks can fail: CartPole-style explicit Euler (the angle advanced with the
    /// old speed) drifts, and its modified energy is not second order.
    #[test]
    fn explicit_euler_would_fail_the_energy_checks() {
        let p = Params::default();
        let (al, h) = (1.5 * p.g / p.l, p.dt);
        let mut s: State = [0.3, 0.0];
        let e0 = energy(&p, &s);
        let mut first = 0f64;
        let mut second = 0f64;
        for t in 0..2000 {
            s = [s[0] + h * s[1], s[1] + h * al * s[0].sin()];
            let d = (energy(&p, &s) - e0).abs();
            if t < 1000 {
                first = first.max(d);
            } else {
                second = second.max(d);
            }
        }
        assert!(second / first > 1.10, "{first} {second}");
    }

    /// The finite difference tells a wrong Jacobian (another gravity's) from the right one.
    #[test]
    fn a_wrong_jacobian_is_noticed() {
        let plant = Pendulum::default();
        assert!(jacobian_error(&plant, |s| plant.jacobian(s)) < 1e-7);
        let other = Pendulum::new(Params { g: 9.81, ..Params::default() });
        assert!(jacobian_error(&plant, |s| other.jacobian(s)) > 1e-3);
    }
}
