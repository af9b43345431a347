//! The LQR section from `runs/lqr_baseline.json` (`polebench lqr`; schema in
//! `crate::lqr::baseline::Baseline`): the design (K, P, ρ, eigenvalues, the Riccati
//! recursion against structured doubling), nominal return, the basin table (critical θ̇₀, ẋ₀, θ₀
//! per controller and plant, with the fine-grid flip counts), the widened-velocity sweep, and the
//! Q and R tables. Every field is read optionally: a missing one shows as "—", never an error.

use super::{figures, html};
use crate::report::figures::lines::Series;
use crate::report::sources::LQR;
use serde_json::Value;

fn f(v: &Value, path: &[&str]) -> Option<f64> {
    path.iter().try_fold(v, |v, k| v.get(k))?.as_f64()
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map(|x| html::sig(x, digits)).unwrap_or_else(|| "—".into())
}

fn count(v: Option<f64>) -> String {
    v.map(html::int).unwrap_or_else(|| "—".into())
}

/// Weights as typed (1, 10, 0.5), not padded to significant digits.
fn plain_vec(v: Option<&Value>) -> String {
    match v.and_then(Value::as_array) {
        Some(a) => format!("diag({})", a.iter().map(html::cell).collect::<Vec<_>>().join(", ")),
        None => "—".into(),
    }
}

fn vec_cell(v: Option<&Value>, digits: usize) -> String {
    match v.and_then(Value::as_array) {
        Some(a) => format!("[{}]", a.iter().map(|x| num(x.as_f64(), digits)).collect::<Vec<_>>().join(", ")),
        None => "—".into(),
    }
}

fn design(d: &Value) -> String {
    let eig = d
        .get("eigenvalues")
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .filter_map(|p| {
                    let (re, im) = (p.get(0)?.as_f64()?, p.get(1)?.as_f64()?);
                    Some(if im == 0.0 {
                        html::sig(re, 6)
                    } else {
                        format!(
                            "{} {} {}i",
                            html::sig(re, 6),
                            if im < 0.0 { "−" } else { "+" },
                            html::sig(im.abs(), 4)
                        )
                    })
                })
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_else(|| "—".into());
    let p_rows: Vec<Vec<String>> = d
        .get("P")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .map(|r| r.as_array().into_iter().flatten().map(|x| num(x.as_f64(), 7)).collect())
        .collect();
    let cc = d.get("cross_check").cloned().unwrap_or(Value::Null);
    let mut s = html::kv(&[
        ("weights Q (diagonal), R", format!("{}, R = {}", plain_vec(d.pointer("/weights/q")), f(d, &["weights", "r"]).map(html::num).unwrap_or_default())),
        ("gain K (u = −Kx, x = [x, ẋ, θ, θ̇])", vec_cell(d.get("K"), 7)),
        ("closed-loop spectral radius ρ(Ad − Bd K)", num(f(d, &["rho"]), 6)),
        ("closed-loop eigenvalues", eig),
        (
            "Riccati recursion",
            format!(
                "{} sweeps (predicted {}), converged {}, last relative change {}",
                count(f(d, &["sweeps"])),
                num(f(d, &["predicted_sweeps"]), 4),
                d.get("converged").map(html::cell).unwrap_or_default(),
                num(f(d, &["last_rel_change"]), 3)
            ),
        ),
        (
            "cross-check",
            format!(
                "{} ({} iterations): P differs by {} (relative), K by {}",
                cc.get("method").and_then(Value::as_str).map(html::esc).unwrap_or_default(),
                count(f(&cc, &["iterations"])),
                num(f(&cc, &["p_rel_diff"]), 3),
                num(f(&cc, &["k_rel_diff"]), 3)
            ),
        ),
        (
            "return, bang-bang, CartPole-v1 resets",
            format!(
                "mean {} (min {}, max {}) over {} episodes, {} failures; max |x| {} m (median of per-episode max {} m)",
                num(f(d, &["return", "mean"]), 4),
                num(f(d, &["return", "min"]), 4),
                num(f(d, &["return", "max"]), 4),
                count(f(d, &["return", "episodes"])),
                count(f(d, &["return", "failures"])),
                num(f(d, &["return", "max_abs_x"]), 3),
                num(f(d, &["return", "median_max_abs_x"]), 3)
            ),
        ),
    ]);
    if p_rows.len() == 4 {
        s += "<h4>P (solution of the discrete algebraic Riccati equation)</h4>";
        s += &html::table(&["", "x", "ẋ", "θ", "θ̇"], &{
            let names = ["x", "ẋ", "θ", "θ̇"];
            p_rows
                .into_iter()
                .zip(names)
                .map(|(mut r, n)| {
                    r.insert(0, format!("<b>{n}</b>"));
                    r
                })
                .collect::<Vec<_>>()
        });
    }
    s
}

/// One axis of a controller's basin: bisection critical value and the fine grid.
fn axis_cells(a: Option<&Value>) -> [String; 2] {
    let Some(a) = a else { return ["—".into(), "—".into()] };
    // `ControllerBasin` nests {bisection, coarse, fine}; `OtherPlant` holds the bisection itself.
    let bis = a.get("bisection").unwrap_or(a);
    let crit = num(f(bis, &["critical"]), 7);
    let grid = match a.get("fine") {
        Some(g) => format!(
            "smallest failing {}, {} flips in [{}, {}] (spacing {})",
            num(f(g, &["smallest_failing"]), 7),
            count(f(g, &["flips"])),
            num(g.pointer("/flip_range/0").and_then(Value::as_f64), 7),
            num(g.pointer("/flip_range/1").and_then(Value::as_f64), 7),
            num(f(g, &["spacing"]), 2)
        ),
        None => "bisection only".into(),
    };
    [crit, grid]
}

fn basin(d: &Value) -> String {
    let Some(b) = d.get("basin").and_then(Value::as_object) else { return String::new() };
    let mut rows = Vec::new();
    for (_, c) in b {
        let who = format!(
            "{} on the {} plant",
            c.get("controller").and_then(Value::as_str).map(html::esc).unwrap_or_default(),
            c.get("integrator").and_then(Value::as_str).map(html::esc).unwrap_or_default()
        );
        let [td, tdg] = axis_cells(c.get("theta_dot"));
        let [xd, xdg] = axis_cells(c.get("x_dot"));
        let [th, _] = axis_cells(c.get("theta"));
        rows.push(vec![who, td, tdg, xd, xdg, th]);
    }
    "<h3>basin: critical disturbance from the exact origin</h3>".to_string()
        + &html::table(
            &["controller", "θ̇₀ (rad/s)", "θ̇₀ fine grid", "ẋ₀ (m/s)", "ẋ₀ fine grid", "θ₀ (rad)"],
            &rows,
        )
        + "<p>Bisection in [0, 4], 60 halvings, survive = no termination in 500 steps. The survive set is not \
           monotone near the edge: the fine grid counts how often the outcome flips, so a single critical \
           value is only meaningful with its bracket.</p>"
}

/// The LQR-only widened sweep as rows `{width, failures, episodes}`.
pub fn widened_series(d: &Value) -> Option<(Series, Option<u64>)> {
    let rows = d.get("widened")?.as_array()?;
    let points: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| Some((r.get("w").or(r.get("width"))?.as_f64()?, r.get("failures")?.as_f64()?)))
        .collect();
    let episodes = rows.iter().find_map(|r| r.get("episodes").and_then(Value::as_u64));
    (!points.is_empty()).then(|| (Series { name: "LQR bang-bang".into(), points }, episodes))
}

fn widened(d: &Value, with_figure: bool) -> String {
    let Some((series, episodes)) = widened_series(d) else { return String::new() };
    let rows: Vec<Vec<String>> = series
        .points
        .iter()
        .map(|(w, n)| {
            vec![html::sig(*w, 3), html::int(*n), episodes.map(|e| html::int(e as f64)).unwrap_or_default()]
        })
        .collect();
    let mut s = "<h3>widened initial velocities</h3>".to_string()
        + &html::table(&["half-width w (ẋ₀, θ̇₀ ~ U(−w, w))", "failures", "episodes"], &rows);
    if with_figure {
        s += &html::figure(
            "lqr-widened",
            figures::lines::failures_vs_width(&[series], episodes),
            "LQR bang-bang only (no compare.json yet): failures out of the same widened initial states at each width.",
        );
    }
    s
}

fn q_table(d: &Value) -> String {
    let Some(rows) = d.get("q_table").and_then(Value::as_array) else { return String::new() };
    let rows: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.get("name").and_then(Value::as_str).map(html::esc).unwrap_or_default(),
                vec_cell(r.get("k"), 5),
                num(f(r, &["rho"]), 6),
                count(f(r, &["sweeps"])),
                num(f(r, &["return", "mean"]), 4),
                num(f(r, &["critical_theta_dot"]), 6),
                num(f(r, &["max_abs_x"]), 3),
            ]
        })
        .collect();
    "<h3>Q sweep (R = 1)</h3>".to_string()
        + &html::table(&["Q", "K", "ρ", "sweeps", "mean return", "critical θ̇₀ (rad/s)", "max |x| (m)"], &rows)
}

fn r_sweep(d: &Value) -> String {
    let Some(rs) = d.get("r_sweep") else { return String::new() };
    let rows: Vec<Vec<String>> = rs
        .get("rows")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .map(|r| {
            vec![
                f(r, &["r"]).map(html::num).unwrap_or_default(),
                vec_cell(r.get("k"), 5),
                vec_cell(r.get("direction"), 4),
                num(f(r, &["angle_from_first"]).map(f64::to_degrees), 3),
                num(f(r, &["rho"]), 6),
                num(f(r, &["return", "mean"]), 4),
                num(f(r, &["return", "max_abs_x"]), 3),
            ]
        })
        .collect();
    format!(
        "<h3>R sweep (Q = {})</h3>{}<p>Across the sweep the gain's direction turns by {}° (largest pairwise angle {}°); \
         the spread of bang-bang mean return over the sweep is {}.</p>",
        plain_vec(rs.get("q")),
        html::table(&["R", "K", "K / |K|", "angle from first (°)", "ρ", "mean return", "max |x| (m)"], &rows),
        num(f(rs, &["rotation_angle"]).map(f64::to_degrees), 3),
        num(f(rs, &["max_pairwise_angle"]).map(f64::to_degrees), 3),
        num(f(rs, &["return_spread"]), 3),
    )
}

/// The section; `compare_present` moves the widened figure to the comparison section.
pub fn render(doc: Option<Value>, compare_present: bool) -> String {
    let Some(d) = doc else { return html::no_data(LQR.command) };
    design(&d) + &basin(&d) + &widened(&d, !compare_present) + &q_table(&d) + &r_sweep(&d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn reads_the_baseline_schema_and_tolerates_missing_fields() {
        let d = json!({
            "K": [-0.91, -2.13, -30.59, -7.84], "rho": 0.983919,
            "eigenvalues": [[0.98, 0.0098], [0.98, -0.0098]],
            "basin": {"bang_bang": {"controller": "LQR bang-bang", "integrator": "explicit",
                "theta_dot": {"bisection": {"critical": 2.169320341729921},
                              "fine": {"smallest_failing": 2.16287, "flips": 165, "flip_range": [2.16286, 2.19], "spacing": 1e-5}}}},
            "widened": [{"w": 0.5, "episodes": 200, "failures": 0}, {"w": 2.5, "episodes": 200, "failures": 71}],
        });
        let s = render(Some(d), false);
        assert!(s.contains("2.169320") && s.contains("165 flips") && s.contains("0.983919"));
        assert!(s.contains("data-figure=\"lqr-widened\"") && s.contains("out of 200"));
        assert!(s.contains("0.980000 − 0.009800i"));
        let s = render(Some(json!({})), true);
        assert!(!s.contains("data-figure"));
    }
}
