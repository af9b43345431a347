//! One function per report section. Each takes the section's data as `Option<serde_json::Value>`
//! (`None` = not produced yet) and returns the section's HTML body; none can fail. Tables are
//! rendered generically from whatever the producer wrote; figures are drawn where data of a
//! known shape is found (see [`shapes`]).

pub mod checks;
pub mod compare;
pub mod demo;
pub mod energy;
pub mod lqr;
pub mod robust;
pub mod shapes;
pub mod study;

use super::figures;
use super::html;
use serde_json::Value;

/// Region-of-attraction maps for every grid found in `doc`.
pub fn grids(doc: &Value, section: &str) -> String {
    let mut s = String::new();
    for (path, v) in shapes::find_all(doc, &shapes::is_grid) {
        let Some(g) = shapes::grid(v) else { continue };
        let label = |k: &str, d: &str| v.get(k).and_then(Value::as_str).unwrap_or(d).to_string();
        let title = label("title", &format!("Region of attraction ({path})"));
        let fig = figures::heatmap::region(&title, &label("x_label", "x"), &label("y_label", "y"), &g);
        let n = g.survive.iter().flatten().count();
        let ok = g.survive.iter().flatten().filter(|&&b| b).count();
        let caption =
            format!("{path}: green = survived the episode, grey = failed; {ok} of {n} grid points survived.");
        s += &html::figure(&format!("{section}-roa-{path}"), fig, &caption);
    }
    s
}

/// Failures-vs-width charts for every width sweep found in `doc`.
pub fn width_sweeps(doc: &Value, section: &str) -> String {
    let mut s = String::new();
    for (path, v) in shapes::find_all(doc, &shapes::is_width_sweep) {
        let Some((series, episodes)) = shapes::width_series(v) else { continue };
        let fig = figures::lines::failures_vs_width(&series, episodes);
        s += &html::figure(
            &format!("{section}-width-{path}"),
            fig,
            &format!("{path}: failures against the half-width of the initial-velocity distribution."),
        );
    }
    s
}

/// The body shown for a missing or unreadable input.
pub fn absent(command: &str, problem: Option<String>) -> String {
    let mut s = problem.map(|p| html::unreadable(&p)).unwrap_or_default();
    s += &html::no_data(command);
    s
}
