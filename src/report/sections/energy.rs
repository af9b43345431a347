//! The energy-drift comparison, computed here from the plant rather than read from a file:
//! θ₀ = 0.5 rad, everything else zero, no force, 500 steps of each integrator of the Rust
//! plant, energy from `plant::energy`. Four series: the signed relative change of energy and
//! its running maximum |ΔE|/E₀ for semi-implicit and explicit Euler. The running maxima at
//! steps 50 and 500 are what checks E1–E3 report, so the section also prints both side by side
//! (this computation against the checks file) as a consistency check of the figure itself.

use super::{figures, html};
use crate::plant::{energy, explicit_euler, semi_implicit_euler, Params, State};
use crate::report::figures::lines::Series;
use serde_json::Value;

/// Steps simulated, and the step the short window ends at.
pub const STEPS: usize = 500;
pub const SHORT: usize = 50;

/// `(signed %, running max |%|)` per step 0..=STEPS for one integrator.
pub fn drift(step: fn(&Params, &State, f64) -> State) -> (Vec<f64>, Vec<f64>) {
    let p = Params::default();
    let mut s: State = [0.0, 0.0, 0.5, 0.0];
    let e0 = energy(&p, &s);
    let (mut signed, mut worst) = (vec![0.0], vec![0.0]);
    let mut w = 0.0f64;
    for _ in 0..STEPS {
        s = step(&p, &s, 0.0);
        let d = 100.0 * (energy(&p, &s) - e0) / e0;
        w = w.max(d.abs());
        signed.push(d);
        worst.push(w);
    }
    (signed, worst)
}

fn series(name: &str, v: &[f64]) -> Series {
    Series { name: name.into(), points: v.iter().enumerate().map(|(i, y)| (i as f64, *y)).collect() }
}

/// A check's numeric `value` by id, anywhere in the checks document.
fn check_value(doc: &Value, id: &str) -> Option<f64> {
    doc.as_object()?
        .values()
        .filter_map(Value::as_array)
        .flatten()
        .find(|c| c.get("id").and_then(Value::as_str) == Some(id))?
        .get("value")?
        .as_f64()
}

/// The figure and its consistency table; `doc` is the checks file (for E1–E3).
pub fn section(doc: &Value) -> String {
    let (semi, semi_max) = drift(semi_implicit_euler);
    let (expl, expl_max) = drift(explicit_euler);
    let all = [
        series("semi-implicit, ΔE/E₀", &semi),
        series("explicit, ΔE/E₀", &expl),
        series("semi-implicit, running max |ΔE|/E₀", &semi_max),
        series("explicit, running max |ΔE|/E₀", &expl_max),
    ];
    let mut s = String::from("<h3>energy drift, no control</h3>");
    s += &html::figure(
        "checks-energy",
        figures::lines::energy_drift(&all),
        "θ₀ = 0.5 rad, F = 0, 500 steps of each integrator on the Rust plant, computed while building this report. \
         Explicit Euler pumps energy in without bound; semi-implicit Euler oscillates within a bounded band.",
    );
    let cell = |v: Option<f64>| v.map(|x| format!("{} %", html::sig(x, 4))).unwrap_or_else(|| "—".into());
    let rows = vec![
        vec!["semi-implicit, 50 steps".into(), cell(Some(semi_max[SHORT])), cell(check_value(doc, "E1"))],
        vec!["semi-implicit, 500 steps".into(), cell(Some(semi_max[STEPS])), cell(check_value(doc, "E2"))],
        vec!["explicit, 500 steps".into(), cell(Some(expl_max[STEPS])), cell(check_value(doc, "E3"))],
    ];
    s += &html::table(&["max |ΔE|/E₀", "this figure", "checks file (E1, E2, E3)"], &rows);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drift_matches_the_checks_computation() {
        // checks::mujoco::energy_table_rust is an independent loop over the same plant.
        let ((s50, s500), (_, e500)) = crate::checks::mujoco::energy_table_rust();
        let (_, semi) = drift(semi_implicit_euler);
        let (_, expl) = drift(explicit_euler);
        assert!((semi[SHORT] - s50).abs() < 1e-12 && (semi[STEPS] - s500).abs() < 1e-12);
        assert!((expl[STEPS] - e500).abs() < 1e-12);
        assert!(expl[STEPS] > 10.0 * semi[STEPS]);
    }
}
