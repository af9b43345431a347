//! The seed study: a plan of configurations × seeds ([`plan`]), run in parallel, resumably and
//! optionally sharded ([`runner`], [`shard`]), by any [`trainer::Trainer`], and summarised from
//! the run files into `summary.json` and `summary.md` ([`summary`], [`markdown`]). The whole
//! sequence is one call, [`run`] ([`sequence`]), for the command line and any other front end.
//!
//! Layout under a study root: `<root>/<family>/<config>/seed<k>.json` and
//! `<root>/<family>/summary.{json,md}`.

pub mod markdown;
pub mod plan;
pub mod robust_trainer;
pub mod run_files;
pub mod runner;
pub mod sequence;
pub mod shard;
pub mod summary;
pub mod trainer;

pub use plan::{Family, Mode};
pub use sequence::{merge, run, Options, Outcome};
pub use shard::Shard;
pub use summary::Summary;
pub use trainer::{PpoTrainer, RunRecord, SyntheticTrainer, TrainOutcome, Trainer};
