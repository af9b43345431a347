//! Acrobot-v1's swing-up by energy pumping: Spong's collocated partial feedback linearisation,
//! on the nearest of Acrobot-v1's three torques.
//!
//! **Source**: M. W. Spong, "The swing up control problem for the Acrobot", *IEEE Control
//! Systems Magazine* 15(1) (1995), 49–55: the collocated partial feedback linearisation. With
//! the mass matrix `[[d₁₁, d₁₂], [d₁₂, d₂₂]]` and the Coriolis-and-gravity terms `φ₁`, `φ₂` of
//! the plant's own dynamics, eliminating `θ̈₁` from the first row gives the second joint's
//! acceleration as an affine function of the torque,
//!
//! ```text
//! θ̈₂ = θ̈₂(τ = 0) + τ / d̄₂₂,     d̄₂₂ = d₂₂ − d₁₂² / d₁₁ > 0,
//! ```
//!
//! so the torque `τ = d̄₂₂·(v − θ̈₂(0))` makes `θ̈₂ = v` exactly. Spong's outer loop drives the
//! second link toward a reference that swings with the first link's speed,
//!
//! ```text
//! v = k_p·(θ₂ᵈ − θ₂) − k_d·θ̇₂,     θ₂ᵈ = α·arctan(θ̇₁),
//! ```
//!
//! which folds the second link with the first link's speed and so pumps energy into the first
//! link's swing each half period (the sign of `α` that pumps depends on the coordinates; see
//! [`ALPHA`]). `d̄₂₂` and `θ̈₂(0)` are computed by the plant's own
//! [`polebench_plants::acrobot::mass_matrix`] and [`polebench_plants::acrobot::dsdt`], so the
//! linearisation is of exactly the dynamics the episodes integrate.
//!
//! **Adapted to {−1, 0, +1}**: the continuous torque is replaced by the nearest available one
//! (−1 and +1 times the actuator's torque, or none), held for the 0.2 s step. With these gains the
//! continuous torque is well beyond 1 N·m over most of the swing, so the law is nearly bang-bang
//! on its sign, and the nearest-torque rule only matters near its zeros. The rest state at the bottom is
//! an equilibrium of the law (θ₂ᵈ = 0, v = 0, τ = 0); a state exactly at rest gets +1, the small
//! perturbation Spong starts from.
//!
//! **No LQR switch**: Acrobot-v1's episode ends the moment the free end rises one link length
//! above the pivot, long before the upright, so the swing-up is the whole task. (Its nearest-action
//! LQR would not hold the upright anyway: `verify acrobot` measures it letting go.)

use crate::Controller;
use polebench_plants::acrobot::{dsdt, mass_matrix, Acrobot, State};
use polebench_plants::{Action, Plant};

/// Spong's reference amplitude `α` (rad per unit of arctan) and the outer loop's `k_p` (1/s²)
/// and `k_d` (1/s). Spong's own values are for his acrobot's constants and a continuous torque;
/// these were chosen on Acrobot-v1 by the mean return from 100 reset starts of a stream the
/// checks do not use (`Checks(3111)`, seed 31) over `α ∈ {−0.5, −1, −1.5, −2}`,
/// `k_p ∈ {5, 10, 30, 60}`, `k_d ∈ {0.5, 1, 3}`. `|α| ≤ 2` keeps the reference's fold
/// `|θ₂ᵈ| < α·π/2` within a half turn, an angle the wrapped θ₂ can reach. In gymnasium's
/// coordinates the fold that pumps is against the first link's motion, `α < 0`: with
/// `α ∈ {0.5, 1, 2}` the law never reached the goal from rest, on the three torques for any
/// `k_p ∈ {5, 10, 30, 60}`, `k_d ∈ {1, 3, 10}`, nor on a continuous torque clipped at ±1 N·m
/// (`k_p = 30`, `k_d = 3`).
pub const ALPHA: f64 = -2.0;
pub const KP: f64 = 60.0;
pub const KD: f64 = 1.0;

/// Spong's energy-pumping swing-up on Acrobot-v1's discrete torques.
#[derive(Clone, Debug)]
pub struct SpongPumping {
    plant: Acrobot,
    /// `α`, `k_p`, `k_d` of the outer loop.
    pub alpha: f64,
    pub kp: f64,
    pub kd: f64,
}

impl SpongPumping {
    /// The law with gains `alpha`, `kp`, `kd` on `plant`.
    pub fn new(plant: &Acrobot, alpha: f64, kp: f64, kd: f64) -> Self {
        SpongPumping { plant: *plant, alpha, kp, kd }
    }

    /// The law at [`ALPHA`], [`KP`], [`KD`].
    pub fn nominal(plant: &Acrobot) -> Self {
        SpongPumping::new(plant, ALPHA, KP, KD)
    }

    /// The continuous torque that makes `θ̈₂ = v` at `s`.
    pub fn torque(&self, s: &State) -> f64 {
        let (p, k) = (self.plant.params(), self.plant.coefficients());
        let (d11, d12, d22) = mass_matrix(p, k, s[1]);
        let reduced = d22 - d12 * d12 / d11;
        let free = dsdt(p, k, s, 0.0)[3];
        let reference = self.alpha * s[2].atan();
        let v = self.kp * (reference - s[1]) - self.kd * s[3];
        reduced * (v - free)
    }
}

impl Controller<State> for SpongPumping {
    fn name(&self) -> String {
        "Spong energy pumping".into()
    }
    fn act(&self, s: &State) -> Action {
        if s.iter().all(|&x| x == 0.0) {
            return Action::Discrete(2);
        }
        let tau = self.torque(s);
        let gap = |a: u8| (self.plant.input(Action::Discrete(a)) - tau).abs();
        Action::Discrete((0..3).min_by(|&x, &y| gap(x).total_cmp(&gap(y))).unwrap_or(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The continuous torque makes the second joint's acceleration Spong's `v` exactly (to
    /// rounding), through the plant's own dynamics, at random states.
    #[test]
    fn the_torque_linearises_the_second_joint() {
        let plant = Acrobot::default();
        let c = SpongPumping::nominal(&plant);
        let (p, k) = (plant.params(), plant.coefficients());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        for _ in 0..200 {
            let s: State =
                std::array::from_fn(|i| rng.random_range(-3.0..3.0) * if i < 2 { 1.0 } else { 2.0 });
            let v = c.kp * (c.alpha * s[2].atan() - s[1]) - c.kd * s[3];
            let got = dsdt(p, k, &s, c.torque(&s))[3];
            assert!((got - v).abs() <= 1e-9 * (1.0 + v.abs()), "{s:?}: {got} vs {v}");
        }
    }

    /// The action is the torque nearest the continuous one, and the rest state gets +1.
    #[test]
    fn the_action_is_the_nearest_torque() {
        let plant = Acrobot::default();
        let c = SpongPumping::nominal(&plant);
        assert_eq!(c.act(&[0.0; 4]), Action::Discrete(2));
        for s in [[0.3, -0.2, 1.0, 0.5], [-1.0, 0.4, -2.0, 1.0], [0.01, 0.0, 0.0, 0.0]] {
            let tau = c.torque(&s);
            let want = if tau > 0.5 {
                2
            } else if tau < -0.5 {
                0
            } else {
                1
            };
            assert_eq!(c.act(&s), Action::Discrete(want), "{s:?}: {tau}");
        }
    }
}
