//! PPO written out: configuration, policy heads, rollouts over several environments, GAE with
//! the truncation bootstrap, the clipped-surrogate update, `train(config, seed)`, one evaluation
//! loop, metrics and safetensors checkpoints. Each of PPO's four ingredients (GAE, advantage
//! normalisation, the clip, multi-epoch minibatching) is a config switch so the ablations change
//! one flag.
//!
//! | module | one job |
//! |---|---|
//! | [`config`] | every knob, declared once ([`Config`], [`Ablations`], [`Switches`], [`Family`], [`Engine`]) |
//! | [`request`] | a front end's request for one run (`polebench train`'s flags) → a [`Config`] |
//! | [`episodes`] | the seam: where training episodes start and what disturbs them; CartPole-v1's default |
//! | [`head`] | categorical and Gaussian policy heads |
//! | `surrogate_avx512` | the clipped surrogate, exp and log sixteen samples at a time, for the heads' loss kernels |
//! | `categorical_avx512`, `gaussian_avx512` | each head's loss over a whole minibatch in AVX-512 |
//! | [`rollout`] | stepping the environments in lockstep into a [`rollout::Buffer`] |
//! | [`gae`] | advantages and returns |
//! | [`update`] | the clipped-surrogate update with its hand-written gradients |
//! | [`train`] | [`Policy`], [`RunResult`] and the loop rollout → GAE → update → metrics |
//! | [`eval`] | one evaluation loop, greedy or sampled actions |
//! | [`clock`] | where the wall time goes, kept by the caller |
//! | [`metrics`] | the episode window, per-update rows, CSV |
//! | [`checkpoint`] | safetensors checkpoints and the run's three files |
//! | [`engine`] | the simulators a run steps with (Rust plant, MuJoCo) |
//! | [`plant`] | a run on each named plant: its defaults and its training |
//! | [`plant_io`] | what a policy for each named plant reads and drives; `Config::plant`'s serialised form |
//! | [`bench`] | speed of the minibatch step and of whole runs |

pub mod agent;
pub mod bench;
pub mod bounds;
#[cfg(target_arch = "x86_64")]
pub mod categorical_avx512;
pub mod checkpoint;
pub mod clock;
pub mod config;
pub mod engine;
pub mod episodes;
pub mod eval;
pub mod gae;
#[cfg(target_arch = "x86_64")]
pub mod gaussian_avx512;
pub mod head;
pub mod metrics;
pub mod plant;
pub mod plant_io;
pub mod request;
pub mod robust;
pub mod rollout;
pub mod settings;
pub mod step_parts;
pub mod surrogate;
#[cfg(target_arch = "x86_64")]
pub mod surrogate_avx512;
pub mod train;
pub mod update;

pub use agent::Policy;
pub use checkpoint::{checkpoint_bytes, load_checkpoint, load_checkpoint_for, write_run, RunPaths};
pub use config::{Ablations, Config, Engine, Family, HeadConfig, Switches};
pub use head::{Categorical, Gaussian, PolicyHead};
pub use plant::train_plant;
pub use request::Request;
pub use train::{train, train_on, train_with, RunResult};
