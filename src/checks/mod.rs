//! Verification checks as data. Each check measures something in the run, states the bound it
//! is held to and whether it passed; `polebench verify` prints them and the tests assert them.

pub mod env;
pub mod lqr;
pub mod mujoco;
pub mod reference_traj;

use serde::Serialize;

/// The `bound` of a [`Check::measurement`]: there is none.
pub const MEASUREMENT: &str = "none (a measurement)";

/// One verification check and what it measured.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// Short identifier, e.g. `"2a"` or `"L3"`.
    pub id: String,
    /// What was compared with what.
    pub what: String,
    /// The measured figure, as a human reads it.
    pub measured: String,
    /// The bound the measurement is held to.
    pub bound: String,
    pub pass: bool,
    /// The measured figure as a number, where there is one (for machines).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Why the check did not run (e.g. a cargo feature is off). A check that did not run is
    /// neither passed nor failed: `pass` is false and `verify` reports it separately.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub not_run: Option<String>,
}

impl Check {
    /// A check whose measurement is a number held below `bound`.
    pub fn at_most(id: &str, what: &str, value: f64, bound: f64) -> Self {
        Check {
            id: id.into(),
            what: what.into(),
            measured: format!("{value:.3e}"),
            bound: format!("≤ {bound:.1e}"),
            // NaN compares false, so a NaN measurement fails.
            pass: value <= bound,
            value: Some(value),
            not_run: None,
        }
    }

    /// A check with free-form measured and bound text.
    pub fn new(id: &str, what: &str, measured: String, bound: &str, pass: bool) -> Self {
        Check {
            id: id.into(),
            what: what.into(),
            measured,
            bound: bound.into(),
            pass,
            value: None,
            not_run: None,
        }
    }

    /// A figure measured in this run and reported, held to no bound (a throughput, say). It is
    /// shown as "measured" and never counted as a passed check; `pass` says only that the
    /// measurement produced a finite figure (a NaN still fails).
    pub fn measurement(id: &str, what: &str, measured: String, value: f64) -> Self {
        Check {
            id: id.into(),
            what: what.into(),
            measured,
            bound: MEASUREMENT.into(),
            pass: value.is_finite(),
            value: Some(value),
            not_run: None,
        }
    }

    /// Whether this is a [`Check::measurement`] rather than a check against a bound.
    pub fn is_measurement(&self) -> bool {
        self.bound == MEASUREMENT && self.not_run.is_none()
    }

    /// A check that could not run in this build, saying why. Never counted as passed.
    pub fn not_run(id: &str, what: &str, reason: &str) -> Self {
        Check {
            id: id.into(),
            what: what.into(),
            measured: reason.into(),
            bound: "-".into(),
            pass: false,
            value: None,
            not_run: Some(reason.into()),
        }
    }

    /// Failed: ran and did not meet its bound.
    pub fn failed(&self) -> bool {
        !self.pass && self.not_run.is_none()
    }

    /// Attach the numeric value of the measurement.
    pub fn with_value(mut self, value: f64) -> Self {
        self.value = Some(value);
        self
    }
}

/// Render checks as an aligned text table.
pub fn table(title: &str, checks: &[Check]) -> String {
    let id_w = checks.iter().map(|c| c.id.chars().count()).max().unwrap_or(2).max(2);
    let what_w = checks.iter().map(|c| c.what.chars().count()).max().unwrap_or(5).max(5);
    let meas_w = checks.iter().map(|c| c.measured.chars().count()).max().unwrap_or(8).max(8);
    let bound_w = checks.iter().map(|c| c.bound.chars().count()).max().unwrap_or(5).max(5);
    let pad = |s: &str, w: usize| format!("{s}{}", " ".repeat(w.saturating_sub(s.chars().count())));
    let mut out = format!("{title}\n");
    out += &format!(
        "{}  {}  {}  {}  result\n",
        pad("id", id_w),
        pad("check", what_w),
        pad("measured", meas_w),
        pad("bound", bound_w)
    );
    for c in checks {
        out += &format!(
            "{}  {}  {}  {}  {}\n",
            pad(&c.id, id_w),
            pad(&c.what, what_w),
            pad(&c.measured, meas_w),
            pad(&c.bound, bound_w),
            if c.pass && c.is_measurement() {
                "measured"
            } else if c.pass {
                "pass"
            } else if c.not_run.is_some() {
                "not run"
            } else {
                "FAIL"
            }
        );
    }
    let (measured, held): (Vec<&Check>, Vec<&Check>) = checks.iter().partition(|c| c.is_measurement());
    let passed = held.iter().filter(|c| c.pass).count();
    let not_run = held.iter().filter(|c| c.not_run.is_some()).count();
    out += &format!("{passed}/{} checks passed", held.len());
    if not_run > 0 {
        out += &format!(", {not_run} not run");
    }
    if !measured.is_empty() {
        out += &format!(", {} measurements", measured.len());
    }
    out += "\n";
    out
}
