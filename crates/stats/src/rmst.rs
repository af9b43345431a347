//! Restricted mean time to threshold (RMST): the area under the Kaplan–Meier curve S(t) (the
//! fraction still unsolved) from 0 to τ, i.e. the estimated mean of min(T, τ) where T is a
//! run's first-passage step. With τ the steps every run was given, it uses each censored run
//! for exactly what was observed (it had not solved by τ) and needs no cap or bound, which makes
//! it the censoring-aware effect size beside the median (Royston & Parmar 2013; lifelines'
//! `restricted_mean_survival_time`, which integrates the KM step function exactly, as here).
//!
//! Intervals are percentile bootstraps: each replicate resamples each group's runs with
//! replacement (groups independently) and recomputes Kaplan–Meier and the RMST.

use super::bootstrap::{bootstrap1, bootstrap2, Interval};
use super::km::{kaplan_meier, Observation};

/// ∫₀^τ S(t) dt for the Kaplan–Meier S of `obs`. Past the last observation S stays at its last
/// value (as lifelines' `predict`); an empty sample gives NaN.
pub fn rmst(obs: &[Observation], tau: f64) -> f64 {
    if obs.is_empty() {
        return f64::NAN;
    }
    let (mut area, mut t_prev, mut s_prev) = (0.0, 0.0, 1.0);
    for p in kaplan_meier(obs) {
        if p.time > tau {
            break;
        }
        area += s_prev * (p.time - t_prev);
        t_prev = p.time;
        s_prev = 1.0 - p.solved_fraction;
    }
    area + s_prev * (tau - t_prev)
}

/// RMST up to `tau` with its `level` percentile-bootstrap interval (`replicates` resamples from
/// `rng::stream(seed, Stream::Stats(k))`).
pub fn rmst_ci(obs: &[Observation], tau: f64, level: f64, replicates: usize, seed: u64, k: u32) -> Interval {
    let reps = bootstrap1(obs, replicates, seed, k, |s| rmst(s, tau));
    Interval::percentile(rmst(obs, tau), reps, level)
}

/// RMST(a)/RMST(b) up to a common `tau`, with its `level` percentile-bootstrap interval
/// (a and b resampled independently in each replicate). Above 1: `a` takes longer.
pub fn rmst_ratio_ci(
    a: &[Observation],
    b: &[Observation],
    tau: f64,
    level: f64,
    replicates: usize,
    seed: u64,
    k: u32,
) -> Interval {
    let reps = bootstrap2(a, b, replicates, seed, k, |sa, sb| rmst(sa, tau) / rmst(sb, tau));
    Interval::percentile(rmst(a, tau) / rmst(b, tau), reps, level)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(time: f64, event: bool) -> Observation {
        Observation { time, event }
    }

    #[test]
    fn closed_forms() {
        // no censoring and τ past every event: the RMST is the sample mean
        let all = [o(2.0, true), o(4.0, true), o(9.0, true)];
        assert!((rmst(&all, 20.0) - 5.0).abs() < 1e-12);
        // every run censored at τ: nobody solved, the area is τ
        let none = [o(10.0, false), o(10.0, false)];
        assert_eq!(rmst(&none, 10.0), 10.0);
        // mean of min(T, τ) with τ inside the data: min(2,5) + min(4,5) + min(9,5) = 11 → 11/3
        assert!((rmst(&all, 5.0) - 11.0 / 3.0).abs() < 1e-12);
        // half solved at 2, half censored at 10: 1·2 + 0.5·8 = 6
        let half = [o(2.0, true), o(10.0, false)];
        assert!((rmst(&half, 10.0) - 6.0).abs() < 1e-12);
    }

    #[test]
    fn bootstrap_is_seeded_and_brackets() {
        let a: Vec<Observation> =
            (0..16).map(|i| o(60_000.0 + 2_000.0 * ((i * 7) % 16) as f64, i % 5 != 0)).collect();
        let b: Vec<Observation> =
            (0..16).map(|i| o(55_000.0 + 1_500.0 * ((i * 3) % 16) as f64, true)).collect();
        let ci = rmst_ratio_ci(&a, &b, 149_504.0, 0.95, 2_000, 1, 9);
        assert_eq!(ci, rmst_ratio_ci(&a, &b, 149_504.0, 0.95, 2_000, 1, 9));
        assert!(ci.low < ci.estimate && ci.estimate < ci.high && ci.estimate > 1.0, "{ci:?}");
        let one = rmst_ci(&b, 149_504.0, 0.95, 2_000, 1, 10);
        assert!(one.low < one.estimate && one.estimate < one.high, "{one:?}");
    }
}
