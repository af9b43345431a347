//! A two-sided permutation test on the difference of medians. Under the null hypothesis ("the
//! switch changed nothing") the group labels are exchangeable, so the observed
//! |median(a) − median(b)| is compared with its distribution over relabellings of the pooled
//! sample.
//!
//! * **Exhaustive** when C(n₁+n₂, n₁) ≤ 10⁶: every split is enumerated once (the observed one
//!   included) and p = #{splits with |Δ| ≥ |Δ_obs|} / C(n₁+n₂, n₁), which is exact.
//! * **Monte Carlo** otherwise: N random relabellings (Fisher–Yates shuffles from
//!   `rng::stream(seed, Stream::Stats(k))`) and p = (#{|Δ| ≥ |Δ_obs|} + 1) / (N + 1), which
//!   counts the observed labelling as one of the draws and so can never be 0.
//!
//! "≥" is taken with a relative tolerance of 1e-9 so that splits whose medians tie the observed
//! difference are not lost to rounding in the averaging of two middle values.

use polebench_core::rng::{stream, Stream};
use rand::Rng;

/// Splits above this are sampled instead of enumerated.
pub const EXHAUSTIVE_LIMIT: u128 = 1_000_000;
/// Monte-Carlo resamples used when the splits cannot be enumerated.
pub const MC_RESAMPLES: usize = 100_000;

/// How a p-value was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PermutationMethod {
    Exhaustive,
    MonteCarlo,
}

/// The outcome of [`median_diff_test`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PermutationTest {
    /// median(a) − median(b).
    #[serde(with = "polebench_core::io::float")]
    pub observed_diff: f64,
    #[serde(with = "polebench_core::io::float")]
    pub p: f64,
    pub method: PermutationMethod,
    /// Splits enumerated, or resamples drawn.
    pub draws: u64,
    /// Of those, how many were at least as extreme as the observed difference.
    pub extreme: u64,
}

impl PermutationTest {
    /// The p as what it says of the truth: "≤ p" where no Monte-Carlo relabelling was as extreme
    /// (p is then the method's floor 1/(N + 1)), exact otherwise.
    pub fn p_bounded(&self) -> crate::Bounded {
        floor_bound(self.p, self.method, self.extreme)
    }
}

/// A permutation p: an upper bound when a Monte-Carlo run saw nothing as extreme.
pub(crate) fn floor_bound(p: f64, method: PermutationMethod, extreme: u64) -> crate::Bounded {
    if method == PermutationMethod::MonteCarlo && extreme == 0 {
        crate::Bounded { value: p, kind: crate::BoundKind::AtMost }
    } else {
        crate::Bounded::exact(p)
    }
}

/// C(n, k) as u128 (saturating far beyond anything used here).
pub fn binomial(n: u64, k: u64) -> u128 {
    let k = k.min(n - k);
    let mut c: u128 = 1;
    for i in 0..k {
        c = c.saturating_mul(u128::from(n - i)) / u128::from(i + 1);
    }
    c
}

/// The pooled sample in ascending order, from which each relabelling's two medians are read
/// without sorting: walking the pool upwards and sending each value to its group leaves both
/// groups sorted, so each median is `quantile_sorted` of the very array a sort would give (the
/// order is `total_cmp`'s, a total order, so equal keys are equal bits) and so the same bits.
/// One pass over n values replaces two sorts per relabelling.
pub(crate) struct Ascending {
    values: Vec<f64>,
    /// `index[r]`: the pooled index of the r-th smallest value.
    index: Vec<usize>,
    /// Scratch for the two groups' sorted values.
    a: Vec<f64>,
    b: Vec<f64>,
}

impl Ascending {
    pub(crate) fn new(pooled: &[f64]) -> Self {
        let mut index: Vec<usize> = (0..pooled.len()).collect();
        index.sort_by(|&i, &j| pooled[i].total_cmp(&pooled[j]));
        let values = index.iter().map(|&i| pooled[i]).collect();
        let n = pooled.len();
        Ascending { values, index, a: vec![0.0; n], b: vec![0.0; n] }
    }

    /// (median of group a, median of group b), pooled index i being in a when `in_a[i]`.
    pub(crate) fn medians(&mut self, in_a: &[bool]) -> (f64, f64) {
        let (mut na, mut nb) = (0, 0);
        // Both slots are written and one count advances: no branch on the label.
        for (&v, &i) in self.values.iter().zip(&self.index) {
            let m = usize::from(in_a[i]);
            self.a[na] = v;
            self.b[nb] = v;
            na += m;
            nb += 1 - m;
        }
        let q = super::quantile::quantile_sorted;
        (q(&self.a[..na], 0.5), q(&self.b[..nb], 0.5))
    }
}

/// |d| ≥ |obs| up to a relative 1e-9 (see the module text).
pub(crate) fn at_least(d: f64, obs: f64) -> bool {
    d.abs() >= obs.abs() * (1.0 - 1e-9)
}

/// Two-sided test of median(a) = median(b). `seed` and `k` pick the resampling stream (used
/// only in the Monte-Carlo case); `mc_resamples` is normally [`MC_RESAMPLES`].
pub fn median_diff_test(a: &[f64], b: &[f64], seed: u64, k: u32, mc_resamples: usize) -> PermutationTest {
    let (n1, n2) = (a.len(), b.len());
    let pooled: Vec<f64> = a.iter().chain(b).copied().collect();
    let obs = super::median(a) - super::median(b);
    if binomial((n1 + n2) as u64, n1 as u64) <= EXHAUSTIVE_LIMIT {
        let (extreme, draws) = exhaustive(&pooled, n1, obs);
        return PermutationTest {
            observed_diff: obs,
            p: extreme as f64 / draws as f64,
            method: PermutationMethod::Exhaustive,
            draws,
            extreme,
        };
    }
    let extreme = monte_carlo(&pooled, n1, obs, seed, k, mc_resamples);
    PermutationTest {
        observed_diff: obs,
        p: (extreme + 1) as f64 / (mc_resamples + 1) as f64,
        method: PermutationMethod::MonteCarlo,
        draws: mc_resamples as u64,
        extreme,
    }
}

/// Count, over `resamples` random relabellings, how many are at least as extreme as `obs`.
fn monte_carlo(pooled: &[f64], n1: usize, obs: f64, seed: u64, k: u32, resamples: usize) -> u64 {
    let mut asc = Ascending::new(pooled);
    let mut in_a = vec![false; pooled.len()];
    let mut extreme = 0u64;
    for_each_random_split(pooled.len(), n1, seed, k, resamples, |perm| {
        in_a.iter_mut().for_each(|f| *f = false);
        perm[..n1].iter().for_each(|&i| in_a[i] = true);
        let (ma, mb) = asc.medians(&in_a);
        if at_least(ma - mb, obs) {
            extreme += 1;
        }
    });
    extreme
}

/// Enumerate every split of the pooled indices, returning (extreme, total).
fn exhaustive(pooled: &[f64], n1: usize, obs: f64) -> (u64, u64) {
    let mut asc = Ascending::new(pooled);
    let (mut extreme, mut total) = (0u64, 0u64);
    for_each_split(pooled.len(), n1, |_, in_a| {
        let (ma, mb) = asc.medians(in_a);
        total += 1;
        if at_least(ma - mb, obs) {
            extreme += 1;
        }
    });
    (extreme, total)
}

/// Call `visit(perm)` for `resamples` uniformly random relabellings of n items: `perm[..n1]`
/// is group a. Partial Fisher–Yates shuffles from `rng::stream(seed, Stream::Stats(k))`, the
/// permutation carried over from one draw to the next (each draw is uniform regardless).
pub(crate) fn for_each_random_split(
    n: usize,
    n1: usize,
    seed: u64,
    k: u32,
    resamples: usize,
    mut visit: impl FnMut(&[usize]),
) {
    let mut rng = stream(seed, Stream::Stats(k));
    let mut perm: Vec<usize> = (0..n).collect();
    for _ in 0..resamples {
        // Only the first n1 positions need to be a uniform random subset.
        for i in 0..n1 {
            let j = rng.random_range(i..perm.len());
            perm.swap(i, j);
        }
        visit(&perm);
    }
}

/// Call `visit(chosen, in_a)` for every n1-subset of 0..n, in lexicographic order (an index
/// array advanced like an odometer); `in_a[i]` says whether i is chosen.
pub(crate) fn for_each_split(n: usize, n1: usize, mut visit: impl FnMut(&[usize], &[bool])) {
    let mut chosen: Vec<usize> = (0..n1).collect();
    let mut in_a = vec![false; n];
    loop {
        in_a.iter_mut().for_each(|f| *f = false);
        chosen.iter().for_each(|&i| in_a[i] = true);
        visit(&chosen, &in_a);
        // advance: find the rightmost index that can still move right
        let mut i = n1;
        loop {
            if i == 0 {
                return;
            }
            i -= 1;
            if chosen[i] < n - n1 + i {
                break;
            }
        }
        chosen[i] += 1;
        for j in i + 1..n1 {
            chosen[j] = chosen[j - 1] + 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent enumeration: every bitmask of n bits with n1 ones is a split.
    fn brute_force(a: &[f64], b: &[f64]) -> f64 {
        let pooled: Vec<f64> = a.iter().chain(b).copied().collect();
        let n = pooled.len();
        let obs = (crate::median(a) - crate::median(b)).abs();
        let (mut hit, mut all) = (0, 0);
        for mask in 0u32..(1 << n) {
            if mask.count_ones() as usize != a.len() {
                continue;
            }
            let ga: Vec<f64> = (0..n).filter(|i| mask >> i & 1 == 1).map(|i| pooled[i]).collect();
            let gb: Vec<f64> = (0..n).filter(|i| mask >> i & 1 == 0).map(|i| pooled[i]).collect();
            all += 1;
            let d = (crate::median(&ga) - crate::median(&gb)).abs();
            if d >= obs - 1e-9 * obs {
                hit += 1;
            }
        }
        hit as f64 / all as f64
    }

    #[test]
    fn exhaustive_matches_bitmask_enumeration() {
        let cases: [(&[f64], &[f64]); 4] = [
            (&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]),
            (&[10.0, 12.0, 9.0, 30.0], &[8.0, 7.5, 11.0]),
            (&[5.0, 5.0, 6.0, 101.0, 101.0], &[5.0, 7.0, 101.0, 3.0, 2.0, 9.0]),
            (&[1.0, 1.0], &[1.0, 1.0, 1.0]),
        ];
        for (a, b) in cases {
            let t = median_diff_test(a, b, 0, 0, 0);
            assert_eq!(t.method, PermutationMethod::Exhaustive);
            assert_eq!(t.draws as u128, binomial((a.len() + b.len()) as u64, a.len() as u64));
            let want = brute_force(a, b);
            assert!((t.p - want).abs() < 1e-15, "{a:?} {b:?}: {} vs {want}", t.p);
        }
        // 1,2,3 | 4,5,6 by hand: |Δ| = 3 is reached by {1,2,3}, {1,2,4} (median 2 vs 5) and
        // their complements {4,5,6}, {3,5,6}; every other split has |Δ| ≤ 2. So p = 4/20.
        let t = median_diff_test(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0], 0, 0, 0);
        assert_eq!((t.extreme, t.draws), (4, 20));
    }

    /// The medians read off the ascending pool are the bits that sorting each group gives: on
    /// data with ties (censored runs share budget + 1), for every relabelling drawn with equal and
    /// unequal groups, and for every split of a small pool with signed zeros and odd sizes.
    #[test]
    fn ascending_pool_medians_equal_sorted_group_medians_bit_for_bit() {
        let sorted_median = |mut v: Vec<f64>| {
            v.sort_unstable_by(f64::total_cmp);
            crate::quantile::quantile_sorted(&v, 0.5)
        };
        let bits = |m: (f64, f64)| (m.0.to_bits(), m.1.to_bits());
        let pooled: Vec<f64> = (0..32)
            .map(|i| match i % 5 {
                0 => 150_001.0,
                1 => 60_000.0 + (i % 3) as f64,
                _ => 58_000.0 + 137.5 * ((i * 13) % 17) as f64,
            })
            .collect();
        let mut asc = Ascending::new(&pooled);
        let mut in_a = vec![false; pooled.len()];
        for n1 in [16, 13] {
            for_each_random_split(pooled.len(), n1, 3, 9, 2_000, |perm| {
                in_a.iter_mut().for_each(|f| *f = false);
                perm[..n1].iter().for_each(|&i| in_a[i] = true);
                let group = |idx: &[usize]| idx.iter().map(|&i| pooled[i]).collect::<Vec<f64>>();
                let want = (sorted_median(group(&perm[..n1])), sorted_median(group(&perm[n1..])));
                assert_eq!(bits(asc.medians(&in_a)), bits(want), "{perm:?}");
            });
        }
        let small = [0.0, -0.0, 3.0, 3.0, 1.5, -2.0, 7.0];
        let mut asc = Ascending::new(&small);
        for_each_split(small.len(), 3, |_, in_a| {
            let group =
                |side: bool| (0..small.len()).filter(|&i| in_a[i] == side).map(|i| small[i]).collect();
            let want = (sorted_median(group(true)), sorted_median(group(false)));
            assert_eq!(bits(asc.medians(in_a)), bits(want), "{in_a:?}");
        });
    }

    #[test]
    fn monte_carlo_close_to_exhaustive() {
        // 10 vs 10: C(20,10) = 184 756 splits, so the public function enumerates; the Monte-Carlo
        // branch is run on the same data and must agree within its binomial standard error.
        let a: Vec<f64> = (0..10).map(|i| 100.0 + (i * 37 % 11) as f64 * 3.0).collect();
        let b: Vec<f64> = (0..10).map(|i| 104.0 + (i * 53 % 13) as f64 * 3.0).collect();
        let exact = median_diff_test(&a, &b, 0, 0, 0);
        assert_eq!(exact.method, PermutationMethod::Exhaustive);
        assert!(exact.p > 0.01 && exact.p < 0.9, "test data should give a middling p: {}", exact.p);
        let pooled: Vec<f64> = a.iter().chain(&b).copied().collect();
        let n = 40_000;
        let hits = monte_carlo(&pooled, 10, exact.observed_diff, 3, 1, n);
        let mc = (hits + 1) as f64 / (n + 1) as f64;
        let se = (exact.p * (1.0 - exact.p) / n as f64).sqrt();
        assert!((mc - exact.p).abs() < 4.0 * se, "mc {mc} exact {} se {se}", exact.p);
    }

    #[test]
    fn sixteen_vs_sixteen_uses_seeded_monte_carlo() {
        let a: Vec<f64> = (0..16).map(|i| 60_000.0 + 500.0 * i as f64).collect();
        let b: Vec<f64> = (0..16).map(|i| 61_000.0 + 480.0 * i as f64).collect();
        let t1 = median_diff_test(&a, &b, 7, 2, 5_000);
        let t2 = median_diff_test(&a, &b, 7, 2, 5_000);
        assert_eq!(t1.method, PermutationMethod::MonteCarlo);
        assert_eq!(t1, t2);
        assert_eq!(t1.p, (t1.extreme + 1) as f64 / 5_001.0);
        assert_eq!(binomial(32, 16), 601_080_390);
    }
}
