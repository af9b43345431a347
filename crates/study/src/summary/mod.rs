//! The study's tables, computed from the run files alone. Runs are read in (config, seed)
//! order and every resampling uses a fixed seed ([`STATS_SEED`]) with one named stream per
//! comparison, so the summary is a pure function of the files: the same files give the same
//! bytes whether they came from one process, many threads or merged shards. Wall-clock time
//! and load average are deliberately left out of it for that reason (they stay in the run
//! files).
//!
//! Sections appear only when their runs exist: search (seeds 100–103), seed study (baseline,
//! seeds 0–15), ablations (each against the baseline's seeds 0–15), A/A (baseline seeds 16–31
//! against 0–15), Kaplan–Meier curves, and the simulated false-positive rate of the
//! permutation test. [`layout`] lays the summary out as a document (`summary.md`, and the
//! report's study sections with their figures).
//!
//! **Published figures and their kinds.** The JSON keys `median`, `iqr`, `iqm`, `ratio` and
//! `ratio_ci` keep the published convention, a censored run at budget + 1. Beside each, a
//! `*_kind` key (format 3 on) says what censoring lets one say of the figure: `exact` where no
//! censored run reaches it (the published number is then the figure itself), otherwise the side
//! censoring bounds it from (`greater`, `at_least`, `less`, `at_most`, or `undetermined`), as
//! the Markdown's "> x" shows. The bound's own value, with censored runs at the steps they ran,
//! is the matching figure in `censor_true` or `effects`.

pub mod claims;
pub mod effects;
mod effects_layout;
pub mod endpoint;
pub mod layout;

use super::plan::{
    ablation_configs, baseline, search_configs, variant_configs, Family, AA_SEEDS, BASELINE, SEARCH_SEEDS,
    STUDY_SEEDS,
};
use super::trainer::{RunRecord, SYNTHETIC_NAME};
use effects::{GroupFigures, SeedCountTable, Testing};
use polebench_core::{Error, Result};
use polebench_stats::{
    self as stats, BoundKind, Censored, FalsePositiveRate, KmPoint, LogRank, Observation, PermutationLogRank,
    PermutationTest, RatioCi,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

/// Seed of every resampling in a summary.
pub const STATS_SEED: u64 = 0;
/// Simulated null experiments for the false-positive rate, and resamples per test in each.
pub const FPR_EXPERIMENTS: usize = 2_000;
pub const FPR_RESAMPLES: usize = 2_000;
pub const ALPHA: f64 = 0.05;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchRow {
    pub config: String,
    pub label: String,
    #[serde(with = "polebench_core::io::float")]
    pub lr: f64,
    pub epochs: u32,
    pub minibatches: u32,
    pub adopted: bool,
    pub runs: usize,
    pub solved: usize,
    #[serde(with = "polebench_core::io::float")]
    pub median: f64,
    pub median_display: String,
    #[serde(with = "polebench_core::io::float")]
    pub iqr: [f64; 2],
    /// The IQR with censored runs at the steps they ran, ends marked (format 2 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub censor_true_iqr: Option<[stats::Bounded; 2]>,
    /// What censoring lets one say of `median` and `iqr` (format 3 on; see the module text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub median_kind: Option<BoundKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iqr_kind: Option<[BoundKind; 2]>,
    /// The configuration the study runs its seed study and comparisons on (format 3 on; written
    /// only where true, so an older file reads and writes back unchanged).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub used_by_study: bool,
    /// The write-up's claim about this candidate against the baseline, judged on the search's
    /// seeds (format 3 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub claim: Option<claims::Claim>,
}

/// The kinds of a ratio interval's published point and ends (format 3 on).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CiKinds {
    pub ratio: BoundKind,
    pub low: BoundKind,
    pub high: BoundKind,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedStudy {
    pub config: String,
    pub runs: usize,
    pub solved: usize,
    #[serde(with = "polebench_core::io::float")]
    pub median: f64,
    pub median_display: String,
    #[serde(with = "polebench_core::io::float")]
    pub iqr: [f64; 2],
    #[serde(with = "polebench_core::io::float")]
    pub iqm: f64,
    /// What censoring lets one say of `median`, `iqr` and `iqm` (format 3 on; see the module text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub median_kind: Option<BoundKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iqr_kind: Option<[BoundKind; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iqm_kind: Option<BoundKind>,
    #[serde(with = "polebench_core::io::float")]
    pub greedy_eval_median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub greedy_eval_worst: f64,
    /// Median over runs of each numeric `extra` field (final σ, saturation, …).
    #[serde(default)]
    #[serde(with = "polebench_core::io::float")]
    pub extra_medians: BTreeMap<String, f64>,
    /// Censored runs at the steps they ran, bounds marked (format 2 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub censor_true: Option<GroupFigures>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AblationRow {
    pub config: String,
    pub label: String,
    pub runs: usize,
    pub solved: usize,
    #[serde(with = "polebench_core::io::float")]
    pub median: f64,
    pub median_display: String,
    #[serde(with = "polebench_core::io::float")]
    pub iqm: f64,
    /// median / baseline median (censored values at budget + 1).
    #[serde(with = "polebench_core::io::float")]
    pub ratio: f64,
    /// The censor-true ratio of medians: "2.34×", "> 2.41×" when the ablation's median is a
    /// lower bound, "< …" when the baseline's is, "undetermined" when both are.
    pub ratio_display: String,
    /// What censoring lets one say of `median`, `iqm`, `ratio` and `ratio_ci` (format 3 on; see the
    /// module text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub median_kind: Option<BoundKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iqm_kind: Option<BoundKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratio_kind: Option<BoundKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratio_ci_kind: Option<CiKinds>,
    pub permutation: Option<PermutationTest>,
    pub ratio_ci: Option<RatioCi>,
    pub log_rank: Option<LogRank>,
    /// Median over runs of each numeric `extra` field (final σ, saturation, …).
    #[serde(with = "polebench_core::io::float")]
    pub extra_medians: BTreeMap<String, f64>,
    /// This group's figures with censored runs at the steps they ran (format 2 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub censor_true: Option<GroupFigures>,
    /// The censoring-aware comparison with the baseline (not on the baseline's own row).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effects: Option<effects::Effects>,
    /// The write-up's figure for this configuration and what this study says about it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub claim: Option<claims::Claim>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AaTest {
    pub seeds: String,
    pub against: String,
    pub runs: usize,
    pub solved: usize,
    #[serde(with = "polebench_core::io::float")]
    pub median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub ratio: f64,
    /// What censoring lets one say of `median` and `ratio` (format 3 on; see the module text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub median_kind: Option<BoundKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratio_kind: Option<BoundKind>,
    pub permutation: PermutationTest,
    pub log_rank: LogRank,
    pub significant: bool,
    /// The log-rank statistic referred to its permutation distribution (format 2 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log_rank_permutation: Option<PermutationLogRank>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KmCurve {
    pub config: String,
    pub seeds: String,
    pub points: Vec<KmPoint>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// `polebench-summary-3` (`-2`, `-1` and untagged files are still read: their new fields
    /// are absent); empty in files written before tags.
    #[serde(default)]
    pub format: String,
    pub trainer: String,
    pub family: Family,
    pub budget: u64,
    pub definitions: Vec<String>,
    pub search: Vec<SearchRow>,
    pub seeds: Option<SeedStudy>,
    pub ablations: Vec<AblationRow>,
    /// Other heads on the study's seeds, each against the baseline (the continuous family's
    /// tanh-squashed Gaussian), with the baseline as the first row.
    #[serde(default)]
    pub variants: Vec<AblationRow>,
    pub aa: Option<AaTest>,
    pub kaplan_meier: Vec<KmCurve>,
    pub false_positive_rate: Option<FalsePositiveRate>,
    /// The primary test and the family the Holm adjustment covers (format 2 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub testing: Option<Testing>,
    /// How many seeds the ablations' claims need (format 2 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed_count: Option<SeedCountTable>,
    /// The second endpoint, the nominal check's first passage, beside the window's (present
    /// when any run file carries the check).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_check: Option<endpoint::Endpoint>,
    /// Planned runs of the sections shown that have no file (a partial study).
    pub missing: Vec<String>,
}

impl polebench_core::rundir::Tagged for Summary {
    const SPEC: polebench_core::rundir::Spec = polebench_core::rundir::SUMMARY;
    fn format_mut(&mut self) -> &mut String {
        &mut self.format
    }
}

/// Read every valid run file of `family` under `dir`, in (config, seed) order.
pub fn load_runs(dir: &Path, family: Family) -> Result<Runs> {
    let specs: BTreeMap<String, _> =
        super::plan::all_configs(family).into_iter().map(|c| (c.name.clone(), c)).collect();
    let mut out = BTreeMap::new();
    for (key, (path, bytes)) in crate::run_files::run_files(dir, family)? {
        let fix = "; rerun `polebench study` to recompute it";
        let r = RunRecord::parse(&bytes)
            .map_err(|why| Error::Corrupt { path: path.clone(), detail: format!("{why}{fix}") })?;
        r.check(family, &specs[&key.0], key.1)
            .map_err(|why| Error::Corrupt { path: path.clone(), detail: format!("{why}{fix}") })?;
        out.insert(key, r);
    }
    Ok(out)
}

/// Every valid run file of one family, by (config, seed).
pub type Runs = BTreeMap<(String, u64), RunRecord>;

fn group<'a>(runs: &'a Runs, config: &str, seeds: &Range<u64>) -> Vec<&'a RunRecord> {
    runs.range((config.to_string(), seeds.start)..(config.to_string(), seeds.end)).map(|(_, r)| r).collect()
}

fn censored(g: &[&RunRecord]) -> Vec<Censored> {
    g.iter().map(|r| Censored { steps: r.steps_to_threshold, budget: r.budget }).collect()
}

fn values(g: &[&RunRecord]) -> Vec<f64> {
    stats::censored_values(&censored(g))
}

/// Runs as Kaplan–Meier and the log-rank test see them: an unsolved run censored at the steps it
/// ran (every event is at or before that, so the curve and the tests are those of censoring at
/// the budget).
fn observations(g: &[&RunRecord]) -> Vec<Observation> {
    effects::sample(g).observations().to_vec()
}

fn seeds_label(r: &Range<u64>) -> String {
    format!("{}–{}", r.start, r.end - 1)
}

fn extra_medians(g: &[&RunRecord]) -> BTreeMap<String, f64> {
    let mut cols: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for r in g {
        if let Some(obj) = r.extra.as_object() {
            for (k, v) in obj {
                if let Some(x) = v.as_f64() {
                    cols.entry(k.clone()).or_default().push(x);
                }
            }
        }
    }
    cols.into_iter().map(|(k, v)| (k, stats::median(&v))).collect()
}

/// Planned runs of the sections shown that have no file, in the order they are noted.
struct Missing<'a> {
    runs: &'a Runs,
    list: Vec<String>,
}

impl Missing<'_> {
    fn note(&mut self, config: &str, seeds: &Range<u64>) {
        for s in seeds.clone() {
            if !self.runs.contains_key(&(config.to_string(), s)) {
                self.list.push(format!("{config}/seed{s}"));
            }
        }
    }
}

/// The one trainer and one budget of every run under `dir` (a study never mixes them).
fn trainer_and_budget(dir: &Path, runs: &Runs) -> Result<(String, u64)> {
    let trainers: std::collections::BTreeSet<&str> = runs.values().map(|r| r.trainer.as_str()).collect();
    if trainers.len() > 1 {
        return Err(Error::invalid(
            "run files",
            format!("{} mixes runs of trainers {trainers:?}", dir.display()),
        ));
    }
    let budgets: std::collections::BTreeSet<u64> = runs.values().map(|r| r.budget).collect();
    if budgets.len() > 1 {
        return Err(Error::invalid("run files", format!("{} mixes step budgets {budgets:?}", dir.display())));
    }
    Ok((trainers.into_iter().next().unwrap_or("none").to_string(), budgets.into_iter().next().unwrap_or(0)))
}

/// The median as printed: censored runs at the steps they ran, "> …" when one reaches it.
fn median_display(g: &[&RunRecord]) -> String {
    if g.is_empty() {
        return "–".into();
    }
    format!("{:.0}", effects::sample(g).median())
}

/// The candidate the search's data adopt: the lowest censor-true median (a bound above an exact
/// figure of the same value), then the most runs solved, then table order.
fn adopted(medians: &[(stats::Bounded, usize)]) -> Option<usize> {
    (0..medians.len()).min_by(|&i, &j| {
        let ((mi, si), (mj, sj)) = (&medians[i], &medians[j]);
        stats::seeds::order(mi, mj).then(sj.cmp(si)).then(i.cmp(&j))
    })
}

fn search_rows(runs: &Runs, family: Family, missing: &mut Missing) -> Vec<SearchRow> {
    let mut search = Vec::new();
    let mut medians = Vec::new();
    let base = group(runs, BASELINE, &SEARCH_SEEDS);
    for (i, c) in (0..).zip(search_configs(family)) {
        let g = group(runs, &c.name, &SEARCH_SEEDS);
        if g.is_empty() {
            continue;
        }
        let v = values(&g);
        let solved = stats::solved_count(&censored(&g));
        let sample = effects::sample(&g);
        medians.push((sample.median(), solved));
        let iqr = sample.iqr();
        search.push(SearchRow {
            median_kind: Some(sample.median().kind),
            iqr_kind: Some([iqr[0].kind, iqr[1].kind]),
            used_by_study: c.name == BASELINE,
            claim: search_claim(family, &c.name, &g, &base, i),
            config: c.name.clone(),
            label: c.label.clone(),
            lr: c.lr,
            epochs: c.epochs,
            minibatches: c.minibatches,
            adopted: false,
            runs: g.len(),
            solved,
            median: stats::median(&v),
            median_display: median_display(&g),
            iqr: stats::iqr(&v),
            censor_true_iqr: Some(effects::sample(&g).iqr()),
        });
    }
    if let Some(best) = adopted(&medians) {
        search[best].adopted = true;
    }
    if !search.is_empty() {
        for c in search_configs(family) {
            missing.note(&c.name, &SEARCH_SEEDS);
        }
    }
    search
}

/// The write-up's claim about a search candidate against the baseline on the search's seeds,
/// judged by the censor-true median ratio's interval (stream [`effects::SEARCH_RATIO_STREAM`] +
/// the candidate's index).
fn search_claim(
    family: Family,
    config: &str,
    g: &[&RunRecord],
    base: &[&RunRecord],
    i: u32,
) -> Option<claims::Claim> {
    if base.is_empty() || !claims::has_claim(family, config, claims::Measure::SearchStepsRatio) {
        return None;
    }
    let ci = effects::search_ratio(&effects::sample(g), &effects::sample(base), i);
    claims::judge(family, config, claims::Evidence { ratio: &ci, study: Some(ci.clone()), steps: None })
}

/// Each run's steps to threshold, `None` when any run is censored.
fn solved_steps(g: &[&RunRecord]) -> Option<Vec<f64>> {
    g.iter().map(|r| r.steps_to_threshold.map(|s| s as f64)).collect()
}

fn seed_study(base: &[&RunRecord], figures: Option<GroupFigures>) -> Option<SeedStudy> {
    if base.is_empty() {
        return None;
    }
    let base_v = values(base);
    let sample = effects::sample(base);
    let iqr = sample.iqr();
    let evals: Vec<f64> = base.iter().map(|r| r.greedy_eval_mean).collect();
    Some(SeedStudy {
        config: BASELINE.into(),
        runs: base.len(),
        solved: stats::solved_count(&censored(base)),
        median: stats::median(&base_v),
        median_display: median_display(base),
        iqr: stats::iqr(&base_v),
        iqm: stats::iqm(&base_v),
        median_kind: Some(sample.median().kind),
        iqr_kind: Some([iqr[0].kind, iqr[1].kind]),
        iqm_kind: Some(sample.iqm().kind),
        greedy_eval_median: stats::median(&evals),
        greedy_eval_worst: evals.iter().copied().fold(f64::INFINITY, f64::min),
        extra_medians: extra_medians(base),
        censor_true: figures,
    })
}

fn km(config: &str, seeds: &Range<u64>, g: &[&RunRecord]) -> KmCurve {
    KmCurve {
        config: config.into(),
        seeds: seeds_label(seeds),
        points: stats::kaplan_meier(&observations(g)),
    }
}

/// What every row of a family's summary shares.
struct Ctx<'a> {
    runs: &'a Runs,
    family: Family,
    /// The RMST horizon ([`effects::tau`]).
    tau: f64,
}

impl Ctx<'_> {
    /// The censor-true figures of `config` on `seeds`.
    fn figures(&self, config: &str, g: &[&RunRecord], aa: bool) -> GroupFigures {
        effects::group_figures(&effects::sample(g), self.tau, effects::group_stream(self.family, config, aa))
    }
}

/// Each of `specs` against the baseline on the study's seeds (the baseline itself first when
/// any has runs); test streams `k0 + i`. The rows are computed in parallel (each draws only
/// from its own streams) and returned in table order.
fn comparison_rows(cx: &Ctx, specs: &[super::plan::ConfigSpec], k0: u32) -> Vec<AblationRow> {
    let base = group(cx.runs, BASELINE, &STUDY_SEEDS);
    let groups: Vec<(u32, &super::plan::ConfigSpec, Vec<&RunRecord>)> = (0..)
        .zip(specs)
        .map(|(i, c)| (k0 + i, c, group(cx.runs, &c.name, &STUDY_SEEDS)))
        .filter(|(_, _, g)| !g.is_empty())
        .collect();
    let baseline_row = || {
        (!base.is_empty() && !groups.is_empty())
            .then(|| ablation_row(cx, &baseline(cx.family).name, "baseline", &base, &base, None))
    };
    let rows = || -> Vec<AblationRow> {
        groups.par_iter().map(|(k, c, g)| ablation_row(cx, &c.name, &c.label, g, &base, Some(*k))).collect()
    };
    let (first, rows) = rayon::join(baseline_row, rows);
    first.into_iter().chain(rows).collect()
}

/// What [`comparison_rows`] of `specs` adds to the missing runs and the Kaplan–Meier curves, in
/// table order.
fn note_comparisons(
    runs: &Runs,
    specs: &[super::plan::ConfigSpec],
    missing: &mut Missing,
    kaplan_meier: &mut Vec<KmCurve>,
) {
    for c in specs {
        let g = group(runs, &c.name, &STUDY_SEEDS);
        if !g.is_empty() {
            missing.note(&c.name, &STUDY_SEEDS);
            kaplan_meier.push(km(&c.name, &STUDY_SEEDS, &g));
        }
    }
}

fn aa_test(aa_runs: &[&RunRecord], base: &[&RunRecord]) -> Option<AaTest> {
    if aa_runs.is_empty() || base.is_empty() {
        return None;
    }
    let (v, base_v) = (values(aa_runs), values(base));
    let (sa, sb) = (effects::sample(aa_runs), effects::sample(base));
    let permutation = stats::median_diff_test(&v, &base_v, STATS_SEED, 900, stats::permutation::MC_RESAMPLES);
    let significant = permutation.p < ALPHA;
    Some(AaTest {
        seeds: seeds_label(&AA_SEEDS),
        against: seeds_label(&STUDY_SEEDS),
        runs: aa_runs.len(),
        solved: stats::solved_count(&censored(aa_runs)),
        median: stats::median(&v),
        ratio: stats::median(&v) / stats::median(&base_v),
        median_kind: Some(sa.median().kind),
        ratio_kind: Some(sa.median().ratio(&sb.median()).kind),
        log_rank: stats::log_rank(&observations(aa_runs), &observations(base)),
        log_rank_permutation: Some(stats::permutation_log_rank(
            effects::sample(aa_runs).observations(),
            effects::sample(base).observations(),
            STATS_SEED,
            901,
            stats::permutation::MC_RESAMPLES,
        )),
        permutation,
        significant,
    })
}

/// Compute the summary of whatever runs of `family` exist under `dir`.
pub fn summarise(dir: &Path, family: Family) -> Result<Summary> {
    let runs = load_runs(dir, family)?;
    let (trainer, budget) = trainer_and_budget(dir, &runs)?;
    let base = group(&runs, BASELINE, &STUDY_SEEDS);
    let aa_runs = group(&runs, BASELINE, &AA_SEEDS);
    // The null simulation is the largest single piece of arithmetic and reads only the
    // baseline's values, so it runs beside the tables (each piece draws from its own named
    // streams, so running them at once changes no figure).
    let (false_positive_rate, mut summary) =
        rayon::join(|| null_rate(&base, &aa_runs), || tables(&runs, family, &base, &aa_runs));
    summary.trainer = trainer;
    summary.budget = budget;
    summary.false_positive_rate = false_positive_rate;
    Ok(summary)
}

/// The simulated false-positive rate of the permutation test. The null is simulated on the
/// baseline's own values (both seed ranges when present), which is data with the study's skew
/// and censoring and no real difference.
fn null_rate(base: &[&RunRecord], aa_runs: &[&RunRecord]) -> Option<FalsePositiveRate> {
    (base.len() >= 2).then(|| {
        let mut pooled = values(base);
        pooled.extend(values(aa_runs));
        stats::false_positive_rate(&pooled, base.len(), ALPHA, FPR_EXPERIMENTS, FPR_RESAMPLES, STATS_SEED)
    })
}

/// Every section of the summary but the false-positive rate (and with no trainer or budget).
/// Its sections are independent pieces of arithmetic, each drawing from its own named streams,
/// so they are computed at once; the missing runs and the curves are then listed in order.
fn tables(runs: &Runs, family: Family, base: &[&RunRecord], aa_runs: &[&RunRecord]) -> Summary {
    let cx = Ctx { runs, family, tau: effects::tau(runs) };
    let (ablation_specs, variant_specs) = (ablation_configs(family), variant_configs(family));
    let seed_figures = || seed_study(base, (!base.is_empty()).then(|| cx.figures(BASELINE, base, false)));
    let comparisons = || {
        rayon::join(|| comparison_rows(&cx, &ablation_specs, 0), || comparison_rows(&cx, &variant_specs, 200))
    };
    let others = || {
        let aa_and_count = || rayon::join(|| aa_test(aa_runs, base), || seed_count(runs, family, aa_runs));
        rayon::join(aa_and_count, || nominal_endpoint(runs, family, base))
    };
    // Variants take k = 200 + i (permutation stream 300 + i, bootstrap 400 + i), disjoint from the
    // ablations', so adding them moves no ablation's figures.
    let (seeds, ((mut ablations, mut variants), ((aa, mut seed_count), nominal_check))) =
        rayon::join(seed_figures, || rayon::join(comparisons, others));
    if let Some(c) = &mut seed_count {
        let determined = |a: &String| {
            let row = ablations.iter().find(|r| &r.config == a);
            row.and_then(|r| r.effects.as_ref()).is_some_and(|e| claims::excludes_null(&e.ratio, 1.0))
        };
        c.sign_determined = Some(c.ablations.iter().map(determined).collect());
    }
    // One family: every comparison with the baseline in this summary, both tests of each.
    let testing =
        effects::adjust(&mut ablations.iter_mut().chain(variants.iter_mut()).collect::<Vec<_>>(), ALPHA);

    let mut missing = Missing { runs, list: Vec::new() };
    let search = search_rows(runs, family, &mut missing);
    let mut kaplan_meier = Vec::new();
    if seeds.is_some() {
        missing.note(BASELINE, &STUDY_SEEDS);
        kaplan_meier.push(km(BASELINE, &STUDY_SEEDS, base));
    }
    note_comparisons(runs, &ablation_specs, &mut missing, &mut kaplan_meier);
    note_comparisons(runs, &variant_specs, &mut missing, &mut kaplan_meier);
    if aa.is_some() {
        missing.note(BASELINE, &AA_SEEDS);
        kaplan_meier.push(km(BASELINE, &AA_SEEDS, aa_runs));
    }

    Summary {
        format: polebench_core::rundir::SUMMARY.format.into(),
        trainer: String::new(),
        family,
        budget: 0,
        definitions: definitions(),
        search,
        seeds,
        ablations,
        variants,
        aa,
        kaplan_meier,
        false_positive_rate: None,
        testing,
        seed_count,
        nominal_check,
        missing: missing.list,
    }
}

/// The second endpoint for the baseline, the ablations and the variants on the study's seeds
/// (comparison numbers as in their tables: ablations from 0, variants from 200).
fn nominal_endpoint(runs: &Runs, family: Family, base: &[&RunRecord]) -> Option<endpoint::Endpoint> {
    let numbered = |specs: Vec<super::plan::ConfigSpec>, k0: u32| {
        specs.into_iter().enumerate().map(move |(i, c)| {
            let g = group(runs, &c.name, &STUDY_SEEDS);
            (c.name, g, k0 + i as u32)
        })
    };
    let configs: Vec<_> =
        numbered(ablation_configs(family), 0).chain(numbered(variant_configs(family), 200)).collect();
    endpoint::table(base, &configs)
}

/// The seed-count table: the baseline on seeds 0–31 (0–15 without the A/A runs) against each
/// ablation on seeds 0–15.
fn seed_count(runs: &Runs, family: Family, aa_runs: &[&RunRecord]) -> Option<SeedCountTable> {
    let seeds = if aa_runs.is_empty() { STUDY_SEEDS } else { STUDY_SEEDS.start..AA_SEEDS.end };
    let base = group(runs, BASELINE, &seeds);
    let ablations: Vec<(String, Vec<&RunRecord>)> = ablation_configs(family)
        .into_iter()
        .map(|c| {
            let g = group(runs, &c.name, &STUDY_SEEDS);
            (c.name, g)
        })
        .filter(|(_, g)| !g.is_empty())
        .collect();
    effects::seed_count_table(&base, seeds_label(&seeds), &ablations)
}

fn ablation_row(
    cx: &Ctx,
    config: &str,
    label: &str,
    g: &[&RunRecord],
    base: &[&RunRecord],
    k: Option<u32>,
) -> AblationRow {
    let v = values(g);
    let bv = values(base);
    let ratio = stats::median(&v) / stats::median(&bv);
    let (sg, sb) = (effects::sample(g), effects::sample(base));
    let effects = k.map(|k| effects::effects(&sg, &sb, cx.tau, k));
    let claim = effects.as_ref().zip(k).and_then(|(e, k)| row_claim(cx.family, config, g, base, e, k));
    let (permutation, ratio_ci, log_rank) = match k {
        Some(k) => (
            Some(stats::median_diff_test(&v, &bv, STATS_SEED, 100 + k, stats::permutation::MC_RESAMPLES)),
            Some(stats::median_ratio_ci(
                &v,
                &bv,
                0.95,
                stats::bootstrap::BOOTSTRAP_REPLICATES,
                STATS_SEED,
                200 + k,
            )),
            Some(stats::log_rank(&observations(g), &observations(base))),
        ),
        None => (None, None, None),
    };
    AblationRow {
        config: config.into(),
        label: label.into(),
        runs: g.len(),
        solved: stats::solved_count(&censored(g)),
        median: stats::median(&v),
        median_display: median_display(g),
        iqm: stats::iqm(&v),
        ratio,
        ratio_display: sg.median().ratio(&sb.median()).display(stats::Style::Fixed(2), "×"),
        median_kind: Some(sg.median().kind),
        iqm_kind: Some(sg.iqm().kind),
        ratio_kind: Some(sg.median().ratio(&sb.median()).kind),
        ratio_ci_kind: effects.as_ref().map(|e| CiKinds {
            ratio: e.ratio.point.kind,
            low: e.ratio.low.kind,
            high: e.ratio.high.kind,
        }),
        permutation,
        ratio_ci,
        log_rank,
        extra_medians: extra_medians(g),
        censor_true: Some(cx.figures(config, g, false)),
        effects,
        claim,
    }
}

/// The write-up's claim on a comparison row: judged by the row's ratio interval, or for a claim
/// on final performance by the greedy-return medians' difference (stream
/// [`effects::GREEDY_DIFF_STREAM`] + k).
fn row_claim(
    family: Family,
    config: &str,
    g: &[&RunRecord],
    base: &[&RunRecord],
    e: &effects::Effects,
    k: u32,
) -> Option<claims::Claim> {
    let study = claims::has_claim(family, config, claims::Measure::GreedyReturnDiff)
        .then(|| effects::greedy_diff(g, base, k));
    let steps = solved_steps(g).zip(solved_steps(base));
    claims::judge(family, config, claims::Evidence { ratio: &e.ratio, study, steps })
}

fn definitions() -> Vec<String> {
    [
        "steps-to-threshold: environment steps until the mean of the last 100 episode returns first reaches 475",
        "censoring: a run that never reaches threshold is censored at the environment steps it actually ran (PPO: 146 updates × 1024 = 149504, not the nominal budget); every figure such a run reaches is printed as the bound it is: \"> x\" (strictly above x), \"≥ x\", \"< x\" (a ratio whose baseline median is a bound), or \"undetermined\"",
        "median, IQR (steps median, IQR columns): numpy's default linear-interpolation quantiles of the runs with censored runs at their bound; marked \"> x\" when a censored run has weight in the interpolation (so a median is a bound from exactly half the runs censored on). The JSON keys median, iqr, iqm, ratio and ratio_ci keep the published figures, with censored runs at budget + 1, and a *_kind key beside each says exact or the bound's side (greater, at_least, less, at_most, undetermined); a bound is printed rounded toward the side it bounds (a lower bound down, an upper bound up)",
        "IQM: mean of the values left after dropping floor(n/4) from each end (scipy.stats.trim_mean(x, 0.25)); its 95% interval is rliable's stratified percentile bootstrap (10000 resamples of the group's runs); marked as above",
        "KM median: the first step at which the Kaplan-Meier fraction unsolved S(t) is <= 1/2; its 95% interval is where the exponential-Greenwood (log-log) bands reach 1/2 (lifelines' median_survival_times of the confidence interval); \"> x\" when a curve never reaches 1/2 by its last run. It and the type-7 median disagree exactly when half the runs are censored",
        "RMST: restricted mean time to threshold, the area under S(t) from 0 to tau, i.e. the mean of min(steps-to-threshold, tau), with tau the most steps any run of the family took; it uses a censored run for exactly what was observed and needs no bound. Interval: 95% percentile bootstrap, 10000 replicates. RMST ratio: ablation over baseline at the same tau, both groups resampled independently",
        "vs baseline: median ratio with censored runs at their bound (\"> r\" when the ablation's median is a bound); 95% CI of ratio: percentile bootstrap of that ratio, 10000 replicates, each group resampled with replacement; an end is marked when censored replicates reach it, and printed with as many decimals as it takes to show on which side of 1 it lies",
        "P(slower): probability of improvement (rliable): P(a run of the ablation takes longer than a baseline run), the Mann-Whitney U/(n·m) with ties 1/2 and a censored run slower than any run solved by its bound (Gehan); 95% stratified-bootstrap interval",
        "permutation p (median test, the primary test): two-sided, |difference of medians| with censored runs at budget + 1; exhaustive (p = extreme/splits) when C(n1+n2, n1) <= 1e6, else 100000 seeded Monte-Carlo relabellings with p = (extreme + 1)/(N + 1), so it can never fall below 1/(N + 1) (printed \"≤ p\" when no relabelling was as extreme)",
        "log-rank p (permutation, secondary test): the log-rank statistic referred to the same relabellings (100000 Monte Carlo, floor 1/(N + 1) ≈ 1.0e-5) instead of chi-square(1), whose asymptotic p (still in the JSON, log_rank.p) can fall below anything 32 runs can produce (the exact floor is 2/C(32,16) ≈ 3.3e-9). Two ablations whose runs all solve after every baseline run (or never) get the same statistic",
        "Holm p: Holm's step-down adjustment (statsmodels multipletests method='holm') over one declared family: both tests of every comparison with the baseline in this summary (ablations and variants); a comparison is significant where its Holm-adjusted p < 0.05; a raw p at its Monte-Carlo floor is an upper bound, and so is every Holm p it can reach (printed \"≤ p\")",
        "write-up verdict: not reproduced only where the 95% CI excludes the write-up's figure; reproduced where the CI is known to contain that figure (no end that censoring only bounds on the wrong side of it, and the figure itself not a bound) and excludes no effect (1 for a ratio, 0 for a difference); an effect, figure unchecked, where it excludes no effect but containment cannot be shown; inconclusive where it contains both. A claim of no effect (the write-up's p >= 0.05) is reproduced only by an equivalence test: TOST on the log ratio of the groups' steps, Welch's two one-sided t tests, margin ±10% (a ratio in [1/1.1, 1.1]), at 0.05, which needs every run of both groups solved; not reproduced where the CI excludes 1",
        "seed count: for n = 4, 6, 8, 12, 16, 10000 draws of n runs without replacement from the baseline's runs (seeds 0-31 when the A/A runs exist) and from each ablation's 16; the share of draws whose ablation ranking by median equals the full-sample ranking, and per ablation the share whose effect (ablation median against baseline median) has the opposite sign to the full sample's (binomial standard error at most 0.005). Tie rule: the ranking is kept only where every pair of ablations is in the full samples' strict order (a tie breaks it); \"ties allowed\" counts a draw as kept unless some pair is reversed. A full-sample sign is undetermined where the ablation's 95% CI of the ratio contains 1",
        "second endpoint (nominal check): after every update, 20 episodes of the current stochastic policy from 20 fixed CartPole-v1 starts (robust training's nominal check, drawn from its own streams, so the trained weights are those of the run without it); its first passage is the global step of the first update whose mean return is >= 475, censored where the run stopped (at its budget; only a configuration with stop_at_threshold = true stops a run when the window passes, and then a check slower than the window is censored there). check median: censor-true median as above; check ratio: its median over the baseline's, percentile bootstrap (10000, stream 6000 + k); median lag: median over runs where both passed of window steps - check steps; check cost: environment steps the checks took, outside the training budget. Run files written before the check have none and are left out of that table",
        "greedy return, delta vs baseline: median over runs of the final greedy evaluation's mean return, and its difference from the baseline's median (the write-up's claim for no_bootstrap is about 100 points of final return; its verdict takes the 95% percentile bootstrap of the difference of medians, 10000 replicates, stream 7000 + k)",
        "no_bootstrap (discrete ablation): the truncation bootstrap switched off, so a step cut by the 500-step limit earns its reward only, as if the pole had fallen there; every other setting is the baseline's",
        "Kaplan-Meier: fraction of runs solved by step s = 1 - S(s), unsolved runs censored at the steps they ran",
        "A/A test: the baseline on seeds 16-31 against seeds 0-15, a true null; a valid test at 0.05 rejects 5% of such comparisons, so one significant A/A result is expected one time in twenty and is no proof of a fault",
        "false-positive rate: both groups drawn with replacement from the pooled baseline runs, permutation test with 2000 resamples each, fraction with p < 0.05. The groups are exchangeable by construction, which makes the permutation test exact: this checks the implementation, not the test's robustness to groups of unequal shape",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// Write `summary.json` and `summary.md` into the family directory `dir` (atomically).
pub fn write(dir: &Path, s: &Summary) -> Result<()> {
    let json = dir.join(polebench_core::rundir::SUMMARY.file);
    let text = polebench_core::io::json_text(&json, s)?;
    let md = polebench_doc::markdown::render(&s.doc());
    polebench_core::io::write_pair((&json, text.as_bytes()), (&json.with_extension("md"), md.as_bytes()))
}

/// Whether the summary's runs came from the synthetic stand-in.
pub fn is_synthetic(s: &Summary) -> bool {
    s.trainer == SYNTHETIC_NAME
}
