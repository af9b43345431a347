//! LQR against PPO, from `compare.json` (format `polebench-compare-1`, schema in the module doc
//! of [`crate::compare`]): nominal return, critical θ̇₀ / ẋ₀ with the grid scan, the widened
//! sweep with its failures-vs-width chart (LQR, PPO median, PPO worst), the per-seed spread of
//! the critical values against LQR's, the three-controller demo, the 2-D regions of attraction
//! (LQR and the worst, median-area and best seed as maps, every seed's area in a table) and the
//! stochastic-vs-greedy basin. Every number is read from the file; the section only chooses
//! which map to draw (the seed whose area is the lower median, by the file's own areas).

use super::{figures, html};
use crate::report::figures::heatmap::Grid;
use crate::report::figures::lines::Series;
use crate::report::figures::spread::Column;
use serde_json::Value;

fn f(v: &Value, path: &str) -> Option<f64> {
    v.pointer(path).and_then(Value::as_f64)
}

/// A number to `d` significant digits, "—" when absent.
fn n(v: Option<f64>, d: usize) -> String {
    v.map(|x| html::sig(x, d)).unwrap_or_else(|| "—".into())
}

fn text(v: &Value, path: &str) -> String {
    v.pointer(path).and_then(Value::as_str).map(html::esc).unwrap_or_else(|| "—".into())
}

/// A count (failures, points) as written: 3, 61.5.
fn c(v: Option<f64>) -> String {
    v.map(html::num).unwrap_or_else(|| "—".into())
}

/// A `Pick` (`{label, seed, value}`) as "value (label)", the value to `d` significant digits.
fn pick(v: &Value, path: &str, d: usize) -> String {
    pick_with(v, path, &|x| n(x, d))
}

fn pick_with(v: &Value, path: &str, fmt: &dyn Fn(Option<f64>) -> String) -> String {
    match v.pointer(path) {
        Some(p) if p.is_object() => format!("{} ({})", fmt(f(p, "/value")), text(p, "/label")),
        _ => "—".into(),
    }
}

fn nominal(doc: &Value) -> String {
    let Some(nom) = doc.get("nominal") else { return String::new() };
    let eps = doc.pointer("/options/nominal_episodes").and_then(Value::as_u64);
    let lqr_fail = nom.pointer("/lqr/failures").and_then(Value::as_u64);
    let rows = vec![vec![
        n(f(nom, "/lqr/mean"), 4),
        lqr_fail.map(|x| x.to_string()).unwrap_or_else(|| "—".into()),
        n(f(nom, "/ppo_median"), 4),
        pick(nom, "/ppo_best", 4),
        pick(nom, "/ppo_worst", 4),
    ]];
    format!(
        "<h3>nominal return</h3><p>Mean return over {} episodes from CartPole-v1's reset distribution, greedy actions.</p>{}",
        eps.map(|e| e.to_string()).unwrap_or_else(|| "the".into()),
        html::table(&["LQR", "LQR failures", "PPO median", "PPO best", "PPO worst"], &rows)
    )
}

fn critical(doc: &Value) -> String {
    let Some(c) = doc.get("critical") else { return String::new() };
    let row = |axis: &str, name: &str, unit: &str| -> Vec<String> {
        let a = &c[axis];
        vec![
            name.into(),
            format!("{} {unit}", n(f(a, "/lqr/critical"), 4)),
            format!("{} {unit}", n(f(a, "/ppo_median"), 4)),
            pick(a, "/ppo_best", 4),
            pick(a, "/ppo_worst", 4),
            format!("{} / {}", n(f(a, "/lqr/smallest_failing"), 4), n(f(a, "/grid_ppo_median"), 4)),
            n(f(a, "/median_ratio_to_lqr"), 3),
        ]
    };
    let spacing = f(doc, "/options/grid_spacing");
    format!(
        "<h3>critical disturbance</h3><p>Bisection from the exact origin; grid = smallest failing value on a grid of \
         spacing {} up to the bisection's failing end (LQR / PPO median).</p>{}",
        n(spacing, 3),
        html::table(
            &["", "LQR", "PPO median", "PPO best", "PPO worst", "grid smallest failing", "median / LQR"],
            &[row("theta_dot", "critical θ̇₀", "rad/s"), row("x_dot", "critical ẋ₀", "m/s")]
        )
    )
}

fn widened(doc: &Value) -> String {
    let Some(rows) = doc.get("widened").and_then(Value::as_array).filter(|r| !r.is_empty()) else {
        return String::new();
    };
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let w = c(f(r, "/width"));
            vec![
                format!("U(−{w}, {w})"),
                c(f(r, "/lqr")),
                c(f(r, "/ppo_median")),
                pick_with(r, "/ppo_best", &c),
                pick_with(r, "/ppo_worst", &c),
                format!("<code>{}</code>", text(r, "/states_fnv")),
            ]
        })
        .collect();
    let series = |name: &str, path: &str| Series {
        name: name.into(),
        points: rows.iter().filter_map(|r| Some((f(r, "/width")?, f(r, path)?))).collect(),
    };
    let all =
        [series("LQR", "/lqr"), series("PPO median", "/ppo_median"), series("PPO worst", "/ppo_worst/value")];
    let episodes = rows.iter().find_map(|r| r.get("episodes").and_then(Value::as_u64));
    let eps = episodes.map(|e| e.to_string()).unwrap_or_else(|| "N".into());
    format!(
        "<h3>widened initial velocities</h3><p>Failures out of {eps} episodes; θ̇₀ and ẋ₀ from U(−w, w), positions \
         from U(−0.05, 0.05), the same states for every controller at each width (their FNV-1a hash shown).</p>{}{}",
        html::table(&["velocities", "LQR", "PPO median", "PPO best", "PPO worst", "states"], &table),
        html::figure(
            "compare-widened",
            figures::lines::failures_vs_width(&all, episodes),
            "Failures against the half-width w: LQR, the median over PPO seeds, and the worst seed at each width.",
        )
    )
}

fn per_seed(doc: &Value) -> String {
    let col = |axis: &str, name: &str| -> Option<Column> {
        let a = doc.pointer(&format!("/critical/{axis}"))?;
        Some(Column {
            name: name.into(),
            reference: f(a, "/lqr/critical")?,
            values: a.get("ppo")?.as_array()?.iter().filter_map(|p| f(p, "/critical")).collect(),
        })
    };
    let cols: Vec<Column> = [col("theta_dot", "critical θ̇₀ (rad/s)"), col("x_dot", "critical ẋ₀ (m/s)")]
        .into_iter()
        .flatten()
        .collect();
    if cols.is_empty() {
        return String::new();
    }
    let below = |c: &Column| c.values.iter().filter(|v| **v < c.reference).count();
    let caption = cols
        .iter()
        .map(|c| format!("{}: {} of {} seeds below LQR", c.name, below(c), c.values.len()))
        .collect::<Vec<_>>()
        .join("; ");
    format!(
        "<h3>per-seed spread</h3>{}",
        html::figure(
            "compare-spread",
            figures::spread::columns("Critical disturbance per seed", "critical value", "LQR", &cols),
            &format!("One dot per PPO seed (bisection); red line: LQR's value. {caption}."),
        )
    )
}

fn demo(doc: &Value) -> String {
    let Some(rows) = doc.pointer("/demo/rows").and_then(Value::as_array) else { return String::new() };
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let outcome =
                match (r.get("survived").and_then(Value::as_bool), f(r, "/steps"), f(r, "/fell_at_s")) {
                    (Some(true), Some(s), _) => {
                        format!("<span class=\"pass\">survives {} steps</span>", html::int(s))
                    }
                    (Some(false), Some(s), t) => format!(
                        "<span class=\"fail\">falls at step {}</span>{}",
                        html::int(s),
                        t.map(|t| format!(" ({} s)", html::sig(t, 3))).unwrap_or_default()
                    ),
                    _ => "—".into(),
                };
            vec![
                text(r, "/role"),
                text(r, "/label"),
                outcome,
                f(r, "/peak_pct_of_limit").map(|p| format!("{:.0} %", p)).unwrap_or_else(|| "—".into()),
            ]
        })
        .collect();
    format!(
        "<h3>same disturbance, three controllers</h3><p>θ̇₀ = {} rad/s from the otherwise exact origin.</p>{}",
        c(f(doc, "/demo/theta_dot0")),
        html::table(&["role", "controller", "outcome", "peak |θ|, % of limit"], &table)
    )
}

/// A `Map`'s grid, `survive` rows of '0'/'1' (row j ↔ ys[j], char i ↔ xs[i]).
fn grid(xs: &[f64], ys: &[f64], map: &Value) -> Option<Grid> {
    let survive: Option<Vec<Vec<bool>>> = map
        .get("survive")?
        .as_array()?
        .iter()
        .map(|row| {
            row.as_str()?
                .chars()
                .map(|ch| match ch {
                    '1' => Some(true),
                    '0' => Some(false),
                    _ => None,
                })
                .collect()
        })
        .collect();
    Some(Grid { xs: xs.to_vec(), ys: ys.to_vec(), survive: survive? })
}

fn roa(doc: &Value) -> String {
    let Some(r) = doc.get("roa").filter(|r| r.is_object()) else { return String::new() };
    let nums = |k: &str| -> Vec<f64> {
        r.get(k).and_then(Value::as_array).into_iter().flatten().filter_map(Value::as_f64).collect()
    };
    let (xs, ys) = (nums("xs"), nums("ys"));
    let ppo: Vec<&Value> = r.get("ppo").and_then(Value::as_array).into_iter().flatten().collect();
    let mut s = String::from("<h3>region of attraction over (θ̇₀, ẋ₀)</h3>");
    s += &format!(
        "<p>{}×{} grid from the otherwise exact origin; a point survives when the episode lasts 500 steps. Area in \
         (rad/s)·(m/s) = surviving points × cell area ({}); mirror = points whose outcome differs at (−θ̇₀, −ẋ₀). \
         Area ratio PPO / LQR: median {}, range [{}, {}].</p>",
        xs.len(),
        ys.len(),
        n(f(r, "/cell_area"), 3),
        n(f(r, "/ratio_median"), 3),
        n(f(r, "/ratio_min"), 3),
        n(f(r, "/ratio_max"), 3)
    );
    // Which seeds to draw: fewest surviving points, the lower median, most (ties: earlier seed).
    let area = |m: &Value| f(m, "/surviving_points").unwrap_or(f64::NAN);
    let mut order: Vec<usize> = (0..ppo.len()).collect();
    order.sort_by(|&a, &b| area(ppo[a]).total_cmp(&area(ppo[b])).then(a.cmp(&b)));
    let mut picks: Vec<(&str, &Value)> = r.get("lqr").map(|m| vec![("LQR", m)]).unwrap_or_default();
    if !order.is_empty() {
        picks.push(("worst seed", ppo[order[0]]));
        picks.push(("median-area seed", ppo[order[(order.len() - 1) / 2]]));
        picks.push(("best seed", ppo[order[order.len() - 1]]));
    }
    let mut maps = String::from("<div class=\"demos\">");
    for (i, (role, m)) in picks.iter().enumerate() {
        let title = format!("{role}: {}", text(m, "/label"));
        let fig = match grid(&xs, &ys, m) {
            Some(g) => figures::heatmap::region(&title, "θ̇₀ (rad/s)", "ẋ₀ (m/s)", &g),
            None => Err(format!("{title}: survive rows are not strings of '0'/'1'")),
        };
        let name =
            ["compare-roa-lqr", "compare-roa-worst", "compare-roa-median", "compare-roa-best"][i.min(3)];
        maps += &html::figure(
            name,
            fig,
            &format!(
                "{role}: {} surviving points, area {}{}. Green = survived 500 steps, grey = failed.",
                c(f(m, "/surviving_points")),
                n(f(m, "/area"), 4),
                f(m, "/ratio_to_lqr")
                    .map(|r| format!(" (ratio to LQR {})", html::sig(r, 3)))
                    .unwrap_or_default()
            ),
        );
    }
    maps += "</div>";
    s += &maps;
    let rows: Vec<Vec<String>> = r
        .get("lqr")
        .into_iter()
        .chain(ppo.iter().copied())
        .map(|m| {
            vec![
                text(m, "/label"),
                c(f(m, "/surviving_points")),
                n(f(m, "/area"), 4),
                n(f(m, "/ratio_to_lqr"), 3),
                c(f(m, "/mirror_mismatch")),
            ]
        })
        .collect();
    s + &html::table(&["controller", "surviving points", "area", "area / LQR", "mirror mismatches"], &rows)
}

fn stochastic(doc: &Value) -> String {
    let Some(st) = doc.get("stochastic").filter(|v| v.is_object()) else { return String::new() };
    let mut rows: Vec<Vec<String>> = st
        .get("ppo")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .map(|p| {
            vec![
                text(p, "/label"),
                n(f(p, "/theta_dot/greedy"), 4),
                n(f(p, "/theta_dot/stochastic"), 4),
                n(f(p, "/theta_dot/p_survive_at_greedy_critical"), 3),
                n(f(p, "/x_dot/greedy"), 4),
                n(f(p, "/x_dot/stochastic"), 4),
                n(f(p, "/x_dot/p_survive_at_greedy_critical"), 3),
            ]
        })
        .collect();
    rows.push(vec![
        "<b>median</b>".into(),
        n(f(st, "/theta_dot_greedy_median"), 4),
        n(f(st, "/theta_dot_median"), 4),
        String::new(),
        n(f(st, "/x_dot_greedy_median"), 4),
        n(f(st, "/x_dot_median"), 4),
        String::new(),
    ]);
    format!(
        "<h3>stochastic against greedy basin</h3><p>{}</p>{}",
        text(st, "/definition"),
        html::table(
            &[
                "policy",
                "θ̇₀ greedy",
                "θ̇₀ sampling",
                "P(survive) at greedy θ̇₀",
                "ẋ₀ greedy",
                "ẋ₀ sampling",
                "P(survive) at greedy ẋ₀",
            ],
            &rows
        )
    )
}

/// The section body; `None` = no `compare.json` yet.
pub fn render(doc: Option<Value>, command: &str) -> String {
    let Some(doc) = doc else { return html::no_data(command) };
    let mut s = String::new();
    if doc.get("format").and_then(Value::as_str) != Some(crate::compare::FORMAT) {
        s += &html::unreadable(&format!(
            "compare.json: format {} is not {}; showing what matches",
            doc.get("format").map(|v| v.to_string()).unwrap_or_else(|| "missing".into()),
            crate::compare::FORMAT
        ));
    }
    let controllers = doc.get("controllers").and_then(Value::as_array).map(Vec::len).unwrap_or(0);
    s += &format!(
        "<p>{} against {} policies, greedy actions, {} plant, CartPole-v1's termination test, 500 steps.</p>",
        text(&doc, "/controllers/0"),
        controllers.saturating_sub(1),
        text(&doc, "/integrator")
    );
    s + &nominal(&doc)
        + &critical(&doc)
        + &widened(&doc)
        + &per_seed(&doc)
        + &demo(&doc)
        + &roa(&doc)
        + &stochastic(&doc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_real_file_shape_renders_every_table_and_figure() {
        let doc = serde_json::json!({
            "format": crate::compare::FORMAT, "integrator": "explicit-Euler", "controllers": ["LQR", "PPO seed 0", "PPO seed 1"],
            "nominal": {"lqr": {"mean": 500.0, "failures": 0}, "ppo_median": 499.5,
                "ppo_best": {"label": "PPO seed 0", "seed": 0, "value": 500.0}, "ppo_worst": {"label": "PPO seed 1", "seed": 1, "value": 499.0}},
            "critical": {"theta_dot": {"lqr": {"critical": 2.17, "smallest_failing": 2.17}, "ppo": [{"critical": 0.5}, {"critical": 1.8}],
                "ppo_median": 1.15, "median_ratio_to_lqr": 0.53, "grid_ppo_median": 1.15,
                "ppo_best": {"label": "PPO seed 1", "value": 1.8}, "ppo_worst": {"label": "PPO seed 0", "value": 0.5}}},
            "widened": [{"width": 0.5, "episodes": 200, "lqr": 0, "ppo_median": 3.0, "ppo_worst": {"label": "PPO seed 1", "value": 62.0}},
                        {"width": 1.0, "episodes": 200, "lqr": 0, "ppo_median": 61.5, "ppo_worst": {"label": "PPO seed 1", "value": 126.0}}],
            "demo": {"theta_dot0": 1.5, "rows": [{"role": "worst seed", "label": "PPO seed 1", "survived": false, "steps": 17, "fell_at_s": 0.34, "peak_pct_of_limit": 113.9}]},
            "roa": {"xs": [-1.0, 0.0, 1.0], "ys": [-1.0, 1.0], "cell_area": 2.0, "ratio_median": 0.5,
                "lqr": {"label": "LQR", "survive": ["111", "110"], "surviving_points": 5},
                "ppo": [{"label": "PPO seed 0", "survive": ["010", "000"], "surviving_points": 1},
                        {"label": "PPO seed 1", "survive": ["011", "010"], "surviving_points": 3}]},
            "stochastic": {"definition": "d", "ppo": [{"label": "PPO seed 0", "theta_dot": {"greedy": 0.98, "stochastic": 1.0}}], "theta_dot_median": 1.0}
        });
        let s = render(Some(doc), "cmd");
        for fig in [
            "compare-widened",
            "compare-spread",
            "compare-roa-lqr",
            "compare-roa-worst",
            "compare-roa-median",
            "compare-roa-best",
        ] {
            assert!(s.contains(&format!("data-figure=\"{fig}\"")), "{fig} missing");
        }
        assert!(!s.contains("figerror"), "{s}");
        // Three series exactly, PPO worst among them, and no stray columns.
        assert!(s.contains("PPO worst") && !s.contains(">seed<"));
        assert!(s.contains("falls at step 17") && s.contains("114 %") && s.contains("0.53"));
        // Worst map = fewest points (seed 0), median-area = lower median (seed 0 of 2), best = seed 1.
        assert!(s.contains("worst seed: PPO seed 0") && s.contains("best seed: PPO seed 1"));
        assert!(render(None, "polebench compare").contains("nodata"));
    }
}
