//! The PPO sections built from a study directory as [`crate::report::load::study`] assembles
//! it (`{"configs": {name: [RunRecord…]}, "summary": Summary}`; schemas in
//! `crate::study::trainer::RunRecord` and `crate::study::summary::Summary`). Tables come from
//! the study's own `summary.json` (so the report shows the figures the study printed); figures
//! come from the run files: steps-to-threshold per configuration as dots with median and IQR,
//! and Kaplan–Meier curves, both computed with `crate::stats`. Seed ranges are the plan's:
//! search 100–103, study 0–15, A/A 16–31.

use super::{figures, html};
use crate::report::figures::dots::Group;
use crate::report::sources::DEFAULT_BUDGET;
use crate::study::plan::{self, Family, AA_SEEDS, SEARCH_SEEDS, STUDY_SEEDS};
use serde_json::Value;
use std::ops::Range;

fn runs_of(doc: &Value, config: &str, seeds: &Range<u64>) -> Vec<Option<f64>> {
    doc.pointer(&format!("/configs/{}", config.replace('~', "~0").replace('/', "~1")))
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter(|r| r.get("seed").and_then(Value::as_u64).is_some_and(|s| seeds.contains(&s)))
        .map(|r| r.get("steps_to_threshold").and_then(Value::as_f64))
        .collect()
}

fn budget(doc: &Value) -> f64 {
    doc.pointer("/summary/budget")
        .and_then(Value::as_f64)
        .filter(|b| *b > 0.0)
        .or_else(|| doc.get("configs")?.as_object()?.values().find_map(|r| r.get(0)?.get("budget")?.as_f64()))
        .unwrap_or(DEFAULT_BUDGET)
}

/// Groups (config, label, runs on `seeds`) in `order`, keeping those with runs.
fn groups(doc: &Value, order: &[(String, String)], seeds: &Range<u64>) -> Vec<Group> {
    order
        .iter()
        // Figures are labelled by directory name: short, and what the tables' `config` column says.
        .map(|(name, _)| Group { name: name.clone(), runs: runs_of(doc, name, seeds) })
        .filter(|g| !g.runs.is_empty())
        .collect()
}

/// Dots + Kaplan–Meier for `groups`.
fn figures_for(groups: Vec<Group>, budget: f64, id: &str, title: &str) -> String {
    if groups.is_empty() {
        return String::new();
    }
    let mut s = html::figure(
        &format!("{id}-dots"),
        figures::dots::steps_to_threshold(title, &groups, budget),
        &format!(
            "One dot per seed; bar = median, whisker = interquartile range (numpy's linear quantiles). Hollow dots \
             never reached threshold and count as {} (budget + 1), as in the study's statistics. Red line: the budget.",
            html::int(budget + 1.0)
        ),
    );
    let km: Vec<(String, Vec<Option<f64>>)> = groups.into_iter().map(|g| (g.name, g.runs)).collect();
    s += &html::figure(
        &format!("{id}-km"),
        figures::survival::curves(&format!("{title}: Kaplan–Meier"), &km, budget),
        "Fraction of seeds that have reached threshold by each environment step (1 − S(t)); runs that never got \
         there are censored at the budget, so a curve that ends below 1 says how many failed.",
    );
    s
}

fn s(v: &Value, k: &str) -> String {
    match v.get(k) {
        Some(Value::String(x)) => html::esc(x),
        Some(Value::Null) | None => "—".into(),
        Some(x) => html::cell(x),
    }
}

/// The study's printed median ("62064", ">150000") with the report's digit grouping.
fn median(v: &Value) -> String {
    let Some(text) = v.get("median_display").and_then(Value::as_str) else { return "—".into() };
    let (bound, digits) = text.strip_prefix('>').map_or(("", text), |d| (">", d));
    match digits.parse::<f64>() {
        Ok(x) => format!("{bound}{}", html::int(x)),
        Err(_) => html::esc(text),
    }
}

fn steps(v: &Value, k: &str) -> String {
    v.get(k).and_then(Value::as_f64).map(html::int).unwrap_or_else(|| "—".into())
}

fn iqr(v: &Value) -> String {
    match (v.pointer("/iqr/0").and_then(Value::as_f64), v.pointer("/iqr/1").and_then(Value::as_f64)) {
        (Some(a), Some(b)) => format!("{} – {}", html::int(a), html::int(b)),
        _ => "—".into(),
    }
}

fn p(v: &Value, path: &str) -> String {
    v.pointer(path).and_then(Value::as_f64).map(|x| html::sig(x, 3)).unwrap_or_else(|| "—".into())
}

fn solved(v: &Value) -> String {
    format!("{}/{}", s(v, "solved"), s(v, "runs"))
}

fn missing_note(doc: &Value) -> String {
    let mut out: String = doc
        .get("unreadable")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .map(|e| html::unreadable(e.as_str().unwrap_or_default()))
        .collect();
    if let Some(m) = doc.pointer("/summary/missing").and_then(Value::as_array).filter(|m| !m.is_empty()) {
        out += &format!(
            "<p class=\"warn\">partial study: {} planned runs have no file yet (rerun the study to finish them).</p>",
            m.len()
        );
    }
    if doc.pointer("/summary/trainer").and_then(Value::as_str) == Some(crate::study::trainer::SYNTHETIC_NAME)
    {
        out += "<p class=\"warn\">These runs come from the synthetic stand-in trainer, not PPO.</p>";
    }
    out
}

fn family(doc: &Value) -> Family {
    match doc.pointer("/summary/family").and_then(Value::as_str) {
        Some("continuous") => Family::Continuous,
        _ => Family::Discrete,
    }
}

/// The search: the study's search table and its runs' figures.
pub fn search(doc: Option<Value>, command: &str) -> String {
    let Some(doc) = doc else { return html::no_data(command) };
    let rows = doc.pointer("/summary/search").and_then(Value::as_array).cloned().unwrap_or_default();
    let order: Vec<(String, String)> = if rows.is_empty() {
        plan::search_configs(family(&doc)).into_iter().map(|c| (c.name, c.label)).collect()
    } else {
        rows.iter().map(|r| (s(r, "config"), s(r, "label"))).collect()
    };
    let g = groups(&doc, &order, &SEARCH_SEEDS);
    if g.is_empty() && rows.is_empty() {
        return html::no_data(command);
    }
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                s(r, "config"),
                s(r, "label"),
                // Rust's shortest round-trip form: 0.0003, not 3.000e-4.
                r.get("lr").and_then(Value::as_f64).map(|x| x.to_string()).unwrap_or_default(),
                s(r, "epochs"),
                s(r, "minibatches"),
                solved(r),
                median(r),
                iqr(r),
                if r.get("adopted") == Some(&Value::Bool(true)) { "adopted".into() } else { String::new() },
            ]
        })
        .collect();
    missing_note(&doc)
        + &html::table(
            &["config", "setting", "lr", "epochs", "minibatches", "solved", "median steps", "IQR", ""],
            &table,
        )
        + &figures_for(g, budget(&doc), "search", "Steps to threshold, search seeds 100–103")
}

/// The seed study: baseline on seeds 0–15, its A/A replicate on 16–31, the false-positive rate.
pub fn seeds(doc: Option<Value>, command: &str) -> String {
    let Some(doc) = doc else { return html::no_data(command) };
    let Some(st) = doc.pointer("/summary/seeds").filter(|v| !v.is_null()).cloned() else {
        return html::no_data(command);
    };
    let mut out = missing_note(&doc);
    out += &html::table(
        &[
            "config",
            "seeds",
            "solved",
            "median steps",
            "IQR",
            "IQM",
            "greedy eval median",
            "greedy eval worst",
        ],
        &[vec![
            s(&st, "config"),
            format!("{}–{}", STUDY_SEEDS.start, STUDY_SEEDS.end - 1),
            solved(&st),
            median(&st),
            iqr(&st),
            steps(&st, "iqm"),
            p(&st, "/greedy_eval_median"),
            p(&st, "/greedy_eval_worst"),
        ]],
    );
    let mut g =
        vec![Group { name: "baseline 0–15".into(), runs: runs_of(&doc, plan::BASELINE, &STUDY_SEEDS) }];
    if let Some(aa) = doc.pointer("/summary/aa").filter(|v| !v.is_null()) {
        out += "<h3>A/A: the same configuration on fresh seeds</h3>";
        out += &html::table(
            &[
                "seeds",
                "against",
                "solved",
                "median steps",
                "ratio",
                "permutation p",
                "log-rank p",
                "significant at 0.05",
            ],
            &[vec![
                s(aa, "seeds"),
                s(aa, "against"),
                solved(aa),
                steps(aa, "median"),
                p(aa, "/ratio"),
                p(aa, "/permutation/p"),
                p(aa, "/log_rank/p"),
                match aa.get("significant") {
                    Some(Value::Bool(true)) => "yes".into(),
                    Some(Value::Bool(false)) => "no".into(),
                    _ => "—".into(),
                },
            ]],
        );
        g.push(Group { name: "baseline 16–31".into(), runs: runs_of(&doc, plan::BASELINE, &AA_SEEDS) });
    }
    if let Some(f) = doc.pointer("/summary/false_positive_rate").filter(|v| !v.is_null()) {
        out += &format!(
            "<p>Simulated false-positive rate of the permutation test at α = {}: {} ± {} ({} null experiments, groups of {} drawn from the {} pooled baseline runs).</p>",
            f.get("alpha").and_then(Value::as_f64).map(html::num).unwrap_or_default(),
            p(f, "/rate"),
            p(f, "/std_error"),
            s(f, "experiments"),
            s(f, "group_size"),
            s(f, "pooled_size")
        );
    }
    g.retain(|g| !g.runs.is_empty());
    out + &figures_for(g, budget(&doc), "seeds", "Steps to threshold, baseline")
}

/// The ablations of a family (or a whole continuous study): the study's ablation table, extra
/// columns for every `extra_medians` key, and the figures on seeds 0–15.
pub fn configs(doc: Option<Value>, command: &str, id: &str, title: &str) -> String {
    let Some(doc) = doc else { return html::no_data(command) };
    let rows = doc.pointer("/summary/ablations").and_then(Value::as_array).cloned().unwrap_or_default();
    let fam = family(&doc);
    let order: Vec<(String, String)> = if rows.is_empty() {
        std::iter::once(plan::baseline(fam))
            .chain(plan::ablation_configs(fam))
            .map(|c| (c.name, c.label))
            .collect()
    } else {
        rows.iter().map(|r| (s(r, "config"), s(r, "label"))).collect()
    };
    let g = groups(&doc, &order, &STUDY_SEEDS);
    if g.is_empty() && rows.is_empty() {
        return html::no_data(command);
    }
    missing_note(&doc) + &ablation_table(&rows, "ablation") + &figures_for(g, budget(&doc), id, title)
}

/// How an `extra_medians` key reads in a column heading.
fn extra_label(k: &str) -> String {
    match k {
        "final_sigma" => "final σ".into(),
        "saturation" => "saturation fraction".into(),
        "greedy_eval_min" => "greedy eval min".into(),
        other => other.replace('_', " "),
    }
}

/// The continuous study: its ablation table and the action-head variants (tanh squash, …)
/// with their final σ and saturation, the baseline beside the discrete family's baseline
/// (`discrete` = the discrete study, when there is one), and figures over every configuration.
pub fn continuous(doc: Option<Value>, discrete: Option<Value>, command: &str) -> String {
    let Some(doc) = doc else { return html::no_data(command) };
    let rows = |k: &str| {
        doc.pointer(&format!("/summary/{k}")).and_then(Value::as_array).cloned().unwrap_or_default()
    };
    let (ablations, variants) = (rows("ablations"), rows("variants"));
    let mut order: Vec<(String, String)> = Vec::new();
    for r in ablations.iter().chain(&variants) {
        let c = (s(r, "config"), s(r, "label"));
        if !order.contains(&c) {
            order.push(c);
        }
    }
    if order.is_empty() {
        order = std::iter::once(plan::baseline(Family::Continuous))
            .chain(plan::ablation_configs(Family::Continuous))
            .map(|c| (c.name, c.label))
            .collect();
    }
    let g = groups(&doc, &order, &STUDY_SEEDS);
    if g.is_empty() && ablations.is_empty() && variants.is_empty() {
        return html::no_data(command);
    }
    let mut out = missing_note(&doc);
    let base = |d: &Value, fam: &str| -> Option<Vec<String>> {
        let st = d.pointer("/summary/seeds").filter(|v| !v.is_null())?;
        Some(vec![
            fam.into(),
            s(st, "config"),
            solved(st),
            median(st),
            iqr(st),
            steps(st, "iqm"),
            p(st, "/greedy_eval_median"),
            p(st, "/greedy_eval_worst"),
            p(st, "/extra_medians/final_sigma"),
            p(st, "/extra_medians/saturation"),
        ])
    };
    let pair: Vec<Vec<String>> =
        [discrete.as_ref().and_then(|d| base(d, "discrete")), base(&doc, "continuous")]
            .into_iter()
            .flatten()
            .collect();
    if !pair.is_empty() {
        out += "<h3>baselines: discrete against continuous actions</h3>";
        out += &html::table(
            &[
                "family",
                "config",
                "solved",
                "median steps",
                "IQR",
                "IQM",
                "greedy eval median",
                "greedy eval worst",
                "median final σ",
                "median saturation",
            ],
            &pair,
        );
        if pair.len() < 2 {
            out += "<p class=\"notrun\">no discrete seed study yet to set beside it: run <code>polebench study --mode seeds</code></p>";
        }
    }
    if !ablations.is_empty() {
        out += "<h3>ablations</h3>";
        out += &ablation_table(&ablations, "ablation");
    }
    if !variants.is_empty() {
        out += "<h3>action-head variants</h3>";
        out += &ablation_table(&variants, "variant");
    }
    out + &figures_for(g, budget(&doc), "continuous", "Steps to threshold, continuous")
}

/// An ablation (or variant) table: the study's columns, then `median <k>` for every
/// `extra_medians` key (final σ, saturation, … for the continuous family).
fn ablation_table(rows: &[Value], what: &str) -> String {
    if rows.is_empty() {
        return String::new();
    }
    // Family-specific columns (final σ, saturation, …), minus the ones every family has.
    let mut extra: Vec<String> = Vec::new();
    for r in rows {
        for k in r.get("extra_medians").and_then(Value::as_object).into_iter().flatten().map(|(k, _)| k) {
            if !extra.contains(k) {
                extra.push(k.clone());
            }
        }
    }
    let mut cols: Vec<String> = [
        "config",
        what,
        "solved",
        "median steps",
        "IQM",
        "× baseline",
        "95 % CI of ratio",
        "permutation p",
        "log-rank p",
    ]
    .iter()
    .map(|c| c.to_string())
    .collect();
    cols.extend(extra.iter().map(|k| format!("median {}", extra_label(k))));
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let ci = match (r.pointer("/ratio_ci/low"), r.pointer("/ratio_ci/high")) {
                (Some(a), Some(b)) => format!("{} – {}", p(a, ""), p(b, "")),
                _ => "—".into(),
            };
            let mut row = vec![
                s(r, "config"),
                s(r, "label"),
                solved(r),
                median(r),
                steps(r, "iqm"),
                s(r, "ratio_display"),
                ci,
                p(r, "/permutation/p"),
                p(r, "/log_rank/p"),
            ];
            row.extend(extra.iter().map(|k| p(r, &format!("/extra_medians/{k}"))));
            row
        })
        .collect();
    let cols: Vec<&str> = cols.iter().map(String::as_str).collect();
    html::table(&cols, &table)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn run(config: &str, seed: u64, steps: Option<u64>) -> Value {
        json!({"config": config, "seed": seed, "budget": 1000, "steps_to_threshold": steps})
    }

    #[test]
    fn tables_from_the_summary_and_figures_from_the_runs() {
        let doc = json!({
            "configs": {
                "baseline": (0..4).map(|s| run("baseline", s, Some(500 + s))).chain((100..102).map(|s| run("baseline", s, Some(600)))).collect::<Vec<_>>(),
                "no_clip": (0..4).map(|s| run("no_clip", s, if s % 2 == 0 { None } else { Some(900) })).collect::<Vec<_>>(),
            },
            "summary": {"budget": 1000, "family": "discrete", "missing": [],
                "search": [{"config": "baseline", "label": "lr 2e-3", "runs": 2, "solved": 2, "median_display": "600", "iqr": [600.0, 600.0], "adopted": true}],
                "seeds": {"config": "baseline", "runs": 4, "solved": 4, "median_display": "501", "iqr": [500.75, 502.25], "iqm": 501.5},
                "ablations": [
                    {"config": "baseline", "label": "baseline", "runs": 4, "solved": 4, "median_display": "501", "ratio_display": "1.00×", "extra_medians": {"final_sigma": 0.12}},
                    {"config": "no_clip", "label": "no ratio clipping", "runs": 4, "solved": 2, "median_display": "950", "ratio_display": "1.90×",
                     "ratio_ci": {"low": 1.5, "high": 2.0}, "permutation": {"p": 0.0286}, "log_rank": {"p": 0.01}, "extra_medians": {"final_sigma": 0.2}}
                ]}
        });
        let a = configs(Some(doc.clone()), "cmd", "ablations", "t");
        assert!(a.contains("<th>median final σ</th>") && a.contains("1.50 – 2.00") && a.contains("0.0286"));
        assert!(a.contains("data-figure=\"ablations-dots\"") && a.contains("data-figure=\"ablations-km\""));
        let s = seeds(Some(doc.clone()), "cmd");
        assert!(s.contains("501") && s.contains("data-figure=\"seeds-km\""));
        let q = search(Some(doc), "cmd");
        assert!(q.contains("adopted") && q.contains("data-figure=\"search-dots\""));
        assert!(seeds(None, "cmd").contains("nodata"));
    }

    #[test]
    fn continuous_shows_sigma_saturation_variants_and_the_discrete_baseline() {
        let row = |config: &str, sigma: f64| {
            json!({"config": config, "label": config, "runs": 2, "solved": 2, "median_display": "700", "ratio_display": "1.00×",
                   "extra_medians": {"final_sigma": sigma, "saturation": 0.0068}})
        };
        let seeds_of = |fam: &str, med: &str| {
            json!({"family": fam, "budget": 1000, "seeds": {"config": "baseline", "runs": 2, "solved": 2, "median_display": med,
                   "extra_medians": {"final_sigma": 0.143, "saturation": 0.0068}}})
        };
        let mut cont = json!({
            "configs": {"baseline": [run("baseline", 0, Some(700)), run("baseline", 1, Some(710))],
                        "tanh_squash": [run("tanh_squash", 0, Some(800))]},
            "summary": seeds_of("continuous", "705"),
        });
        cont["summary"]["ablations"] = json!([row("baseline", 0.143)]);
        cont["summary"]["variants"] = json!([row("baseline", 0.143), row("tanh_squash", 0.116)]);
        let disc = json!({"configs": {}, "summary": seeds_of("discrete", "62064")});
        let c = continuous(Some(cont.clone()), Some(disc), "cmd");
        assert!(c.contains("<th>median final σ</th>") && c.contains("<th>median saturation fraction</th>"));
        assert!(c.contains("action-head variants") && c.contains("tanh_squash") && c.contains("0.116"));
        assert!(
            c.contains("discrete against continuous") && c.contains("62\u{2009}064") && c.contains("705")
        );
        assert!(
            c.contains("data-figure=\"continuous-dots\"") && c.contains("(1/1)"),
            "tanh_squash drawn too"
        );
        assert!(continuous(Some(cont), None, "cmd").contains("no discrete seed study yet"));
        assert!(continuous(None, None, "cmd").contains("nodata"));
    }
}
