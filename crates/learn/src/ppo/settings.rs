//! The training-distribution sections of a configuration beyond `init`, as data only
//! ([`Settings`], flattened into [`super::Config`]): a robust run's result file and checkpoint
//! hold them, and the checkpoint's checksum covers them, so where they are written is a file
//! contract. What they do is [`super::robust`]'s; where they enter training is
//! [`super::episodes`].

use polebench_core::fmt::num;
use polebench_core::{Error, Result};
use serde::{Deserialize, Serialize};

/// The training-distribution sections of a configuration beyond `init`, each absent by default
/// and then left out of the serialised form, so a default configuration (and every run file and
/// checkpoint holding one) is byte-for-byte what it was before they existed. Their meaning and
/// implementation are `crate::ppo::robust`'s.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curriculum: Option<Curriculum>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub push: Option<Push>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nominal_check: Option<NominalCheck>,
}

impl Settings {
    /// True when no section is set: CartPole-v1's episodes, which `ppo::train` runs itself.
    pub fn is_cartpole_v1(&self) -> bool {
        *self == Settings::default()
    }

    /// Check every section that is set; the error names the key.
    pub fn validate(&self) -> Result<()> {
        if let Some(c) = &self.curriculum {
            c.validate()?;
        }
        if let Some(p) = &self.push {
            p.validate()?;
        }
        if let Some(n) = &self.nominal_check {
            n.validate()?;
        }
        Ok(())
    }
}

/// Widen the training starts as the policy succeeds (the rule is [`crate::ppo::robust`]'s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curriculum {
    /// First width (0.05 is CartPole-v1's own distribution exactly).
    pub start: f64,
    pub step: f64,
    pub cap: f64,
    pub threshold: f64,
    pub min_episodes: usize,
    pub window: usize,
}

impl Default for Curriculum {
    fn default() -> Self {
        Curriculum { start: 0.05, step: 0.25, cap: 2.0, threshold: 475.0, min_episodes: 16, window: 100 }
    }
}

/// Random impulsive pushes during training episodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Push {
    /// Probability per step.
    pub prob: f64,
    /// Largest |Δθ̇| (rad/s).
    pub theta_dot: f64,
    /// Largest |Δẋ| (m/s).
    pub x_dot: f64,
}

/// The nominal steps-to-threshold measurement taken during robust training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalCheck {
    pub episodes: usize,
    pub threshold: f64,
}

impl Default for NominalCheck {
    fn default() -> Self {
        NominalCheck { episodes: 20, threshold: 475.0 }
    }
}

fn bad(key: &str, detail: String) -> Error {
    Error::invalid(format!("config key '{key}'"), detail)
}

fn finite_pos(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(key, format!("{} must be finite and > 0", num(v))))
    }
}

impl Curriculum {
    pub fn validate(&self) -> Result<()> {
        finite_pos("curriculum.start", self.start)?;
        finite_pos("curriculum.step", self.step)?;
        if !(self.cap.is_finite() && self.cap >= self.start) {
            return Err(bad(
                "curriculum.cap",
                format!("{} must be finite and ≥ start {}", num(self.cap), num(self.start)),
            ));
        }
        if !self.threshold.is_finite() {
            return Err(bad("curriculum.threshold", format!("{} is not finite", num(self.threshold))));
        }
        const MAX: usize = super::bounds::WINDOW;
        for (key, v) in [("curriculum.min_episodes", self.min_episodes), ("curriculum.window", self.window)] {
            if !(1..=MAX).contains(&v) {
                return Err(bad(key, format!("{v} is outside 1..={MAX}")));
            }
        }
        Ok(())
    }
}

impl Push {
    pub fn validate(&self) -> Result<()> {
        if !(self.prob.is_finite() && (0.0..=1.0).contains(&self.prob)) {
            return Err(bad("push.prob", format!("{} is outside [0, 1]", num(self.prob))));
        }
        for (k, v) in [("push.theta_dot", self.theta_dot), ("push.x_dot", self.x_dot)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(k, format!("{} must be finite and ≥ 0", num(v))));
            }
        }
        Ok(())
    }
}

impl NominalCheck {
    pub fn validate(&self) -> Result<()> {
        if self.episodes == 0 || self.episodes > 4096 {
            return Err(bad("nominal_check.episodes", format!("{} (expected 1..=4096)", self.episodes)));
        }
        if !self.threshold.is_finite() {
            return Err(bad("nominal_check.threshold", format!("{} is not finite", num(self.threshold))));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_settings_are_refused_in_a_few_characters() {
        let c = Curriculum { start: -1e300, ..Curriculum::default() };
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("-1.000e300 must be finite and > 0") && e.len() < 120, "{e}");
        let p = Push { prob: 1e300, theta_dot: 1.0, x_dot: 1.0 };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("1.000e300 is outside [0, 1]") && e.len() < 120, "{e}");
    }
}
