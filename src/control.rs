//! The `Controller` trait shared by every controller polebench compares: the LQR laws and the
//! trained policies. A controller maps the full state to an action and nothing else.

use crate::plant::{Params, State};

/// What a controller asks the plant to do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// CartPole-v1's discrete action: 0 pushes toward −x, 1 toward +x, with `force_mag` newtons.
    Discrete(u8),
    /// A horizontal force in newtons (the continuous-action plant).
    Force(f64),
}

impl Action {
    /// The force this action applies on plant `p`.
    #[inline]
    pub fn force(self, p: &Params) -> f64 {
        match self {
            Action::Discrete(a) => p.action_force(a),
            Action::Force(f) => f,
        }
    }
}

/// A state-feedback controller. `Sync` so that basin scans can run controllers on many threads.
pub trait Controller: Sync {
    /// A short human name for tables ("LQR bang-bang", "PPO seed 3").
    fn name(&self) -> String;
    /// The action for state `s`.
    fn act(&self, s: &State) -> Action;
}
