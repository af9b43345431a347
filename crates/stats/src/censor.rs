//! Censoring. A run that never reaches threshold has no steps-to-threshold; dropping it would
//! make a bad configuration look good, so it enters the order statistics as `budget + 1`. The
//! median is then exact whenever fewer than half the runs fail, and when more than half fail it
//! is only known to exceed the budget, which is how it is printed (`>150000`).
//!
//! [`CensoredSample`] is the truthful representation beside it: a censored run is censored at
//! the steps it actually ran, and every figure reached by a censored value says so
//! ([`Bounded`]).

use super::bounded::Bounded;
use super::km::Observation;

/// One run's outcome as the statistics see it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Censored {
    /// Steps to threshold, or `None` if the run never got there within `budget`.
    pub steps: Option<u64>,
    /// The run's environment-step budget.
    pub budget: u64,
}

impl Censored {
    /// The value used in medians and tests: the steps, or budget + 1 for an unsolved run.
    pub fn value(&self) -> f64 {
        self.steps.unwrap_or(self.budget + 1) as f64
    }
}

/// The censored values of a set of runs, in the given order.
pub fn censored_values(runs: &[Censored]) -> Vec<f64> {
    runs.iter().map(Censored::value).collect()
}

/// How many runs reached threshold.
pub fn solved_count(runs: &[Censored]) -> usize {
    runs.iter().filter(|r| r.steps.is_some()).count()
}

/// The median as printed: `>budget` when more than half the runs are censored (the median
/// itself is then a censored value), else the number rounded to whole steps.
pub fn format_median(runs: &[Censored]) -> String {
    if runs.is_empty() {
        return "–".into();
    }
    let unsolved = runs.len() - solved_count(runs);
    if 2 * unsolved > runs.len() {
        let budget = runs.iter().map(|r| r.budget).max().unwrap_or(0);
        return format!(">{budget}");
    }
    format!("{:.0}", crate::median(&censored_values(runs)))
}

/// A sample of first passages as observed: each run either reached threshold at a step, or
/// was still unsolved when it stopped — censored at the steps it actually ran (146 updates of
/// 1024 steps = 149 504, not the nominal 150 000 budget), which is all that was observed.
///
/// Unlike [`Censored::value`] (budget + 1, kept for the figures already published), the
/// statistics here return [`Bounded`] figures: exact where no censored value reaches them, and
/// the one-sided bound they really are otherwise. The elements are [`Observation`]s, the same
/// representation Kaplan–Meier and the log-rank test use.
#[derive(Clone, Debug, PartialEq)]
pub struct CensoredSample {
    obs: Vec<Observation>,
}

impl CensoredSample {
    /// From (first-passage step if solved, environment steps the run actually took).
    pub fn from_runs(runs: impl IntoIterator<Item = (Option<u64>, u64)>) -> Self {
        let obs = runs
            .into_iter()
            .map(|(steps, run)| match steps {
                Some(s) => Observation { time: s as f64, event: true },
                None => Observation { time: run as f64, event: false },
            })
            .collect();
        CensoredSample { obs }
    }

    pub fn from_observations(obs: Vec<Observation>) -> Self {
        CensoredSample { obs }
    }

    pub fn observations(&self) -> &[Observation] {
        &self.obs
    }

    pub fn len(&self) -> usize {
        self.obs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.obs.is_empty()
    }

    /// How many runs reached threshold.
    pub fn solved(&self) -> usize {
        self.obs.iter().filter(|o| o.event).count()
    }

    /// The largest censoring step (the bound an unsolved run is printed against), if any run
    /// is censored.
    pub fn censoring_bound(&self) -> Option<f64> {
        self.obs.iter().filter(|o| !o.event).map(|o| o.time).max_by(f64::total_cmp)
    }

    /// Each run as a bounded value: exact steps, or "> steps run".
    pub fn bounded(&self) -> Vec<Bounded> {
        self.obs
            .iter()
            .map(|o| if o.event { Bounded::exact(o.time) } else { Bounded::greater(o.time) })
            .collect()
    }

    /// The q-quantile, numpy-linear like [`super::quantile()`]; a censored value at a weighed
    /// position makes it "> …" (see [`super::bounded`]).
    pub fn quantile(&self, q: f64) -> Bounded {
        super::bounded::quantile_bounded(&self.bounded(), q)
    }

    /// The median: exact when fewer than half the runs are censored (at a common bound), and a
    /// lower bound from exactly half on (for even n, "> (x + c)/2" averages the last solved
    /// run with the bound; beyond half, "> c").
    pub fn median(&self) -> Bounded {
        self.quantile(0.5)
    }

    /// [Q1, Q3], each marked if a censored value reaches it.
    pub fn iqr(&self) -> [Bounded; 2] {
        [self.quantile(0.25), self.quantile(0.75)]
    }

    /// The interquartile mean (⌊n/4⌋ dropped at each end, as [`super::iqm`]), "> …" as soon
    /// as one censored value is among the kept middle.
    pub fn iqm(&self) -> Bounded {
        super::bounded::iqm_bounded(&self.bounded())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn runs(v: &[Option<u64>]) -> Vec<Censored> {
        v.iter().map(|&steps| Censored { steps, budget: 150_000 }).collect()
    }

    #[test]
    fn censored_runs_count_as_budget_plus_one() {
        let r = runs(&[Some(100), None, Some(300)]);
        assert_eq!(censored_values(&r), vec![100.0, 150_001.0, 300.0]);
        assert_eq!(solved_count(&r), 2);
        assert_eq!(format_median(&r), "300");
        // exactly half censored: the median averages a real value and budget+1, still printed
        let half = runs(&[Some(100), None]);
        assert_eq!(format_median(&half), "75050");
        let most = runs(&[Some(100), None, None]);
        assert_eq!(format_median(&most), ">150000");
    }

    #[test]
    fn censored_sample_bounds_at_the_steps_run() {
        let run = 149_504;
        let s = CensoredSample::from_runs([(Some(100), run), (None, run), (Some(300), run)]);
        assert_eq!((s.len(), s.solved(), s.censoring_bound()), (3, 2, Some(149_504.0)));
        assert_eq!(s.median(), Bounded::exact(300.0));
        let half = CensoredSample::from_runs([(Some(100), run), (None, run)]);
        assert_eq!(format!("{:.0}", half.median()), "> 74802");
        let most = CensoredSample::from_runs([(Some(100), run), (None, run), (None, run)]);
        assert_eq!(format!("{:.0}", most.median()), "> 149504");
        // the IQR of the study's shape: the upper end interpolating into the bound is marked
        let mixed = CensoredSample::from_runs(
            (0..16).map(|i| (if i < 12 { Some(60_000 + 1000 * i) } else { None }, run)),
        );
        let [q1, q3] = mixed.iqr();
        assert!(q1.is_exact() && !q3.is_exact(), "{q1:?} {q3:?}");
        assert_eq!(format!("{:.0}", q3), format!("> {:.0}", 71_000.0 + 0.25 * (149_504.0 - 71_000.0)));
    }
}
