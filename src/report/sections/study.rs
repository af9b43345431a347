//! The PPO sections built from a study directory (`{"configs": {name: [RunResult…]},
//! "summary": …}` as [`crate::report::load::study`] assembles it): steps-to-threshold dots with
//! median and IQR, Kaplan–Meier curves, per-seed tables and the study's own summary. Search runs
//! are the ones on seeds ≥ 100 (the study keeps search seeds disjoint from reported ones).

use super::{figures, html, shapes};
use crate::report::figures::dots::Group;
use crate::report::sources::DEFAULT_BUDGET;
use serde_json::Value;

/// First seed of the hyper-parameter search (reported seeds are below it).
pub const SEARCH_SEED0: u64 = 100;

fn is_search(run: &Value) -> bool {
    run.get("seed").and_then(Value::as_u64).is_some_and(|s| s >= SEARCH_SEED0)
}

/// `(config, runs)` for every config, keeping the runs `keep` accepts.
fn select(doc: &Value, keep: &dyn Fn(&str, &Value) -> bool) -> Vec<(String, Vec<Value>)> {
    let Some(configs) = doc.get("configs").and_then(Value::as_object) else { return Vec::new() };
    configs
        .iter()
        .map(|(name, runs)| {
            let kept = runs.as_array().into_iter().flatten().filter(|r| keep(name, r)).cloned().collect();
            (name.clone(), kept)
        })
        .filter(|(_, r): &(String, Vec<Value>)| !r.is_empty())
        .collect()
}

/// Per-run table: the scalar fields of each RunResult.
fn runs_table(runs: &[Value]) -> String {
    let rows: Vec<Value> = runs
        .iter()
        .map(|r| {
            let m: serde_json::Map<String, Value> = r
                .as_object()
                .into_iter()
                .flatten()
                .filter(|(_, v)| !v.is_object() && !v.is_array())
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect();
            Value::Object(m)
        })
        .collect();
    if rows.is_empty() {
        String::new()
    } else {
        html::records_table(&rows)
    }
}

/// Dots + Kaplan–Meier for the selected configs.
fn figures_for(doc: &Value, sel: &[(String, Vec<Value>)], id: &str, title: &str) -> String {
    if sel.is_empty() {
        return String::new();
    }
    let budget = shapes::budget(doc).unwrap_or(DEFAULT_BUDGET);
    let groups: Vec<Group> = sel
        .iter()
        .map(|(n, runs)| Group {
            name: n.clone(),
            runs: runs.iter().map(shapes::steps_to_threshold).collect(),
        })
        .collect();
    let mut s = html::figure(
        &format!("{id}-dots"),
        figures::dots::steps_to_threshold(title, &groups, budget),
        &format!(
            "One dot per seed; bar = median, whisker = interquartile range. Hollow dots never reached threshold and count as {} (budget + 1). Red line: the budget.",
            html::num(budget + 1.0)
        ),
    );
    let km: Vec<(String, Vec<Option<f64>>)> = groups.into_iter().map(|g| (g.name, g.runs)).collect();
    s += &html::figure(
        &format!("{id}-km"),
        figures::survival::curves(&format!("{title}: Kaplan–Meier"), &km, budget),
        "Fraction of seeds not yet at threshold against environment steps; runs that never got there are censored at the budget.",
    );
    s
}

fn summary(doc: &Value, key: &str) -> String {
    match doc.get("summary") {
        Some(Value::Null) | None => String::new(),
        Some(sum) => {
            let part = sum.get(key).unwrap_or(sum);
            format!("<h3>summary</h3>{}", html::value(part))
        }
    }
}

fn unreadable(doc: &Value) -> String {
    doc.get("unreadable")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .map(|e| html::unreadable(e.as_str().unwrap_or_default()))
        .collect()
}

/// The seed study: the baseline configuration on the reported seeds.
pub fn seeds(doc: Option<Value>, command: &str) -> String {
    let Some(doc) = doc else { return html::no_data(command) };
    let all = select(&doc, &|_, r| !is_search(r));
    let base: Vec<_> = all.iter().filter(|(n, _)| n == "baseline").cloned().collect();
    let sel = if base.is_empty() { all.into_iter().take(1).collect() } else { base };
    let mut s = unreadable(&doc) + &figures_for(&doc, &sel, "seeds", "Steps to threshold, baseline");
    for (name, runs) in &sel {
        s += &format!("<h3>{} — per seed</h3>{}", html::esc(name), runs_table(runs));
    }
    s + &summary(&doc, "seeds")
}

/// Every configuration on the reported seeds, side by side (the ablations, or a whole family).
pub fn configs(doc: Option<Value>, command: &str, id: &str, title: &str, key: &str) -> String {
    let Some(doc) = doc else { return html::no_data(command) };
    let sel = select(&doc, &|_, r| !is_search(r));
    if sel.is_empty() && doc.get("summary").is_none_or(Value::is_null) {
        return html::no_data(command);
    }
    unreadable(&doc) + &figures_for(&doc, &sel, id, title) + &summary(&doc, key)
}

/// The search: its own table (`search.json`) and the configurations run on search seeds.
pub fn search(table: Option<Value>, study: Option<Value>, command: &str) -> String {
    let sel = study.as_ref().map(|d| select(d, &|_, r| is_search(r))).unwrap_or_default();
    if table.is_none() && sel.is_empty() {
        return html::no_data(command);
    }
    let mut s = String::new();
    if let Some(d) = &study {
        s += &figures_for(d, &sel, "search", "Steps to threshold, search seeds");
    }
    if let Some(t) = table {
        s += &html::value(&t);
    }
    s
}
