//! # polebench
//!
//! What does a learned cart-pole controller buy over one you can solve for with pen and paper,
//! and what does it cost? polebench answers with measurements: a verified plant, an LQR
//! baseline computed by hand, PPO written from scratch, seed studies with honest statistics, and
//! a comparison on the basin of attraction rather than on reward curves.
//!
//! ## Module map
//!
//! | module | one job |
//! |---|---|
//! | [`plant`] | cart-pole physics (CartPole-v1 constants, closed-form accelerations, explicit and semi-implicit Euler, energy, momentum) and the episodic [`plant::Env`] |
//! | [`plant::reference`] | what the checks compare against: Lagrangian mass-matrix solve, RK4 |
//! | [`checks`] | verification checks as data, printed by `polebench verify` and asserted by the tests |
//! | [`control`] | the `Controller` trait shared by LQR and trained policies, and `Action` |
//! | [`rng`] | named, seeded ChaCha8 streams; no global RNG anywhere |
//! | [`bench`] | throughput measurements printed by `polebench bench` |
//! | [`io`] | run-directory files: atomic JSON writes (temp file + rename), reads that say what is wrong |
//! | [`error`] | the crate's error type |
//! | [`nn`] | f32/f64 MLP with hand-written forward and backward, orthogonal init, Adam, gradient clipping, fast tanh |
//! | [`ppo`] | PPO from scratch: config, policy heads, rollout, GAE with the truncation bootstrap, update, `train`, checkpoints |

pub mod bench;
pub mod checks;
pub mod control;
pub mod error;
pub mod io;
pub mod nn;
pub mod plant;
pub mod ppo;
pub mod rng;

pub use error::{Error, Result};
