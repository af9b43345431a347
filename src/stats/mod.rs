//! Statistics for seed studies, written by hand (no statistics crates): censoring of runs that
//! never reach threshold, order statistics (median, IQR, interquartile mean), a permutation test
//! on the difference of medians, a bootstrap interval for a ratio of medians, Kaplan–Meier
//! curves with a log-rank test, the special functions those need, and a simulation of the
//! permutation test's false-positive rate.
//!
//! Every resampling procedure takes an explicit seed and draws from
//! `rng::stream(seed, Stream::Stats(k))`, so a summary is a pure function of its run files.

pub mod bootstrap;
pub mod censor;
pub mod fpr;
pub mod km;
pub mod logrank;
pub mod permutation;
pub mod quantile;
pub mod special;

pub use bootstrap::{median_ci, median_ratio_ci, MedianCi, RatioCi};
pub use censor::{censored_values, format_median, solved_count, Censored};
pub use fpr::{false_positive_rate, FalsePositiveRate};
pub use km::{kaplan_meier, KmPoint, Observation};
pub use logrank::{log_rank, LogRank};
pub use permutation::{median_diff_test, PermutationMethod, PermutationTest};
pub use quantile::{iqm, iqr, median, quantile};
