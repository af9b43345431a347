//! How often the permutation test calls a difference significant when there is none. Both
//! groups of each simulated experiment are drawn with replacement from one pooled sample of
//! real run values, so the null hypothesis holds by construction while the data keep the shape
//! (skew, ties, censoring at budget + 1) of the study's own runs. The estimate is the fraction of
//! R experiments with p < α, reported with its binomial standard error. Each experiment's test
//! uses fewer Monte-Carlo resamples than the study (stated in the result) because R of them are
//! run; at α = 0.05 a resample count in the low thousands resolves p well enough.

use polebench_core::rng::{stream, Stream};
use rand::Rng;
use rayon::prelude::*;

/// The estimate and how it was made.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FalsePositiveRate {
    #[serde(with = "polebench_core::io::float")]
    pub alpha: f64,
    pub experiments: usize,
    pub resamples_per_test: usize,
    pub group_size: usize,
    pub pooled_size: usize,
    #[serde(with = "polebench_core::io::float")]
    pub rate: f64,
    #[serde(with = "polebench_core::io::float")]
    pub std_error: f64,
}

/// Simulate `experiments` null experiments of two groups of `group_size` from `pooled`.
pub fn false_positive_rate(
    pooled: &[f64],
    group_size: usize,
    alpha: f64,
    experiments: usize,
    resamples_per_test: usize,
    seed: u64,
) -> FalsePositiveRate {
    // The groups are drawn from one stream in experiment order, so they are drawn first, in
    // that order; the tests then run in parallel (each has its own stream, and only the count
    // of rejections is kept, so how they are spread over threads changes nothing).
    let mut draw = stream(seed, Stream::Stats(u32::MAX));
    let mut group =
        || -> Vec<f64> { (0..group_size).map(|_| pooled[draw.random_range(0..pooled.len())]).collect() };
    let groups: Vec<(Vec<f64>, Vec<f64>)> = (0..experiments).map(|_| (group(), group())).collect();
    let rejections = groups
        .par_iter()
        .enumerate()
        // each experiment's permutations come from their own stream so the estimate does not
        // depend on how many draws earlier experiments used
        .filter(|(e, (a, b))| super::median_diff_test(a, b, seed, *e as u32, resamples_per_test).p < alpha)
        .count();
    let rate = rejections as f64 / experiments as f64;
    FalsePositiveRate {
        alpha,
        experiments,
        resamples_per_test,
        group_size,
        pooled_size: pooled.len(),
        rate,
        std_error: (rate * (1.0 - rate) / experiments as f64).sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_is_at_most_nominal_on_continuous_and_censored_data() {
        // a skewed sample, a quarter of it censored at one tied value
        let mut rng = stream(4, Stream::Stats(7));
        let pooled: Vec<f64> =
            (0..32)
                .map(|i| {
                    if i % 4 == 0 {
                        150_001.0
                    } else {
                        60_000.0 + 20_000.0 * -(1.0 - rng.random::<f64>()).ln()
                    }
                })
                .collect();
        let r = false_positive_rate(&pooled, 8, 0.05, 300, 300, 1);
        // a valid test keeps the rate at or below α (up to simulation error: 3 standard errors)
        assert!(r.rate <= 0.05 + 3.0 * (0.05f64 * 0.95 / 300.0).sqrt(), "{r:?}");
    }
}
