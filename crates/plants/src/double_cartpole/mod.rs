//! The double inverted pendulum on a cart (`polebench/DoubleCartPole-v0`): CartPole-v1's cart
//! with two equal uniform poles stacked on it, pole 1 hinged on the cart and pole 2 hinged at
//! the top of pole 1. The equations of motion are derived by hand in
//! `docs/plants/double_cartpole.md` (Lagrangian, the 3×3 mass matrix, its adjugate solve);
//! [`dynamics`] is that closed form and the RK4 step, [`plant::DoubleCartPole`] the plant behind
//! the [`crate::Plant`] trait.
//!
//! State is `[x, ẋ, θ₁, θ̇₁, θ₂, θ̇₂]` in float64. Both angles are absolute, measured from the
//! upright, positive leaning toward +x (CartPole-v1's sign).

pub mod dynamics;
pub mod plant;
pub mod trig;
pub mod trig_rates;

pub use dynamics::{accelerations, derivative, energy, rk4_step};
pub use plant::{ActionKind, DoubleCartPole};

/// `[x, ẋ, θ₁, θ̇₁, θ₂, θ̇₂]`.
pub type State = [f64; 6];

/// The id the plant is registered under.
pub const ID: &str = "polebench/DoubleCartPole-v0";

/// The episode's step limit (CartPole-v1's).
pub const MAX_EPISODE_STEPS: u32 = 500;

/// Physical constants and limits, all in one place. [`Params::default`] is CartPole-v1's cart,
/// force, period and limits with two of CartPole-v1's poles. Nothing is derived and stored, so a
/// scaled copy cannot hold a stale constant.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Params {
    pub gravity: f64,
    pub masscart: f64,
    /// Mass of pole 1 (on the cart), kg.
    pub masspole1: f64,
    /// Mass of pole 2 (on top of pole 1), kg.
    pub masspole2: f64,
    /// Half of pole 1's length (hinge to centre of mass), as CartPole-v1's `length` is.
    pub half_length1: f64,
    /// Half of pole 2's length.
    pub half_length2: f64,
    /// The actuator's limit F: a discrete action pushes with ±F, a continuous input is clipped
    /// to [−F, F].
    pub force_mag: f64,
    /// Control period, s.
    pub tau: f64,
    pub x_threshold: f64,
    /// The limit on each pole's absolute angle |θᵢ|.
    pub theta_threshold: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            gravity: 9.8,
            masscart: 1.0,
            masspole1: 0.1,
            masspole2: 0.1,
            half_length1: 0.5,
            half_length2: 0.5,
            force_mag: 10.0,
            tau: 0.02,
            x_threshold: 2.4,
            // CartPole-v1's threshold, written as the reference writes it.
            theta_threshold: 12.0 * 2.0 * std::f64::consts::PI / 360.0,
        }
    }
}

impl Params {
    /// Force for a discrete action: 1 pushes toward +x, 0 toward −x (CartPole-v1's).
    #[inline]
    pub fn action_force(&self, action: u8) -> f64 {
        if action == 1 {
            self.force_mag
        } else {
            -self.force_mag
        }
    }

    /// `input` held to the actuator's range [−F, F]; a NaN stays NaN, so a broken controller
    /// shows as a broken state rather than a plausible force.
    #[inline]
    pub fn saturate(&self, input: f64) -> f64 {
        if input > self.force_mag {
            self.force_mag
        } else if input < -self.force_mag {
            -self.force_mag
        } else {
            input
        }
    }

    /// `|x| > 2.4`, or either pole's absolute angle `|θᵢ| > 12°`, strict (CartPole-v1's test,
    /// applied to each pole).
    #[inline]
    pub fn is_terminal(&self, s: &State) -> bool {
        let out = |v: f64, lim: f64| v < -lim || v > lim;
        out(s[0], self.x_threshold) || out(s[2], self.theta_threshold) || out(s[4], self.theta_threshold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cart, the force, the period, the limits and each pole are CartPole-v1's own values.
    #[test]
    fn defaults_are_cartpole_v1_values() {
        let c = crate::cartpole::Params::default();
        let p = Params::default();
        assert_eq!((p.gravity, p.masscart, p.force_mag, p.tau), (c.gravity, c.masscart, c.force_mag, c.tau));
        assert_eq!((p.x_threshold, p.theta_threshold), (c.x_threshold, c.theta_threshold));
        assert_eq!((p.masspole1, p.masspole2), (c.masspole, c.masspole));
        assert_eq!((p.half_length1, p.half_length2), (c.length, c.length));
    }

    #[test]
    fn termination_is_strict_on_each_limit() {
        let p = Params::default();
        let lim = p.theta_threshold;
        let at = |i: usize, v: f64| {
            let mut s = [0.0; 6];
            s[i] = v;
            s
        };
        for i in [0, 2, 4] {
            let l = if i == 0 { p.x_threshold } else { lim };
            assert!(!p.is_terminal(&at(i, l)) && !p.is_terminal(&at(i, -l)), "component {i} at the limit");
            assert!(p.is_terminal(&at(i, l * (1.0 + 1e-12))) && p.is_terminal(&at(i, -l * (1.0 + 1e-12))));
        }
        // The velocities never end an episode.
        assert!(!p.is_terminal(&[0.0, 1e3, 0.0, -1e3, 0.0, 1e3]));
    }

    #[test]
    fn saturation_holds_the_range_and_passes_nan() {
        let p = Params::default();
        assert_eq!([p.saturate(25.0), p.saturate(-25.0), p.saturate(3.5)], [10.0, -10.0, 3.5]);
        assert!(p.saturate(f64::NAN).is_nan());
    }
}
