//! What an episode is for, and whether one achieved it. The cart-pole's episodes succeed by
//! lasting: no termination within the step limit. A swing-up's succeed by arriving: Acrobot-v1's
//! termination *is* its goal (the tip above the bar), and Pendulum-v1 never terminates, so its
//! goal is to reach the top and stay there. Every measurement that asks "did it survive?" asks
//! the plant's [`Goal`] instead, through a [`GoalTracker`] beside each episode; under
//! [`Goal::Survive`] the answer is the termination test's, exactly as before goals existed.

use crate::plant::Plant;
use serde::{Deserialize, Serialize};

/// What counts as a successful episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Goal {
    /// No termination within the step limit (the cart-pole, the double cart-pole).
    Survive,
    /// A state at the goal ([`Plant::at_goal`]) within the step limit; the plant's termination
    /// test is that arrival (Acrobot-v1).
    Reach,
    /// At the goal from some step on until the step limit (Pendulum-v1 held at the top): a pass
    /// through the goal that leaves it again does not count, and the time to the goal is the
    /// step the final stay begins.
    Settle,
}

impl Goal {
    /// The goal in words, for the protocol beside every figure.
    pub fn words(self) -> &'static str {
        match self {
            Goal::Survive => "no termination within the step limit",
            Goal::Reach => "reaches the goal within the step limit",
            Goal::Settle => "is at the goal from some step on until the step limit",
        }
    }
}

/// One episode's progress toward its plant's goal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GoalTracker {
    /// The first arrival ([`Goal::Reach`]), or the start of the current stay ([`Goal::Settle`]).
    arrived: Option<u32>,
}

impl GoalTracker {
    /// Record the state `s` reached by step `t` (counted from 1), whose termination test said
    /// `terminated`; `true` when the episode ends here.
    #[inline(always)]
    pub fn after_step<P: Plant>(&mut self, plant: &P, s: &P::State, t: u32, terminated: bool) -> bool {
        match plant.goal() {
            Goal::Survive => {}
            Goal::Reach => {
                if self.arrived.is_none() && plant.at_goal(s) {
                    self.arrived = Some(t);
                }
            }
            Goal::Settle => {
                if !plant.at_goal(s) {
                    self.arrived = None;
                } else if self.arrived.is_none() {
                    self.arrived = Some(t);
                }
            }
        }
        terminated
    }

    /// Whether the episode, now over, met `goal`; `terminated` is its last termination test.
    #[inline(always)]
    pub fn succeeded(&self, goal: Goal, terminated: bool) -> bool {
        match goal {
            Goal::Survive => !terminated,
            Goal::Reach | Goal::Settle => self.arrived.is_some(),
        }
    }

    /// The step the goal was reached on: the first arrival, or the start of the stay that lasts
    /// ([`Goal::Settle`]); `None` under [`Goal::Survive`].
    pub fn arrived(&self) -> Option<u32> {
        self.arrived
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acrobot::Acrobot;
    use crate::pendulum::Pendulum;

    #[test]
    fn a_settle_goal_counts_the_last_stay_and_a_reach_goal_the_first_arrival() {
        let p = Pendulum::default();
        let (top, off) = ([0.05, 0.0], [0.5, 0.0]);
        let mut g = GoalTracker::default();
        assert!(!g.after_step(&p, &off, 1, false));
        g.after_step(&p, &top, 2, false);
        assert_eq!(g.arrived(), Some(2));
        g.after_step(&p, &off, 3, false);
        assert!(!g.succeeded(Goal::Settle, false), "a pass through the top is not a stay");
        g.after_step(&p, &top, 4, false);
        g.after_step(&p, &top, 5, false);
        assert_eq!((g.succeeded(Goal::Settle, false), g.arrived()), (true, Some(4)));
        // θ = 2π is the top again, through gymnasium's angle_normalize
        let mut g = GoalTracker::default();
        g.after_step(&p, &[std::f64::consts::TAU - 0.01, 0.0], 1, false);
        assert_eq!(g.arrived(), Some(1));

        let a = Acrobot::default();
        let mut g = GoalTracker::default();
        assert!(!g.after_step(&a, &[0.0; 4], 1, false));
        assert!(!g.succeeded(Goal::Reach, false), "not arrived by the limit");
        let up = [std::f64::consts::PI, 0.0, 0.0, 0.0];
        assert!(a.terminated(&up) && a.at_goal(&up));
        assert!(g.after_step(&a, &up, 7, true));
        assert_eq!((g.succeeded(Goal::Reach, true), g.arrived()), (true, Some(7)));
        assert!(!GoalTracker::default().succeeded(Goal::Survive, true));
    }
}
