//! `robust.md` and the "Robust policies" section of `summary.md`, read off a [`RobustReport`];
//! nothing here computes a statistic.

use super::table::{Measure, Row};
use super::RobustReport;
use crate::study::markdown::p_value;
use std::fmt::Write;

/// Heading of the section in `summary.md` (everything from it to the end is the section).
pub const SECTION: &str = "## Robust policies";

fn ci(m: &Measure, digits: usize) -> String {
    format!("{:.d$} [{:.d$}, {:.d$}]", m.ci.median, m.ci.low, m.ci.high, d = digits)
}

fn vs_lqr(m: &Measure) -> String {
    m.vs_lqr.map(|[r, lo, hi]| format!("{r:.2}× [{lo:.2}, {hi:.2}]")).unwrap_or_default()
}

fn p(m: &Measure) -> String {
    m.vs_default.as_ref().map(|v| p_value(v.permutation.p)).unwrap_or_else(|| "—".into())
}

/// A label safe inside a Markdown table cell (labels may hold `|Δθ̇|`).
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

fn label(r: &Row) -> String {
    match &r.searched {
        Some(s) => format!("{} (adopted by the {s} search)", cell(&r.label)),
        None => cell(&r.label),
    }
}

/// The section (heading included), as it appears in both files.
pub fn section(rep: &RobustReport) -> String {
    let mut m = String::new();
    let w = &mut m;
    let l = &rep.lqr;
    let _ = writeln!(w, "{SECTION}\n");
    let _ = writeln!(
        w,
        "Can a learned policy earn LQR's basin, and what does it cost? Same PPO, same {}-step budget, each variant trained on seeds 0–15; every checkpoint measured by `compare` against bang-bang LQR (critical θ̇₀ {:.4} rad/s, ẋ₀ {:.4} m/s, {} ROA grid points survive, widened failures {}).\n",
        rep.budget,
        l.theta_dot,
        l.x_dot,
        l.roa_points,
        l.failures.iter().map(|f| f.to_string()).collect::<Vec<_>>().join("/")
    );
    let _ = writeln!(w, "**Answer.** {}\n", rep.answer.statement);
    let h = super::table::headline_index(&l.widths);
    let _ = writeln!(
        w,
        "| variant | solved (nominal) | nominal steps-to-threshold, median [95% CI] | p vs default | critical θ̇₀ (rad/s) | vs LQR | p | critical ẋ₀ (m/s) | vs LQR | p | ROA area ratio to LQR | p | failures at w = 2.0 (of {}) | p |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        l.episodes
    );
    for r in &rep.rows {
        let s = &r.nominal_steps;
        let steps_ci = format!("{} [{:.0}, {:.0}]", s.median_display, s.measure.ci.low, s.measure.ci.high);
        let (f, fp) = match h {
            Some(j) => (ci(&r.failures[j], 1), p(&r.failures[j])),
            None => (String::new(), String::new()),
        };
        let _ = writeln!(
            w,
            "| {} | {}/{} | {steps_ci} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {f} | {fp} |",
            label(r),
            s.solved,
            s.runs,
            p(&s.measure),
            ci(&r.theta_dot, 3),
            vs_lqr(&r.theta_dot),
            p(&r.theta_dot),
            ci(&r.x_dot, 3),
            vs_lqr(&r.x_dot),
            p(&r.x_dot),
            ci(&r.roa_ratio, 2),
            p(&r.roa_ratio),
        );
    }
    let _ = writeln!(
        w,
        "| LQR (bang-bang) | — | 0 | | {:.3} | 1.00× | | {:.3} | 1.00× | | 1.00 | | {} | |\n",
        l.theta_dot,
        l.x_dot,
        h.map(|j| l.failures[j].to_string()).unwrap_or_default()
    );

    let _ = write!(w, "Failures out of {} episodes, initial velocities widened (median over seeds [95% CI]):\n\n| variant |", l.episodes);
    for x in &l.widths {
        let _ = write!(w, " U(−{x:.1}, {x:.1}) |");
    }
    let _ = writeln!(w, "\n|---|{}", "---|".repeat(l.widths.len()));
    for r in &rep.rows {
        let _ = write!(w, "| {} |", r.config);
        for f in &r.failures {
            let _ = write!(w, " {} |", ci(f, 1));
        }
        let _ = writeln!(w);
    }
    let _ = write!(w, "| LQR |");
    for f in &l.failures {
        let _ = write!(w, " {f} |");
    }
    let _ = writeln!(w, "\n");

    let _ = writeln!(w, "Training side (medians over seeds): training-distribution steps-to-threshold (the study's training-window figure, which for widened or pushed training measures the harder training task, not the nominal one), greedy nominal return, final curriculum width, pushes applied, and the environment steps the nominal checks cost on top of the budget.\n");
    let _ = writeln!(w, "| variant | training-window steps-to-threshold | solved | greedy nominal return | final width | pushes | nominal-check env steps |\n|---|---|---|---|---|---|---|");
    for r in &rep.rows {
        let _ = writeln!(
            w,
            "| {} | {} | {}/{} | {:.1} | {} | {:.0} | {:.0} |",
            r.config,
            r.train_steps.median_display,
            r.train_steps.solved,
            r.train_steps.runs,
            r.nominal_return_median,
            r.final_width_median.map(|x| format!("{x:.2}")).unwrap_or_else(|| "—".into()),
            r.pushes_median,
            r.nominal_check_env_steps_median
        );
    }
    let _ = writeln!(w);

    if !rep.search.is_empty() {
        let _ = writeln!(w, "Search (seeds 100–103; adopted: largest median ROA ratio among candidates nominally solving ≥ 3/4):\n\n| candidate | nominal solved | ROA ratio median | critical θ̇₀ median | critical ẋ₀ median |\n|---|---|---|---|---|");
        for c in &rep.search {
            let mark = if c.adopted { " — **adopted**" } else { "" };
            let _ = writeln!(
                w,
                "| {}{mark} | {}/{} | {:.2} | {:.3} | {:.3} |",
                cell(&c.label),
                c.nominal_solved,
                c.seeds,
                c.roa_ratio_median,
                c.theta_dot_median,
                c.x_dot_median
            );
        }
        let _ = writeln!(w);
    }
    let _ = writeln!(w, "Definitions:\n");
    for d in &rep.definitions {
        let _ = writeln!(w, "- {d}");
    }
    let _ = writeln!(
        w,
        "\nEvaluation: {:.0} s wall on {} threads, load average at start {}.",
        rep.evaluation_wall_s,
        rep.threads,
        rep.loadavg
            .map(|l| format!("{:.2} {:.2} {:.2}", l[0], l[1], l[2]))
            .unwrap_or_else(|| "unknown".into())
    );
    m
}

/// `robust.md`.
pub fn render(rep: &RobustReport) -> String {
    format!("# Robust policies — {}\n\n{}", rep.format, section(rep).trim_start_matches(SECTION).trim_start())
}

/// `summary` with its robust section (from [`SECTION`] to the end) replaced by `section`.
pub fn splice(summary: &str, section: &str) -> String {
    let head = match summary.find(&format!("\n{SECTION}\n")) {
        Some(i) => &summary[..i + 1],
        None => summary,
    };
    let mut out = head.trim_end().to_string();
    out.push_str("\n\n");
    out.push_str(section);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pipes_in_labels_do_not_split_table_cells() {
        assert_eq!(cell("|Δθ̇| ≤ 1"), "\\|Δθ̇\\| ≤ 1");
    }

    #[test]
    fn splice_replaces_only_the_robust_section() {
        let s = "# Seed study\n\n## Definitions\n\n- x\n";
        let a = splice(s, "## Robust policies\n\none\n");
        assert_eq!(a, "# Seed study\n\n## Definitions\n\n- x\n\n## Robust policies\n\none\n");
        let b = splice(&a, "## Robust policies\n\ntwo\n");
        assert_eq!(b, "# Seed study\n\n## Definitions\n\n- x\n\n## Robust policies\n\ntwo\n");
    }
}
