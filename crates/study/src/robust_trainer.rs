//! The study's PPO trainer for the robust study: training through
//! [`polebench_learn::ppo::robust::train`], so that a variant's robust sections (curriculum,
//! pushes, the nominal check) run and their trace lands in the run file.

use crate::plan::{ConfigSpec, Family};
use crate::{PpoTrainer, TrainOutcome, Trainer};
use polebench_core::Result;
use polebench_learn::ppo::robust::{train, Trace};

/// The study's PPO trainer, training through [`train`]: what the robust study runs its plan
/// with. Same name and budget as the trainer it wraps, so its run files are that trainer's.
pub struct StudyTrainer<'a>(pub &'a PpoTrainer);

impl Trainer for StudyTrainer<'_> {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn budget(&self) -> u64 {
        self.0.budget()
    }
    fn run(&self, family: Family, spec: &ConfigSpec, seed: u64) -> Result<TrainOutcome> {
        let t = train(&self.0.config_for_family(family, spec), seed)?;
        PpoTrainer::outcome(&t.run, t.robust.as_ref().map(Trace::run_file_extra))
    }
}
