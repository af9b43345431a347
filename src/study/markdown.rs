//! `summary.md`: the summary's tables as Markdown, laid out like the write-up's. Every figure
//! is read from the [`Summary`] value; nothing here computes statistics.

use super::summary::{is_synthetic, Summary};
use std::fmt::Write;

fn steps(x: f64) -> String {
    format!("{x:.0}")
}

/// A p-value: three decimals from 0.001 up, else two significant figures in e-notation.
pub fn p_value(p: f64) -> String {
    if p >= 0.001 {
        format!("{p:.3}")
    } else {
        format!("{p:.1e}")
    }
}

fn perm(t: &Option<crate::stats::PermutationTest>) -> String {
    match t {
        Some(t) if t.extreme == 0 && t.method == crate::stats::PermutationMethod::MonteCarlo => {
            format!("≤{}", p_value(t.p))
        }
        Some(t) => p_value(t.p),
        None => String::new(),
    }
}

/// A table of rows compared with the baseline, one column per numeric `extra` key.
fn comparison_table(w: &mut String, rows: &[super::summary::AblationRow], what: &str) {
    let extra: std::collections::BTreeSet<&String> =
        rows.iter().flat_map(|r| r.extra_medians.keys()).collect();
    let mut head = format!(
        "| {what} | solved | steps median | vs baseline | permutation p | 95% CI of ratio | IQM | log-rank p |"
    );
    let mut rule = "|---|---|---|---|---|---|---|---|".to_string();
    for k in &extra {
        let _ = write!(head, " {k} (median) |");
        rule.push_str("---|");
    }
    let _ = writeln!(w, "{head}\n{rule}");
    for r in rows {
        let ci = r.ratio_ci.as_ref().map(|c| format!("[{:.2}, {:.2}]", c.low, c.high)).unwrap_or_default();
        let lr = r.log_rank.as_ref().map(|l| p_value(l.p)).unwrap_or_default();
        let mut line = format!(
            "| {} | {}/{} | {} | {} | {} | {ci} | {} | {lr} |",
            r.label,
            r.solved,
            r.runs,
            r.median_display,
            r.ratio_display,
            perm(&r.permutation),
            steps(r.iqm)
        );
        for k in &extra {
            let v = r.extra_medians.get(*k).map(|v| format!("{v:.4}")).unwrap_or_default();
            let _ = write!(line, " {v} |");
        }
        let _ = writeln!(w, "{line}");
    }
    let _ = writeln!(w);
}

/// Render the whole summary.
pub fn render(s: &Summary) -> String {
    let mut m = String::new();
    let w = &mut m;
    let _ = writeln!(w, "# Seed study — {} family\n", s.family.as_str());
    if is_synthetic(s) {
        let _ = writeln!(
            w,
            "> **SYNTHETIC TRAINER — NOT PPO.** These runs were drawn by a deterministic stand-in to exercise the study machinery; no figure below says anything about PPO.\n"
        );
    }
    let _ = writeln!(w, "trainer `{}`, budget {} environment steps per run.\n", s.trainer, s.budget);

    if !s.search.is_empty() {
        let _ = writeln!(w, "## Search (seeds 100–103)\n");
        let _ =
            writeln!(w, "| configuration | solved | steps-to-threshold, median | IQR |\n|---|---|---|---|");
        for r in &s.search {
            let mark = if r.adopted { " — **adopted**" } else { "" };
            let _ = writeln!(
                w,
                "| {}{mark} | {}/{} | {} | [{}, {}] |",
                r.label,
                r.solved,
                r.runs,
                r.median_display,
                steps(r.iqr[0]),
                steps(r.iqr[1])
            );
        }
        let _ = writeln!(w);
    }

    if let Some(b) = &s.seeds {
        let _ = writeln!(w, "## Seed study (baseline, seeds 0–15)\n");
        let _ = writeln!(w, "| | baseline |\n|---|---|");
        let _ = writeln!(w, "| solved | {}/{} |", b.solved, b.runs);
        let _ = writeln!(w, "| steps-to-threshold, median | {} |", b.median_display);
        let _ = writeln!(w, "| steps-to-threshold, IQR | [{}, {}] |", steps(b.iqr[0]), steps(b.iqr[1]));
        let _ = writeln!(w, "| steps-to-threshold, IQM | {} |", steps(b.iqm));
        let _ = writeln!(w, "| greedy evaluation, median | {:.1} |", b.greedy_eval_median);
        let _ = writeln!(w, "| greedy evaluation, worst seed | {:.1} |", b.greedy_eval_worst);
        for (k, v) in &b.extra_medians {
            let _ = writeln!(w, "| {k}, median | {v:.4} |");
        }
        let _ = writeln!(w);
    }

    if !s.ablations.is_empty() {
        let _ = writeln!(w, "## Ablations (one switch off, seeds 0–15, against the baseline's seeds 0–15)\n");
        comparison_table(w, &s.ablations, "ablation");
    }

    if !s.variants.is_empty() {
        let _ = writeln!(w, "## Variants (another head, seeds 0–15, against the baseline's seeds 0–15)\n");
        comparison_table(w, &s.variants, "variant");
    }

    if let Some(a) = &s.aa {
        let _ = writeln!(w, "## A/A test (baseline seeds {} against seeds {})\n", a.seeds, a.against);
        let _ = writeln!(
            w,
            "{}/{} solved, median {}, ratio {:.3}×, permutation p {}, log-rank p {} — {}.\n",
            a.solved,
            a.runs,
            steps(a.median),
            a.ratio,
            p_value(a.permutation.p),
            p_value(a.log_rank.p),
            if a.significant {
                "**significant at 0.05: the test or the runs are suspect**"
            } else {
                "not significant at 0.05, as it must not be"
            }
        );
    }

    if let Some(f) = &s.false_positive_rate {
        let _ = writeln!(w, "## False-positive rate of the permutation test\n");
        let _ = writeln!(
            w,
            "{} simulated null experiments, two groups of {} drawn with replacement from {} pooled baseline runs, {} resamples per test: \
             rejection rate at α = {} is {:.4} ± {:.4} (binomial standard error).\n",
            f.experiments, f.group_size, f.pooled_size, f.resamples_per_test, f.alpha, f.rate, f.std_error
        );
    }

    if !s.kaplan_meier.is_empty() {
        let _ = writeln!(w, "## Kaplan–Meier: fraction of runs solved by step s\n");
        let _ = writeln!(w, "Unsolved runs are censored at the budget. Each curve as (step, fraction solved) at its event steps:\n");
        for c in &s.kaplan_meier {
            let pts: Vec<String> = c
                .points
                .iter()
                .filter(|p| p.events > 0)
                .map(|p| format!("({}, {:.4})", steps(p.time), p.solved_fraction))
                .collect();
            let _ = writeln!(
                w,
                "- `{}` seeds {}: {}",
                c.config,
                c.seeds,
                if pts.is_empty() { "none solved".into() } else { pts.join(" ") }
            );
        }
        let _ = writeln!(w);
    }

    if !s.missing.is_empty() {
        let _ = writeln!(
            w,
            "## Incomplete\n\n{} planned runs have no file: {}\n",
            s.missing.len(),
            s.missing.join(", ")
        );
    }
    let _ = writeln!(w, "## Definitions\n");
    for d in &s.definitions {
        let _ = writeln!(w, "- {d}");
    }
    m
}
