//! The cart-pole's engines: whatever advances it by one control step under a given force
//! ([`Dynamics`] over its state). The Rust plant implements it directly; with the `mujoco`
//! feature, so does `mujoco::cartpole::MjCartPole`, which lets training choose
//! `--engine rust|mujoco` without knowing which one it is driving.

use super::{step, Integrator, Params, State};
pub use crate::env::Dynamics;
use polebench_core::Result;

/// The Rust plant with a chosen integrator; never fails on finite input, and refuses
/// non-finite results so both engines report numerical trouble the same way.
#[derive(Clone, Copy, Debug, Default)]
pub struct RustPlant {
    pub params: Params,
    pub integrator: Integrator,
}

impl RustPlant {
    /// CartPole-v1's constants with `integrator`.
    pub fn new(integrator: Integrator) -> Self {
        RustPlant { params: Params::default(), integrator }
    }
}

impl Dynamics<State> for RustPlant {
    fn step(&mut self, s: &State, force: f64) -> Result<State> {
        let next = step(&self.params, self.integrator, s, force);
        if next.iter().all(|v| v.is_finite()) {
            Ok(next)
        } else {
            Err(polebench_core::Error::Numerical(format!(
                "non-finite state {next:?} after a {} step from {s:?} with force {}",
                self.name(),
                polebench_core::fmt::num(force)
            )))
        }
    }

    fn tau(&self) -> f64 {
        self.params.tau
    }

    fn name(&self) -> String {
        match self.integrator {
            Integrator::Explicit => "rust explicit Euler".into(),
            Integrator::SemiImplicit => "rust semi-implicit Euler".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Dynamics, Integrator, RustPlant};

    #[test]
    fn a_force_that_overflows_the_state_is_named_in_a_few_characters() {
        let mut plant = RustPlant::new(Integrator::Explicit);
        let err = plant.step(&[0.0; 4], 1.7e308).and_then(|s| plant.step(&s, 1.7e308));
        let msg = err.expect_err("the state overflows").to_string();
        assert!(msg.contains("force 1.700e308") && msg.len() < 200, "{msg}");
    }
}
