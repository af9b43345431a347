//! The bounds [`super::Config::validate`] enforces on every knob (the config module's table):
//! what a configuration file may ask for without the run exhausting the machine.

pub const NUM_ENVS: usize = 4096;
pub const NUM_STEPS: usize = 65_536;
/// Transitions per batch, `num_envs × num_steps`.
pub const BATCH: usize = 1 << 18;
/// Environment steps of one run.
pub const BUDGET: u64 = 1 << 30;
/// Updates of one run, `budget / batch` (one row of metrics each).
pub const UPDATES: u64 = 1 << 20;
pub const WINDOW: usize = 100_000;
pub const EVAL_EPISODES: usize = 10_000;
pub const MAX_EPISODE_STEPS: u32 = 100_000;
/// The greedy evaluation's worst case, `eval_episodes × max_episode_steps`.
pub const EVAL_STEPS: u64 = 10_000_000;
pub const EPOCHS: usize = 100;
pub const LAYERS: usize = 8;
pub const WIDTH: usize = 1024;
/// Rows × total hidden width one network holds activations for (128 MiB of f32).
pub const ACTIVATIONS: usize = 1 << 25;
/// Largest |component| of a start state: the bound of every state a user gives.
pub const INIT_ABS: f64 = polebench_plants::cartpole::text::STATE_BOUND;
