//! The cart-pole on MuJoCo: polebench's state `[x, ẋ, θ, θ̇]` is MuJoCo's
//! `(qpos, qvel) = ([x, θ], [ẋ, θ̇])` and the force is `ctrl[0]` (a gear-1 motor on the slide).
//! The model's `Euler` integrator is semi-implicit, so this is the MuJoCo twin of
//! [`crate::cartpole::semi_implicit_euler`].

use super::{Data, Model};
use crate::cartpole::engine::Dynamics;
use crate::cartpole::State;
use polebench_core::{Error, Result};

/// A [`Dynamics`] backed by `mj_step` on a cart-pole model.
pub struct MjCartPole<'m> {
    data: Data<'m>,
}

impl<'m> MjCartPole<'m> {
    /// Check that `model` has the cart-pole's shape (2 coordinates, 2 dofs, 1 actuator).
    pub fn new(model: &'m Model) -> Result<Self> {
        if (model.nq(), model.nv(), model.nu()) != (2, 2, 1) {
            return Err(Error::invalid(
                "MuJoCo model",
                format!(
                    "a cart-pole needs nq = 2, nv = 2, nu = 1; this model has {}, {}, {}",
                    model.nq(),
                    model.nv(),
                    model.nu()
                ),
            ));
        }
        Ok(MjCartPole { data: Data::new(model)? })
    }

    /// Write `s` and `force` into the MuJoCo data.
    pub fn set(&mut self, s: &State, force: f64) {
        self.data.qpos_mut().copy_from_slice(&[s[0], s[2]]);
        self.data.qvel_mut().copy_from_slice(&[s[1], s[3]]);
        self.data.ctrl_mut()[0] = force;
    }

    /// The current state, read back from MuJoCo.
    pub fn state(&self) -> State {
        let (q, v) = (self.data.qpos(), self.data.qvel());
        [q[0], v[0], q[1], v[1]]
    }

    /// MuJoCo's `(ẍ, θ̈)` at `s` under `force` (one `mj_forward`).
    pub fn accelerations(&mut self, s: &State, force: f64) -> Result<(f64, f64)> {
        self.set(s, force);
        self.data.forward()?;
        let a = self.data.qacc();
        Ok((a[0], a[1]))
    }

    /// MuJoCo's total mechanical energy at `s` (potential + kinetic, from `mj_forward`).
    pub fn energy(&mut self, s: &State) -> Result<f64> {
        self.set(s, 0.0);
        self.data.forward()?;
        let (pe, ke) = self.data.energy();
        Ok(pe + ke)
    }

    /// The underlying data, for callers that need more than the state.
    pub fn data(&mut self) -> &mut Data<'m> {
        &mut self.data
    }
}

impl Dynamics<State> for MjCartPole<'_> {
    fn step(&mut self, s: &State, force: f64) -> Result<State> {
        self.set(s, force);
        self.data.step()?;
        Ok(self.state())
    }

    fn tau(&self) -> f64 {
        self.data.model().timestep()
    }

    fn name(&self) -> String {
        format!("mujoco {} mj_step", super::version_string())
    }
}
