//! The censoring-aware figures of issue 14, computed beside the summary's published ones (which
//! keep their keys and values): a run that never reached threshold is censored at the steps it
//! actually ran (146 updates × 1024 = 149 504 for PPO, not the nominal budget), and every figure
//! a censored value reaches is a [`Bounded`] that says so.
//!
//! * per group ([`GroupFigures`]): median, IQR and IQM (with rliable's stratified-bootstrap
//!   interval) as bounds, the Kaplan–Meier median with its interval, and the restricted mean
//!   time to threshold (RMST) up to τ, the steps every run was given;
//! * per comparison with the baseline ([`Effects`]): the median ratio with censor-true bounds,
//!   the permutation log-rank test with its floor, the RMST ratio, the probability of
//!   improvement, and Holm-adjusted p-values across the declared family ([`Testing`]);
//! * the seed-count table ([`SeedCountTable`]): how often fewer seeds tell the same story.
//!
//! Streams: each figure draws from its own block of `Stream::Stats` ids (documented at each
//! constant), disjoint from the published figures' (100 + k, 200 + k, 900, u32::MAX), so adding
//! these moved no published number.

use super::Runs;
use crate::trainer::RunRecord;
use polebench_stats::{
    self as stats, BoundedCi, CensoredSample, Interval, KmMedian, PermutationLogRank,
    ProbabilityOfImprovement, SeedCount,
};
use polebench_stats::{bootstrap::BOOTSTRAP_REPLICATES, permutation::MC_RESAMPLES, BoundKind, Bounded};
use serde::{Deserialize, Serialize};

/// Interval level of every interval here.
pub const LEVEL: f64 = 0.95;
/// Permutation log-rank of comparison k: stream 1000 + k.
const LOG_RANK_STREAM: u32 = 1_000;
/// RMST ratio of comparison k: 1500 + k.
const RMST_RATIO_STREAM: u32 = 1_500;
/// Probability of improvement of comparison k: 2000 + k.
const IMPROVEMENT_STREAM: u32 = 2_000;
/// IQM interval of group g: 3000 + g; RMST interval: 3500 + g (g = 2 · config index + A/A).
const IQM_STREAM: u32 = 3_000;
const RMST_STREAM: u32 = 3_500;
/// Seed-count sizes: 5000 + i.
const SEED_COUNT_STREAM: u32 = 5_000;
/// Greedy-return median difference of comparison k: 7000 + k.
pub const GREEDY_DIFF_STREAM: u32 = 7_000;
/// Median ratio of search candidate i against the baseline on the search's seeds: 7500 + i.
pub const SEARCH_RATIO_STREAM: u32 = 7_500;

/// One group's figures with censored runs at the steps they ran.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupFigures {
    /// The steps an unsolved run of this group had run when it stopped (None: all solved).
    pub censored_at: Option<f64>,
    pub median: Bounded,
    pub iqr: [Bounded; 2],
    /// Interquartile mean with its stratified-bootstrap interval.
    pub iqm: BoundedCi,
    /// Kaplan–Meier median with the interval its exponential-Greenwood bands give.
    pub km_median: KmMedian,
    /// Restricted mean time to threshold up to `tau`, percentile-bootstrap interval.
    pub rmst: Interval,
    pub tau: f64,
}

/// Holm-adjusted p-values of one comparison's two tests, within [`Testing`]'s family.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HolmP {
    pub median_test: f64,
    pub log_rank: f64,
    /// "at_most" where the adjusted p is only an upper bound (a raw p at its Monte-Carlo floor
    /// reaches it), "exact" otherwise (format 3 on; older files read as exact).
    #[serde(default)]
    pub median_test_kind: BoundKind,
    #[serde(default)]
    pub log_rank_kind: BoundKind,
}

impl HolmP {
    pub fn median_test_bounded(&self) -> Bounded {
        Bounded { value: self.median_test, kind: self.median_test_kind }
    }
    pub fn log_rank_bounded(&self) -> Bounded {
        Bounded { value: self.log_rank, kind: self.log_rank_kind }
    }
}

/// One comparison with the baseline, censoring-aware.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Effects {
    /// median(config)/median(baseline), censored runs at the steps they ran; ends marked.
    pub ratio: BoundedCi,
    /// The log-rank statistic referred to its permutation distribution (floor included).
    pub log_rank: PermutationLogRank,
    /// RMST(config)/RMST(baseline) up to the common τ.
    pub rmst_ratio: Interval,
    /// P(a run of this configuration is slower than a baseline run).
    pub improvement: ProbabilityOfImprovement,
    /// Filled once the whole family is known.
    pub holm: Option<HolmP>,
}

/// The declared tests and the family their Holm adjustment covers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Testing {
    pub primary: String,
    pub secondary: String,
    /// The configurations compared with the baseline, in table order.
    pub family: Vec<String>,
    /// Tests in the family (two per comparison).
    pub tests: usize,
    pub alpha: f64,
}

/// The primary test, as the summary declares it.
pub const PRIMARY: &str = "two-sided permutation test of the difference of medians";
pub const SECONDARY: &str = "log-rank test, permutation p-value";

/// [`stats::seed_count`] on the study's runs, with what it was drawn from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedCountTable {
    pub baseline_seeds: String,
    pub baseline_runs: usize,
    /// The ablations in the order of `result`'s per-ablation columns.
    pub ablations: Vec<String>,
    pub result: SeedCount,
    /// Per ablation, whether its full-sample sign is determined: its 95 % interval of the
    /// censor-true median ratio (against the baseline's seeds 0–15) excludes 1 (format 3 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sign_determined: Option<Vec<bool>>,
}

/// Runs as observed: first passage, or censored at the environment steps the run took.
pub fn sample(g: &[&RunRecord]) -> CensoredSample {
    CensoredSample::from_runs(g.iter().map(|r| (r.steps_to_threshold, r.env_steps)))
}

/// τ for every RMST of a family: the most steps any run took (a censored run ran to the end of
/// training; a solved one at most that long), so every group is integrated over the same span.
pub fn tau(runs: &Runs) -> f64 {
    runs.values().map(|r| r.env_steps).max().unwrap_or(0) as f64
}

/// The interval of median(greedy return of `g`) − median(greedy return of `base`), comparison k.
pub fn greedy_diff(g: &[&RunRecord], base: &[&RunRecord], k: u32) -> BoundedCi {
    let evals = |x: &[&RunRecord]| x.iter().map(|r| r.greedy_eval_mean).collect::<Vec<f64>>();
    let iv = stats::median_diff_ci(
        &evals(g),
        &evals(base),
        LEVEL,
        BOOTSTRAP_REPLICATES,
        super::STATS_SEED,
        GREEDY_DIFF_STREAM + k,
    );
    BoundedCi::from(&iv)
}

/// The censor-true median ratio of search candidate `i` against the baseline, with its interval.
pub fn search_ratio(a: &CensoredSample, base: &CensoredSample, i: u32) -> BoundedCi {
    stats::median_ratio_ci_bounded(
        a,
        base,
        LEVEL,
        BOOTSTRAP_REPLICATES,
        super::STATS_SEED,
        SEARCH_RATIO_STREAM + i,
    )
}

/// The figures of one group; `g` numbers its streams.
pub fn group_figures(s: &CensoredSample, tau: f64, g: u32) -> GroupFigures {
    GroupFigures {
        censored_at: s.censoring_bound(),
        median: s.median(),
        iqr: s.iqr(),
        iqm: stats::iqm_ci(s, LEVEL, BOOTSTRAP_REPLICATES, super::STATS_SEED, IQM_STREAM + g),
        km_median: stats::km_median(s.observations(), LEVEL),
        rmst: stats::rmst_ci(
            s.observations(),
            tau,
            LEVEL,
            BOOTSTRAP_REPLICATES,
            super::STATS_SEED,
            RMST_STREAM + g,
        ),
        tau,
    }
}

/// The stream number of a (config, seed range) group: 2 · its index in the plan, + 1 on the
/// A/A seeds.
pub fn group_stream(family: crate::Family, config: &str, aa: bool) -> u32 {
    let i = crate::plan::all_configs(family).iter().position(|c| c.name == config).unwrap_or(0);
    2 * i as u32 + aa as u32
}

/// `a` against the baseline `b`, comparison number `k` (the same k as the published tests).
pub fn effects(a: &CensoredSample, b: &CensoredSample, tau: f64, k: u32) -> Effects {
    let seed = super::STATS_SEED;
    let (oa, ob) = (a.observations(), b.observations());
    Effects {
        // the published ratio interval's stream, so the two share their draws
        ratio: stats::median_ratio_ci_bounded(a, b, LEVEL, BOOTSTRAP_REPLICATES, seed, 200 + k),
        log_rank: stats::permutation_log_rank(oa, ob, seed, LOG_RANK_STREAM + k, MC_RESAMPLES),
        rmst_ratio: stats::rmst_ratio_ci(
            oa,
            ob,
            tau,
            LEVEL,
            BOOTSTRAP_REPLICATES,
            seed,
            RMST_RATIO_STREAM + k,
        ),
        improvement: stats::probability_of_improvement(
            oa,
            ob,
            LEVEL,
            BOOTSTRAP_REPLICATES,
            seed,
            IMPROVEMENT_STREAM + k,
        ),
        holm: None,
    }
}

/// Holm-adjust both tests of every row that has them, as one family; the declaration.
pub fn adjust(rows: &mut [&mut super::AblationRow], alpha: f64) -> Option<Testing> {
    let mut raw = Vec::new();
    let mut family = Vec::new();
    for r in rows.iter() {
        if let (Some(perm), Some(e)) = (&r.permutation, &r.effects) {
            raw.extend([perm.p_bounded(), e.log_rank.p_bounded()]);
            family.push(r.config.clone());
        }
    }
    if family.is_empty() {
        return None;
    }
    let adjusted = stats::holm_bounded(&raw);
    let mut pairs = adjusted.chunks(2);
    for r in rows.iter_mut() {
        if let (Some(_), Some(e)) = (&r.permutation, &mut r.effects) {
            let p = pairs.next().expect("one pair per member");
            e.holm = Some(HolmP {
                median_test: p[0].value,
                log_rank: p[1].value,
                median_test_kind: p[0].kind,
                log_rank_kind: p[1].kind,
            });
        }
    }
    Some(Testing { primary: PRIMARY.into(), secondary: SECONDARY.into(), tests: raw.len(), family, alpha })
}

/// The seed-count table: the baseline's runs on every seed it has in `base` against each
/// ablation's, at the sizes that every group can supply.
pub fn seed_count_table(
    base: &[&RunRecord],
    base_seeds: String,
    ablations: &[(String, Vec<&RunRecord>)],
) -> Option<SeedCountTable> {
    let smallest = ablations.iter().map(|(_, g)| g.len()).chain([base.len()]).min()?;
    let sizes: Vec<usize> = stats::SEED_COUNTS.into_iter().filter(|&n| n <= smallest).collect();
    if ablations.is_empty() || sizes.is_empty() {
        return None;
    }
    let samples: Vec<CensoredSample> = ablations.iter().map(|(_, g)| sample(g)).collect();
    let result = stats::seed_count(
        &sample(base),
        &samples,
        &sizes,
        stats::SEED_COUNT_DRAWS,
        super::STATS_SEED,
        SEED_COUNT_STREAM,
    )
    .ok()?;
    Some(SeedCountTable {
        baseline_seeds: base_seeds,
        baseline_runs: base.len(),
        ablations: ablations.iter().map(|(n, _)| n.clone()).collect(),
        result,
        sign_determined: None,
    })
}
