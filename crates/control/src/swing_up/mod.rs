//! Swing-up controllers by hand: the textbook nonlinear answers for the plants whose task starts
//! far from the upright, where LQR alone has nothing to say.
//!
//! - [`pendulum::EnergyShaping`]: Pendulum-v1, energy shaping after Åström & Furuta (2000),
//!   saturated at the torque limit, switching to the upright LQR inside a level set of LQR's
//!   cost.
//! - [`acrobot::SpongPumping`]: Acrobot-v1, energy pumping by collocated partial feedback
//!   linearisation after Spong (1995), on the nearest of the three torques. Acrobot-v1's episode
//!   ends at its goal height, so the swing-up is the whole task and no LQR switch is needed.

pub mod acrobot;
pub mod pendulum;
