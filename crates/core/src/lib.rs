//! polebench's foundation, below every other crate: the one error type, atomic writes and JSON
//! with non-finite numbers, named seeded streams, the CPU clocks and the load average, the run
//! directory's names and format tags, the longest-first work queue, and progress bars.

pub mod clock;
pub mod error;
pub mod fmt;
pub mod guard;
pub mod io;
pub mod lock;
pub mod progress;
pub mod queue;
pub mod rng;
pub mod rundir;

pub use error::{Error, Result};
