//! The plants polebench measures, each bit-exact with its reference, behind one trait
//! ([`Plant`]), with the episodes ([`mod@env`]) and disturbances ([`perturbed`]) any plant has, and
//! each plant's checks.

pub mod acrobot;
pub mod action;
pub mod cartpole;
pub mod checks;
pub mod double_cartpole;
pub mod env;
pub mod goal;
pub mod id;
#[cfg(feature = "mujoco")]
pub mod mujoco;
pub mod noise;
pub mod pendulum;
pub mod perturbed;
pub mod plant;
pub mod throughput;

pub use action::Action;
pub use env::{Dynamics, Env, InitDist, Step};
pub use goal::{Goal, GoalTracker};
pub use id::PlantId;
pub use perturbed::{Perturbation, PerturbedPlant};
pub use plant::{start, ActionSpace, Axis, Factor, Plant, StateVector};
