//! The control layer's verification checks: the LQR design's and, with MuJoCo, the controllers
//! on the MuJoCo plant.

pub mod lqr;
pub mod mujoco;
pub mod swing_up;
pub mod upright;
