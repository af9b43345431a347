//! The two ways the LQR law `u = −K·x` reaches the plant.
//!
//! CartPole-v1 offers only ±10 N, so [`BangBang`] pushes toward the sign of `−K·x`: an LQR
//! switching surface with a bang-bang actuator, invariant to any positive rescaling of `K`.
//! [`Clipped`] applies `−K·x` itself as a force, saturated at the same ±10 N, for the
//! continuous-action plant.

use super::mat::{dot, Vec4};
use crate::Controller;
use polebench_plants::cartpole::State;
use polebench_plants::Action;

/// `action = 1 (push +x) if −K·x > 0, else 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BangBang {
    pub k: Vec4,
}

impl Controller for BangBang {
    fn name(&self) -> String {
        "LQR bang-bang".into()
    }
    #[inline]
    fn act(&self, s: &State) -> Action {
        Action::Discrete(u8::from(-dot(&self.k, s) > 0.0))
    }
}

/// Force `−K·x`, clipped to `±limit` newtons.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clipped {
    pub k: Vec4,
    pub limit: f64,
}

impl Clipped {
    /// Clipped at CartPole-v1's actuator strength, ±10 N.
    pub fn new(k: Vec4) -> Self {
        Clipped { k, limit: 10.0 }
    }
}

impl Controller for Clipped {
    fn name(&self) -> String {
        format!("LQR clipped ±{} N", self.limit)
    }
    #[inline]
    fn act(&self, s: &State) -> Action {
        Action::Force((-dot(&self.k, s)).clamp(-self.limit, self.limit))
    }
}
