//! PPO written out: configuration, policy heads, rollouts over several environments, GAE with
//! the truncation bootstrap, the clipped-surrogate update, `train(config, seed)`, metrics and
//! safetensors checkpoints. Each of PPO's four ingredients (GAE, advantage normalisation, the
//! clip, multi-epoch minibatching) is a config switch so the ablations change one flag.

pub mod bench;
pub mod checkpoint;
pub mod config;
pub mod engine;
pub mod gae;
pub mod head;
pub mod metrics;
pub mod robust;
pub mod rollout;
pub mod train;
pub mod update;

pub use checkpoint::{checkpoint_bytes, load_checkpoint, write_run, RunPaths};
pub use config::{Config, Engine, HeadConfig};
pub use head::{Categorical, Gaussian, PolicyHead};
pub use train::{train, Policy, RunResult};
