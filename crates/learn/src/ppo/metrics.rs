//! What a run records: the moving window of finished-episode returns that decides
//! steps-to-threshold, and one row of diagnostics per update (written as CSV).

use serde::{Deserialize, Serialize};

/// Finished training episodes and the first global step at which the mean return of the last
/// `window` of them reached the threshold. The check runs after every finished episode, with
/// the global step counted at the end of the vectorised step in which the episode finished
/// (`num_envs` steps per vectorised step, as CleanRL counts); a full window is required.
#[derive(Clone, Debug)]
pub struct EpisodeLog {
    window: usize,
    threshold: f64,
    recent: Vec<f64>,
    next: usize,
    pub episodes: u64,
    pub steps_to_threshold: Option<u64>,
}

impl EpisodeLog {
    pub fn new(window: usize, threshold: f64) -> Self {
        EpisodeLog {
            window,
            threshold,
            recent: Vec::with_capacity(window),
            next: 0,
            episodes: 0,
            steps_to_threshold: None,
        }
    }

    /// Record an episode that finished by global step `step`.
    pub fn finish(&mut self, ret: f64, step: u64) {
        if self.recent.len() < self.window {
            self.recent.push(ret);
        } else {
            self.recent[self.next] = ret;
        }
        self.next = (self.next + 1) % self.window;
        self.episodes += 1;
        if self.steps_to_threshold.is_none() {
            if let Some(m) = self.mean() {
                if m >= self.threshold {
                    self.steps_to_threshold = Some(step);
                }
            }
        }
    }

    /// Mean of the window, once it is full (summed afresh: no drift from running sums).
    pub fn mean(&self) -> Option<f64> {
        (self.recent.len() == self.window).then(|| self.recent.iter().sum::<f64>() / self.window as f64)
    }
}

/// Diagnostics of one update (averages over all its minibatches).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UpdateMetrics {
    pub update: usize,
    pub global_step: u64,
    pub learning_rate: f64,
    pub policy_loss: f64,
    pub value_loss: f64,
    pub entropy: f64,
    pub approx_kl: f64,
    pub clip_frac: f64,
    pub explained_variance: f64,
    pub grad_norm: f64,
    pub episodes: u64,
    /// Mean return of the last `window` finished episodes (None until the window is full).
    pub mean_return: Option<f64>,
    /// Environment steps per second of wall time since the start (the only wall-clock column).
    pub steps_per_s: f64,
}

/// The per-update rows as CSV, header first.
pub fn to_csv(rows: &[UpdateMetrics]) -> String {
    let mut s = String::from(
        "update,global_step,learning_rate,policy_loss,value_loss,entropy,approx_kl,clip_frac,explained_variance,grad_norm,episodes,mean_return,steps_per_s\n",
    );
    for r in rows {
        let mr = r.mean_return.map(|m| m.to_string()).unwrap_or_default();
        s.push_str(&format!(
            "{},{},{:e},{},{},{},{},{},{},{},{},{},{:.1}\n",
            r.update,
            r.global_step,
            r.learning_rate,
            r.policy_loss,
            r.value_loss,
            r.entropy,
            r.approx_kl,
            r.clip_frac,
            r.explained_variance,
            r.grad_norm,
            r.episodes,
            mr,
            r.steps_per_s
        ));
    }
    s
}

/// Whether the clip never engaged (printed clip fraction 0.000 on every update): such a run is
/// A2C with extra arithmetic, not PPO.
pub fn clip_never_engaged(rows: &[UpdateMetrics]) -> bool {
    !rows.is_empty() && rows.iter().all(|r| r.clip_frac < 0.0005)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_needs_a_full_window_and_records_the_first_step() {
        let mut log = EpisodeLog::new(3, 10.0);
        log.finish(500.0, 8);
        log.finish(500.0, 16);
        assert_eq!(log.steps_to_threshold, None);
        log.finish(1.0, 24); // mean 333.7
        assert_eq!(log.steps_to_threshold, Some(24));
        log.finish(0.0, 32);
        assert_eq!(log.steps_to_threshold, Some(24));
        assert_eq!(log.mean(), Some((500.0 + 1.0 + 0.0) / 3.0));
    }
}
