//! Kaplan–Meier with pointwise confidence bands, and the Kaplan–Meier median with its interval,
//! defined as lifelines defines them (`KaplanMeierFitter`, its default), so that the figures can
//! be checked against it.
//!
//! * **Bands: exponential Greenwood, i.e. on the log(−log S) scale** (Kalbfleisch & Prentice;
//!   lifelines' only KM interval). With Greenwood's σ²(t) = Σ_{tᵢ ≤ t} dᵢ/(nᵢ(nᵢ − dᵢ)) and
//!   z = Φ⁻¹((1 + level)/2), the band on S is exp(−exp(log(−log S) ∓ z·σ/log S)). It stays in
//!   [0, 1], unlike the plain S ± z·S·σ. Where S = 1 (no event yet) the band is [1, 1], where
//!   S = 0 it is [0, 0], and a time at which everyone at risk solves adds no variance term — all
//!   as lifelines does.
//! * **Median**: the first time S(t) ≤ 1/2 (lifelines' `median_survival_time_`); if S stays
//!   above 1/2 to the last observation, the median is only known to exceed that time ("> t").
//! * **Median interval**: the first times the lower and the upper band reach 1/2 (lifelines'
//!   `median_survival_times(kmf.confidence_interval_)`), the interval obtained by inverting the
//!   pointwise bands; an end whose band never reaches 1/2 is "> last time". This is not the
//!   Brookmeyer–Crowley test-inversion interval (R's `survfit` default).
//!
//! "S ≤ 1/2" is taken with a 1e-12 tolerance so that a product that equals 1/2 in exact
//! arithmetic (8 of 16 solved with no censoring before) is not pushed past by rounding.

use super::bounded::Bounded;
use super::km::{risk_table, Observation};

/// One distinct time of the curve with its band. `survival` is S(t), the fraction still
/// unsolved; the figure's "fraction solved" band is [1 − upper, 1 − lower].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KmBandPoint {
    pub time: f64,
    pub at_risk: usize,
    pub events: usize,
    pub censored: usize,
    pub survival: f64,
    pub lower: f64,
    pub upper: f64,
}

/// The Kaplan–Meier median and its interval, from [`km_median`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KmMedian {
    pub median: Bounded,
    pub low: Bounded,
    pub high: Bounded,
    pub level: f64,
}

const HALF_TOLERANCE: f64 = 1e-12;

/// The Kaplan–Meier curve S(t) with its `level` (e.g. 0.95) exponential-Greenwood band, one
/// point per distinct time (event or censoring), ascending.
pub fn kaplan_meier_bands(obs: &[Observation], level: f64) -> Vec<KmBandPoint> {
    let z = super::special::normal_quantile(0.5 + level / 2.0);
    let (mut survival, mut greenwood) = (1.0_f64, 0.0_f64);
    risk_table(obs)
        .into_iter()
        .map(|r| {
            if r.events > 0 {
                let (n, d) = (r.at_risk as f64, r.events as f64);
                survival *= 1.0 - d / n;
                if r.events < r.at_risk {
                    greenwood += d / (n * (n - d));
                }
            }
            let (lower, upper) = log_log_band(survival, greenwood, z);
            KmBandPoint {
                time: r.time,
                at_risk: r.at_risk,
                events: r.events,
                censored: r.censored,
                survival,
                lower,
                upper,
            }
        })
        .collect()
}

/// The band exp(−exp(log(−log S) ∓ z·σ/log S)), degenerate at S ∈ {0, 1}.
fn log_log_band(survival: f64, greenwood: f64, z: f64) -> (f64, f64) {
    if survival >= 1.0 {
        return (1.0, 1.0);
    }
    if survival <= 0.0 {
        return (0.0, 0.0);
    }
    let v = survival.ln();
    let half_width = z * greenwood.sqrt() / v;
    let band = |sign: f64| (-((-v).ln() + sign * half_width).exp()).exp();
    (band(-1.0), band(1.0))
}

/// The Kaplan–Meier median with the interval its `level` bands give (see the module text).
pub fn km_median(obs: &[Observation], level: f64) -> KmMedian {
    let curve = kaplan_meier_bands(obs, level);
    let last = curve.last().map_or(f64::NAN, |p| p.time);
    let first_at_half = |s: &dyn Fn(&KmBandPoint) -> f64| {
        curve
            .iter()
            .find(|p| s(p) <= 0.5 + HALF_TOLERANCE)
            .map_or(Bounded::greater(last), |p| Bounded::exact(p.time))
    };
    KmMedian {
        median: first_at_half(&|p| p.survival),
        low: first_at_half(&|p| p.lower),
        high: first_at_half(&|p| p.upper),
        level,
    }
}

#[cfg(test)]
mod tests {
    use super::super::km::tests::six_mp;
    use super::*;

    /// Greenwood's variance for the 6-MP arm, by hand at t = 6, 7, 10:
    /// 3/(21·18), + 1/(17·16), + 1/(15·14); the plain standard errors S·σ are the textbook
    /// 0.0764, 0.0869, 0.0963 (Kleinbaum & Klein, table 2.2; Collett, table 2.2).
    #[test]
    fn greenwood_variance_of_the_six_mp_arm() {
        let curve = kaplan_meier_bands(&six_mp(), 0.95);
        let var = [3.0 / (21.0 * 18.0), 1.0 / (17.0 * 16.0), 1.0 / (15.0 * 14.0)];
        let mut cum = 0.0;
        for (t, (dv, se)) in [6.0, 7.0, 10.0].iter().zip(var.iter().zip([0.0764, 0.0869, 0.0963])) {
            cum += dv;
            let p = curve.iter().find(|p| p.time == *t).unwrap();
            let z = 1.959_963_984_540_054;
            let (lo, hi) = log_log_band(p.survival, cum, z);
            // the curve sums the same terms in the same order; allow a few ulps all the same
            assert!((p.lower - lo).abs() < 1e-14 && (p.upper - hi).abs() < 1e-14, "t={t}");
            assert!((p.survival * cum.sqrt() - se).abs() < 5e-5, "t={t}");
            assert!(p.lower < p.survival && p.survival < p.upper);
        }
    }

    #[test]
    fn median_never_reached_is_a_lower_bound() {
        // 6-MP: S falls to 0.448 at 23, so the median is 23; the upper band stays above 1/2
        let m = km_median(&six_mp(), 0.95);
        assert_eq!(m.median, Bounded::exact(23.0));
        assert_eq!(m.high, Bounded::greater(35.0));
        let few = [Observation { time: 5.0, event: true }, Observation { time: 9.0, event: false }];
        let few = [few[0], few[1], few[1]];
        assert_eq!(km_median(&few, 0.95).median, Bounded::greater(9.0));
    }

    #[test]
    fn half_solved_in_exact_arithmetic_is_the_median() {
        let obs: Vec<Observation> =
            (0..16).map(|i| Observation { time: (i + 1) as f64, event: i < 8 }).collect();
        assert_eq!(km_median(&obs, 0.95).median, Bounded::exact(8.0));
    }
}
