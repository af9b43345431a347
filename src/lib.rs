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
//! | [`lqr`] | the LQR design: linearisation, exact discretisation, the Riccati recursion by hand, a doubling cross-check, gain, closed-loop eigenvalues, the bang-bang and clipped controllers, the weightings and gain rotation; no episode code |
//! | [`baseline`] | the LQR baseline measured on the plant (return, basin, widened sweeps, Q and R tables): `lqr_baseline.json` and its document |
//! | [`basin`] | episodes from exact states, critical-disturbance bisection, fine grid scans, widened sweeps, nominal return; for any `Controller` and either integrator |
//! | [`profile`] | the robustness profile of any controller: one bisection per axis (initial state, model mismatch, actuation, sensor noise, pushes) on `plant::perturbed`, batched |
//! | [`progress`] | progress bars, drawn on a terminal only |
//! | [`queue`] | one longest-first work queue (the study's runs, the leaderboard's members), results by job |
//! | [`rng`] | named, seeded ChaCha8 streams; no global RNG anywhere |
//! | [`bench`] | throughput measurements printed by `polebench bench`; the process's CPU clock ([`bench::cpu`]) |
//! | [`io`] | atomic writes (temp file + rename), reads that say what is wrong, non-finite numbers in JSON |
//! | [`rundir`] | the run directory: every path, file name and format tag under it; reads that check the tag |
//! | [`doc`] | the document model every result lays itself out in, with its Markdown and HTML renderers and the one palette |
//! | [`error`] | the crate's error type |
//! | [`plant::engine`] | the `Dynamics` trait: one control step of any cart-pole simulator (Rust plant or MuJoCo) |
//! | `mujoco` | (feature `mujoco`) safe RAII wrapper over the system MuJoCo and the MuJoCo cart-pole |
//! | [`render`] | one recorded episode (stepped on the plant by any controller) drawn as GIF, animated SVG or HTML |
//! | [`report`] | one self-contained HTML page assembled from the results' documents, the figure kinds (plotters SVG), the README's answer |
//! | [`guard`] | refuse to train above a load-average limit, naming the busiest process |
//! | [`study`] | seed-study plan (configs × seeds), parallel resumable runner, shards and merge, summaries; [`study::run`] is the whole sequence |
//! | [`stats`] | hand-written statistics for seed studies: censoring, median/IQR/IQM, permutation test, bootstrap CI, Kaplan–Meier, log-rank |
//! | [`nn`] | f32/f64 MLP with hand-written forward and backward, orthogonal init, Adam, gradient clipping, fast tanh |
//! | [`robust`] | robust training (widened, curriculum and pushed training starts, the nominal check) as implementations of PPO's episode seam ([`robust::training`]), and the robust study: every checkpoint through `compare`, medians with bootstrap intervals and permutation p-values against the default-trained PPO; `robust.json` |
//! | [`compare`] | LQR against any set of trained policies on the basin: nominal return, bisection and grid, widened sweep with common random numbers, 2-D region of attraction, stochastic-policy basin; `compare.json` |
//! | [`policy`] | policies read from files behind one batched interface: polebench checkpoints and (feature `onnx`) ONNX graphs from any framework, run by tract; the import convention (outputs, argmax ties, VecNormalize) and export |
//! | [`ppo`] | PPO from scratch: config (each knob declared once), policy heads, rollout, GAE with the truncation bootstrap, update, `train`, one evaluation loop, checkpoints; where training episodes start and what disturbs them comes in through one seam, [`ppo::episodes`] |

pub mod baseline;
pub mod basin;
pub mod bench;
pub mod checks;
pub mod compare;
pub mod control;
pub mod doc;
pub mod error;
pub mod guard;
pub mod io;
pub mod leaderboard;
pub mod limit;
pub mod lqr;
#[cfg(feature = "mujoco")]
pub mod mujoco;
pub mod nn;
pub mod plant;
pub mod policy;
pub mod ppo;
pub mod profile;
pub mod progress;
pub mod queue;
pub mod render;
pub mod report;
pub mod rng;
pub mod robust;
pub mod rundir;
pub mod stats;
pub mod study;

pub use error::{Error, Result};
