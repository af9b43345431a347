//! Statistics for seed studies, written by hand (no statistics crates): censoring of runs that
//! never reach threshold, order statistics (median, IQR, interquartile mean), a permutation test
//! on the difference of medians, a bootstrap interval for a ratio of medians, Kaplan–Meier
//! curves with a log-rank test, the special functions those need, and a simulation of the
//! permutation test's false-positive rate.
//!
//! Beside those (whose figures the published summaries pin), the estimators of issue 14:
//! * [`CensoredSample`] and [`Bounded`]: censoring at the steps actually run, and order
//!   statistics (median, IQR, IQM, ratios, bootstrap ends) marked "> …" or "≥ …" when a censored
//!   value reaches them ([`bounded`], [`censor`]);
//! * [`permutation_log_rank`]: the log-rank statistic with a permutation p-value and its floor;
//! * [`holm`]: Holm-adjusted p-values for a declared family of tests;
//! * [`rmst()`], [`rmst_ci`], [`rmst_ratio_ci`]: restricted mean time to threshold from
//!   Kaplan–Meier, with percentile-bootstrap intervals;
//! * [`kaplan_meier_bands`], [`km_median`]: exponential-Greenwood 95 % bands and the KM median
//!   with its interval, as lifelines defines them;
//! * [`probability_of_improvement`], [`iqm_ci`]: rliable's estimators with stratified-bootstrap
//!   intervals;
//! * [`seed_count`]: how often n seeds would have told the full sample's story;
//! * [`tost_log_ratio`]: an equivalence test (TOST) for a claim of no effect.
//!
//! Every resampling procedure takes an explicit seed and draws from
//! `rng::stream(seed, Stream::Stats(k))`, so a summary is a pure function of its run files.

pub mod bootstrap;
pub mod bounded;
pub mod censor;
pub mod equivalence;
pub mod fpr;
pub mod improvement;
pub mod km;
pub mod km_bands;
pub mod logrank;
pub mod multiplicity;
pub mod permutation;
pub mod quantile;
pub mod rmst;
pub mod seeds;
pub mod special;

pub use bootstrap::{
    iqm_ci, median_ci, median_diff_ci, median_ratio_ci, median_ratio_ci_bounded, BoundedCi, Interval,
    MedianCi, RatioCi,
};
pub use bounded::{decimals_keeping_side, round_toward, BoundKind, Bounded, Rounding, Style};
pub use censor::{censored_values, format_median, solved_count, Censored, CensoredSample};
pub use equivalence::{tost_log_ratio, Tost};
pub use fpr::{false_positive_rate, FalsePositiveRate};
pub use improvement::{probability_of_improvement, ProbabilityOfImprovement};
pub use km::{kaplan_meier, risk_table, KmPoint, Observation, RiskRow};
pub use km_bands::{kaplan_meier_bands, km_median, KmBandPoint, KmMedian};
pub use logrank::{log_rank, permutation_log_rank, LogRank, PermutationLogRank};
pub use multiplicity::{holm, holm_bounded};
pub use permutation::{median_diff_test, PermutationMethod, PermutationTest};
pub use quantile::{iqm, iqr, median, quantile};
pub use rmst::{rmst, rmst_ci, rmst_ratio_ci};
pub use seeds::{seed_count, SeedCount, SeedCountRow, SEED_COUNTS, SEED_COUNT_DRAWS};
