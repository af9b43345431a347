//! A receding-horizon controller for any plant with discrete actions held at an equilibrium:
//! at every step it searches every sequence of `H` actions on the plant's own model and applies
//! the first action of the cheapest, cost being
//!
//! ```text
//! Σ_{k=1..H} d_kᵀ Q d_k  +  d_Hᵀ P d_H          (d = s − eq; the upright LQR's Q and cost-to-go P)
//! ```
//!
//! with a sequence that terminates at step `k` costing `PENALTY·(H + 1 − k)` more (sooner is
//! worse). Costs are never negative, so a branch is cut as soon as its partial cost reaches the
//! best complete one (branch and bound: the action full enumeration would pick, found sooner).
//! Ties go to the sequence met first, lower actions first, so the controller is deterministic.
//! It is the cart-pole limit's receding-horizon controller (`measure::limit::Mpc`) without the
//! cart-pole's pole bound, for the further plants.

use crate::lqr::upright::UprightLqr;
use crate::Controller;
use polebench_core::{Error, Result};
use polebench_plants::{Action, ActionSpace, Plant};

/// What terminating costs, per step of the horizon left; far above any state cost met alive.
pub const PENALTY: f64 = 1e9;

/// The controller: the plant it plans on, the LQR whose weights and cost-to-go it scores with,
/// and its horizon.
#[derive(Clone, Debug)]
pub struct RecedingHorizon<const N: usize, P> {
    plant: P,
    lqr: UprightLqr<N>,
    horizon: u32,
    actions: u8,
}

impl<const N: usize, P: Plant<State = [f64; N]>> RecedingHorizon<N, P> {
    /// Plan `horizon` steps ahead (1 to 10) on `plant`, scored by `lqr`'s weights and
    /// cost-to-go; a plant with continuous inputs is refused.
    pub fn new(plant: &P, lqr: &UprightLqr<N>, horizon: u32) -> Result<Self> {
        let ActionSpace::Discrete(actions) = plant.action_space() else {
            return Err(Error::invalid(
                "receding-horizon controller",
                format!("{} takes {}, not discrete actions", plant.describe(), plant.action_space()),
            ));
        };
        if !(1..=10).contains(&horizon) {
            return Err(Error::invalid("receding-horizon horizon", format!("{horizon} (need 1 to 10)")));
        }
        Ok(RecedingHorizon { plant: plant.clone(), lqr: lqr.clone(), horizon, actions })
    }

    /// `dᵀ W d` for the diagonal weights `q`.
    fn stage_cost(&self, s: &[f64; N]) -> f64 {
        let d = self.lqr.deviation(s);
        d.iter().zip(&self.lqr.q).map(|(d, q)| q * d * d).sum()
    }

    /// `dᵀ P d`, the LQR's cost-to-go.
    fn terminal_cost(&self, s: &[f64; N]) -> f64 {
        self.lqr.cost_to_go(s)
    }

    /// The cheapest cost of a sequence from `s` with `left` steps to go that beats `bound`,
    /// given the cost `so_far` of the path to `s`; `bound` when none does.
    fn search(&self, s: &[f64; N], left: u32, so_far: f64, bound: f64) -> f64 {
        let mut best = bound;
        for a in 0..self.actions {
            let next = self.plant.step(s, self.plant.input(Action::Discrete(a)));
            let cost = if self.plant.terminated(&next) {
                so_far + PENALTY * f64::from(left)
            } else {
                let c = so_far + self.stage_cost(&next);
                if c >= best {
                    continue;
                }
                if left == 1 {
                    c + self.terminal_cost(&next)
                } else {
                    self.search(&next, left - 1, c, best)
                }
            };
            best = best.min(cost);
        }
        best
    }
}

impl<const N: usize, P: Plant<State = [f64; N]>> Controller<[f64; N]> for RecedingHorizon<N, P> {
    fn name(&self) -> String {
        format!("receding horizon {} (exact model)", self.horizon)
    }
    fn act(&self, s: &[f64; N]) -> Action {
        let mut best = (f64::INFINITY, 0);
        for a in 0..self.actions {
            let next = self.plant.step(s, self.plant.input(Action::Discrete(a)));
            let cost = if self.plant.terminated(&next) {
                PENALTY * f64::from(self.horizon)
            } else {
                let c = self.stage_cost(&next);
                if self.horizon == 1 {
                    c + self.terminal_cost(&next)
                } else {
                    self.search(&next, self.horizon - 1, c, best.0)
                }
            };
            if cost < best.0 {
                best = (cost, a);
            }
        }
        Action::Discrete(best.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lqr::upright;
    use polebench_plants::double_cartpole::DoubleCartPole;

    /// Branch and bound picks what full enumeration of every sequence picks.
    #[test]
    fn the_pruned_search_picks_full_enumerations_action() {
        let p = DoubleCartPole::default();
        let lqr = upright::design(&p, [0.0; 6], 0.0, [1.0; 6], 1.0).unwrap();
        let mpc = RecedingHorizon::new(&p, &lqr, 4).unwrap();
        let full = |s0: &[f64; 6]| -> u8 {
            let mut best = (f64::INFINITY, 0u8);
            for seq in 0..16u32 {
                let (mut s, mut cost) = (*s0, 0.0);
                for k in 0..4 {
                    s = p.step(&s, p.input(Action::Discrete(((seq >> (3 - k)) & 1) as u8)));
                    if p.terminated(&s) {
                        cost += PENALTY * f64::from(4 - k);
                        break;
                    }
                    cost += mpc.stage_cost(&s) + if k == 3 { mpc.terminal_cost(&s) } else { 0.0 };
                }
                if cost < best.0 {
                    best = (cost, (seq >> 3) as u8);
                }
            }
            best.1
        };
        for s in [[0.0, 0.1, 0.05, -0.4, -0.02, 0.3], [0.2, -0.5, -0.1, 1.0, 0.08, -0.6], [0.0; 6]] {
            assert_eq!(mpc.act(&s), Action::Discrete(full(&s)), "{s:?}");
        }
        assert!(RecedingHorizon::new(&DoubleCartPole::continuous(), &lqr, 4).is_err());
    }
}
