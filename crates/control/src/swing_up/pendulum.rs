//! Pendulum-v1's swing-up by energy shaping, switching to the upright LQR near the top.
//!
//! **Source**: K. J. Åström and K. Furuta, "Swinging up a pendulum by energy control",
//! *Automatica* 36 (2000), 287–295. Their pendulum is driven by its pivot's acceleration; the
//! idea carries over to a torque at the pivot unchanged. Pendulum-v1's rod
//! (`(m·l²/3)·θ̈ = m·g·(l/2)·sin θ + u`, θ from the upright) has the energy
//! `E = ½·(m·l²/3)·θ̇² + m·g·(l/2)·cos θ` ([`polebench_plants::pendulum::energy`]), and along its
//! motion
//!
//! ```text
//! dE/dt = (m·l²/3)·θ̇·θ̈ − m·g·(l/2)·sin θ·θ̇ = u·θ̇.
//! ```
//!
//! The upright at rest has `E_top = m·g·l/2`, and the homoclinic orbit through it is the level
//! set `E = E_top`. With `V = ½·(E − E_top)²` the law `u = k·(E_top − E)·θ̇` gives
//! `dV/dt = −k·(E − E_top)²·θ̇² ≤ 0`: the energy approaches the orbit's. Saturated at the torque
//! limit (as Åström & Furuta saturate theirs, `u = sat_{u_max}(k·(E_top − E)·θ̇)`), the energy still moves
//! toward `E_top` whenever `θ̇ ≠ 0`, at most `u_max·|θ̇|` per second; for large `k` the law is
//! their sign form `u_max·sign((E_top − E)·θ̇)`, the fastest the actuator allows. Pendulum-v1's
//! 2 N·m is below the 5 N·m gravity torque of the horizontal rod, so the energy is pumped over
//! several swings.
//!
//! The rest state at the bottom is an equilibrium of the law (`θ̇ = 0`, so `u = 0`); Åström &
//! Furuta start from a small perturbation. Here a state at exactly zero speed below the orbit
//! gets the full torque in the positive sense, which is that perturbation.
//!
//! The orbit reaches the upright only in infinite time, so near the top the law hands over to
//! the LQR of the plant's own step at the upright ([`crate::lqr::upright`], `Q = I`, `R = 1`,
//! clipped at the torque limit) inside the switching region `x̃ᵀ·P·x̃ ≤ c`, where `x̃` is the
//! state with its angle wrapped into `[−π, π)` and `P` the Riccati solution: a level set of
//! LQR's own cost-to-go, so the region is the ellipse LQR's quadratic model is surest on. That
//! the clipped LQR holds the plant from every point of it is measured, not assumed
//! ([`crate::checks::swing_up`]).

use crate::lqr::upright::{self, UprightLqr};
use crate::Controller;
use polebench_core::Result;
use polebench_plants::pendulum::{angle_normalize, energy, Pendulum, State};
use polebench_plants::Action;

/// The energy law's gain `k` (1/(J·s)): it saturates over most of the swing, so the law is
/// close to the sign form far from the orbit and proportional near it. Measured on Pendulum-v1
/// at [`SWITCH_LEVEL`], every `k` from 0.5 to 20 swings up from rest and from all of the 21 × 21
/// grid of [`crate::checks::swing_up::pendulum`]; at 0.3 the energy creeps up to the orbit's
/// from below and the pendulum never crosses into the switching region.
pub const GAIN: f64 = 2.0;

/// The switching level `c` of `x̃ᵀ·P·x̃ ≤ c` for Pendulum-v1's LQR at `Q = I`, `R = 1`
/// (`P ≈ [[285, 61], [61, 16]]`, an ellipse of half-widths 0.61 rad and 2.5 rad/s). The clipped
/// LQR was measured to hold its whole ellipse up to a level between 35 and 40 (check P-SU3
/// re-measures it at this level on every run); 20 leaves a margin of about half. At levels of 10
/// and below the swing-up failed for some gains `k` in [0.5, 5]: the sampled orbit steps over
/// the smaller ellipse without landing inside it.
pub const SWITCH_LEVEL: f64 = 20.0;

/// The energy-shaping swing-up with its LQR catch.
#[derive(Clone, Debug)]
pub struct EnergyShaping {
    plant: Pendulum,
    lqr: UprightLqr<2>,
    gain: f64,
    switch_level: f64,
    e_top: f64,
}

impl EnergyShaping {
    /// The controller of `plant` with gain `gain`, switching to the LQR (`Q = I`, `R = 1`) at cost
    /// level `switch_level`.
    pub fn new(plant: &Pendulum, gain: f64, switch_level: f64) -> Result<Self> {
        let lqr = upright::design(plant, [0.0; 2], 0.0, [1.0; 2], 1.0)?;
        let e_top = energy(plant.params(), &[0.0, 0.0]);
        Ok(EnergyShaping { plant: *plant, lqr, gain, switch_level, e_top })
    }

    /// Pendulum-v1's controller at [`GAIN`] and [`SWITCH_LEVEL`].
    pub fn nominal(plant: &Pendulum) -> Result<Self> {
        EnergyShaping::new(plant, GAIN, SWITCH_LEVEL)
    }

    /// The LQR it switches to.
    pub fn lqr(&self) -> &UprightLqr<2> {
        &self.lqr
    }

    /// The switching level `c`.
    pub fn switch_level(&self) -> f64 {
        self.switch_level
    }

    /// LQR's cost-to-go `x̃ᵀ·P·x̃` at `s`, its angle wrapped into `[−π, π)` (θ itself is never
    /// wrapped by the plant and grows by 2π a turn).
    pub fn cost_to_go(&self, s: &State) -> f64 {
        let x = wrapped(s);
        let p = &self.lqr.p;
        x[0] * (p[0][0] * x[0] + p[0][1] * x[1]) + x[1] * (p[1][0] * x[0] + p[1][1] * x[1])
    }

    /// Whether `s` is inside the switching region, where LQR acts.
    pub fn in_switch_region(&self, s: &State) -> bool {
        self.cost_to_go(s) <= self.switch_level
    }

    /// The energy law's torque at `s`, saturated at the limit.
    pub fn energy_input(&self, s: &State) -> f64 {
        let u_max = self.plant.params().max_torque;
        let deficit = self.e_top - energy(self.plant.params(), s);
        // The rest state below the orbit is the law's equilibrium; the positive push leaves it.
        let speed = if s[1] == 0.0 && deficit > 0.0 { 1.0 } else { s[1] };
        (self.gain * deficit * speed).clamp(-u_max, u_max)
    }

    /// The torque the controller applies at `s`.
    pub fn input(&self, s: &State) -> f64 {
        if self.in_switch_region(s) {
            let u_max = self.plant.params().max_torque;
            self.lqr.input(&wrapped(s)).clamp(-u_max, u_max)
        } else {
            self.energy_input(s)
        }
    }
}

/// `s` with its angle wrapped into `[−π, π)` by gymnasium's own `angle_normalize`.
pub fn wrapped(s: &State) -> State {
    [angle_normalize(s[0]), s[1]]
}

impl Controller<State> for EnergyShaping {
    fn name(&self) -> String {
        "energy shaping + LQR".into()
    }
    fn act(&self, s: &State) -> Action {
        Action::Force(self.input(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use polebench_plants::Plant;
    use std::f64::consts::PI;

    /// `dE/dt = u·θ̇`: over one step from a state below the orbit, the energy law's torque raises
    /// the energy and its opposite lowers it; it saturates at the limit and leaves the rest state
    /// in the positive sense.
    #[test]
    fn the_energy_law_pumps_toward_the_top() {
        let plant = Pendulum::default();
        let c = EnergyShaping::nominal(&plant).unwrap();
        let e = |s: &State| energy(plant.params(), s);
        for s in [[2.5, 1.0], [-2.0, -0.5], [PI - 0.3, 2.0]] {
            let u = c.energy_input(&s);
            assert!(u * s[1] > 0.0, "{s:?}: {u}");
            assert!(e(&plant.step(&s, u)) > e(&plant.step(&s, -u)), "{s:?}");
        }
        // Above the orbit it brakes.
        assert!(c.energy_input(&[0.5, 7.0]) < 0.0);
        assert_eq!(c.energy_input(&[PI - 0.3, 5.0]), 2.0);
        assert_eq!(c.energy_input(&[PI, 0.0]), 2.0);
    }

    /// The switching region is a level set of LQR's cost with the angle wrapped: a state a turn
    /// away from one inside is inside, and the LQR's torque there is the same.
    #[test]
    fn the_switching_region_wraps_the_angle() {
        let plant = Pendulum::default();
        let c = EnergyShaping::nominal(&plant).unwrap();
        let s = [0.1, -0.3];
        let turned = [0.1 + 4.0 * PI, -0.3];
        assert!(c.in_switch_region(&s) && c.in_switch_region(&turned));
        assert!((c.input(&s) - c.input(&turned)).abs() < 1e-12);
        assert!((c.input(&s) - c.lqr().input(&s).clamp(-2.0, 2.0)).abs() < 1e-15);
        assert!(!c.in_switch_region(&[PI, 0.0]));
        assert!((c.cost_to_go(&[0.0, 0.0])).abs() < 1e-300);
    }
}
