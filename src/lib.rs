//! # polebench
//!
//! What does a learned cart-pole controller buy over one you can solve for with pen and paper,
//! and what does it cost? This crate is the top layer: it assembles the results of the crates
//! below it (`compare`, the leaderboard, the robust study, the physical limit's fractions) and
//! builds the report. `docs/architecture.md` holds the one module map.
//!
//! The lower crates' modules are re-exported under the names they have always had
//! (`polebench::cartpole`, `polebench::ppo`, …), so that a user of the library, the tests and the
//! Python module see one crate.

pub mod bench;
pub mod compare;
pub mod leaderboard;
pub mod plants_study;
pub mod render;
pub mod report;
pub mod robust;
pub mod watch;

pub use polebench_control::{self as control, lqr, swing_up};
pub use polebench_core::{clock, error, fmt, guard, io, lock, progress, queue, rng, rundir, Error, Result};
pub use polebench_doc as doc;
pub use polebench_learn::{nn, policy, ppo};
pub use polebench_measure::{baseline, basin, limit, profile, roa};
pub use polebench_plants as plants;
pub use polebench_plants::cartpole;
#[cfg(feature = "mujoco")]
pub use polebench_plants::mujoco;
pub use polebench_stats as stats;
pub use polebench_study as study;

/// The verification checks of every layer, as `polebench verify` runs them.
pub mod checks {
    pub use polebench_control::checks::{lqr, mujoco, swing_up, upright};
    pub use polebench_plants::checks::*;
}
