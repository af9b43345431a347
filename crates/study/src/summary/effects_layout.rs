//! The censoring-aware parts of the summary as document blocks: the cells of bounded figures
//! and intervals, the per-configuration figures table, the tests table with its declared
//! family, the write-up verdicts and the seed-count table and figure. Nothing here computes a
//! statistic; it prints what [`super::effects`] computed, with an interval's decimals chosen so
//! that which side of the reference (1 for a ratio, ½ for a probability) each end lies on shows.

use super::claims::{Claim, Measure};
use super::effects::{GroupFigures, SeedCountTable, Testing};
use super::{AblationRow, SearchRow};
use polebench_doc::figures::lines::{Lines, Series};
use polebench_doc::fmt::{p_bounded, p_value};
use polebench_doc::{Doc, Figure, Table};
use polebench_stats::{decimals_keeping_side, Bounded, BoundedCi, Interval, KmMedian, PermutationLogRank};
use polebench_stats::{BoundKind, PermutationTest, Style};

/// A permutation p, marked as a bound when no Monte-Carlo resample was as extreme.
pub(super) fn perm(t: &Option<PermutationTest>) -> String {
    t.as_ref().map(|t| p_bounded(&t.p_bounded())).unwrap_or_default()
}

/// "62144", "> 149504".
pub fn steps_b(b: &Bounded) -> String {
    format!("{b:.0}")
}

/// "71000 [65000, > 149504]".
fn steps_ci(point: &Bounded, low: &Bounded, high: &Bounded) -> String {
    format!("{} [{}, {}]", steps_b(point), steps_b(low), steps_b(high))
}

fn km_cell(m: &KmMedian) -> String {
    steps_ci(&m.median, &m.low, &m.high)
}

fn rmst_cell(iv: &Interval) -> String {
    format!("{:.0} [{:.0}, {:.0}]", iv.estimate, iv.low, iv.high)
}

/// A ratio's interval: "[0.997, 1.105]" where two decimals would print "1.00".
pub fn ratio_ci_cell(c: &BoundedCi) -> String {
    let d = decimals_keeping_side(&[c.low.value, c.high.value], 1.0, 2);
    let end = |b: &Bounded| match b.kind {
        BoundKind::Undetermined => "undetermined".to_string(),
        _ => format!("{b:.d$}"),
    };
    format!("[{}, {}]", end(&c.low), end(&c.high))
}

/// An estimate with its interval, decimals keeping each end's side of `reference`.
fn interval_cell(iv: &Interval, reference: f64) -> String {
    let d = decimals_keeping_side(&[iv.low, iv.high], reference, 2);
    format!("{:.d$} [{:.d$}, {:.d$}]", iv.estimate, iv.low, iv.high)
}

/// A permutation log-rank p: "≤ p" when no Monte-Carlo relabelling was as extreme (p is then its
/// floor), else p.
pub(super) fn log_rank_cell(t: &PermutationLogRank) -> String {
    p_bounded(&t.p_bounded())
}

/// One row per configuration: its censor-true figures.
pub fn figures_table(rows: &[(String, String, &GroupFigures)]) -> Table {
    let mut t = Table::new([
        "config",
        "solved",
        "censored at",
        "median",
        "IQR",
        "IQM [95% CI]",
        "KM median [95% CI]",
        "RMST [95% CI]",
    ]);
    for (config, solved, f) in rows {
        t.row([
            config.clone(),
            solved.clone(),
            f.censored_at.map_or("–".into(), |c| format!("{c:.0}")),
            steps_b(&f.median),
            format!("[{}, {}]", steps_b(&f.iqr[0]), steps_b(&f.iqr[1])),
            steps_ci(&f.iqm.point, &f.iqm.low, &f.iqm.high),
            km_cell(&f.km_median),
            rmst_cell(&f.rmst),
        ]);
    }
    t
}

/// The headings of [`comparison_cells`].
pub const COMPARISON_HEAD: [&str; 7] = [
    "95% CI of ratio",
    "permutation p",
    "Holm p (permutation)",
    "log-rank p (permutation)",
    "Holm p (log-rank)",
    "RMST ratio [95% CI]",
    "P(slower) [95% CI]",
];

/// A comparison row's interval, tests and censoring-aware effect sizes; a summary of format 1
/// (no censor-true figures) shows its published interval and the χ² log-rank p, marked.
pub fn comparison_cells(r: &AblationRow) -> Vec<String> {
    let perm = perm(&r.permutation);
    let Some(e) = &r.effects else {
        let ci = r.ratio_ci.as_ref().map(|c| {
            let d = decimals_keeping_side(&[c.low, c.high], 1.0, 2);
            format!("[{:.d$}, {:.d$}]", c.low, c.high)
        });
        let chi2 = r.log_rank.as_ref().map(|l| format!("{} (χ²)", p_value(l.p)));
        let mut cells = vec![ci.unwrap_or_default(), perm, String::new(), chi2.unwrap_or_default()];
        cells.resize(COMPARISON_HEAD.len(), String::new());
        return cells;
    };
    let holm = |f: fn(&super::effects::HolmP) -> Bounded| {
        e.holm.as_ref().map(|h| p_bounded(&f(h))).unwrap_or_default()
    };
    vec![
        ratio_ci_cell(&e.ratio),
        perm,
        holm(super::effects::HolmP::median_test_bounded),
        log_rank_cell(&e.log_rank),
        holm(super::effects::HolmP::log_rank_bounded),
        interval_cell(&e.rmst_ratio, 1.0),
        interval_cell(&e.improvement.interval, 0.5),
    ]
}

/// What the tests are and which family Holm covers, said before the tables.
pub fn testing_para(d: &mut Doc, t: &Testing) {
    d.para(format!(
        "Primary test: the {}; secondary: the {}. Multiplicity: Holm's adjustment over one family of {} tests \
         (both tests of each of the {} comparisons with the baseline in this summary: {}); a comparison is \
         significant at α = {} only where its Holm p is below α. Raw p-values are shown beside the adjusted ones.",
        t.primary,
        t.secondary,
        t.tests,
        t.family.len(),
        t.family.join(", "),
        t.alpha
    ));
    if t.family.iter().any(|c| c == "no_bootstrap") {
        d.para(format!(
            "The family's size changed: the no_bootstrap ablation joined it, so it holds {} tests where it held {} before, and every other comparison's Holm p is adjusted for the larger family.",
            t.tests,
            t.tests - 2
        ));
    }
}

/// The write-up's figures and the verdicts on them: the comparison rows' and the search's.
pub fn claims_table(rows: &[AblationRow], search: &[SearchRow]) -> Option<Table> {
    let mut t = Table::new(["config", "write-up", "this study [95% CI]", "verdict"]);
    let mut any = false;
    for r in rows {
        let (Some(c), Some(e)) = (&r.claim, &r.effects) else { continue };
        any = true;
        let steps = format!("{} {}", r.ratio_display, ratio_ci_cell(&e.ratio));
        let study = match (c.measure, &c.study) {
            (Measure::GreedyReturnDiff, Some(d)) => format!(
                "greedy return {} {} (median difference; {}/{} runs solved); the cost appears in steps instead: {steps}",
                diff_cell(&d.point),
                diff_ci_cell(d),
                r.solved,
                r.runs
            ),
            _ => steps,
        };
        t.row([r.config.clone(), write_up_cell(c), study, c.wording()]);
    }
    for r in search {
        let Some(c) = &r.claim else { continue };
        let Some(ci) = &c.study else { continue };
        any = true;
        t.row([
            format!("{} (search, seeds 100–103, {} runs each)", r.config, r.runs),
            write_up_cell(c),
            format!("{} {}", c.measure.show(&ci.point), ratio_ci_cell(ci)),
            c.wording(),
        ]);
    }
    any.then_some(t)
}

/// The write-up's figure, with its words where the figure is from its text.
fn write_up_cell(c: &Claim) -> String {
    let x = c.measure.show(&c.write_up);
    match (&c.text, c.write_up_p) {
        (Some(text), _) => format!("{x} (\"{text}\")"),
        (None, Some(p)) => format!("{x}, p {p}"),
        (None, None) => x,
    }
}

/// A difference in points: "+0.0".
fn diff_cell(b: &Bounded) -> String {
    format!("{}{}", if b.value >= 0.0 { "+" } else { "" }, b.display(Style::Fixed(1), ""))
}

fn diff_ci_cell(c: &BoundedCi) -> String {
    format!("[{}, {}]", diff_cell(&c.low), diff_cell(&c.high))
}

/// The seed-count table, and (for the report) its figure.
/// The full-sample sign of each ablation: "slower", "faster", "tied", or "undetermined" where
/// its ratio's interval contains 1 (the sign a subsample would flip is then not established).
fn full_signs(s: &SeedCountTable) -> String {
    let determined = |j: usize| s.sign_determined.as_ref().is_none_or(|d| d.get(j).copied().unwrap_or(true));
    let word = |j: usize, sg: i8| match sg {
        _ if !determined(j) => "undetermined (its ratio's 95% interval contains 1)",
        1.. => "slower",
        ..=-1 => "faster",
        0 => "tied",
    };
    let signs = s.ablations.iter().zip(&s.result.full_sign).enumerate();
    signs.map(|(j, (a, &sg))| format!("{a} {}", word(j, sg))).collect::<Vec<_>>().join(", ")
}

pub fn seed_count_part(d: &mut Doc, s: &SeedCountTable, figure: Option<&str>) {
    d.heading(2, "How many seeds does a claim need?");
    d.para(format!(
        "Each row draws n runs without replacement from the baseline's {} runs (seeds {}) and n from each \
         ablation's, {} times, and counts how often the ablations' ranking by median is the full samples' and how \
         often each effect's sign (ablation median against baseline median) is the opposite of the full samples'. \
         Tie rule: P(ranking kept) needs every pair of ablations in the full samples' strict order, so a tie between \
         two subsample medians breaks the ranking; P(ranking kept, ties allowed) counts a draw as kept unless some \
         pair is in the opposite strict order. Full-sample signs: {}.",
        s.baseline_runs,
        s.baseline_seeds,
        s.result.rows.first().map_or(0, |r| r.draws),
        full_signs(s)
    ));
    let mut head =
        vec!["seeds n".to_string(), "P(ranking kept)".into(), "P(ranking kept, ties allowed)".into()];
    head.extend(s.ablations.iter().map(|a| format!("P(sign flips), {a}")));
    let mut t = Table::new(head);
    for r in &s.result.rows {
        let mut cells = vec![
            r.n.to_string(),
            format!("{:.3}", r.ranking_kept),
            r.ranking_kept_ties.map_or("–".into(), |p| format!("{p:.3}")),
        ];
        cells.extend(r.sign_flipped.iter().map(|p| format!("{p:.3}")));
        t.row(cells);
    }
    d.table(t);
    if let Some(family) = figure {
        let mut series = vec![Series {
            name: "ranking kept".into(),
            points: s.result.rows.iter().map(|r| (r.n as f64, r.ranking_kept)).collect(),
        }];
        for (j, a) in s.ablations.iter().enumerate() {
            series.push(Series {
                name: format!("sign flips: {a}"),
                points: s.result.rows.iter().map(|r| (r.n as f64, r.sign_flipped[j])).collect(),
            });
        }
        let lines = Lines {
            title: "How often n seeds tell the full study's story".into(),
            x_desc: "seeds per configuration, n".into(),
            y_desc: "probability".into(),
            series,
        };
        let draws = s.result.rows.first().map_or(0, |r| r.draws);
        d.figure(Figure::new(
            format!("{family}-seed-count"),
            format!(
                "For each n, the share of {draws} draws of n seeds per configuration (without replacement) whose \
                 ablation ranking by median equals the full study's, and the share in which each ablation's \
                 effect points the other way."
            ),
            lines,
        ));
    }
}

/// The second endpoint beside the window's, per configuration.
pub fn endpoint_part(d: &mut Doc, e: &super::endpoint::Endpoint) {
    d.heading(2, "Second endpoint: the nominal check's first passage");
    let unchecked = e.unchecked;
    d.para(format!(
        "After every update, {} episodes of the current stochastic policy from fixed CartPole-v1 starts (robust \
         training's nominal check, its own random streams, so the trained weights are those of a run without it); \
         the endpoint is the global step of the first update whose {}-episode mean return is ≥ {}. The window \
         endpoint (mean of the last 100 training returns) is shown for the same runs.{}",
        e.episodes,
        e.episodes,
        e.threshold,
        if unchecked > 0 {
            format!(" {unchecked} run files predate the check and are left out of this table.")
        } else {
            String::new()
        }
    ));
    let mut t = Table::new([
        "config",
        "runs checked",
        "window solved",
        "window median",
        "check solved",
        "check median",
        "check ratio [95% CI]",
        "median lag (window − check)",
        "check cost, env steps (median)",
        "greedy return (median)",
        "Δ return vs baseline",
    ]);
    for r in &e.rows {
        t.row([
            r.config.clone(),
            format!("{}/{}", r.checked, r.runs),
            r.window_solved.to_string(),
            steps_b(&r.window_median),
            r.nominal_solved.to_string(),
            steps_b(&r.nominal_median),
            r.nominal_ratio.as_ref().map_or("–".into(), |c| format!("{:.2} {}", c.point, ratio_ci_cell(c))),
            r.lag_median.map_or("–".into(), |l| format!("{l:.0}")),
            format!("{:.0}", r.check_env_steps_median),
            format!("{:.1}", r.greedy_return_median),
            r.greedy_return_diff.map_or("–".into(), |x| format!("{x:+.1}")),
        ]);
    }
    d.table(t);
}
