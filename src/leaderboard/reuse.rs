//! Profiles another stage of the same run already measured, taken instead of measured again
//! when they are provably the same measurement. `compare` profiles every baseline checkpoint
//! (`compare.json`'s `profile.ppo`) with the profile options the leaderboard uses by default;
//! a leaderboard member takes such a profile only when all of these hold:
//!
//! - the file was written by this crate version (`crate_version`) built from the same sources
//!   (`profile.source_digest`: a file from any other build, or without the key, reuses nothing);
//! - the profile is in this build's profile format and was measured under exactly the
//!   leaderboard's options (`profile.options`, the grid included);
//! - it is the member's label, and the bytes the member was loaded from have the SHA-256
//!   `compare` recorded for the bytes it loaded (`profile.ppo_sha256`; a file without that key
//!   reuses nothing). Both digests are taken when the file is read
//!   ([`polebench_learn::policy::PolicyFile::sha256`]), so they name what was measured, even if the file
//!   changes later.
//!
//! The figures are then the same by construction: a profile is a deterministic function of the
//! controller (its file's bytes), the options and the code. The reused profile keeps its own
//! cost (`compare` measured it and reused its own bisections and grid, so its step count is
//! smaller than a fresh profile's); each reused member says where its profile came from.

use super::entry::Entry;
use crate::compare::CompareReport;
use polebench_core::rundir::{self, RunDir};
use polebench_measure::profile::{self, Profile};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Where a reused profile came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reused {
    /// The file that holds it (`…/compare.json`) and the key within it.
    pub file: String,
    pub key: String,
    /// The SHA-256 of the member's file, the same at both measurements.
    pub sha256: String,
}

/// The profiles a run directory already holds, with what identifies each one's input.
#[derive(Default)]
pub struct Prior {
    source: PathBuf,
    /// (profile, SHA-256 of its file, index in `profile.ppo`).
    profiles: Vec<(Profile, String, usize)>,
}

impl Prior {
    /// The profiles of `rd`'s `compare.json`, if it is there, readable, of this crate version
    /// and carries the file digests; otherwise none (everything is measured).
    pub fn of_run(rd: &RunDir) -> Prior {
        let source = rd.file(&rundir::COMPARE);
        let rundir::Read::Found(report) = rundir::read::<CompareReport>(&source) else {
            return Prior::default();
        };
        Prior::of_compare(report, source)
    }

    /// The profiles of one comparison `report` read from `source`.
    pub fn of_compare(report: CompareReport, source: PathBuf) -> Prior {
        let same_code = |s: &crate::compare::ProfileSection| {
            report.crate_version == env!("CARGO_PKG_VERSION")
                && s.source_digest.as_deref() == Some(crate::compare::profile::SOURCE_DIGEST)
        };
        let Some(section) = report.profile.filter(same_code) else {
            return Prior::default();
        };
        let profiles = section
            .ppo
            .into_iter()
            .zip(section.ppo_sha256)
            .enumerate()
            .filter_map(|(i, (p, d))| Some((p, d?, i)))
            .filter(|(p, _, _)| p.format == profile::FORMAT)
            .collect();
        Prior { source, profiles }
    }

    /// How many profiles it offers.
    pub fn len(&self) -> usize {
        self.profiles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.profiles.is_empty()
    }

    /// The profile `e` would measure under `opts`, if one is here: same label, same options,
    /// and `e` was loaded from bytes of the recorded digest.
    pub fn find(&self, e: &Entry, opts: &profile::Options) -> Option<(Profile, Reused)> {
        let candidates: Vec<usize> = (0..self.profiles.len())
            .filter(|&i| self.profiles[i].0.controller == e.label && self.profiles[i].0.options == *opts)
            .collect();
        if candidates.is_empty() {
            return None;
        }
        let loaded = e.sha256.as_deref()?;
        let (p, _, at) = candidates.into_iter().map(|i| &self.profiles[i]).find(|c| c.1 == loaded)?;
        let reused = Reused {
            file: self.source.display().to_string(),
            key: format!("profile.ppo[{at}]"),
            sha256: loaded.to_string(),
        };
        Some((p.clone(), reused))
    }
}
