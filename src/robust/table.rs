//! The robust study's table, from each variant's run records and its [`CompareReport`]: per
//! variant the median over seeds of every figure with a 95% percentile-bootstrap interval of
//! that median, the ratio to LQR's (one deterministic number, so its interval is the median's
//! divided by it), and against the default-trained variant a permutation p-value on the
//! difference of medians and a bootstrap interval of the ratio of medians. Then the answer:
//! which variants, and which single checkpoints, reach LQR's basin on every basin figure.
//!
//! Verdict of a variant on one basin figure, from the interval of its median against LQR's value:
//! *exceeds* when the whole interval is on the better side of it (or touches it), *matches*
//! when the interval contains it, *short* otherwise. A variant "reaches LQR's basin" when none
//! of critical θ̇₀, critical ẋ₀, ROA area ratio and failures at w = 2.0 is *short*.

use crate::compare::CompareReport;
use polebench_stats::{self as stats, Censored, MedianCi, PermutationTest, RatioCi};
use polebench_study::summary::STATS_SEED;
use polebench_study::RunRecord;
use serde::{Deserialize, Serialize};

/// Confidence level of every interval.
pub const LEVEL: f64 = 0.95;
/// The width whose failure count is in the headline table.
pub const HEADLINE_WIDTH: f64 = 2.0;

/// One checkpoint's figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedFigures {
    pub seed: u64,
    /// Nominal steps-to-threshold (the nominal check), None when never reached.
    pub nominal_steps: Option<u64>,
    /// Training-distribution steps-to-threshold (the study's training-window figure).
    pub train_steps: Option<u64>,
    /// Greedy critical θ̇₀ and ẋ₀ by bisection (0 when the bracket was invalid).
    #[serde(with = "polebench_core::io::float")]
    pub theta_dot: f64,
    #[serde(with = "polebench_core::io::float")]
    pub x_dot: f64,
    #[serde(with = "polebench_core::io::float")]
    pub roa_ratio: f64,
    /// Failures out of the sweep's episodes, one per width.
    pub failures: Vec<u32>,
    /// Greedy nominal return over the comparison's nominal episodes.
    #[serde(with = "polebench_core::io::float")]
    pub nominal_return: f64,
    /// Curriculum width at the end of training; pushes applied.
    #[serde(with = "polebench_core::io::float")]
    pub final_width: Option<f64>,
    pub pushes: u64,
    /// Environment steps the nominal checks took, on top of the training budget.
    pub nominal_check_env_steps: u64,
}

/// Per-seed figures of one variant, in seed order (records and report in the same order).
pub fn seed_figures(records: &[RunRecord], report: &CompareReport) -> Vec<SeedFigures> {
    records
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let rob = &r.extra["robust"];
            SeedFigures {
                seed: r.seed,
                nominal_steps: rob["nominal_steps_to_threshold"].as_u64(),
                train_steps: r.steps_to_threshold,
                theta_dot: report.critical.theta_dot.ppo[i].critical.unwrap_or(0.0),
                x_dot: report.critical.x_dot.ppo[i].critical.unwrap_or(0.0),
                // LQR's map always has surviving points (the origin survives); 0 is never used
                roa_ratio: report.roa.ppo[i].ratio_to_lqr.unwrap_or(0.0),
                failures: report.widened.iter().map(|w| w.ppo[i]).collect(),
                nominal_return: report.nominal.ppo[i].stats.mean,
                final_width: rob["final_width"].as_f64(),
                pushes: rob["pushes"].as_u64().unwrap_or(0),
                nominal_check_env_steps: rob["nominal_check_env_steps"].as_u64().unwrap_or(0),
            }
        })
        .collect()
}

/// LQR's figures (the same in every variant's report).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LqrFigures {
    #[serde(with = "polebench_core::io::float")]
    pub theta_dot: f64,
    #[serde(with = "polebench_core::io::float")]
    pub x_dot: f64,
    pub roa_points: u32,
    #[serde(with = "polebench_core::io::float")]
    pub roa_area: f64,
    #[serde(with = "polebench_core::io::float")]
    pub widths: Vec<f64>,
    pub failures: Vec<u32>,
    pub episodes: u32,
}

pub fn lqr_figures(report: &CompareReport) -> LqrFigures {
    LqrFigures {
        theta_dot: report.critical.theta_dot.lqr.critical.unwrap_or(0.0),
        x_dot: report.critical.x_dot.lqr.critical.unwrap_or(0.0),
        roa_points: report.roa.lqr.surviving_points,
        roa_area: report.roa.lqr.area,
        widths: report.widened.iter().map(|w| w.width).collect(),
        failures: report.widened.iter().map(|w| w.lqr).collect(),
        episodes: report.widened.first().map(|w| w.episodes).unwrap_or(0),
    }
}

/// Against the default-trained variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Versus {
    pub permutation: PermutationTest,
    /// Ratio of medians with its interval; None when the default's median is 0 (no ratio).
    pub ratio: Option<RatioCi>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Exceeds,
    Matches,
    Short,
}

/// One figure of one variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measure {
    pub ci: MedianCi,
    /// LQR's value and the median's ratio to it, with the interval's ends divided by it.
    #[serde(with = "polebench_core::io::float")]
    pub lqr: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub vs_lqr: Option<[f64; 3]>,
    pub verdict: Option<Verdict>,
    pub vs_default: Option<Versus>,
    /// Per-seed values, in seed order.
    #[serde(with = "polebench_core::io::float")]
    pub values: Vec<f64>,
}

fn measure(values: Vec<f64>, base: Option<&[f64]>, lqr: Option<f64>, higher_better: bool, k: u32) -> Measure {
    let ci = stats::median_ci(&values, LEVEL, stats::bootstrap::BOOTSTRAP_REPLICATES, STATS_SEED, k);
    let vs_lqr = lqr.filter(|&l| l != 0.0).map(|l| [ci.median / l, ci.low / l, ci.high / l]);
    let verdict = lqr.map(|l| {
        let (worse_end, better_end) = if higher_better { (ci.low, ci.high) } else { (-ci.high, -ci.low) };
        let l = if higher_better { l } else { -l };
        if worse_end >= l {
            Verdict::Exceeds
        } else if better_end >= l {
            Verdict::Matches
        } else {
            Verdict::Short
        }
    });
    let vs_default = base.map(|b| Versus {
        permutation: stats::median_diff_test(&values, b, STATS_SEED, k + 1, stats::permutation::MC_RESAMPLES),
        ratio: (stats::median(b) != 0.0).then(|| {
            stats::median_ratio_ci(
                &values,
                b,
                LEVEL,
                stats::bootstrap::BOOTSTRAP_REPLICATES,
                STATS_SEED,
                k + 2,
            )
        }),
    });
    Measure { ci, lqr, vs_lqr, verdict, vs_default, values }
}

/// Steps-to-threshold of one variant (censored at budget + 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Steps {
    pub solved: usize,
    pub runs: usize,
    /// "62 144" or ">150000" when more than half are censored.
    pub median_display: String,
    pub measure: Measure,
}

fn steps(runs: &[Option<u64>], budget: u64, base: Option<&[f64]>, k: u32) -> Steps {
    let c: Vec<Censored> = runs.iter().map(|&s| Censored { steps: s, budget }).collect();
    Steps {
        solved: stats::solved_count(&c),
        runs: c.len(),
        median_display: stats::format_median(&c),
        measure: measure(stats::censored_values(&c), base, None, false, k),
    }
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub config: String,
    pub label: String,
    /// The search that chose it, when it was searched.
    pub searched: Option<String>,
    pub nominal_steps: Steps,
    pub train_steps: Steps,
    pub theta_dot: Measure,
    pub x_dot: Measure,
    pub roa_ratio: Measure,
    /// Failures per width of the sweep (index as `LqrFigures::widths`).
    pub failures: Vec<Measure>,
    #[serde(with = "polebench_core::io::float")]
    pub nominal_return_median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub nominal_check_env_steps_median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub final_width_median: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub pushes_median: f64,
    /// Reaches LQR's basin (no basin figure short).
    pub reaches_lqr: bool,
    pub seeds: Vec<SeedFigures>,
}

/// Index of the headline width in `widths`.
pub fn headline_index(widths: &[f64]) -> Option<usize> {
    widths.iter().position(|&w| (w - HEADLINE_WIDTH).abs() < 1e-12)
}

/// Build one row; `base` is the default variant's seeds (None for the default itself), `vi`
/// numbers the resampling streams of this row.
#[allow(clippy::too_many_arguments)]
pub fn row(
    config: &str,
    label: &str,
    searched: Option<String>,
    seeds: Vec<SeedFigures>,
    base: Option<&[SeedFigures]>,
    lqr: &LqrFigures,
    budget: u64,
    vi: u32,
) -> Row {
    let k = |m: u32| 10_000 + 100 * vi + 4 * m;
    let col = |s: &[SeedFigures], f: &dyn Fn(&SeedFigures) -> f64| s.iter().map(f).collect::<Vec<f64>>();
    let censor = |v: Vec<Option<u64>>| {
        stats::censored_values(&v.into_iter().map(|s| Censored { steps: s, budget }).collect::<Vec<_>>())
    };
    let base_nom = base.map(|b| censor(b.iter().map(|s| s.nominal_steps).collect()));
    let base_train = base.map(|b| censor(b.iter().map(|s| s.train_steps).collect()));
    let bcol = |f: &dyn Fn(&SeedFigures) -> f64| base.map(|b| col(b, f));
    let nominal_steps =
        steps(&seeds.iter().map(|s| s.nominal_steps).collect::<Vec<_>>(), budget, base_nom.as_deref(), k(0));
    let train_steps =
        steps(&seeds.iter().map(|s| s.train_steps).collect::<Vec<_>>(), budget, base_train.as_deref(), k(1));
    let theta_dot = measure(
        col(&seeds, &|s| s.theta_dot),
        bcol(&|s| s.theta_dot).as_deref(),
        Some(lqr.theta_dot),
        true,
        k(2),
    );
    let x_dot =
        measure(col(&seeds, &|s| s.x_dot), bcol(&|s| s.x_dot).as_deref(), Some(lqr.x_dot), true, k(3));
    let roa_ratio =
        measure(col(&seeds, &|s| s.roa_ratio), bcol(&|s| s.roa_ratio).as_deref(), Some(1.0), true, k(4));
    let failures: Vec<Measure> = (0..lqr.widths.len())
        .map(|j| {
            let f = move |s: &SeedFigures| s.failures[j] as f64;
            measure(
                col(&seeds, &f),
                bcol(&f).as_deref(),
                Some(lqr.failures[j] as f64),
                false,
                k(5 + j as u32),
            )
        })
        .collect();
    let headline_short =
        headline_index(&lqr.widths).map(|j| failures[j].verdict == Some(Verdict::Short)).unwrap_or(true);
    let reaches_lqr =
        [&theta_dot, &x_dot, &roa_ratio].iter().all(|m| m.verdict != Some(Verdict::Short)) && !headline_short;
    let widths: Vec<f64> = seeds.iter().filter_map(|s| s.final_width).collect();
    Row {
        config: config.into(),
        label: label.into(),
        searched,
        nominal_steps,
        train_steps,
        nominal_return_median: stats::median(&col(&seeds, &|s| s.nominal_return)),
        nominal_check_env_steps_median: stats::median(&col(&seeds, &|s| s.nominal_check_env_steps as f64)),
        final_width_median: (!widths.is_empty()).then(|| stats::median(&widths)),
        pushes_median: stats::median(&col(&seeds, &|s| s.pushes as f64)),
        theta_dot,
        x_dot,
        roa_ratio,
        failures,
        reaches_lqr,
        seeds,
    }
}

/// A checkpoint at least as good as LQR on every basin figure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    pub config: String,
    pub seed: u64,
    #[serde(with = "polebench_core::io::float")]
    pub theta_dot: f64,
    #[serde(with = "polebench_core::io::float")]
    pub x_dot: f64,
    #[serde(with = "polebench_core::io::float")]
    pub roa_ratio: f64,
    pub failures_headline: u32,
    pub nominal_steps: Option<u64>,
}

/// The answer, computed from the rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Answer {
    /// Variants none of whose basin figures is short of LQR's.
    pub variants_reaching_lqr: Vec<String>,
    /// Single checkpoints with θ̇₀ ≥ LQR, ẋ₀ ≥ LQR, ROA ratio ≥ 1 and failures at w = 2 ≤ LQR.
    pub checkpoints_reaching_lqr: Vec<Checkpoint>,
    /// The variant with the largest median ROA ratio.
    pub closest: String,
    pub statement: String,
}

fn fmt_steps(s: &Steps) -> String {
    format!("{} nominal steps-to-threshold (median, {}/{} solved)", s.median_display, s.solved, s.runs)
}

/// Single checkpoints at least LQR's equal on all four basin figures (`h`: the headline width).
fn checkpoints_reaching(rows: &[Row], lqr: &LqrFigures, h: Option<usize>) -> Vec<Checkpoint> {
    let mut out = Vec::new();
    for r in rows {
        for s in &r.seeds {
            let fh = h.map(|j| s.failures[j]).unwrap_or(u32::MAX);
            let lh = h.map(|j| lqr.failures[j]).unwrap_or(0);
            if s.theta_dot >= lqr.theta_dot && s.x_dot >= lqr.x_dot && s.roa_ratio >= 1.0 && fh <= lh {
                out.push(Checkpoint {
                    config: r.config.clone(),
                    seed: s.seed,
                    theta_dot: s.theta_dot,
                    x_dot: s.x_dot,
                    roa_ratio: s.roa_ratio,
                    failures_headline: fh,
                    nominal_steps: s.nominal_steps,
                });
            }
        }
    }
    out
}

/// The headline failure count of a row and of LQR, as the statement prints them.
fn headline_counts(r: &Row, lqr: &LqrFigures, h: Option<usize>) -> (String, String) {
    let row = h.map(|j| format!("{:.0}", r.failures[j].ci.median)).unwrap_or_else(|| "–".into());
    (row, h.map(|j| lqr.failures[j].to_string()).unwrap_or_else(|| "–".into()))
}

fn vs(m: &Measure) -> f64 {
    m.vs_lqr.map(|v| v[0]).unwrap_or(f64::NAN)
}

/// The sentence on the variants that reach LQR's basin, or that none does.
fn reaching_sentence(
    rows: &[Row],
    reaching: &[String],
    lqr: &LqrFigures,
    h: Option<usize>,
    budget: u64,
) -> String {
    if reaching.is_empty() {
        return "No learned variant reaches LQR's basin: every one falls short of it on at least one basin figure (the 95% interval of its median lies entirely on the worse side of LQR's value). ".into();
    }
    let mut st = String::new();
    for r in rows.iter().filter(|r| reaching.contains(&r.config)) {
        let (hl, lqr_h) = headline_counts(r, lqr, h);
        st.push_str(&format!(
            "`{}` reaches LQR's basin (no basin figure short of LQR's): critical θ̇₀ median {:.3} ({:.2}× LQR), ẋ₀ {:.3} ({:.2}×), ROA area ratio {:.2}, failures at w = 2.0 {hl} vs LQR {lqr_h}; it costs {} within the same {budget}-step budget. ",
            r.config,
            r.theta_dot.ci.median,
            vs(&r.theta_dot),
            r.x_dot.ci.median,
            vs(&r.x_dot),
            r.roa_ratio.ci.median,
            fmt_steps(&r.nominal_steps),
        ));
    }
    st
}

/// The sentences on the variant closest to LQR by ROA area: its figures, verdicts and seeds.
fn closest_sentences(r: &Row, lqr: &LqrFigures, h: Option<usize>) -> String {
    let (hl, lqr_h) = headline_counts(r, lqr, h);
    let mut st = format!(
        "Closest by ROA area: `{}`, ratio {:.2} [{:.2}, {:.2}], critical θ̇₀ {:.2}× and ẋ₀ {:.2}× LQR's, failures at w = 2.0 {hl} vs LQR {lqr_h}, at {}. ",
        r.config,
        r.roa_ratio.ci.median,
        r.roa_ratio.ci.low,
        r.roa_ratio.ci.high,
        vs(&r.theta_dot),
        vs(&r.x_dot),
        fmt_steps(&r.nominal_steps),
    );
    let v = |m: &Measure| match m.verdict {
        Some(Verdict::Exceeds) => "exceeds",
        Some(Verdict::Matches) => "matches",
        Some(Verdict::Short) => "short",
        None => "—",
    };
    let n = r.seeds.len();
    let count = |f: &dyn Fn(&SeedFigures) -> bool| r.seeds.iter().filter(|s| f(s)).count();
    let best_roa = r.seeds.iter().map(|s| s.roa_ratio).fold(0.0, f64::max);
    st.push_str(&format!(
        "Against LQR its medians are: θ̇₀ {}, ẋ₀ {}, ROA {}, failures at w = 2.0 {}; of its {n} checkpoints, {} reach LQR's θ̇₀, {} its ẋ₀, {} its ROA area (best ratio {best_roa:.2}) and {} its failure count at w = 2.0. ",
        v(&r.theta_dot),
        v(&r.x_dot),
        v(&r.roa_ratio),
        h.map(|j| v(&r.failures[j])).unwrap_or("—"),
        count(&|s| s.theta_dot >= lqr.theta_dot),
        count(&|s| s.x_dot >= lqr.x_dot),
        count(&|s| s.roa_ratio >= 1.0),
        h.map(|j| count(&|s| s.failures[j] <= lqr.failures[j])).unwrap_or(0),
    ));
    st
}

pub fn answer(rows: &[Row], lqr: &LqrFigures, budget: u64) -> Answer {
    let h = headline_index(&lqr.widths);
    let variants_reaching_lqr: Vec<String> =
        rows.iter().filter(|r| r.reaches_lqr).map(|r| r.config.clone()).collect();
    let checkpoints_reaching_lqr = checkpoints_reaching(rows, lqr, h);
    let closest = rows
        .iter()
        .reduce(|a, b| if b.roa_ratio.ci.median > a.roa_ratio.ci.median { b } else { a })
        .map(|r| r.config.clone())
        .unwrap_or_default();
    let mut st = reaching_sentence(rows, &variants_reaching_lqr, lqr, h, budget);
    if let Some(r) = rows.iter().find(|r| r.config == closest) {
        st.push_str(&closest_sentences(r, lqr, h));
    }
    let n_ckpt: usize = rows.iter().map(|r| r.seeds.len()).sum();
    let named: Vec<String> =
        checkpoints_reaching_lqr.iter().map(|c| format!("{} seed {}", c.config, c.seed)).collect();
    st.push_str(&format!(
        "{} of {n_ckpt} single checkpoints are at least LQR's equal on all four basin figures{}.",
        checkpoints_reaching_lqr.len(),
        if named.is_empty() { String::new() } else { format!(" ({})", named.join(", ")) }
    ));
    Answer { variants_reaching_lqr, checkpoints_reaching_lqr, closest, statement: st }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_follow_the_interval() {
        let v: Vec<f64> = (0..16).map(|i| 1.0 + 0.01 * i as f64).collect();
        assert_eq!(measure(v.clone(), None, Some(0.5), true, 0).verdict, Some(Verdict::Exceeds));
        assert_eq!(measure(v.clone(), None, Some(1.07), true, 0).verdict, Some(Verdict::Matches));
        assert_eq!(measure(v.clone(), None, Some(2.0), true, 0).verdict, Some(Verdict::Short));
        // lower is better (failures): LQR at 0.5 failures is better than all of these
        assert_eq!(measure(v.clone(), None, Some(0.5), false, 0).verdict, Some(Verdict::Short));
        assert_eq!(measure(v.clone(), None, Some(2.0), false, 0).verdict, Some(Verdict::Exceeds));
        assert_eq!(measure(v.clone(), None, Some(1.07), false, 0).verdict, Some(Verdict::Matches));
        let m = measure(v.clone(), Some(&v), Some(2.0), true, 0);
        let vs = m.vs_default.unwrap();
        assert_eq!(vs.ratio.unwrap().ratio, 1.0);
        assert!(vs.permutation.p > 0.9, "identical groups: p {}", vs.permutation.p);
        let [r, lo, hi] = m.vs_lqr.unwrap();
        assert!((r - m.ci.median / 2.0).abs() < 1e-15 && lo <= r && r <= hi);
    }
}
