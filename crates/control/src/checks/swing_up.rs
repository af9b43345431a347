//! The swing-up controllers' checks ([`crate::swing_up`]), each on the plant's own step and
//! episode length:
//!
//! - Pendulum-v1 ([`pendulum`]): from rest at the bottom the controller reaches `|θ| < 0.1`
//!   (θ wrapped) and stays until step 200 (P-SU1); the fraction of a 21 × 21 grid of starts over
//!   `θ ∈ [−π, π]`, `θ̇ ∈ [−8, 8]` it brings there (P-SU2, a measurement); and the clipped LQR
//!   alone holding every start on the boundary and on a grid inside the switching region, so the
//!   switch hands over inside LQR's measured basin (P-SU3); the mean return from 100 starts of
//!   the reset distribution (P-SU4, a measurement).
//! - Acrobot-v1 ([`acrobot`]): from rest at the bottom it reaches the goal within 500 steps
//!   (A-SU1); from 100 starts of the plant's reset distribution, the steps to the goal (A-SU2, a
//!   measurement: median, largest, how many never reach it), and their mean return against
//!   gymnasium's `reward_threshold` of −100 (A-SU3).

use crate::Controller;
use polebench_plants::{Action, Plant};

/// How one episode of a controller went: the step at which it reached its target for good (or
/// `None`) and the episode's return.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub arrival: Option<u32>,
    pub ret: f64,
}

/// One episode of `c` on `plant` from `s0`, to its end (termination or the step limit), with
/// `inside` the target test. `arrival` is the first step count `n` such that the state after `n`
/// steps and every later one passes `inside` (for a terminating plant the episode's last state
/// counts); a non-finite torque ends the episode as a failure.
pub fn episode<S, P, C>(plant: &P, c: &C, s0: S, inside: impl Fn(&S) -> bool) -> Outcome
where
    S: polebench_plants::StateVector,
    P: Plant<State = S>,
    C: Controller<S>,
{
    let mut s = s0;
    let mut arrival = inside(&s).then_some(0);
    let mut ret = 0.0;
    for n in 1..=plant.max_steps() {
        let u = plant.input(c.act(&s));
        if !u.is_finite() {
            return Outcome { arrival: None, ret: f64::NAN };
        }
        let next = plant.step(&s, u);
        let done = plant.terminated(&next);
        ret += plant.reward(&s, &next, u, done);
        s = next;
        match (inside(&s), arrival) {
            (true, None) => arrival = Some(n),
            (false, _) => arrival = None,
            (true, Some(_)) => {}
        }
        if done {
            break;
        }
    }
    Outcome { arrival, ret }
}

/// A controller that always takes one action (the do-nothing baseline of the tests).
#[derive(Clone, Copy, Debug)]
pub struct Constant(pub Action);

impl<S> Controller<S> for Constant {
    fn name(&self) -> String {
        format!("constant {:?}", self.0)
    }
    fn act(&self, _s: &S) -> Action {
        self.0
    }
}

pub mod acrobot;
pub mod pendulum;
