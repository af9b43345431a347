//! One controller the leaderboard measures, as gathered and as matched against the profiles a
//! run directory already holds.

use polebench_control::Controller;

/// A measured controller.
pub struct Entry {
    pub label: String,
    /// The training seed, if it has one.
    pub seed: Option<u64>,
    pub controller: Box<dyn Controller>,
    /// The SHA-256 of the bytes it was loaded from, if it was read from a file (what
    /// [`super::reuse`] matches).
    pub sha256: Option<String>,
}

impl Entry {
    /// A controller that was not read from a file.
    pub fn built(label: impl Into<String>, controller: Box<dyn Controller>) -> Entry {
        Entry { label: label.into(), seed: None, controller, sha256: None }
    }
}
