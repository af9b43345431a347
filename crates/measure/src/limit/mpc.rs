//! A receding-horizon controller that gets close to the limit: at every step it searches all
//! `2^H` sequences of the two actions on the exact plant and applies the first action of the
//! cheapest, cost being
//!
//! ```text
//! Σ_{k=1..H} s_kᵀ Q s_k  +  s_Hᵀ P s_H          (LQR's Q = I and its cost-to-go P)
//! ```
//!
//! with a sequence that terminates at step `k` costing `PENALTY·(H + 1 − k)` more (sooner is
//! worse), and one whose last state the pole bound proves doomed costing `PENALTY/2` on top of
//! its path — the bound looks up to 30 steps past the horizon for free. Costs are never
//! negative, so a branch is cut as soon as its partial cost reaches the best complete one
//! (branch and bound: the same action as full enumeration, found faster). Ties go to the
//! sequence met first, action 0 before 1, so the controller is deterministic.

use super::pole;
use super::track::TrackBound;
use super::witness::{cost_to_go, lqr_law};
use polebench_control::lqr::mat::Mat4;
use polebench_control::Controller;
use polebench_plants::cartpole::{explicit_euler, Params, State};
use polebench_plants::Action;
use std::sync::Arc;

/// What terminating costs, per step of the horizon left; far above any state cost met alive.
pub const PENALTY: f64 = 1e9;

/// The receding-horizon controller.
#[derive(Clone)]
pub struct Mpc {
    pub horizon: u32,
    params: Params,
    p: Mat4,
    /// The diagonal of the stage weight `Q`.
    q: [f64; 4],
    /// Also penalise leaves the track bound proves doomed (its look-ahead is ~100 steps).
    track: Option<Arc<TrackBound>>,
}

impl Mpc {
    /// Horizon `h` steps (1..=20), CartPole-v1's plant, LQR's `P` (Q = I, R = 1).
    pub fn new(h: u32) -> polebench_core::Result<Self> {
        if !(1..=20).contains(&h) {
            return Err(polebench_core::Error::invalid("MPC horizon", format!("{h} (need 1..=20)")));
        }
        Ok(Mpc { horizon: h, params: Params::default(), p: lqr_law().1, q: [1.0; 4], track: None })
    }

    /// Horizon `h` with stage weights `w` and the cost-to-go of LQR designed for the same `w`.
    pub fn with_weights(h: u32, w: &polebench_control::lqr::Weights) -> polebench_core::Result<Self> {
        let mut m = Mpc::new(h)?;
        m.p = polebench_control::lqr::design(&m.params, w).p;
        m.q = w.q;
        Ok(m)
    }

    /// `sᵀQs`.
    fn stage(&self, s: &State) -> f64 {
        s.iter().zip(&self.q).map(|(v, q)| q * v * v).sum()
    }

    /// The same controller, also steering clear of states the track bound proves doomed.
    pub fn with_track(mut self, track: Arc<TrackBound>) -> Self {
        self.track = Some(track);
        self
    }

    /// What a leaf state costs beyond its path: LQR's cost-to-go, plus `PENALTY/2` when a bound
    /// proves it doomed.
    fn leaf(&self, n: &State) -> f64 {
        let doomed = pole::doomed(&self.params, n).is_some()
            || self.track.as_ref().is_some_and(|tb| tb.doomed(n).is_some());
        cost_to_go(&self.p, n) + if doomed { PENALTY / 2.0 } else { 0.0 }
    }

    /// The cheapest completion of a path at depth `k` with cost `acc` so far, or `bound` when
    /// none beats it.
    fn best(&self, s: &State, k: u32, acc: f64, bound: f64) -> f64 {
        let p = &self.params;
        let mut best = bound;
        for a in [0u8, 1] {
            let n = explicit_euler(p, s, p.action_force(a));
            let cost = if p.is_terminal(&n) {
                acc + PENALTY * (self.horizon + 1 - k) as f64
            } else {
                let stage = acc + self.stage(&n);
                if stage >= best {
                    continue;
                }
                if k == self.horizon {
                    stage + self.leaf(&n)
                } else {
                    self.best(&n, k + 1, stage, best)
                }
            };
            if cost < best {
                best = cost;
            }
        }
        best
    }

    /// The first action of the cheapest sequence from `s`.
    pub fn action(&self, s: &State) -> u8 {
        let p = &self.params;
        let mut choice = (f64::INFINITY, 0u8);
        for a in [0u8, 1] {
            let n = explicit_euler(p, s, p.action_force(a));
            let cost = if p.is_terminal(&n) {
                PENALTY * self.horizon as f64
            } else if self.horizon == 1 {
                self.stage(&n) + self.leaf(&n)
            } else {
                self.best(&n, 2, self.stage(&n), choice.0)
            };
            if cost < choice.0 {
                choice = (cost, a);
            }
        }
        choice.1
    }
}

impl Controller for Mpc {
    fn name(&self) -> String {
        let bounds = if self.track.is_some() { "pole and track bounds" } else { "pole bound" };
        format!("MPC (horizon {}, exact model, {bounds})", self.horizon)
    }
    fn act(&self, s: &State) -> Action {
        Action::Discrete(self.action(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Branch and bound must pick what full enumeration of all 2^H sequences picks.
    #[test]
    fn matches_full_enumeration() {
        let m = Mpc::new(6).unwrap();
        let p = Params::default();
        let full = |s: &State| -> u8 {
            let mut best = (f64::INFINITY, 0u8);
            for seq in 0u32..(1 << 6) {
                let mut st = *s;
                let mut cost = 0.0;
                for k in 1..=6u32 {
                    let a = ((seq >> (k - 1)) & 1) as u8;
                    st = explicit_euler(&p, &st, p.action_force(a));
                    if p.is_terminal(&st) {
                        cost += PENALTY * (6 + 1 - k) as f64;
                        break;
                    }
                    cost += st.iter().map(|v| v * v).sum::<f64>();
                    if k == 6 {
                        cost += cost_to_go(&m.p, &st);
                        if pole::doomed(&p, &st).is_some() {
                            cost += PENALTY / 2.0;
                        }
                    }
                }
                // Enumeration order: lowest bit is the first action, so ties favour action 0
                // only if they come first — compare on the first action explicitly.
                let first = (seq & 1) as u8;
                if cost < best.0 || (cost == best.0 && first < best.1) {
                    best = (cost, first);
                }
            }
            best.1
        };
        for s in [[0.0, 0.0, 0.0, 1.0], [0.5, -1.0, 0.1, 0.3], [-2.0, 0.5, -0.15, 1.2], [0.0, 2.5, 0.0, 0.0]]
        {
            assert_eq!(m.action(&s), full(&s), "state {s:?}");
        }
    }
}
