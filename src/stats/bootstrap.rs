//! A bootstrap confidence interval for the ratio median(a) / median(b). Each of B replicates
//! resamples both groups independently with replacement (sizes kept), from
//! `rng::stream(seed, Stream::Stats(k))`; the interval is the percentile method: the
//! (1−level)/2 and (1+level)/2 quantiles (numpy-linear, see [`super::quantile`]) of the B
//! replicate ratios. Censored values enter as budget + 1 like everywhere else, so when most
//! runs of a group are censored the interval bounds a lower bound, which the caller must say.

use crate::rng::{stream, Stream};
use rand::Rng;

/// Replicates used by the study.
pub const BOOTSTRAP_REPLICATES: usize = 10_000;

/// A percentile-bootstrap interval for a ratio of medians.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RatioCi {
    #[serde(with = "crate::io::float")]
    pub ratio: f64,
    #[serde(with = "crate::io::float")]
    pub low: f64,
    #[serde(with = "crate::io::float")]
    pub high: f64,
    #[serde(with = "crate::io::float")]
    pub level: f64,
    pub replicates: usize,
}

/// The `level` (e.g. 0.95) percentile-bootstrap interval of median(a)/median(b).
pub fn median_ratio_ci(a: &[f64], b: &[f64], level: f64, replicates: usize, seed: u64, k: u32) -> RatioCi {
    let mut rng = stream(seed, Stream::Stats(k));
    let mut ratios = Vec::with_capacity(replicates);
    let mut sa = vec![0.0; a.len()];
    let mut sb = vec![0.0; b.len()];
    for _ in 0..replicates {
        for x in sa.iter_mut() {
            *x = a[rng.random_range(0..a.len())];
        }
        for x in sb.iter_mut() {
            *x = b[rng.random_range(0..b.len())];
        }
        ratios.push(super::median(&sa) / super::median(&sb));
    }
    ratios.sort_by(f64::total_cmp);
    let tail = (1.0 - level) / 2.0;
    RatioCi {
        ratio: super::median(a) / super::median(b),
        low: super::quantile::quantile_sorted(&ratios, tail),
        high: super::quantile::quantile_sorted(&ratios, 1.0 - tail),
        level,
        replicates,
    }
}

/// A percentile-bootstrap interval for one group's median.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MedianCi {
    #[serde(with = "crate::io::float")]
    pub median: f64,
    #[serde(with = "crate::io::float")]
    pub low: f64,
    #[serde(with = "crate::io::float")]
    pub high: f64,
    #[serde(with = "crate::io::float")]
    pub level: f64,
    pub replicates: usize,
}

/// The `level` percentile-bootstrap interval of median(a): `replicates` resamples of `a` with
/// replacement from `rng::stream(seed, Stream::Stats(k))`.
pub fn median_ci(a: &[f64], level: f64, replicates: usize, seed: u64, k: u32) -> MedianCi {
    let mut rng = stream(seed, Stream::Stats(k));
    let mut meds = Vec::with_capacity(replicates);
    let mut sa = vec![0.0; a.len()];
    for _ in 0..replicates {
        for x in sa.iter_mut() {
            *x = a[rng.random_range(0..a.len())];
        }
        meds.push(super::median(&sa));
    }
    meds.sort_by(f64::total_cmp);
    let tail = (1.0 - level) / 2.0;
    MedianCi {
        median: super::median(a),
        low: super::quantile::quantile_sorted(&meds, tail),
        high: super::quantile::quantile_sorted(&meds, 1.0 - tail),
        level,
        replicates,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_brackets_the_ratio_and_is_seeded() {
        let a: Vec<f64> = (0..16).map(|i| 66_000.0 + 700.0 * ((i * 7) % 16) as f64).collect();
        let b: Vec<f64> = (0..16).map(|i| 60_000.0 + 600.0 * ((i * 5) % 16) as f64).collect();
        let ci = median_ratio_ci(&a, &b, 0.95, 2_000, 1, 3);
        assert!(ci.low < ci.ratio && ci.ratio < ci.high, "{ci:?}");
        assert_eq!(ci, median_ratio_ci(&a, &b, 0.95, 2_000, 1, 3));
        assert_ne!(ci.low, median_ratio_ci(&a, &b, 0.95, 2_000, 2, 3).low);
        // a constant sample has a degenerate interval at exactly the ratio
        let c = vec![2.0; 8];
        let d = vec![4.0; 8];
        let z = median_ratio_ci(&c, &d, 0.95, 100, 0, 0);
        assert_eq!((z.low, z.ratio, z.high), (0.5, 0.5, 0.5));
    }

    #[test]
    fn median_interval_brackets_is_seeded_and_shift_equivariant() {
        let a: Vec<f64> = (0..16).map(|i| ((i * 7) % 16) as f64).collect();
        let ci = median_ci(&a, 0.95, 2_000, 4, 1);
        assert!(ci.low < ci.median && ci.median < ci.high, "{ci:?}");
        assert_eq!(ci, median_ci(&a, 0.95, 2_000, 4, 1));
        // integers shifted by 1000 are exact in f64: the interval moves by exactly 1000
        let b: Vec<f64> = a.iter().map(|x| x + 1000.0).collect();
        let cb = median_ci(&b, 0.95, 2_000, 4, 1);
        assert_eq!((cb.low - 1000.0, cb.high - 1000.0), (ci.low, ci.high));
        let c = median_ci(&[3.0; 5], 0.95, 100, 0, 0);
        assert_eq!((c.low, c.median, c.high), (3.0, 3.0, 3.0));
    }

    #[test]
    fn coverage_is_near_nominal_on_a_known_distribution() {
        // Two exponential samples with true median ratio 1.5: the 95% interval should cover
        // 1.5 in roughly 95% of repeated experiments (percentile bootstrap is a bit liberal at
        // n = 16; accept 85–99%).
        let mut rng = stream(11, Stream::Stats(99));
        let reps = 200;
        let mut covered = 0;
        for r in 0..reps {
            let a: Vec<f64> = (0..16).map(|_| -1.5 * (1.0 - rng.random::<f64>()).ln()).collect();
            let b: Vec<f64> = (0..16).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
            let ci = median_ratio_ci(&a, &b, 0.95, 400, 5, r);
            if ci.low <= 1.5 && 1.5 <= ci.high {
                covered += 1;
            }
        }
        let rate = covered as f64 / reps as f64;
        assert!((0.85..=0.99).contains(&rate), "coverage {rate}");
    }
}
