//! The physical limit (issue 19): the largest disturbance *any* controller could survive with
//! CartPole-v1's ±10 N, explicit-Euler plant and termination test — bracketed by certificates.
pub mod interval;
pub mod mpc;
pub mod pole;
pub mod refute;
pub mod track;
pub mod witness;
