//! Multiplicity control for a declared family of tests. Holm's step-down procedure (Holm 1979)
//! controls the family-wise error rate at α under any dependence between the tests, and is
//! uniformly more powerful than Bonferroni. Adjusted p-values: with the m raw p-values sorted
//! p₍₁₎ ≤ … ≤ p₍ₘ₎, p̃₍ᵢ₎ = max_{j ≤ i} min(1, (m − j + 1)·p₍ⱼ₎); reject where p̃ < α. These are
//! the values of statsmodels' `multipletests(p, method="holm")`.
//!
//! A raw p that is only bounded (a Monte-Carlo p at its floor 1/(N + 1), where no relabelling
//! was as extreme: the truth is at most that) makes the adjusted values bounds too:
//! [`holm_bounded`] says which.

use super::bounded::{BoundKind, Bounded};

/// Holm-adjusted p-values, in the order of `p` (ties keep their input order, which does not
/// change the values). NaN inputs are not allowed to reorder the rest: they sort last and
/// come back NaN.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut adjusted = vec![f64::NAN; m];
    let mut running = 0.0_f64;
    for (rank, &i) in order.iter().enumerate() {
        if p[i].is_nan() {
            continue;
        }
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

/// Holm-adjusted p-values of raw p-values that may be upper bounds ("≤ p"). Each adjusted value
/// is a nondecreasing function of every raw one, so the adjustment of the printed values is an
/// upper bound of the truth and the adjustment with every bounded p at 0 (its infimum) a lower
/// bound; where the two agree the adjusted p is exact, elsewhere it is "≤" the first. A bounded
/// p can change the adjusted value of an exact one, by moving it down the order.
pub fn holm_bounded(p: &[Bounded]) -> Vec<Bounded> {
    let values: Vec<f64> = p.iter().map(|b| b.value).collect();
    let lows: Vec<f64> = p
        .iter()
        .map(|b| if matches!(b.kind, BoundKind::AtMost | BoundKind::Less) { 0.0 } else { b.value })
        .collect();
    holm(&values)
        .into_iter()
        .zip(holm(&lows))
        .map(|(high, low)| {
            if high == low || high.is_nan() {
                Bounded::exact(high)
            } else {
                Bounded { value: high, kind: BoundKind::AtMost }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_most(v: f64) -> Bounded {
        Bounded { value: v, kind: BoundKind::AtMost }
    }

    /// The case (a log-rank p at its floor 1/100001 in a family of 10 adjusts to
    /// "≤ 1.0e-4") and one where the bound reaches an exact p's adjusted value through the
    /// order: with 0.02 only an upper bound, 0.01's adjusted 2 × 0.01 falls to 0.01 when the
    /// bounded p is small, so it is "≤ 0.02".
    #[test]
    fn bounds_carry_through_the_adjustment() {
        let floor = 1.0 / 100_001.0;
        let mut family = vec![Bounded::exact(0.678), at_most(floor), Bounded::exact(0.031)];
        family.extend([0.51, 0.498, 0.9, 0.2, 0.3, 0.4].map(Bounded::exact));
        family.push(Bounded::exact(9.6e-4));
        let adj = holm_bounded(&family);
        assert_eq!(adj[1].kind, BoundKind::AtMost);
        assert!((adj[1].value - 10.0 * floor).abs() < 1e-15);
        // 9.6e-4 is second in the order with or without the bound: 9 × 9.6e-4, exact
        assert_eq!(adj[9], Bounded::exact(9.0 * 9.6e-4));
        let adj = holm_bounded(&[Bounded::exact(0.01), at_most(0.02)]);
        assert_eq!(adj[0], at_most(0.02));
        assert_eq!(adj[1], at_most(0.02));
        // nothing bounded: the plain adjustment, exact
        let plain = holm_bounded(&[Bounded::exact(0.03), Bounded::exact(0.01)]);
        assert_eq!(plain, vec![Bounded::exact(0.03), Bounded::exact(0.02)]);
    }

    #[test]
    fn hand_computed_case() {
        // sorted 0.01, 0.02, 0.03, 0.04 with m = 4: 0.04, 0.06, 0.06 (max with 0.06), 0.06
        let adj = holm(&[0.03, 0.01, 0.04, 0.02]);
        let want = [0.06, 0.04, 0.06, 0.06];
        for (a, w) in adj.iter().zip(want) {
            assert!((a - w).abs() < 1e-15, "{adj:?}");
        }
        // capped at 1, a single test unchanged, empty stays empty
        assert_eq!(holm(&[0.5, 0.9]), vec![1.0, 1.0]);
        assert_eq!(holm(&[0.2]), vec![0.2]);
        assert!(holm(&[]).is_empty());
    }
}
