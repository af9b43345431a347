//! The log-rank test of two Kaplan–Meier curves. At each distinct event time the expected
//! number of group-1 events under the null (same hazard) is dᵢ·n₁ᵢ/nᵢ, with hypergeometric
//! variance dᵢ(n₁ᵢ/nᵢ)(n₂ᵢ/nᵢ)(nᵢ−dᵢ)/(nᵢ−1); the statistic (O₁ − E₁)²/V is chi-square with one
//! degree of freedom, so p = P(χ²₁ > stat) = erfc(√(stat/2)).
//!
//! That χ² reference is asymptotic, and with 16 runs a group it can print p-values that no
//! relabelling of 32 runs could produce. [`permutation_log_rank`] refers the same statistic to
//! its permutation distribution instead — the rule and p-value convention of the median test
//! ([`super::permutation`]): exhaustive (p = #{χ² ≥ χ²_obs}/C(n₁+n₂, n₁)) up to 10⁶ splits,
//! Monte Carlo otherwise (p = (#{χ² ≥ χ²_obs} + 1)/(N + 1)), "≥" with a relative 1e-9 tolerance,
//! and it reports its floor: the smallest p the method could have returned on these data.

use super::km::Observation;
use super::permutation::{
    at_least, binomial, for_each_random_split, for_each_split, PermutationMethod, EXHAUSTIVE_LIMIT,
};

/// The result of [`log_rank`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LogRank {
    #[serde(with = "polebench_core::io::float")]
    pub observed_a: f64,
    #[serde(with = "polebench_core::io::float")]
    pub expected_a: f64,
    #[serde(with = "polebench_core::io::float")]
    pub variance: f64,
    #[serde(with = "polebench_core::io::float")]
    pub chi2: f64,
    #[serde(with = "polebench_core::io::float")]
    pub p: f64,
}

/// Log-rank test of group `a` against group `b`.
pub fn log_rank(a: &[Observation], b: &[Observation]) -> LogRank {
    let mut times: Vec<f64> = a.iter().chain(b).filter(|o| o.event).map(|o| o.time).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let (mut o1, mut e1, mut var) = (0.0, 0.0, 0.0);
    for &t in &times {
        // at risk at t: time >= t (events and censorings at t are both still at risk)
        let n1 = a.iter().filter(|o| o.time >= t).count() as f64;
        let n2 = b.iter().filter(|o| o.time >= t).count() as f64;
        let d1 = a.iter().filter(|o| o.event && o.time == t).count() as f64;
        let d2 = b.iter().filter(|o| o.event && o.time == t).count() as f64;
        let (n, d) = (n1 + n2, d1 + d2);
        o1 += d1;
        e1 += d * n1 / n;
        if n > 1.0 {
            var += d * (n1 / n) * (n2 / n) * (n - d) / (n - 1.0);
        }
    }
    let chi2 = if var > 0.0 { (o1 - e1) * (o1 - e1) / var } else { 0.0 };
    let p = if var > 0.0 { super::special::erfc((chi2 / 2.0).sqrt()) } else { 1.0 };
    LogRank { observed_a: o1, expected_a: e1, variance: var, chi2, p }
}

/// The result of [`permutation_log_rank`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PermutationLogRank {
    /// The log-rank statistic (O₁ − E₁)²/V of the observed labelling.
    pub chi2: f64,
    /// Its permutation p-value (two-sided: large χ² either way).
    pub p: f64,
    pub method: PermutationMethod,
    /// Splits enumerated, or relabellings drawn.
    pub draws: u64,
    /// Of those, how many had χ² at least the observed.
    pub extreme: u64,
    /// The smallest p this method could return here: exhaustive, the share of splits tying the
    /// largest χ² of all; Monte Carlo, 1/(N + 1).
    pub floor: f64,
    /// The same statistic referred to χ²₁ (what [`log_rank`] reports), for comparison.
    pub asymptotic: LogRank,
}

impl PermutationLogRank {
    /// The p as what it says of the truth: "≤ p" at the Monte-Carlo floor, exact otherwise.
    pub fn p_bounded(&self) -> crate::Bounded {
        super::permutation::floor_bound(self.p, self.method, self.extreme)
    }
}

/// The pooled runs sorted by time, grouped by distinct time, so that one labelling's log-rank
/// statistic is a single O(n) sweep.
struct Pooled {
    obs: Vec<Observation>,
    /// `obs` index ranges sharing a time, ascending.
    ties: Vec<std::ops::Range<usize>>,
    /// The events in each of `ties` (whatever the labelling).
    events: Vec<f64>,
}

impl Pooled {
    fn new(a: &[Observation], b: &[Observation]) -> (Self, Vec<bool>) {
        let mut tagged: Vec<(Observation, bool)> =
            a.iter().map(|&o| (o, true)).chain(b.iter().map(|&o| (o, false))).collect();
        tagged.sort_by(|x, y| x.0.time.total_cmp(&y.0.time));
        let obs: Vec<Observation> = tagged.iter().map(|t| t.0).collect();
        let mut ties = Vec::new();
        let mut start = 0;
        for i in 1..=obs.len() {
            if i == obs.len() || obs[i].time != obs[start].time {
                ties.push(start..i);
                start = i;
            }
        }
        let events = ties.iter().map(|r| r.clone().filter(|&i| obs[i].event).count() as f64).collect();
        (Pooled { obs, ties, events }, tagged.iter().map(|t| t.1).collect())
    }

    /// χ² of the labelling `in_a` (indices into the sorted pool), with the arithmetic of
    /// [`log_rank`] in the same order, so the observed labelling reproduces its value.
    fn chi2(&self, in_a: &[bool]) -> f64 {
        let mut n1 = in_a.iter().filter(|&&f| f).count() as f64;
        let mut n = self.obs.len() as f64;
        let (mut o1, mut e1, mut var) = (0.0, 0.0, 0.0);
        for (r, &d) in self.ties.iter().zip(&self.events) {
            // One pass over the time's runs: how many are in group a, and how many of those are
            // events (counts, so the same f64 whatever order they are counted in).
            let (mut in_group, mut events) = (0usize, 0usize);
            for i in r.clone() {
                let a = usize::from(in_a[i]);
                in_group += a;
                events += a & usize::from(self.obs[i].event);
            }
            let d1 = events as f64;
            if d > 0.0 {
                let n2 = n - n1;
                o1 += d1;
                e1 += d * n1 / n;
                if n > 1.0 {
                    var += d * (n1 / n) * (n2 / n) * (n - d) / (n - 1.0);
                }
            }
            n1 -= in_group as f64;
            n -= r.len() as f64;
        }
        if var > 0.0 {
            (o1 - e1) * (o1 - e1) / var
        } else {
            0.0
        }
    }
}

/// The log-rank test of `a` against `b` with a permutation p-value (see the module text).
/// `seed`, `k` pick the stream of the Monte-Carlo case; `mc_resamples` is normally
/// [`super::permutation::MC_RESAMPLES`].
pub fn permutation_log_rank(
    a: &[Observation],
    b: &[Observation],
    seed: u64,
    k: u32,
    mc_resamples: usize,
) -> PermutationLogRank {
    let (pool, observed) = Pooled::new(a, b);
    let (n, n1) = (pool.obs.len(), a.len());
    let chi2 = pool.chi2(&observed);
    let extreme_at = |stat: f64| at_least(stat.sqrt(), chi2.sqrt());
    let (method, draws, extreme, floor) = if binomial(n as u64, n1 as u64) <= EXHAUSTIVE_LIMIT {
        let mut all = Vec::new();
        for_each_split(n, n1, |_, in_a| all.push(pool.chi2(in_a)));
        let max = all.iter().copied().fold(0.0, f64::max);
        let at_max = all.iter().filter(|&&s| at_least(s.sqrt(), max.sqrt())).count();
        let extreme = all.iter().filter(|&&s| extreme_at(s)).count() as u64;
        let total = all.len() as f64;
        (PermutationMethod::Exhaustive, all.len() as u64, extreme, at_max as f64 / total)
    } else {
        let (mut extreme, mut in_a) = (0u64, vec![false; n]);
        for_each_random_split(n, n1, seed, k, mc_resamples, |perm| {
            in_a.iter_mut().for_each(|f| *f = false);
            perm[..n1].iter().for_each(|&i| in_a[i] = true);
            if extreme_at(pool.chi2(&in_a)) {
                extreme += 1;
            }
        });
        (PermutationMethod::MonteCarlo, mc_resamples as u64, extreme, 1.0 / (mc_resamples + 1) as f64)
    };
    let p = match method {
        PermutationMethod::Exhaustive => extreme as f64 / draws as f64,
        PermutationMethod::MonteCarlo => (extreme + 1) as f64 / (draws + 1) as f64,
    };
    PermutationLogRank { chi2, p, method, draws, extreme, floor, asymptotic: log_rank(a, b) }
}

#[cfg(test)]
mod tests {
    use super::super::km::tests::six_mp;
    use super::*;

    /// Freireich et al. (1963), 6-MP against placebo, the standard worked example: the
    /// textbooks (e.g. Kleinbaum & Klein, Survival Analysis, ch. 2) and R's survdiff report
    /// O = 9, E = 19.25 for 6-MP, log-rank χ² = 16.79, p = 4.17e-5.
    #[test]
    fn freireich_worked_example() {
        let placebo: Vec<Observation> =
            [1, 1, 2, 2, 3, 4, 4, 5, 5, 8, 8, 8, 8, 11, 11, 12, 12, 15, 17, 22, 23]
                .iter()
                .map(|&t| Observation { time: t as f64, event: true })
                .collect();
        let lr = log_rank(&six_mp(), &placebo);
        assert_eq!(lr.observed_a, 9.0);
        assert!((lr.expected_a - 19.25).abs() < 0.005, "E = {}", lr.expected_a);
        assert!((lr.chi2 - 16.79).abs() < 0.005, "chi2 = {}", lr.chi2);
        assert!((lr.p - 4.17e-5).abs() < 0.005e-5, "p = {}", lr.p);
        // symmetric in the groups
        let rev = log_rank(&placebo, &six_mp());
        assert!((rev.chi2 - lr.chi2).abs() < 1e-12);
    }

    #[test]
    fn identical_groups_give_p_one() {
        let g = six_mp();
        let lr = log_rank(&g, &g);
        assert!(lr.chi2 < 1e-20 && (lr.p - 1.0).abs() < 1e-12);
    }

    /// Independent enumeration: every bitmask with |a| ones relabels the pooled runs, and the
    /// statistic comes from [`log_rank`] itself.
    fn brute_force(a: &[Observation], b: &[Observation]) -> (f64, f64) {
        let pooled: Vec<Observation> = a.iter().chain(b).copied().collect();
        let n = pooled.len();
        let obs = log_rank(a, b).chi2;
        let (mut hit, mut all, mut stats) = (0, 0, Vec::new());
        for mask in 0u32..(1 << n) {
            if mask.count_ones() as usize != a.len() {
                continue;
            }
            let ga: Vec<_> = (0..n).filter(|i| mask >> i & 1 == 1).map(|i| pooled[i]).collect();
            let gb: Vec<_> = (0..n).filter(|i| mask >> i & 1 == 0).map(|i| pooled[i]).collect();
            let s = log_rank(&ga, &gb).chi2;
            stats.push(s);
            all += 1;
            if s >= obs * (1.0 - 1e-9) - 1e-12 {
                hit += 1;
            }
        }
        let max = stats.iter().copied().fold(0.0, f64::max);
        let at_max = stats.iter().filter(|&&s| s >= max * (1.0 - 1e-9)).count();
        (hit as f64 / all as f64, at_max as f64 / all as f64)
    }

    fn obs(v: &[(f64, bool)]) -> Vec<Observation> {
        v.iter().map(|&(time, event)| Observation { time, event }).collect()
    }

    #[test]
    fn permutation_p_matches_bitmask_enumeration() {
        let cases = [
            (
                obs(&[(1.0, true), (3.0, true), (4.0, false)]),
                obs(&[(2.0, true), (5.0, true), (6.0, false), (6.0, false)]),
            ),
            (
                obs(&[(2.0, true), (2.0, true), (7.0, false), (7.0, false), (3.0, true)]),
                obs(&[(1.0, true), (2.0, true), (4.0, true), (5.0, true), (7.0, false)]),
            ),
            (
                obs(&[(5.0, true), (6.0, true), (7.0, true), (8.0, true)]),
                obs(&[(1.0, true), (2.0, true), (3.0, true), (4.0, true)]),
            ),
        ];
        for (a, b) in cases {
            let t = permutation_log_rank(&a, &b, 0, 0, 0);
            assert_eq!(t.method, PermutationMethod::Exhaustive);
            let (p, floor) = brute_force(&a, &b);
            assert!((t.p - p).abs() < 1e-15 && (t.floor - floor).abs() < 1e-15, "{t:?} vs {p} {floor}");
            assert_eq!(t.chi2.to_bits(), log_rank(&a, &b).chi2.to_bits());
        }
        // complete separation of 4 vs 4: only the observed split and its mirror reach the
        // largest χ², so p = floor = 2/C(8,4) = 2/70 — while the χ² reference says 0.0047
        let (a, b) = (
            obs(&[(5.0, true), (6.0, true), (7.0, true), (8.0, true)]),
            obs(&[(1.0, true), (2.0, true), (3.0, true), (4.0, true)]),
        );
        let t = permutation_log_rank(&a, &b, 0, 0, 0);
        assert_eq!((t.extreme, t.draws), (2, 70));
        assert!(t.asymptotic.p < t.floor);
    }

    #[test]
    fn monte_carlo_agrees_with_enumeration_and_is_seeded() {
        // 10 vs 10 (184 756 splits) enumerates; the Monte-Carlo branch, forced by a sample
        // too large to enumerate (the same runs twice over), is compared on its own terms:
        // seeded, (b+1)/(N+1), floor 1/(N+1).
        let a: Vec<Observation> =
            (0..10).map(|i| Observation { time: 10.0 + ((i * 7) % 10) as f64, event: i % 4 != 0 }).collect();
        let b: Vec<Observation> =
            (0..10).map(|i| Observation { time: 12.0 + ((i * 3) % 10) as f64, event: true }).collect();
        let exact = permutation_log_rank(&a, &b, 0, 0, 0);
        assert_eq!(exact.method, PermutationMethod::Exhaustive);
        assert!(exact.p > 0.01 && exact.p < 0.9, "{}", exact.p);
        let (pool, _) = Pooled::new(&a, &b);
        let m = 20_000;
        let mut hits = 0;
        let mut in_a = vec![false; 20];
        for_each_random_split(20, 10, 5, 1, m, |perm| {
            in_a.iter_mut().for_each(|f| *f = false);
            perm[..10].iter().for_each(|&i| in_a[i] = true);
            hits += at_least(pool.chi2(&in_a).sqrt(), exact.chi2.sqrt()) as usize;
        });
        let mc = (hits + 1) as f64 / (m + 1) as f64;
        let se = (exact.p * (1.0 - exact.p) / m as f64).sqrt();
        assert!((mc - exact.p).abs() < 4.0 * se, "mc {mc} exact {} se {se}", exact.p);
        let big_a: Vec<Observation> = a.iter().chain(&a).copied().collect();
        let big_b: Vec<Observation> = b.iter().chain(&b).copied().collect();
        let t = permutation_log_rank(&big_a, &big_b, 3, 2, 2_000);
        assert_eq!(t.method, PermutationMethod::MonteCarlo);
        assert_eq!(t, permutation_log_rank(&big_a, &big_b, 3, 2, 2_000));
        assert_eq!((t.p, t.floor), ((t.extreme + 1) as f64 / 2_001.0, 1.0 / 2_001.0));
    }
}
