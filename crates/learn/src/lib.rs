//! Learning: the hand-written MLP and its kernels ([`nn`]), PPO from scratch ([`ppo`]), and
//! trained policies read from checkpoints and ONNX files ([`policy`]).

pub mod nn;
pub mod policy;
pub mod ppo;
