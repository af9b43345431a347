//! Verification checks as data. Each check measures something in the run, states the bound it
//! is held to and whether it passed; `polebench verify` prints them and the tests assert them.
//! [`Checks`] is the result `verify --json` writes (`RUNS/checks.json`): the groups by name,
//! format-tagged, laid out by [`Checks::doc`] for the terminal and the report alike.

pub mod acrobot;
pub mod acrobot_reference;
pub mod double_cartpole;
pub mod env;
pub mod integrator_gap;
pub mod mujoco;
pub mod pendulum;
pub mod pendulum_reference;
pub mod reference_traj;

use crate::cartpole::{energy, explicit_euler, semi_implicit_euler, Params, State};
use polebench_doc::{self as doc, Cell, Doc, Table, Tone};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `bound` of a [`Check::measurement`]: there is none.
pub const MEASUREMENT: &str = "none (a measurement)";

/// One verification check and what it measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    #[serde(default, skip_serializing_if = "Option::is_none", with = "polebench_core::io::float")]
    pub value: Option<f64>,
    /// Why the check did not run (e.g. a cargo feature is off). A check that did not run is
    /// neither passed nor failed: `pass` is false and `verify` reports it separately.
    #[serde(default, skip_serializing_if = "Option::is_none")]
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

/// Every group `verify` ran, by name (`env`, `lqr`, `mujoco`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checks {
    #[serde(default = "untagged")]
    pub format: String,
    #[serde(flatten)]
    pub groups: BTreeMap<String, Vec<Check>>,
}

impl polebench_core::rundir::Tagged for Checks {
    const SPEC: polebench_core::rundir::Spec = polebench_core::rundir::CHECKS;
    fn format_mut(&mut self) -> &mut String {
        &mut self.format
    }
}

fn untagged() -> String {
    String::new()
}

impl Checks {
    pub fn new(groups: BTreeMap<String, Vec<Check>>) -> Self {
        Checks { format: polebench_core::rundir::CHECKS.format.into(), groups }
    }

    /// The checks that ran and failed, as `group/id`.
    pub fn failed(&self) -> Vec<String> {
        let each = self.groups.iter().flat_map(|(g, cs)| cs.iter().map(move |c| (g, c)));
        each.filter(|(_, c)| c.failed()).map(|(g, c)| format!("{g}/{}", c.id)).collect()
    }

    /// One table per group (a check that did not run says so, and why, rather than failing),
    /// then, when the cart-pole's `env` group ran, its energy drift beside checks E1–E3.
    pub fn doc(&self) -> Doc {
        let mut d = Doc::new();
        d.heading(1, "Verification checks");
        for (name, list) in &self.groups {
            group(&mut d, name, list);
        }
        if self.groups.contains_key("env") {
            d.append(energy_drift(self));
        }
        d
    }

    /// A check's numeric value by id, in any group.
    pub fn value(&self, id: &str) -> Option<f64> {
        self.groups.values().flatten().find(|c| c.id == id)?.value
    }
}

fn result(c: &Check) -> Cell {
    match &c.not_run {
        Some(why) => Cell { text: "not run".into(), tone: Tone::NotRun, title: Some(why.clone()) },
        // a measurement has no bound to pass: it is reported, never counted as a passed check
        None if c.pass && c.is_measurement() => Cell::toned("measured", Tone::Plain),
        None if c.pass => Cell::toned("pass", Tone::Pass),
        None => Cell::toned("FAIL", Tone::Fail),
    }
}

fn group(d: &mut Doc, name: &str, list: &[Check]) {
    let (measured, held): (Vec<&Check>, Vec<&Check>) = list.iter().partition(|c| c.is_measurement());
    let ran = held.iter().filter(|c| c.not_run.is_none()).count();
    let passed = held.iter().filter(|c| c.pass).count();
    let skipped = held.len() - ran;
    let mut note = if skipped > 0 { format!(", {skipped} not run") } else { String::new() };
    if !measured.is_empty() {
        note += &format!(", {} measurements", measured.len());
    }
    d.heading(2, format!("verify {name}: {passed} of {ran} run passed{note}"));
    let mut t = Table::new(["id", "what", "measured", "bound", "result"]);
    for c in list {
        let cells: Vec<Cell> = vec![
            c.id.clone().into(),
            c.what.clone().into(),
            c.measured.clone().into(),
            c.bound.clone().into(),
            result(c),
        ];
        t.rows.push(cells);
    }
    d.table(t);
}

/// Steps the drift figure simulates, and the step the short window ends at (E1's).
pub const DRIFT_STEPS: usize = 500;
pub const DRIFT_SHORT: usize = 50;

/// `(signed %, running max |%|)` per step 0..=DRIFT_STEPS of one integrator: θ₀ = 0.5 rad,
/// everything else zero, no force.
pub fn drift(step: fn(&Params, &State, f64) -> State) -> (Vec<f64>, Vec<f64>) {
    let p = Params::default();
    let mut s: State = [0.0, 0.0, 0.5, 0.0];
    let e0 = energy(&p, &s);
    let (mut signed, mut worst) = (vec![0.0], vec![0.0]);
    let mut w = 0.0f64;
    for _ in 0..DRIFT_STEPS {
        s = step(&p, &s, 0.0);
        let d = 100.0 * (energy(&p, &s) - e0) / e0;
        w = w.max(d.abs());
        signed.push(d);
        worst.push(w);
    }
    (signed, worst)
}

/// The energy-drift figure, and its running maxima beside the checks' own E1–E3 (a second,
/// independent loop over the same plant: the two columns must agree).
fn energy_drift(c: &Checks) -> Doc {
    use polebench_doc::figures::lines::{Lines, Series};
    let (semi, semi_max) = drift(semi_implicit_euler);
    let (expl, expl_max) = drift(explicit_euler);
    let series = |name: &str, v: &[f64]| Series {
        name: name.into(),
        points: v.iter().enumerate().map(|(i, y)| (i as f64, *y)).collect(),
    };
    let all = vec![
        series("semi-implicit, ΔE/E₀", &semi),
        series("explicit, ΔE/E₀", &expl),
        series("semi-implicit, running max |ΔE|/E₀", &semi_max),
        series("explicit, running max |ΔE|/E₀", &expl_max),
    ];
    let mut d = Doc::new();
    d.heading(2, "energy drift, no control");
    d.figure(doc::Figure::new(
        "checks-energy",
        "θ₀ = 0.5 rad, F = 0, 500 steps of each integrator on the Rust plant. Explicit Euler pumps energy in \
         without bound; semi-implicit Euler oscillates within a bounded band.",
        Lines::energy_drift(all),
    ));
    let pct = |v: Option<f64>| v.map(|x| format!("{} %", doc::fmt::sig(x, 4))).unwrap_or_else(|| "—".into());
    let mut t = Table::new(["max |ΔE|/E₀", "this figure", "checks E1, E2, E3"]);
    t.row(["semi-implicit, 50 steps".into(), pct(Some(semi_max[DRIFT_SHORT])), pct(c.value("E1"))]);
    t.row(["semi-implicit, 500 steps".into(), pct(Some(semi_max[DRIFT_STEPS])), pct(c.value("E2"))]);
    t.row(["explicit, 500 steps".into(), pct(Some(expl_max[DRIFT_STEPS])), pct(c.value("E3"))]);
    d.table(t);
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use polebench_doc::markdown;

    #[test]
    fn tables_in_reading_order_and_not_run_is_not_a_failure() {
        let c = Checks::new(BTreeMap::from([(
            "env".to_string(),
            vec![
                Check::at_most("E1", "drift", 6.69, 10.0),
                Check::not_run("V1", "qacc", "not built"),
                Check::new("V9", "bad", "2".into(), "≤ 1", false),
            ],
        )]));
        let md = markdown::render(&c.doc());
        assert!(md.contains("## verify env: 1 of 2 run passed, 1 not run"), "{md}");
        assert!(md.contains("| id | what | measured | bound | result |"));
        assert!(md.contains("| not run |") && md.contains("| FAIL |") && md.contains("| pass |"));
        assert_eq!(md.matches("| FAIL |").count(), 1);
        assert_eq!(c.failed(), ["env/V9"]);
        assert!(md.contains("| semi-implicit, 50 steps |") && md.contains("| 6.690 % |"));
        let html = polebench_doc::html::render(&c.doc());
        assert!(html.contains("<span class=\"notrun\" title=\"not built\">not run</span>"));
        assert!(html.contains("data-figure=\"checks-energy\""));
        // Without the cart-pole's env group (E1–E3) the cart-pole's energy figure is left out.
        let other = Checks::new(BTreeMap::from([(
            "pendulum".to_string(),
            vec![Check::at_most("P3", "j", 0.0, 1.0)],
        )]));
        let md = markdown::render(&other.doc());
        assert!(
            !md.contains("energy drift")
                && !polebench_doc::html::render(&other.doc()).contains("checks-energy")
        );
    }

    #[test]
    fn drift_matches_the_checks_computation() {
        // checks::mujoco::energy_table_rust is an independent loop over the same plant.
        let ((s50, s500), (_, e500)) = mujoco::energy_table_rust();
        let (_, semi) = drift(semi_implicit_euler);
        let (_, expl) = drift(explicit_euler);
        assert!((semi[DRIFT_SHORT] - s50).abs() < 1e-12 && (semi[DRIFT_STEPS] - s500).abs() < 1e-12);
        assert!((expl[DRIFT_STEPS] - e500).abs() < 1e-12);
        assert!(expl[DRIFT_STEPS] > 10.0 * semi[DRIFT_STEPS]);
    }

    #[test]
    fn checks_round_trip_with_a_nan_measurement_and_read_the_untagged_layout() {
        let c =
            Checks::new(BTreeMap::from([("env".to_string(), vec![Check::at_most("1", "x", f64::NAN, 1.0)])]));
        let text = serde_json::to_string(&c).unwrap();
        assert!(text.contains("\"value\":\"NaN\"") && text.contains("polebench-checks-1"));
        let back: Checks = serde_json::from_str(&text).unwrap();
        assert!(back.groups["env"][0].value.unwrap().is_nan() && !back.groups["env"][0].pass);
        let legacy: Checks =
            serde_json::from_str(r#"{"env":[{"bound":"-","id":"1","measured":"m","pass":true,"what":"w"}]}"#)
                .unwrap();
        assert_eq!(legacy.format, "");
        assert_eq!(legacy.groups["env"][0].id, "1");
    }
}
