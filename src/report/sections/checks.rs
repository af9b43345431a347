//! The checks section: every verification group of `polebench verify all --json` (`env`, `lqr`,
//! `mujoco`, …; each an array of `{id, what, measured, bound, pass, value?, not_run?}`) as a
//! table in reading order (id, what, measured, bound, result), a check that was not run shown
//! as "not run" with its reason rather than as a failure, and the energy-drift figure.

use super::{energy, html};
use crate::report::sources::CHECKS;
use serde_json::Value;

fn text(c: &Value, k: &str) -> String {
    match c.get(k) {
        Some(Value::String(s)) => html::esc(s),
        Some(Value::Null) | None => "—".into(),
        Some(other) => html::cell(other),
    }
}

/// The result cell: pass, FAIL, or not run (with why).
fn result(c: &Value) -> String {
    if let Some(why) = c.get("not_run").filter(|v| !v.is_null()) {
        let why = why.as_str().map(html::esc).unwrap_or_else(|| html::cell(why));
        // The reason is usually the measured column already; keep it as a tooltip.
        return format!("<span class=\"notrun\" title=\"{why}\">not run</span>");
    }
    match c.get("pass") {
        Some(Value::Bool(true)) => "<span class=\"pass\">pass</span>".into(),
        Some(Value::Bool(false)) => "<span class=\"fail\">FAIL</span>".into(),
        _ => "—".into(),
    }
}

fn is_not_run(c: &Value) -> bool {
    c.get("not_run").is_some_and(|v| !v.is_null())
}

/// One group's heading and table.
fn group(name: &str, list: &[Value]) -> String {
    let ran: Vec<&Value> = list.iter().filter(|c| !is_not_run(c)).collect();
    let passed = ran.iter().filter(|c| c.get("pass") == Some(&Value::Bool(true))).count();
    let skipped = list.len() - ran.len();
    let note = if skipped > 0 { format!(", {skipped} not run") } else { String::new() };
    let rows: Vec<Vec<String>> = list
        .iter()
        .map(|c| vec![text(c, "id"), text(c, "what"), text(c, "measured"), text(c, "bound"), result(c)])
        .collect();
    format!(
        "<h3>verify {}: {passed} of {} run passed{note}</h3>{}",
        html::esc(name),
        ran.len(),
        html::table(&["id", "what", "measured", "bound", "result"], &rows)
    )
}

pub fn render(doc: Option<Value>) -> String {
    let Some(doc) = doc else { return html::no_data(CHECKS.command) };
    let mut s = String::new();
    match &doc {
        Value::Object(groups) => {
            for (name, g) in groups {
                match g.get("checks").unwrap_or(g).as_array() {
                    Some(list) => s += &group(name, list),
                    None => s += &format!("<h3>verify {}</h3>{}", html::esc(name), html::value(g)),
                }
            }
        }
        other => s += &html::value(other),
    }
    s + &energy::section(&doc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn columns_in_reading_order_and_not_run_is_not_a_failure() {
        let doc = json!({"mujoco": [
            {"id": "E1", "what": "drift", "measured": "+6.69 %", "bound": "±0.01", "pass": true, "value": 6.69},
            {"id": "V1", "what": "qacc", "measured": "not built", "bound": "-", "pass": false, "not_run": "not built"},
            {"id": "V9", "what": "bad", "measured": "2", "bound": "≤ 1", "pass": false}
        ]});
        let s = render(Some(doc));
        assert!(s.contains("<th>id</th><th>what</th><th>measured</th><th>bound</th><th>result</th>"));
        assert!(s.contains("1 of 2 run passed, 1 not run"));
        assert!(s.contains(">not run<") && s.contains(">FAIL<") && s.contains(">pass<"));
        assert_eq!(s.matches(">FAIL<").count(), 1);
    }
}
