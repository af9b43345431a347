//! Order statistics. Quantiles use numpy's default definition (`method="linear"`, Hyndman and
//! Fan type 7), which is what the original study's figures were computed with: on the sorted
//! sample x₀ ≤ … ≤ xₙ₋₁ the q-quantile is x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋₊₁ − x_⌊h⌋) with h = (n − 1)q.

/// The q-quantile (0 ≤ q ≤ 1) of `values` by linear interpolation (numpy's default).
/// Returns NaN for an empty sample.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    quantile_sorted(&v, q)
}

/// [`quantile`] on a sample already sorted ascending.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The median (the 0.5 quantile above: the mean of the two middle values for even n).
pub fn median(values: &[f64]) -> f64 {
    quantile(values, 0.5)
}

/// The median, smallest and largest value, or `None` for no values: the "median [min–max]" that
/// compare, its profile table and the leaderboard print over seeds.
pub fn median_range(values: &[f64]) -> Option<(f64, f64, f64)> {
    let min = values.iter().copied().reduce(f64::min)?;
    let max = values.iter().copied().reduce(f64::max)?;
    Some((median(values), min, max))
}

/// The interquartile range as the pair [Q1, Q3].
pub fn iqr(values: &[f64]) -> [f64; 2] {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    [quantile_sorted(&v, 0.25), quantile_sorted(&v, 0.75)]
}

/// The interquartile mean: the mean after dropping ⌊n/4⌋ values from each end (the same
/// convention as `scipy.stats.trim_mean(x, 0.25)`). With n = 16 it is the mean of the middle 8.
pub fn iqm(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let cut = v.len() / 4;
    let mid = &v[cut..v.len() - cut];
    if mid.is_empty() {
        return f64::NAN;
    }
    mid.iter().sum::<f64>() / mid.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    // Expected values worked by hand from the definition h = (n-1)q (and equal to what
    // numpy.quantile gives for these inputs).
    #[test]
    fn linear_quantiles_by_hand() {
        let x = [7.0, 1.0, 3.0, 5.0];
        // sorted 1 3 5 7; q=0.25: h=0.75 -> 1 + 0.75*2 = 2.5; q=0.75: h=2.25 -> 5 + 0.25*2 = 5.5
        assert_eq!(iqr(&x), [2.5, 5.5]);
        assert_eq!(median(&x), 4.0);
        assert_eq!(median(&[2.0, 9.0, 4.0]), 4.0);
        assert_eq!(quantile(&x, 0.0), 1.0);
        assert_eq!(quantile(&x, 1.0), 7.0);
        assert_eq!(quantile(&[3.0], 0.3), 3.0);
        assert!(median(&[]).is_nan());
        // 16 values 1..=16: Q1 at h=3.75 -> 4.75, Q3 at h=11.25 -> 12.25
        let s: Vec<f64> = (1..=16).map(f64::from).collect();
        assert_eq!(iqr(&s), [4.75, 12.25]);
        assert_eq!(median(&s), 8.5);
    }

    #[test]
    fn iqm_drops_quarters() {
        let s: Vec<f64> = (1..=16).map(f64::from).collect();
        // middle 8 are 5..=12, mean 8.5
        assert_eq!(iqm(&s), 8.5);
        // 10 values: drop 2 each end -> mean of 3..=8 with an outlier at the top ignored
        let t = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 1e9];
        assert_eq!(iqm(&t), 5.5);
    }
}
