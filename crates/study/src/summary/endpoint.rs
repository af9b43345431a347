//! The second endpoint: the nominal check's first passage beside the 100-episode window's. The
//! window's mean of the last 100 training returns lags the policy by tens of thousands of steps
//! (its episodes were played by older policies); the nominal check (20 episodes of the current
//! stochastic policy from fixed CartPole-v1 starts after every update, robust training's check)
//! does not. Both are read from the same run files; runs written before the check have none and
//! are left out of this table (and counted as such).
//!
//! Per configuration: the censor-true median of each endpoint over the runs that have the check,
//! the nominal median's ratio to the baseline's (percentile bootstrap, stream 6000 + k), the
//! median lag (window − nominal, over runs where both passed), what the check cost in
//! environment steps, and the median greedy return with its difference from the baseline's.

use super::effects::LEVEL;
use crate::trainer::{NominalCheckRecord, RunRecord};
use polebench_stats::{self as stats, bootstrap::BOOTSTRAP_REPLICATES, Bounded, BoundedCi, CensoredSample};
use serde::{Deserialize, Serialize};

/// Nominal-median ratio of comparison k: stream 6000 + k (disjoint from [`super::effects`]'s).
const NOMINAL_RATIO_STREAM: u32 = 6_000;

/// One configuration's two endpoints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EndpointRow {
    pub config: String,
    /// Runs of this configuration on the study's seeds, and how many of them carry the check.
    pub runs: usize,
    pub checked: usize,
    /// Of the checked runs: how many passed the window, and the nominal check.
    pub window_solved: usize,
    pub nominal_solved: usize,
    /// Censor-true medians over the checked runs.
    pub window_median: Bounded,
    pub nominal_median: Bounded,
    /// Nominal median / the baseline's nominal median (not on the baseline's row).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_ratio: Option<BoundedCi>,
    /// Median of (window steps − nominal steps) over the runs where both passed.
    #[serde(with = "polebench_core::io::float")]
    pub lag_median: Option<f64>,
    /// Median environment steps the checks of one run took (outside the training budget).
    #[serde(with = "polebench_core::io::float")]
    pub check_env_steps_median: f64,
    /// Median greedy-evaluation return, and its difference from the baseline's.
    #[serde(with = "polebench_core::io::float")]
    pub greedy_return_median: f64,
    #[serde(default, skip_serializing_if = "Option::is_none", with = "polebench_core::io::float")]
    pub greedy_return_diff: Option<f64>,
}

/// The table, baseline first (present when any run carries the check).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Endpoint {
    /// Episodes per check and the mean return it must reach.
    pub episodes: usize,
    #[serde(with = "polebench_core::io::float")]
    pub threshold: f64,
    /// Runs on the study's seeds whose files predate the check (left out of the rows).
    pub unchecked: usize,
    pub rows: Vec<EndpointRow>,
}

/// The checked runs of a group, with their records.
fn checked<'a>(g: &[&'a RunRecord]) -> Vec<(&'a RunRecord, NominalCheckRecord)> {
    g.iter().filter_map(|r| Some((*r, NominalCheckRecord::of(r)?))).collect()
}

/// The nominal endpoint as observed: first passage, or censored where the run stopped.
fn nominal_sample(c: &[(&RunRecord, NominalCheckRecord)]) -> CensoredSample {
    CensoredSample::from_runs(c.iter().map(|(r, n)| (n.steps_to_threshold, r.env_steps)))
}

fn window_sample(c: &[(&RunRecord, NominalCheckRecord)]) -> CensoredSample {
    CensoredSample::from_runs(c.iter().map(|(r, _)| (r.steps_to_threshold, r.env_steps)))
}

fn greedy_median(c: &[(&RunRecord, NominalCheckRecord)]) -> f64 {
    stats::median(&c.iter().map(|(r, _)| r.greedy_eval_mean).collect::<Vec<_>>())
}

/// Median of window − nominal over runs where both endpoints were reached.
pub fn lag_median(c: &[(&RunRecord, NominalCheckRecord)]) -> Option<f64> {
    let lags: Vec<f64> = c
        .iter()
        .filter_map(|(r, n)| Some(r.steps_to_threshold? as f64 - n.steps_to_threshold? as f64))
        .collect();
    (!lags.is_empty()).then(|| stats::median(&lags))
}

/// One row; `base` is the baseline's checked runs and `k` numbers the comparison (None: the
/// baseline's own row).
fn row(
    config: &str,
    g: &[&RunRecord],
    base: &[(&RunRecord, NominalCheckRecord)],
    k: Option<u32>,
) -> Option<EndpointRow> {
    let c = checked(g);
    if c.is_empty() {
        return None;
    }
    let nominal = nominal_sample(&c);
    let window = window_sample(&c);
    let base_nominal = nominal_sample(base);
    let nominal_ratio = k.filter(|_| !base.is_empty()).map(|k| {
        // both samples are non-empty here
        let stream = NOMINAL_RATIO_STREAM + k;
        stats::median_ratio_ci_bounded(
            &nominal,
            &base_nominal,
            LEVEL,
            BOOTSTRAP_REPLICATES,
            super::STATS_SEED,
            stream,
        )
    });
    let costs: Vec<f64> = c.iter().map(|(_, n)| n.env_steps as f64).collect();
    let greedy = greedy_median(&c);
    Some(EndpointRow {
        config: config.into(),
        runs: g.len(),
        checked: c.len(),
        window_solved: window.solved(),
        nominal_solved: nominal.solved(),
        window_median: window.median(),
        nominal_median: nominal.median(),
        nominal_ratio,
        lag_median: lag_median(&c),
        check_env_steps_median: stats::median(&costs),
        greedy_return_median: greedy,
        greedy_return_diff: k.filter(|_| !base.is_empty()).map(|_| greedy - greedy_median(base)),
    })
}

/// The endpoint table for the baseline and each of `configs` (name, runs, comparison number),
/// or None when no run carries the check.
pub fn table(base: &[&RunRecord], configs: &[(String, Vec<&RunRecord>, u32)]) -> Option<Endpoint> {
    let b = checked(base);
    let mut rows: Vec<EndpointRow> = row(super::BASELINE, base, &b, None).into_iter().collect();
    rows.extend(configs.iter().filter_map(|(name, g, k)| row(name, g, &b, Some(*k))));
    if rows.is_empty() {
        return None;
    }
    let all = base.len() + configs.iter().map(|(_, g, _)| g.len()).sum::<usize>();
    let unchecked = all - rows.iter().map(|r| r.checked).sum::<usize>();
    let check = polebench_learn::ppo::settings::NominalCheck::default();
    Some(Endpoint { episodes: check.episodes, threshold: check.threshold, unchecked, rows })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(window: Option<u64>, nominal: Option<u64>, stopped: u64, greedy: f64) -> RunRecord {
        let spec = crate::plan::baseline(crate::Family::Discrete);
        RunRecord {
            format: 2,
            trainer: "t".into(),
            family: crate::Family::Discrete,
            config: spec.name.clone(),
            seed: 0,
            budget: 150_000,
            steps_to_threshold: window,
            solved: window.is_some(),
            greedy_eval_mean: greedy,
            env_steps: stopped,
            wall_s: 0.0,
            loadavg: None,
            spec,
            extra: serde_json::json!({ "nominal_check": NominalCheckRecord {
                steps_to_threshold: nominal, env_steps: 1000, wall_s: 0.0 } }),
            artifacts: Default::default(),
            checksum: None,
        }
    }

    /// Medians with censoring and the lag, against values worked by hand (numpy's type-7
    /// median of the observed values with a censored run at its bound, marked).
    #[test]
    fn medians_lag_and_differences_by_hand() {
        let base = [
            run(Some(60_000), Some(20_480), 60_000, 500.0),
            run(Some(50_000), Some(10_240), 50_000, 480.0),
            run(None, Some(30_720), 149_504, 300.0),
        ];
        let abl = [
            run(Some(80_000), None, 80_000, 400.0),
            run(None, None, 149_504, 200.0),
            run(Some(70_000), Some(40_960), 70_000, 450.0),
            run(Some(90_000), Some(51_200), 90_000, 420.0),
        ];
        let (b, a): (Vec<&RunRecord>, Vec<&RunRecord>) = (base.iter().collect(), abl.iter().collect());
        let t = table(&b, &[("x".into(), a, 0)]).unwrap();
        let (r0, r1) = (&t.rows[0], &t.rows[1]);
        // baseline: window 50000, 60000, >149504 → median 60000; nominal 10240, 20480, 30720
        assert_eq!(
            (r0.window_median, r0.nominal_median),
            (Bounded::exact(60_000.0), Bounded::exact(20_480.0))
        );
        // lags 39520, 39760 → 39640
        assert_eq!(r0.lag_median, Some(39_640.0));
        assert_eq!((r0.window_solved, r0.nominal_solved, r0.checked), (2, 3, 3));
        // ablation: nominal 40960, 51200, >80000, >149504 → median between 51200 and a bound
        assert_eq!(format!("{:.0}", r1.nominal_median), "> 65600");
        assert_eq!(r1.lag_median, Some((29_040.0 + 38_800.0) / 2.0));
        // greedy returns: 200, 400, 420, 450 → 410 against the baseline's 480
        assert_eq!(r1.greedy_return_diff, Some(410.0 - 480.0));
        assert!(r1.nominal_ratio.is_some() && r0.nominal_ratio.is_none());
        assert_eq!(r1.check_env_steps_median, 1000.0);
    }

    #[test]
    fn absent_without_any_checked_run() {
        let mut r = run(Some(1), Some(1), 1, 1.0);
        r.extra = serde_json::json!({});
        assert!(table(&[&r], &[]).is_none());
        // an ablation checked, the baseline not: its row alone, without a ratio, and the
        // baseline's run counted as unchecked
        let a = run(Some(1), Some(1), 1, 1.0);
        let t = table(&[&r], &[("x".into(), vec![&a], 0)]).unwrap();
        assert_eq!((t.rows.len(), t.unchecked), (1, 1));
        assert!(t.rows[0].nominal_ratio.is_none() && t.rows[0].greedy_return_diff.is_none());
    }
}
