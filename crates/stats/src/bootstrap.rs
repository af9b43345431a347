//! A bootstrap confidence interval for the ratio median(a) / median(b). Each of B replicates
//! resamples both groups independently with replacement (sizes kept), from
//! `rng::stream(seed, Stream::Stats(k))`; the interval is the percentile method: the
//! (1−level)/2 and (1+level)/2 quantiles (numpy-linear, see [`super::quantile`]) of the B
//! replicate ratios. Censored values enter as budget + 1 like everywhere else, so when most
//! runs of a group are censored the interval bounds a lower bound, which the caller must say.

use super::bounded::{quantile_bounded, Bounded};
use super::censor::CensoredSample;
use polebench_core::rng::{stream, Stream};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Replicates used by the study.
pub const BOOTSTRAP_REPLICATES: usize = 10_000;

/// A percentile-bootstrap interval for a ratio of medians.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RatioCi {
    #[serde(with = "polebench_core::io::float")]
    pub ratio: f64,
    #[serde(with = "polebench_core::io::float")]
    pub low: f64,
    #[serde(with = "polebench_core::io::float")]
    pub high: f64,
    #[serde(with = "polebench_core::io::float")]
    pub level: f64,
    pub replicates: usize,
}

/// The `level` (e.g. 0.95) percentile-bootstrap interval of median(a)/median(b).
pub fn median_ratio_ci(a: &[f64], b: &[f64], level: f64, replicates: usize, seed: u64, k: u32) -> RatioCi {
    let ratios = bootstrap2(a, b, replicates, seed, k, |sa, sb| super::median(sa) / super::median(sb));
    let iv = Interval::percentile(super::median(a) / super::median(b), ratios, level);
    RatioCi { ratio: iv.estimate, low: iv.low, high: iv.high, level, replicates }
}

/// A percentile-bootstrap interval for one group's median.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MedianCi {
    #[serde(with = "polebench_core::io::float")]
    pub median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub low: f64,
    #[serde(with = "polebench_core::io::float")]
    pub high: f64,
    #[serde(with = "polebench_core::io::float")]
    pub level: f64,
    pub replicates: usize,
}

/// The `level` percentile-bootstrap interval of median(a): `replicates` resamples of `a` with
/// replacement from `rng::stream(seed, Stream::Stats(k))`.
pub fn median_ci(a: &[f64], level: f64, replicates: usize, seed: u64, k: u32) -> MedianCi {
    let meds = bootstrap1(a, replicates, seed, k, super::median);
    let iv = Interval::percentile(super::median(a), meds, level);
    MedianCi { median: iv.estimate, low: iv.low, high: iv.high, level, replicates }
}

/// Fill `dst` with draws from `src` with replacement, one `random_range` per element in order.
fn resample<T: Copy>(src: &[T], dst: &mut [T], rng: &mut ChaCha8Rng) {
    for x in dst.iter_mut() {
        *x = src[rng.random_range(0..src.len())];
    }
}

/// `stat` on `replicates` resamples of `a` (with replacement, its size kept) drawn from
/// `rng::stream(seed, Stream::Stats(k))`: the bootstrap replicates of a one-group figure.
pub fn bootstrap1<T: Copy, R>(
    a: &[T],
    replicates: usize,
    seed: u64,
    k: u32,
    mut stat: impl FnMut(&[T]) -> R,
) -> Vec<R> {
    let mut rng = stream(seed, Stream::Stats(k));
    let mut sa = a.to_vec();
    (0..replicates)
        .map(|_| {
            resample(a, &mut sa, &mut rng);
            stat(&sa)
        })
        .collect()
}

/// `stat` on `replicates` pairs of resamples, `a` then `b` in each replicate, every group
/// resampled within itself (rliable's stratified bootstrap, the groups being the strata).
pub fn bootstrap2<T: Copy, R>(
    a: &[T],
    b: &[T],
    replicates: usize,
    seed: u64,
    k: u32,
    mut stat: impl FnMut(&[T], &[T]) -> R,
) -> Vec<R> {
    let mut rng = stream(seed, Stream::Stats(k));
    let (mut sa, mut sb) = (a.to_vec(), b.to_vec());
    (0..replicates)
        .map(|_| {
            resample(a, &mut sa, &mut rng);
            resample(b, &mut sb, &mut rng);
            stat(&sa, &sb)
        })
        .collect()
}

/// A point estimate with a percentile-bootstrap interval.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    pub estimate: f64,
    pub low: f64,
    pub high: f64,
    pub level: f64,
    pub replicates: usize,
}

impl Interval {
    /// The (1−level)/2 and (1+level)/2 numpy-linear quantiles of the replicate figures.
    pub fn percentile(estimate: f64, mut replicate: Vec<f64>, level: f64) -> Self {
        replicate.sort_by(f64::total_cmp);
        let tail = (1.0 - level) / 2.0;
        Interval {
            estimate,
            low: super::quantile::quantile_sorted(&replicate, tail),
            high: super::quantile::quantile_sorted(&replicate, 1.0 - tail),
            level,
            replicates: replicate.len(),
        }
    }

    /// Whether `x` lies in [low, high].
    pub fn contains(&self, x: f64) -> bool {
        self.low <= x && x <= self.high
    }
}

/// The `level` percentile-bootstrap interval of median(a) − median(b) (exact values; each group
/// resampled within itself, `replicates` times, from `rng::stream(seed, Stream::Stats(k))`).
pub fn median_diff_ci(a: &[f64], b: &[f64], level: f64, replicates: usize, seed: u64, k: u32) -> Interval {
    let reps = bootstrap2(a, b, replicates, seed, k, |sa, sb| {
        super::quantile::median(sa) - super::quantile::median(sb)
    });
    Interval::percentile(super::quantile::median(a) - super::quantile::median(b), reps, level)
}

impl From<&Interval> for BoundedCi {
    /// An interval of exact figures as a [`BoundedCi`] with every end exact.
    fn from(iv: &Interval) -> Self {
        BoundedCi {
            point: Bounded::exact(iv.estimate),
            low: Bounded::exact(iv.low),
            high: Bounded::exact(iv.high),
            level: iv.level,
            replicates: iv.replicates,
        }
    }
}

/// A percentile-bootstrap interval of a figure that censoring may only bound: the point
/// estimate and both ends are [`Bounded`] (an end is marked when censored replicates reach the
/// order statistic that defines it, see [`super::bounded`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BoundedCi {
    pub point: Bounded,
    pub low: Bounded,
    pub high: Bounded,
    pub level: f64,
    pub replicates: usize,
}

impl BoundedCi {
    /// The percentile interval of `replicate` figures around `point`: their (1−level)/2 and
    /// (1+level)/2 quantiles, numpy-linear.
    pub fn percentile(point: Bounded, replicate: &[Bounded], level: f64) -> Self {
        let tail = (1.0 - level) / 2.0;
        BoundedCi {
            point,
            low: quantile_bounded(replicate, tail),
            high: quantile_bounded(replicate, 1.0 - tail),
            level,
            replicates: replicate.len(),
        }
    }
}

/// The `level` percentile-bootstrap interval of median(a)/median(b) with censored runs at the
/// steps they ran. The draws are those of [`median_ratio_ci`] for the same seed and stream, so
/// with nothing censored the numbers are identical; where censored runs reach a median the
/// ratio is a bound (a censored numerator: "> …"; a censored denominator: "< …").
pub fn median_ratio_ci_bounded(
    a: &CensoredSample,
    b: &CensoredSample,
    level: f64,
    replicates: usize,
    seed: u64,
    k: u32,
) -> BoundedCi {
    let reps = bootstrap2(&a.bounded(), &b.bounded(), replicates, seed, k, |sa, sb| {
        quantile_bounded(sa, 0.5).ratio(&quantile_bounded(sb, 0.5))
    });
    BoundedCi::percentile(a.median().ratio(&b.median()), &reps, level)
}

/// rliable's interval for the interquartile mean (Agarwal et al. 2021, "Deep RL at the edge of
/// the statistical precipice"): the stratified percentile bootstrap, which resamples runs with
/// replacement within each task; a group here is one task, so each replicate resamples the
/// group's n runs and takes their IQM (25 % trimmed mean, as `scipy.stats.trim_mean(x, 0.25)`).
/// Censored runs are bounds at the steps run, so the IQM and the ends are marked when reached.
pub fn iqm_ci(a: &CensoredSample, level: f64, replicates: usize, seed: u64, k: u32) -> BoundedCi {
    let reps = bootstrap1(&a.bounded(), replicates, seed, k, super::bounded::iqm_bounded);
    BoundedCi::percentile(a.iqm(), &reps, level)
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

    fn sample(values: &[f64], censored_from: usize) -> CensoredSample {
        CensoredSample::from_runs(
            values.iter().enumerate().map(|(i, &v)| ((i < censored_from).then_some(v as u64), 149_504)),
        )
    }

    #[test]
    fn bounded_ratio_interval_is_the_plain_one_without_censoring() {
        let a: Vec<f64> = (0..16).map(|i| 66_000.0 + 700.0 * ((i * 7) % 16) as f64).collect();
        let b: Vec<f64> = (0..16).map(|i| 60_000.0 + 600.0 * ((i * 5) % 16) as f64).collect();
        let plain = median_ratio_ci(&a, &b, 0.95, 2_000, 1, 3);
        let bounded = median_ratio_ci_bounded(&sample(&a, 16), &sample(&b, 16), 0.95, 2_000, 1, 3);
        assert_eq!(bounded.point, Bounded::exact(plain.ratio));
        assert_eq!((bounded.low, bounded.high), (Bounded::exact(plain.low), Bounded::exact(plain.high)));
    }

    #[test]
    fn censored_runs_mark_the_interval_ends_they_reach() {
        // 5 of 16 censored: the median is exact, but resamples with ≥ 8 censored runs make the
        // upper end a bound at the steps run; the lower end stays exact
        let a: Vec<f64> = (0..16).map(|i| 66_000.0 + 700.0 * i as f64).collect();
        let b: Vec<f64> = (0..16).map(|i| 60_000.0 + 600.0 * i as f64).collect();
        let ci = median_ratio_ci_bounded(&sample(&a, 11), &sample(&b, 16), 0.95, 4_000, 2, 0);
        assert!(ci.point.is_exact() && ci.low.is_exact(), "{ci:?}");
        assert_eq!(ci.high.kind, super::super::BoundKind::Greater, "{ci:?}");
        // where the baseline is censored instead, the ratio's end is an upper bound
        let flip = median_ratio_ci_bounded(&sample(&b, 16), &sample(&a, 11), 0.95, 4_000, 2, 0);
        assert_eq!(flip.low.kind, super::super::BoundKind::Less, "{flip:?}");
        let iqm = iqm_ci(&sample(&a, 11), 0.95, 2_000, 3, 0);
        assert_eq!(iqm.point.kind, super::super::BoundKind::Greater, "{iqm:?}");
    }

    /// With 5 runs there are only 5⁵ = 3125 equally likely resamples, so the bootstrap
    /// distribution of the IQM is known exactly; the Monte-Carlo percentile ends must be its
    /// 2.5 % and 97.5 % quantiles (the test data keep the CDF well away from those levels at
    /// every jump, so 20 000 replicates cannot land on the neighbouring value).
    #[test]
    fn iqm_interval_is_the_exact_bootstrap_distribution_quantile() {
        let x = [1.0, 2.0, 4.0, 7.0, 11.0];
        let mut dist = Vec::new();
        for code in 0..3125usize {
            let r: Vec<f64> = (0..5).map(|d| x[code / 5usize.pow(d) % 5]).collect();
            dist.push(crate::iqm(&r));
        }
        dist.sort_by(f64::total_cmp);
        let cdf = |v: f64| dist.iter().filter(|&&d| d <= v).count() as f64 / 3125.0;
        let inverse = |p: f64| dist.iter().copied().find(|&d| cdf(d) >= p).unwrap();
        for p in [0.025, 0.975] {
            let gap = dist.iter().map(|&d| (cdf(d) - p).abs()).fold(1.0, f64::min);
            assert!(gap > 0.004, "test data: a jump of the CDF lies {gap} from {p}");
        }
        let s = CensoredSample::from_runs(x.iter().map(|&v| (Some(v as u64), 100)));
        let ci = iqm_ci(&s, 0.95, 20_000, 5, 0);
        assert_eq!(ci.point, Bounded::exact(crate::iqm(&x)));
        assert_eq!((ci.low, ci.high), (Bounded::exact(inverse(0.025)), Bounded::exact(inverse(0.975))));
    }
}
