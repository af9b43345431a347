//! What a controller asks a plant to do.

use crate::cartpole::Params;

/// What a controller asks the plant to do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// CartPole-v1's discrete action: 0 pushes toward −x, 1 toward +x, with `force_mag` newtons.
    Discrete(u8),
    /// A horizontal force in newtons (the continuous-action plant).
    Force(f64),
}

impl std::fmt::Display for Action {
    /// "discrete action 1", "input 1.000e300" (numbers through the one formatter).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Action::Discrete(a) => write!(f, "discrete action {a}"),
            Action::Force(u) => write!(f, "input {}", polebench_core::fmt::num(*u)),
        }
    }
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
