//! A figure as a fraction of the physical limit, and how such fractions and limits are printed.
//! A figure `c` against a limit bracketed `[lower, upper]` is the fraction `[c / upper, c / lower]`.

/// A fraction of the limit, bracketed: `[low, high]` (equal when the limit is exact).
pub type Bracket = [f64; 2];

/// `critical` as a fraction of a limit known to lie in `[lower, upper]`.
pub fn fraction_of_limit(critical: f64, lower: f64, upper: f64) -> (f64, f64) {
    (critical / upper, critical / lower)
}

/// `[a, b]` as a percentage range, or one percentage when the ends agree to the digits shown.
pub fn pct(b: Option<Bracket>) -> String {
    match b {
        Some([lo, hi]) => {
            let (a, z) = (format!("{:.1}", 100.0 * lo), format!("{:.1}", 100.0 * hi));
            if a == z {
                format!("{a} %")
            } else {
                format!("{a}–{z} %")
            }
        }
        None => "—".into(),
    }
}

/// A limit's interval as text, to `digits` decimals.
pub fn interval(v: Option<[f64; 2]>, digits: usize) -> String {
    match v {
        Some([lo, hi]) => {
            let (a, z) = (format!("{lo:.digits$}"), format!("{hi:.digits$}"));
            if a == z {
                a
            } else {
                format!("[{a}, {z}]")
            }
        }
        None => "—".into(),
    }
}

/// `value` as a fraction of `[lower, upper]` ([`fraction_of_limit`], the one place that divides by
/// a limit), when both exist and the interval is positive.
pub fn of(value: Option<f64>, limit: Option<[f64; 2]>) -> Option<Bracket> {
    let (v, [lo, hi]) = (value?, limit?);
    (v.is_finite() && lo > 0.0 && hi >= lo).then(|| {
        let (low, high) = fraction_of_limit(v, lo, hi);
        [low, high]
    })
}
