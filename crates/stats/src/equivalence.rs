//! An equivalence test for a claim of no effect. A test that fails to reject "no difference"
//! does not show that there is none; two one-sided tests (TOST, Schuirmann 1987) do, within a
//! margin declared in advance. Here the effect is the log ratio of two groups' geometric means,
//! log(a) − log(b) averaged, and the hypotheses are
//!
//! * H₀: |mean log a − mean log b| ≥ δ (the ratio lies outside [e^−δ, e^δ]), against
//! * H₁: |mean log a − mean log b| < δ (equivalent within the margin).
//!
//! Each side is Welch's one-sided t test on the logs (unequal variances, Welch–Satterthwaite
//! degrees of freedom), and the TOST p is the larger of the two, which is what statsmodels'
//! `ttost_ind(log a, log b, -δ, δ, usevar="unequal")` returns. Rejecting at α is the same as
//! the (1 − 2α) Welch interval of the log ratio lying inside (−δ, δ); that interval, as a ratio,
//! is reported beside the p.
//!
//! The logs need every value exact and positive: a run that never reached threshold has no
//! value to take the log of, so a group with a censored run has no TOST ([`tost_log_ratio`]
//! returns `None`).

use super::special::{t_cdf, t_quantile};

/// The result of [`tost_log_ratio`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tost {
    /// The margin δ on the log scale: equivalent means a ratio inside [e^−δ, e^δ].
    pub margin: f64,
    /// mean log a − mean log b, and its Welch standard error and degrees of freedom.
    pub log_ratio: f64,
    pub std_error: f64,
    pub df: f64,
    /// P-values of the two one-sided tests: H₀ log ratio ≤ −δ, and H₀ log ratio ≥ δ.
    pub p_lower: f64,
    pub p_upper: f64,
    /// The TOST p, max(p_lower, p_upper).
    pub p: f64,
    /// The geometric-mean ratio e^log_ratio and its (1 − 2α) Welch interval.
    pub ratio: f64,
    pub ratio_low: f64,
    pub ratio_high: f64,
    pub alpha: f64,
}

impl Tost {
    /// Whether equivalence within the margin is shown at `alpha`.
    pub fn equivalent(&self) -> bool {
        self.p < self.alpha
    }
}

fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (m, x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0))
}

/// TOST of the module text on samples `a`, `b` (every value finite and > 0, at least two in
/// each group, not both without spread), margin δ = `margin` on the log scale, level `alpha`.
/// `None` where the test does not exist.
pub fn tost_log_ratio(a: &[f64], b: &[f64], margin: f64, alpha: f64) -> Option<Tost> {
    let usable = |x: &[f64]| x.len() >= 2 && x.iter().all(|v| v.is_finite() && *v > 0.0);
    let valid = usable(a) && usable(b) && margin > 0.0 && alpha > 0.0 && alpha < 0.5;
    if !valid {
        return None;
    }
    let la: Vec<f64> = a.iter().map(|v| v.ln()).collect();
    let lb: Vec<f64> = b.iter().map(|v| v.ln()).collect();
    let ((ma, va), (mb, vb)) = (mean_var(&la), mean_var(&lb));
    let (wa, wb) = (va / a.len() as f64, vb / b.len() as f64);
    let se = (wa + wb).sqrt();
    if se.is_nan() || se <= 0.0 {
        return None;
    }
    let df = (wa + wb).powi(2) / (wa * wa / (a.len() as f64 - 1.0) + wb * wb / (b.len() as f64 - 1.0));
    let d = ma - mb;
    let p_lower = 1.0 - t_cdf((d + margin) / se, df);
    let p_upper = t_cdf((d - margin) / se, df);
    let half = t_quantile(1.0 - alpha, df) * se;
    Some(Tost {
        margin,
        log_ratio: d,
        std_error: se,
        df,
        p_lower,
        p_upper,
        p: p_lower.max(p_upper),
        ratio: d.exp(),
        ratio_low: (d - half).exp(),
        ratio_high: (d + half).exp(),
        alpha,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two readings of the test agree: equivalence at α exactly where the (1 − 2α)
    /// interval lies inside the margin, on groups built to land on either side.
    #[test]
    fn p_and_interval_tell_the_same_story() {
        let base: Vec<f64> = (0..16).map(|i| 60_000.0 * (1.0 + 0.004 * ((i * 7) % 16) as f64)).collect();
        for (shift, spread) in [(1.0, 1.0), (1.05, 1.0), (1.12, 1.0), (1.0, 6.0), (0.93, 2.0)] {
            let a: Vec<f64> = base
                .iter()
                .enumerate()
                .map(|(i, v)| v * shift * (1.0 + spread * 0.003 * ((i * 5) % 16) as f64))
                .collect();
            let t = tost_log_ratio(&a, &base, 1.1f64.ln(), 0.05).unwrap();
            let inside = t.ratio_low > 1.0 / 1.1 && t.ratio_high < 1.1;
            assert_eq!(t.equivalent(), inside, "{t:?}");
        }
    }

    #[test]
    fn no_test_without_values_to_take_logs_of() {
        assert!(tost_log_ratio(&[1.0], &[1.0, 2.0], 0.1, 0.05).is_none());
        assert!(tost_log_ratio(&[1.0, f64::INFINITY], &[1.0, 2.0], 0.1, 0.05).is_none());
        assert!(tost_log_ratio(&[1.0, 0.0], &[1.0, 2.0], 0.1, 0.05).is_none());
        assert!(tost_log_ratio(&[3.0, 3.0], &[2.0, 2.0], 0.1, 0.05).is_none());
        assert!(tost_log_ratio(&[1.0, 2.0], &[1.0, 2.0], 0.0, 0.05).is_none());
    }
}
