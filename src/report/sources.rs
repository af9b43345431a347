//! Where each section's data lives in the run directory and which command produces it: the one
//! table to edit when a producer's file name or command changes.

/// A section's inputs.
pub struct Source {
    /// Anchor id and heading.
    pub id: &'static str,
    pub heading: &'static str,
    /// JSON file relative to the run directory (study sections read a directory instead).
    pub file: &'static str,
    /// What the reader should run to fill the section.
    pub command: &'static str,
}

pub const CHECKS: Source = Source {
    id: "checks",
    heading: "Checks",
    file: "checks.json",
    command: "polebench verify all --json > runs/checks.json",
};
pub const LQR: Source =
    Source { id: "lqr", heading: "LQR", file: "lqr_baseline.json", command: "polebench lqr" };
pub const SEARCH: Source = Source {
    id: "search",
    heading: "PPO search",
    file: "study/discrete",
    command: "polebench study --mode search",
};
pub const SEEDS: Source = Source {
    id: "seeds",
    heading: "Seed study",
    file: "study/discrete",
    command: "polebench study --mode seeds",
};
pub const ABLATIONS: Source = Source {
    id: "ablations",
    heading: "Ablations",
    file: "study/discrete",
    command: "polebench study --mode ablations",
};
pub const CONTINUOUS: Source = Source {
    id: "continuous",
    heading: "Continuous",
    file: "study/continuous",
    command: "polebench study --family continuous --mode all",
};
pub const COMPARE: Source =
    Source { id: "compare", heading: "LQR against PPO", file: "compare.json", command: "polebench compare" };
pub const ROBUST: Source = Source {
    id: "robust",
    heading: "Robustness",
    file: "robust.json",
    command: "polebench study --mode robust",
};
pub const DEMO: Source = Source {
    id: "demo",
    heading: "Three controllers, one disturbance",
    file: "demo",
    command: "polebench reproduce (its demo stage renders runs/demo/*.svg)",
};

/// The budget assumed when no run states its own (the study's 150 000 steps).
pub const DEFAULT_BUDGET: f64 = 150_000.0;
