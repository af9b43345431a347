//! Robustness, from `robust.json` (format `polebench-robust-1`, written by `polebench study
//! --mode robust`; schema in `crate::robust::RobustReport`): the answer in the study's own
//! words, then one row per training variant with median and 95 % bootstrap interval of nominal
//! steps-to-threshold, critical θ̇₀ and ẋ₀ (and as multiples of LQR's), ROA area ratio and
//! failures at the headline width, each with its verdict against LQR; LQR's own figures last;
//! and a failures-vs-width chart of every variant's median beside LQR. Numbers are read, not
//! recomputed.

use super::{figures, html};
use crate::report::figures::lines::Series;
use serde_json::Value;

/// The width the answer's failure figure is taken at (the robust study's headline).
const HEADLINE_WIDTH: f64 = 2.0;

fn f(v: &Value, path: &str) -> Option<f64> {
    v.pointer(path).and_then(Value::as_f64)
}

fn n(v: Option<f64>, d: usize) -> String {
    v.map(|x| html::sig(x, d)).unwrap_or_else(|| "—".into())
}

/// "median [low, high]" of a `Measure`'s interval.
fn ci(m: &Value, d: usize) -> String {
    ci_with(m, &|x| html::sig(x, d))
}

fn ci_with(m: &Value, fmt: &dyn Fn(f64) -> String) -> String {
    match (f(m, "/ci/median"), f(m, "/ci/low"), f(m, "/ci/high")) {
        (Some(a), Some(lo), Some(hi)) => format!("{} [{}, {}]", fmt(a), fmt(lo), fmt(hi)),
        (Some(a), _, _) => fmt(a),
        _ => "—".into(),
    }
}

/// A count as written (43, 55.5).
fn count(v: Option<f64>) -> String {
    v.map(html::num).unwrap_or_else(|| "—".into())
}

/// "0.50× [0.45, 0.60]" from `vs_lqr`.
fn vs_lqr(m: &Value) -> String {
    match (f(m, "/vs_lqr/0"), f(m, "/vs_lqr/1"), f(m, "/vs_lqr/2")) {
        (Some(a), Some(lo), Some(hi)) => format!("{a:.2}× [{lo:.2}, {hi:.2}]"),
        _ => "—".into(),
    }
}

fn verdict(m: &Value) -> String {
    match m.get("verdict").and_then(Value::as_str) {
        Some("short") => "<span class=\"fail\">short</span>".into(),
        Some(v @ ("matches" | "exceeds")) => format!("<span class=\"pass\">{v}</span>"),
        Some(v) => html::esc(v),
        None => "—".into(),
    }
}

fn p_default(m: &Value) -> String {
    f(m, "/vs_default/permutation/p").map(|p| html::sig(p, 2)).unwrap_or_else(|| "—".into())
}

/// The statement with its `code` spans kept as code.
fn statement(s: &str) -> String {
    html::esc(s)
        .split('`')
        .enumerate()
        .map(|(i, part)| if i % 2 == 1 { format!("<code>{part}</code>") } else { part.to_string() })
        .collect()
}

/// The section body; `None` = no `robust.json` yet.
pub fn render(doc: Option<Value>, command: &str) -> String {
    let Some(doc) = doc else { return html::no_data(command) };
    let mut s = String::new();
    if doc.get("format").and_then(Value::as_str) != Some(crate::robust::FORMAT) {
        s += &html::unreadable("robust.json: format is not polebench-robust-1; showing what matches");
    }
    if let Some(st) = doc.pointer("/answer/statement").and_then(Value::as_str) {
        s += &format!("<p><b>Answer.</b> {}</p>", statement(st));
    }
    let widths: Vec<f64> = doc
        .pointer("/lqr/widths")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(Value::as_f64)
        .collect();
    let hw = widths.iter().position(|w| (w - HEADLINE_WIDTH).abs() < 1e-12);
    let episodes = doc.pointer("/lqr/episodes").and_then(Value::as_u64);
    let rows: Vec<&Value> = doc.get("rows").and_then(Value::as_array).into_iter().flatten().collect();
    let mut table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let fail = hw.and_then(|i| r.pointer(&format!("/failures/{i}")));
            let mut label = html::esc(r.get("label").and_then(Value::as_str).unwrap_or("—"));
            if let Some(by) = r.get("searched").and_then(Value::as_str) {
                label += &format!(" <i>(adopted by the {} search)</i>", html::esc(by));
            }
            vec![
                label,
                format!("{}/{}", count(f(r, "/nominal_steps/solved")), count(f(r, "/nominal_steps/runs"))),
                format!(
                    "{} [{}, {}]",
                    html::esc(
                        r.pointer("/nominal_steps/median_display").and_then(Value::as_str).unwrap_or("—")
                    ),
                    f(r, "/nominal_steps/measure/ci/low").map(html::int).unwrap_or_else(|| "—".into()),
                    f(r, "/nominal_steps/measure/ci/high").map(html::int).unwrap_or_else(|| "—".into())
                ),
                p_default(&r["nominal_steps"]["measure"]),
                ci(&r["theta_dot"], 3),
                vs_lqr(&r["theta_dot"]),
                verdict(&r["theta_dot"]),
                ci(&r["x_dot"], 3),
                vs_lqr(&r["x_dot"]),
                verdict(&r["x_dot"]),
                ci(&r["roa_ratio"], 2),
                verdict(&r["roa_ratio"]),
                fail.map(|m| ci_with(m, &html::num)).unwrap_or_else(|| "—".into()),
                fail.map(verdict).unwrap_or_else(|| "—".into()),
                if r.get("reaches_lqr") == Some(&Value::Bool(true)) {
                    "<span class=\"pass\">yes</span>".into()
                } else {
                    "<span class=\"fail\">no</span>".into()
                },
            ]
        })
        .collect();
    if let Some(l) = doc.get("lqr") {
        let fail = hw.and_then(|i| f(l, &format!("/failures/{i}")));
        let mut row = vec!["<b>LQR (bang-bang)</b>".into(), "—".into(), "—".into(), String::new()];
        row.extend([n(f(l, "/theta_dot"), 4), "1.00×".into(), String::new()]);
        row.extend([n(f(l, "/x_dot"), 4), "1.00×".into(), String::new()]);
        row.extend(["1.00".into(), String::new(), count(fail), String::new(), String::new()]);
        table.push(row);
    }
    let w_head = format!(
        "failures at w = {}{}",
        html::num(HEADLINE_WIDTH),
        episodes.map(|e| format!(" (of {e})")).unwrap_or_default()
    );
    s += &html::table(
        &[
            "variant",
            "solved (nominal)",
            "nominal steps-to-threshold [95 % CI]",
            "p vs default",
            "critical θ̇₀ (rad/s)",
            "vs LQR",
            "",
            "critical ẋ₀ (m/s)",
            "vs LQR",
            "",
            "ROA area ratio to LQR",
            "",
            &w_head,
            "",
            "reaches LQR's basin",
        ],
        &table,
    );
    s += "<p>Intervals: 95 % percentile bootstrap of the median over seeds; verdicts compare that interval with \
          LQR's value (short = entirely on the worse side); p: permutation test against the default variant.</p>";
    // Failures against width: each variant's median, and LQR.
    let mut series: Vec<Series> = rows
        .iter()
        .map(|r| Series {
            name: r.get("config").and_then(Value::as_str).unwrap_or("?").to_string(),
            points: widths
                .iter()
                .enumerate()
                .filter_map(|(i, w)| Some((*w, f(r, &format!("/failures/{i}/ci/median"))?)))
                .collect(),
        })
        .collect();
    series.push(Series {
        name: "LQR".into(),
        points: widths
            .iter()
            .enumerate()
            .filter_map(|(i, w)| Some((*w, f(&doc, &format!("/lqr/failures/{i}"))?)))
            .collect(),
    });
    if series.iter().any(|s| !s.points.is_empty()) {
        s += &html::figure(
            "robust-widened",
            figures::lines::failures_vs_width(&series, episodes),
            "Median failures over seeds for each training variant, and LQR's, as the initial velocities widen.",
        );
    }
    if let Some(defs) = doc.get("definitions").and_then(Value::as_array) {
        s += "<h4>definitions</h4><ul>";
        for d in defs.iter().filter_map(Value::as_str) {
            s += &format!("<li>{}</li>", html::esc(d));
        }
        s += "</ul>";
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answer_table_and_chart_from_the_real_shape() {
        let m = |med: f64, verdict: &str| {
            serde_json::json!({"ci": {"median": med, "low": med * 0.9, "high": med * 1.1}, "vs_lqr": [0.5, 0.45, 0.55], "verdict": verdict,
                "vs_default": {"permutation": {"p": 0.0031}}})
        };
        let doc = serde_json::json!({
            "format": crate::robust::FORMAT,
            "lqr": {"theta_dot": 2.169, "x_dot": 2.435, "widths": [1.0, 2.0], "failures": [0, 40], "episodes": 200},
            "rows": [{"config": "push_a1", "label": "pushes", "searched": "push",
                "nominal_steps": {"solved": 16, "runs": 16, "median_display": "15360", "measure": m(15360.0, "")},
                "theta_dot": m(2.068, "short"), "x_dot": m(2.347, "short"), "roa_ratio": m(0.9, "short"),
                "failures": [m(0.0, "matches"), m(43.0, "short")], "reaches_lqr": false}],
            "answer": {"statement": "Closest: `push_a1`."}
        });
        let s = render(Some(doc), "polebench study --mode robust");
        assert!(
            s.contains("<code>push_a1</code>")
                && s.contains("2.07 [1.86, 2.27]")
                && s.contains("0.50× [0.45, 0.55]")
        );
        assert!(
            s.contains("43 [38.7, 47.3]") && s.contains("0.0031") && s.contains("adopted by the push search")
        );
        assert!(s.contains("data-figure=\"robust-widened\"") && !s.contains("figerror"));
        assert!(render(None, "polebench study --mode robust").contains("polebench study --mode robust"));
    }
}
