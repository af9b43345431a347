//! Probability of improvement (rliable; Agarwal et al. 2021): P(X > Y) for a run X of one
//! configuration and a run Y of another, the Mann–Whitney U statistic over n·m (ties count ½).
//! For steps to threshold "X > Y" means X is slower, so with X an ablation and Y the baseline
//! it is the probability that the ablation is slower than the baseline.
//!
//! Censoring is handled pair by pair (Gehan's scoring of the Wilcoxon test): a run censored at
//! c is known to be slower than any run that solved by c, and faster than none. Two runs
//! censored at the same bound tie (½). A pair whose order censoring hides (one run censored
//! before the other solved, or two censored at different bounds) also counts ½ and is counted
//! in `indeterminate_pairs`, so a reader sees when that convention mattered; with a common
//! censoring bound and every solved run inside it, there are none.
//!
//! The interval is rliable's stratified percentile bootstrap: each replicate resamples both
//! groups' runs with replacement, independently, and recomputes the probability.

use super::bootstrap::{bootstrap2, Interval};
use super::km::Observation;

/// The result of [`probability_of_improvement`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProbabilityOfImprovement {
    /// P(X > Y) with its interval.
    pub interval: Interval,
    /// Pairs whose order censoring hides (each counted ½).
    pub indeterminate_pairs: usize,
}

/// The score of one pair: 1 if x is known slower, 0 if known faster, ½ for a tie; `None` when
/// censoring hides the order.
fn score(x: &Observation, y: &Observation) -> Option<f64> {
    match (x.event, y.event) {
        (true, true) => Some(if x.time > y.time {
            1.0
        } else if x.time < y.time {
            0.0
        } else {
            0.5
        }),
        (false, true) => (y.time <= x.time).then_some(1.0),
        (true, false) => (x.time <= y.time).then_some(0.0),
        (false, false) => (x.time == y.time).then_some(0.5),
    }
}

/// (P(X > Y), indeterminate pairs) over all pairs of `x` and `y`.
fn estimate(x: &[Observation], y: &[Observation]) -> (f64, usize) {
    let (mut sum, mut hidden) = (0.0, 0);
    for a in x {
        for b in y {
            sum += score(a, b).unwrap_or_else(|| {
                hidden += 1;
                0.5
            });
        }
    }
    (sum / (x.len() * y.len()) as f64, hidden)
}

/// P(X > Y) for X from `x`, Y from `y`, with the `level` stratified-bootstrap interval
/// (`replicates` resamples from `rng::stream(seed, Stream::Stats(k))`).
pub fn probability_of_improvement(
    x: &[Observation],
    y: &[Observation],
    level: f64,
    replicates: usize,
    seed: u64,
    k: u32,
) -> ProbabilityOfImprovement {
    let (p, indeterminate_pairs) = estimate(x, y);
    let reps = bootstrap2(x, y, replicates, seed, k, |sx, sy| estimate(sx, sy).0);
    ProbabilityOfImprovement { interval: Interval::percentile(p, reps, level), indeterminate_pairs }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(time: f64, event: bool) -> Observation {
        Observation { time, event }
    }

    #[test]
    fn pairs_by_hand() {
        // x = {3, 5, >10}, y = {4, >10}: pairs (3,4)=0 (3,>10)=0 (5,4)=1 (5,>10)=0
        // (>10,4)=1 (>10,>10)=½  → 2.5/6
        let x = [o(3.0, true), o(5.0, true), o(10.0, false)];
        let y = [o(4.0, true), o(10.0, false)];
        let r = probability_of_improvement(&x, &y, 0.95, 200, 0, 0);
        assert!((r.interval.estimate - 2.5 / 6.0).abs() < 1e-15);
        assert_eq!(r.indeterminate_pairs, 0);
        // censored at 2 against a run solved at 4: hidden, counted ½ and reported
        let (p, hidden) = estimate(&[o(2.0, false)], &[o(4.0, true), o(1.0, true)]);
        assert_eq!((p, hidden), (0.75, 1));
        // symmetry: P(X > Y) + P(Y > X) = 1
        let (pxy, _) = estimate(&x, &y);
        let (pyx, _) = estimate(&y, &x);
        assert!((pxy + pyx - 1.0).abs() < 1e-15);
    }
}
