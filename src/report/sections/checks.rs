//! The checks section: every verification group (`env`, `lqr`, `mujoco`, …) as a table with
//! its pass count, and the energy-drift comparison wherever a group reports one.

use super::{figures, html, shapes};
use crate::report::sources::CHECKS;
use serde_json::Value;

pub fn render(doc: Option<Value>) -> String {
    let Some(doc) = doc else { return html::no_data(CHECKS.command) };
    let mut s = String::new();
    match &doc {
        Value::Object(groups) => {
            for (name, group) in groups {
                // A group is a list of checks, or an object holding one under `checks`.
                let checks = group.get("checks").unwrap_or(group);
                let Some(list) = checks.as_array() else {
                    s += &format!(
                        "<h3>verify {}</h3>{}",
                        html::esc(name),
                        html::value(&shapes::pruned(group))
                    );
                    continue;
                };
                let passed = list.iter().filter(|c| c.get("pass") == Some(&Value::Bool(true))).count();
                s += &format!("<h3>verify {}: {passed}/{} passed</h3>", html::esc(name), list.len());
                s += &html::value(checks);
                if group.is_object() {
                    s += &html::value(&shapes::pruned(group).as_object().map_or(Value::Null, |m| {
                        Value::Object(
                            m.iter()
                                .filter(|(k, _)| *k != "checks")
                                .map(|(k, v)| (k.clone(), v.clone()))
                                .collect(),
                        )
                    }));
                }
            }
        }
        other => s += &html::value(other),
    }
    let energy = shapes::energy(&doc);
    if !energy.is_empty() {
        s += &html::figure(
            "checks-energy",
            figures::lines::energy_drift(&energy),
            "Relative energy drift with zero control, one line per series in the checks file's energy_drift.",
        );
    }
    s
}
