//! Censoring. A run that never reaches threshold has no steps-to-threshold; dropping it would
//! make a bad configuration look good, so it enters the order statistics as `budget + 1`. The
//! median is then exact whenever fewer than half the runs fail, and when more than half fail it
//! is only known to exceed the budget, which is how it is printed (`>150000`).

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
    format!("{:.0}", crate::stats::median(&censored_values(runs)))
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
}
