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

pub mod layout;

use super::plan::{
    ablation_configs, baseline, search_configs, variant_configs, Family, AA_SEEDS, BASELINE, SEARCH_SEEDS,
    STUDY_SEEDS,
};
use super::trainer::{RunRecord, SYNTHETIC_NAME};
use crate::stats::{
    self, Censored, FalsePositiveRate, KmPoint, LogRank, Observation, PermutationTest, RatioCi,
};
use crate::{Error, Result};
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
    #[serde(with = "crate::io::float")]
    pub lr: f64,
    pub epochs: u32,
    pub minibatches: u32,
    pub adopted: bool,
    pub runs: usize,
    pub solved: usize,
    #[serde(with = "crate::io::float")]
    pub median: f64,
    pub median_display: String,
    #[serde(with = "crate::io::float")]
    pub iqr: [f64; 2],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedStudy {
    pub config: String,
    pub runs: usize,
    pub solved: usize,
    #[serde(with = "crate::io::float")]
    pub median: f64,
    pub median_display: String,
    #[serde(with = "crate::io::float")]
    pub iqr: [f64; 2],
    #[serde(with = "crate::io::float")]
    pub iqm: f64,
    #[serde(with = "crate::io::float")]
    pub greedy_eval_median: f64,
    #[serde(with = "crate::io::float")]
    pub greedy_eval_worst: f64,
    /// Median over runs of each numeric `extra` field (final σ, saturation, …).
    #[serde(default)]
    #[serde(with = "crate::io::float")]
    pub extra_medians: BTreeMap<String, f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AblationRow {
    pub config: String,
    pub label: String,
    pub runs: usize,
    pub solved: usize,
    #[serde(with = "crate::io::float")]
    pub median: f64,
    pub median_display: String,
    #[serde(with = "crate::io::float")]
    pub iqm: f64,
    /// median / baseline median (censored values at budget + 1).
    #[serde(with = "crate::io::float")]
    pub ratio: f64,
    /// "2.34×", or ">2.42×" when either median is censored (the ratio is then a bound).
    pub ratio_display: String,
    pub permutation: Option<PermutationTest>,
    pub ratio_ci: Option<RatioCi>,
    pub log_rank: Option<LogRank>,
    /// Median over runs of each numeric `extra` field (final σ, saturation, …).
    #[serde(with = "crate::io::float")]
    pub extra_medians: BTreeMap<String, f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AaTest {
    pub seeds: String,
    pub against: String,
    pub runs: usize,
    pub solved: usize,
    #[serde(with = "crate::io::float")]
    pub median: f64,
    #[serde(with = "crate::io::float")]
    pub ratio: f64,
    pub permutation: PermutationTest,
    pub log_rank: LogRank,
    pub significant: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KmCurve {
    pub config: String,
    pub seeds: String,
    pub points: Vec<KmPoint>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// `polebench-summary-1`; empty in files written before tags.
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
    /// Planned runs of the sections shown that have no file (a partial study).
    pub missing: Vec<String>,
}

impl crate::rundir::Tagged for Summary {
    const SPEC: crate::rundir::Spec = crate::rundir::SUMMARY;
    fn format_mut(&mut self) -> &mut String {
        &mut self.format
    }
}

/// Read every valid run file of `family` under `dir`, in (config, seed) order.
pub fn load_runs(dir: &Path, family: Family) -> Result<Runs> {
    let specs: BTreeMap<String, _> =
        super::plan::all_configs(family).into_iter().map(|c| (c.name.clone(), c)).collect();
    let mut out = BTreeMap::new();
    for (key, (path, bytes)) in super::shard::run_files(dir, family)? {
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

fn observations(g: &[&RunRecord]) -> Vec<Observation> {
    g.iter().map(|r| Observation::from_run(r.steps_to_threshold, r.budget)).collect()
}

fn majority_censored(g: &[&RunRecord]) -> bool {
    2 * (g.len() - stats::solved_count(&censored(g))) > g.len()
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

fn search_rows(runs: &Runs, family: Family, missing: &mut Missing) -> Vec<SearchRow> {
    let mut search = Vec::new();
    for c in search_configs(family) {
        let g = group(runs, &c.name, &SEARCH_SEEDS);
        if g.is_empty() {
            continue;
        }
        let v = values(&g);
        search.push(SearchRow {
            config: c.name.clone(),
            label: c.label.clone(),
            lr: c.lr,
            epochs: c.epochs,
            minibatches: c.minibatches,
            adopted: c.name == BASELINE,
            runs: g.len(),
            solved: stats::solved_count(&censored(&g)),
            median: stats::median(&v),
            median_display: stats::format_median(&censored(&g)),
            iqr: stats::iqr(&v),
        });
    }
    if !search.is_empty() {
        for c in search_configs(family) {
            missing.note(&c.name, &SEARCH_SEEDS);
        }
    }
    search
}

fn seed_study(base: &[&RunRecord]) -> Option<SeedStudy> {
    if base.is_empty() {
        return None;
    }
    let base_v = values(base);
    let evals: Vec<f64> = base.iter().map(|r| r.greedy_eval_mean).collect();
    Some(SeedStudy {
        config: BASELINE.into(),
        runs: base.len(),
        solved: stats::solved_count(&censored(base)),
        median: stats::median(&base_v),
        median_display: stats::format_median(&censored(base)),
        iqr: stats::iqr(&base_v),
        iqm: stats::iqm(&base_v),
        greedy_eval_median: stats::median(&evals),
        greedy_eval_worst: evals.iter().copied().fold(f64::INFINITY, f64::min),
        extra_medians: extra_medians(base),
    })
}

fn km(config: &str, seeds: &Range<u64>, g: &[&RunRecord]) -> KmCurve {
    KmCurve {
        config: config.into(),
        seeds: seeds_label(seeds),
        points: stats::kaplan_meier(&observations(g)),
    }
}

/// Each of `specs` against the baseline on the study's seeds (the baseline itself first when
/// any has runs); test streams `k0 + i`.
fn comparison_rows(
    runs: &Runs,
    family: Family,
    specs: &[super::plan::ConfigSpec],
    k0: u32,
    missing: &mut Missing,
    kaplan_meier: &mut Vec<KmCurve>,
) -> Vec<AblationRow> {
    let base = group(runs, BASELINE, &STUDY_SEEDS);
    let mut rows = Vec::new();
    if !base.is_empty() && specs.iter().any(|c| !group(runs, &c.name, &STUDY_SEEDS).is_empty()) {
        rows.push(ablation_row(&baseline(family).name, "baseline", &base, &base, None));
    }
    for (i, c) in specs.iter().enumerate() {
        let g = group(runs, &c.name, &STUDY_SEEDS);
        if g.is_empty() {
            continue;
        }
        missing.note(&c.name, &STUDY_SEEDS);
        rows.push(ablation_row(&c.name, &c.label, &g, &base, Some(k0 + i as u32)));
        kaplan_meier.push(km(&c.name, &STUDY_SEEDS, &g));
    }
    rows
}

fn aa_test(aa_runs: &[&RunRecord], base: &[&RunRecord]) -> Option<AaTest> {
    if aa_runs.is_empty() || base.is_empty() {
        return None;
    }
    let (v, base_v) = (values(aa_runs), values(base));
    let permutation = stats::median_diff_test(&v, &base_v, STATS_SEED, 900, stats::permutation::MC_RESAMPLES);
    let significant = permutation.p < ALPHA;
    Some(AaTest {
        seeds: seeds_label(&AA_SEEDS),
        against: seeds_label(&STUDY_SEEDS),
        runs: aa_runs.len(),
        solved: stats::solved_count(&censored(aa_runs)),
        median: stats::median(&v),
        ratio: stats::median(&v) / stats::median(&base_v),
        log_rank: stats::log_rank(&observations(aa_runs), &observations(base)),
        permutation,
        significant,
    })
}

/// Compute the summary of whatever runs of `family` exist under `dir`.
pub fn summarise(dir: &Path, family: Family) -> Result<Summary> {
    let runs = load_runs(dir, family)?;
    let (trainer, budget) = trainer_and_budget(dir, &runs)?;
    let mut missing = Missing { runs: &runs, list: Vec::new() };
    let search = search_rows(&runs, family, &mut missing);

    let base = group(&runs, BASELINE, &STUDY_SEEDS);
    let mut kaplan_meier = Vec::new();
    let seeds = seed_study(&base);
    if seeds.is_some() {
        missing.note(BASELINE, &STUDY_SEEDS);
        kaplan_meier.push(km(BASELINE, &STUDY_SEEDS, &base));
    }
    let ablations =
        comparison_rows(&runs, family, &ablation_configs(family), 0, &mut missing, &mut kaplan_meier);
    // Variants take k = 200 + i (permutation stream 300 + i, bootstrap 400 + i), disjoint from the
    // ablations', so adding them moves no ablation's figures.
    let variants =
        comparison_rows(&runs, family, &variant_configs(family), 200, &mut missing, &mut kaplan_meier);

    let aa_runs = group(&runs, BASELINE, &AA_SEEDS);
    let aa = aa_test(&aa_runs, &base);
    if aa.is_some() {
        missing.note(BASELINE, &AA_SEEDS);
        kaplan_meier.push(km(BASELINE, &AA_SEEDS, &aa_runs));
    }

    // The null is simulated on the baseline's own values (both seed ranges when present), which
    // is data with the study's skew and censoring and no real difference.
    let false_positive_rate = (base.len() >= 2).then(|| {
        let mut pooled = values(&base);
        pooled.extend(values(&aa_runs));
        stats::false_positive_rate(&pooled, base.len(), ALPHA, FPR_EXPERIMENTS, FPR_RESAMPLES, STATS_SEED)
    });

    Ok(Summary {
        format: crate::rundir::SUMMARY.format.into(),
        trainer,
        family,
        budget,
        definitions: definitions(),
        search,
        seeds,
        ablations,
        variants,
        aa,
        kaplan_meier,
        false_positive_rate,
        missing: missing.list,
    })
}

fn ablation_row(
    config: &str,
    label: &str,
    g: &[&RunRecord],
    base: &[&RunRecord],
    k: Option<u32>,
) -> AblationRow {
    let v = values(g);
    let bv = values(base);
    let ratio = stats::median(&v) / stats::median(&bv);
    let bound = majority_censored(g) || majority_censored(base);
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
        median_display: stats::format_median(&censored(g)),
        iqm: stats::iqm(&v),
        ratio,
        ratio_display: format!("{}{ratio:.2}×", if bound { ">" } else { "" }),
        permutation,
        ratio_ci,
        log_rank,
        extra_medians: extra_medians(g),
    }
}

fn definitions() -> Vec<String> {
    [
        "steps-to-threshold: environment steps until the mean of the last 100 episode returns first reaches 475; a run that never does enters every statistic as budget + 1 (censored)",
        "median and IQR: numpy's default linear-interpolation quantiles; a median is shown as >budget when more than half the runs are censored",
        "IQM: mean of the values left after dropping floor(n/4) from each end",
        "permutation p: two-sided, |difference of medians|; exhaustive (p = extreme/splits) when C(n1+n2, n1) <= 1e6, else 100000 seeded Monte-Carlo relabellings with p = (extreme + 1)/(N + 1)",
        "ratio CI: 95% percentile bootstrap of median ratio, 10000 replicates, each group resampled with replacement; when more than half of either group is censored (ratio shown as >r) the ratio and its interval are lower bounds",
        "log-rank p is identical for two ablations whose runs all solve after every baseline run (or never): the statistic then depends only on the baseline events",
        "Kaplan-Meier: fraction of runs solved by step s = 1 - S(s), unsolved runs censored at the budget; log-rank p from chi-square(1) = erfc(sqrt(chi2/2))",
        "false-positive rate: both groups drawn with replacement from the pooled baseline runs, permutation test with 2000 resamples each, fraction with p < 0.05",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// Write `summary.json` and `summary.md` into the family directory `dir` (atomically).
pub fn write(dir: &Path, s: &Summary) -> Result<()> {
    let json = dir.join(crate::rundir::SUMMARY.file);
    crate::io::write_json(&json, s)?;
    crate::io::write_atomic(&json.with_extension("md"), crate::doc::markdown::render(&s.doc()).as_bytes())
}

/// Whether the summary's runs came from the synthetic stand-in.
pub fn is_synthetic(s: &Summary) -> bool {
    s.trainer == SYNTHETIC_NAME
}
