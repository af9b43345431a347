//! The pole bound: a proof, from one state, that *every* action sequence lets the pole pass
//! ±12° within a few tens of steps — so the state can be pruned from a refutation.
//!
//! ## Why it is sound
//! The angle update never reads `x` or `ẋ` (`θ̈` depends on `θ`, `θ̇` and the force only), so
//! the pole is a two-state system of its own, `(θ, θ̇) ↦ (θ + τθ̇, θ̇ + τ·α(θ, θ̇, F))`, and its
//! float computation is bit for bit the one inside the full plant. On the box
//! `R = {|θ| ≤ 0.3, |θ̇| ≤ 20}` this map is *monotone*: all four partial derivatives are
//! positive (`∂θ̇'/∂θ = 1 + τ∂α/∂θ ≥ 0.55`, `∂θ̇'/∂θ̇ ≥ 0.98`, `∂θ'/∂θ = 1`, `∂θ'/∂θ̇ = τ`,
//! bounding `|F| ≤ 10`, `|sin θ| ≤ 0.3`, `θ̇² ≤ 400` in the closed form), and `α` decreases in
//! the force (`∂α/∂F = −cos θ / (M·l·(4/3 − m cos²θ / M)) < 0`). Hence the trajectory `L` under
//! +10 N at every step is, component by component, a lower bound on the trajectory under any
//! sequence from the same state, for as long as both stay in `R`; if `L` passes +12°, so has
//! every sequence by then. −10 N bounds from above the same way (the mirror image).
//!
//! An alive trajectory stays in `R`: `|θ| ≤ 12°` by definition and, with `|α| ≤ 24` there, its
//! `θ̇` moves by at most 0.48 per step, so from `|θ̇₀| ≤` [`MAX_START_RATE`] it stays under 20
//! for the [`HORIZON`]. `L` is checked to stay in `R` at every step.
//!
//! ## Rounding
//! The plant is float arithmetic, the argument above real arithmetic. One float step differs
//! from the real map by less than 1e-14 on `R` (a dozen correctly rounded operations on values
//! below 25, libm `sin`/`cos` within one ulp). `L` is therefore pushed down by
//! [`MARGIN_PER_STEP`] = 1e-12 after every step (up for the mirror bound), which covers both
//! the plant's rounding and `L`'s own a hundred times over.

use polebench_plants::cartpole::{explicit_euler, Params, State};

/// `L` is lowered by this much per step, in both components.
pub const MARGIN_PER_STEP: f64 = 1e-12;
/// Steps the bounding trajectory is followed.
pub const HORIZON: u32 = 30;
/// The argument needs `|θ̇| ≤ 5.5` at the start (so that `|θ̇| ≤ 20` over the horizon).
pub const MAX_START_RATE: f64 = 5.5;
const REGION_THETA: f64 = 0.3;
const REGION_RATE: f64 = 20.0;

/// Which way the pole is bound to fall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Past +12° whatever is done.
    Forward,
    /// Past −12° whatever is done.
    Backward,
}

/// A proof that every sequence from a state terminates on the pole's angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoleDoom {
    pub side: Side,
    /// Every sequence has terminated within this many steps.
    pub within: u32,
}

/// The step, within [`HORIZON`], by which every sequence from `s` has passed +12°, if the
/// +10 N lower bound proves it. By monotonicity the proof also covers every state that is
/// componentwise `≥ s` in `(θ, θ̇)` (and in the region): the track bound uses that for cells.
pub fn forward(p: &Params, s: &State) -> Option<u32> {
    if s[2].abs() > p.theta_threshold || s[3].abs() > MAX_START_RATE {
        return None;
    }
    let mut l = *s;
    for k in 1..=HORIZON {
        let n = explicit_euler(p, &l, p.force_mag);
        l = [n[0], n[1], n[2] - MARGIN_PER_STEP, n[3] - MARGIN_PER_STEP];
        if l[2] > p.theta_threshold {
            return Some(k);
        }
        // Falling back already, or out of the region where the argument holds: no proof.
        if l[3] < 0.0 || l[2].abs() > REGION_THETA || l[3].abs() > REGION_RATE {
            return None;
        }
    }
    None
}

/// The mirror image of [`forward`]: every sequence passes −12° (covers every state `≤ s`).
pub fn backward(p: &Params, s: &State) -> Option<u32> {
    forward(p, &mirror(s))
}

/// The plant's mirror symmetry `(x, ẋ, θ, θ̇) ↦ −(x, ẋ, θ, θ̇)`, under which action 0 ↔ 1.
pub fn mirror(s: &State) -> State {
    [-s[0], -s[1], -s[2], -s[3]]
}

/// Whether every action sequence from `s` terminates on the angle within [`HORIZON`] steps,
/// by the monotone bound. `None` means *not proven*, never *survivable*.
pub fn doomed(p: &Params, s: &State) -> Option<PoleDoom> {
    if let Some(within) = forward(p, s) {
        return Some(PoleDoom { side: Side::Forward, within });
    }
    // The plant is odd-symmetric, so the −10 N upper bound is the +10 N bound of the mirror.
    backward(p, s).map(|within| PoleDoom { side: Side::Backward, within })
}

#[cfg(test)]
mod tests {
    use super::*;
    use polebench_plants::cartpole::rollout;
    use polebench_plants::cartpole::Integrator;

    #[test]
    fn a_doomed_start_fails_under_every_sequence_of_its_length() {
        // θ̇₀ = 2.25: the bound fires; then all 2^k sequences of that length must terminate.
        let p = Params::default();
        let s0 = [0.0, 0.0, 0.0, 2.25];
        let d = doomed(&p, &s0).expect("2.25 rad/s is beyond the pole's reach");
        assert_eq!(d.side, Side::Forward);
        let k = d.within as usize;
        for seq in 0u32..(1 << k) {
            let actions: Vec<u8> = (0..k).map(|i| ((seq >> i) & 1) as u8).collect();
            let steps = rollout(&p, Integrator::Explicit, s0, &actions);
            assert!(steps.iter().any(|s| s.terminated), "sequence {seq:b} survived {k} steps");
        }
        // The mirror start is doomed the other way; the origin is not doomed at all.
        assert_eq!(doomed(&p, &[0.0, 0.0, 0.0, -2.25]).map(|d| d.side), Some(Side::Backward));
        assert_eq!(doomed(&p, &[0.0; 4]), None);
    }
}
