//! The log-rank test of two Kaplan–Meier curves. At each distinct event time the expected
//! number of group-1 events under the null (same hazard) is dᵢ·n₁ᵢ/nᵢ, with hypergeometric
//! variance dᵢ(n₁ᵢ/nᵢ)(n₂ᵢ/nᵢ)(nᵢ−dᵢ)/(nᵢ−1); the statistic (O₁ − E₁)²/V is chi-square with one
//! degree of freedom, so p = P(χ²₁ > stat) = erfc(√(stat/2)).

use super::km::Observation;

/// The result of [`log_rank`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LogRank {
    #[serde(with = "crate::io::float")]
    pub observed_a: f64,
    #[serde(with = "crate::io::float")]
    pub expected_a: f64,
    #[serde(with = "crate::io::float")]
    pub variance: f64,
    #[serde(with = "crate::io::float")]
    pub chi2: f64,
    #[serde(with = "crate::io::float")]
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
}
