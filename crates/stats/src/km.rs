//! Kaplan–Meier estimate of "fraction of runs solved by step s". The event is reaching
//! threshold; a run that never does is right-censored at its budget (it was watched that long
//! and had not solved). The survival estimate is S(t) = Π_{tᵢ ≤ t} (1 − dᵢ/nᵢ) over the distinct
//! event steps tᵢ, with dᵢ runs solving at tᵢ and nᵢ runs still unsolved and uncensored just
//! before tᵢ; the curve reported is 1 − S(t). Censored runs leave the risk set without
//! counting as failures or successes, which is what dropping or budget+1-ing them gets wrong.

/// One run: the step of the event or of censoring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    pub time: f64,
    /// true: solved at `time`; false: censored at `time` (never solved within it).
    pub event: bool,
}

impl Observation {
    /// From a run: solved at `steps`, or censored at `budget`.
    pub fn from_run(steps: Option<u64>, budget: u64) -> Self {
        match steps {
            Some(s) => Observation { time: s as f64, event: true },
            None => Observation { time: budget as f64, event: false },
        }
    }
}

/// One step of the curve: from `time` on, the fraction solved is `solved_fraction`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KmPoint {
    #[serde(with = "polebench_core::io::float")]
    pub time: f64,
    pub at_risk: usize,
    pub events: usize,
    pub censored: usize,
    #[serde(with = "polebench_core::io::float")]
    pub solved_fraction: f64,
}

/// One distinct time of a sample: how many were at risk just before it, and how many solved
/// or were censored at it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiskRow {
    pub time: f64,
    pub at_risk: usize,
    pub events: usize,
    pub censored: usize,
}

/// The risk table: one row per distinct time (event or censoring), ascending. A run censored
/// at t is still at risk at t, so events at a time are counted before censorings there.
pub fn risk_table(obs: &[Observation]) -> Vec<RiskRow> {
    let mut sorted = obs.to_vec();
    sorted.sort_by(|a, b| a.time.total_cmp(&b.time));
    let mut at_risk = sorted.len();
    let mut out = Vec::new();
    let mut i = 0;
    while i < sorted.len() {
        let t = sorted[i].time;
        let (mut events, mut censored) = (0, 0);
        while i < sorted.len() && sorted[i].time == t {
            if sorted[i].event {
                events += 1;
            } else {
                censored += 1;
            }
            i += 1;
        }
        out.push(RiskRow { time: t, at_risk, events, censored });
        at_risk -= events + censored;
    }
    out
}

/// The Kaplan–Meier curve 1 − S(t), one point per distinct time (event or censoring).
/// Events at a time are counted before censorings at the same time (the usual convention).
pub fn kaplan_meier(obs: &[Observation]) -> Vec<KmPoint> {
    let mut survival = 1.0;
    risk_table(obs)
        .into_iter()
        .map(|r| {
            if r.events > 0 {
                survival *= 1.0 - r.events as f64 / r.at_risk as f64;
            }
            KmPoint {
                time: r.time,
                at_risk: r.at_risk,
                events: r.events,
                censored: r.censored,
                solved_fraction: 1.0 - survival,
            }
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn o(time: f64, event: bool) -> Observation {
        Observation { time, event }
    }

    /// The 6-MP arm of Freireich et al. (1963), the textbook Kaplan–Meier example (weeks in
    /// remission; false = censored). Survival worked by hand:
    /// t=6: n=21, d=3 -> 18/21 = 0.857143;  (one censored at 6 leaves after the events)
    /// t=7: n=17, d=1 -> ·16/17 = 0.806723; t=10: n=15, d=1 -> ·14/15 = 0.752941
    /// t=13: n=12 -> ·11/12 = 0.690196; t=16: n=11 -> ·10/11 = 0.627451
    /// t=22: n=7 -> ·6/7 = 0.537815; t=23: n=6 -> ·5/6 = 0.448179
    pub fn six_mp() -> Vec<Observation> {
        let ev = [6, 6, 6, 7, 10, 13, 16, 22, 23];
        let ce = [6, 9, 10, 11, 17, 19, 20, 25, 32, 32, 34, 35];
        ev.iter().map(|&t| o(t as f64, true)).chain(ce.iter().map(|&t| o(t as f64, false))).collect()
    }

    #[test]
    fn textbook_six_mp_curve() {
        let km = kaplan_meier(&six_mp());
        let s_at = |t: f64| 1.0 - km.iter().rev().find(|p| p.time <= t).unwrap().solved_fraction;
        let hand = [
            (6.0, 18.0 / 21.0),
            (7.0, 18.0 / 21.0 * 16.0 / 17.0),
            (10.0, 18.0 / 21.0 * 16.0 / 17.0 * 14.0 / 15.0),
            (13.0, 18.0 / 21.0 * 16.0 / 17.0 * 14.0 / 15.0 * 11.0 / 12.0),
            (16.0, 18.0 / 21.0 * 16.0 / 17.0 * 14.0 / 15.0 * 11.0 / 12.0 * 10.0 / 11.0),
            (22.0, 18.0 / 21.0 * 16.0 / 17.0 * 14.0 / 15.0 * 11.0 / 12.0 * 10.0 / 11.0 * 6.0 / 7.0),
            (
                23.0,
                18.0 / 21.0 * 16.0 / 17.0 * 14.0 / 15.0 * 11.0 / 12.0 * 10.0 / 11.0 * 6.0 / 7.0 * 5.0 / 6.0,
            ),
        ];
        for (t, s) in hand {
            assert!((s_at(t) - s).abs() < 1e-12, "t={t}");
        }
        // the published rounded values
        for (t, s) in [
            (6.0, 0.857),
            (7.0, 0.807),
            (10.0, 0.753),
            (13.0, 0.690),
            (16.0, 0.627),
            (22.0, 0.538),
            (23.0, 0.448),
        ] {
            assert!((s_at(t) - s).abs() < 6e-4, "t={t}: {}", s_at(t));
        }
        // no event after 23: the curve stays flat to the last censoring
        assert!((s_at(35.0) - s_at(23.0)).abs() < 1e-15);
        assert_eq!(km[0].at_risk, 21);
    }

    #[test]
    fn censoring_is_not_counted_as_failure_or_success() {
        // all solved: the curve reaches 1; half censored at the budget: it stays at 0.5
        let all: Vec<_> = (1..=4).map(|t| o(t as f64, true)).collect();
        assert_eq!(kaplan_meier(&all).last().unwrap().solved_fraction, 1.0);
        let half = [o(1.0, true), o(2.0, true), o(10.0, false), o(10.0, false)];
        assert_eq!(kaplan_meier(&half).last().unwrap().solved_fraction, 0.5);
        // censored early, before others solve, shrinks the risk set: 1 - (1)(1-1/2) = 0.5 at t=3
        let early = [o(1.0, false), o(3.0, true), o(5.0, false)];
        assert_eq!(kaplan_meier(&early)[1].solved_fraction, 0.5);
    }
}
