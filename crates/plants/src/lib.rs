//! The plants polebench measures, each bit-exact with its reference, and their checks.

pub mod action;
pub mod checks;
#[cfg(feature = "mujoco")]
pub mod mujoco;
pub mod cartpole;

pub use action::Action;
