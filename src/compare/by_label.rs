//! Each policy's own figures, keyed by its label: what `compare --json` readers look up when
//! they compared their own files (`--policy F --label NAME`) and want NAME's numbers without
//! indexing the per-phase arrays. Every value is copied from the phases' results; nothing here
//! measures. `input` says what the file was and how it was read (output kind, normalisation).

use super::CompareReport;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What file a policy came from and how its outputs became actions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Input {
    pub file: String,
    /// `"polebench checkpoint"` or `"onnx"`.
    pub format: String,
    /// `logits`, `q_values`, `action` (force = 10·clip(a, −1, 1)) or `tanh_mean` (10·tanh(a)).
    pub output: String,
    /// The output rule in words.
    pub rule: String,
    pub normalisation: String,
    /// The loader's one-line description of the file.
    pub describe: String,
}

impl Input {
    /// The description of a loaded policy file.
    pub fn of(p: &polebench_learn::policy::PolicyFile) -> Input {
        let readout = p.readout();
        Input {
            file: p.path().display().to_string(),
            format: if p.checkpoint().is_some() { "polebench checkpoint" } else { "onnx" }.into(),
            output: readout.as_str().into(),
            rule: readout.describe(),
            normalisation: p.normalisation(),
            describe: p.describe(),
        }
    }
}

/// One policy's figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    pub seed: Option<u64>,
    pub input: Option<Input>,
    #[serde(with = "polebench_core::io::float")]
    pub nominal_mean: f64,
    #[serde(with = "polebench_core::io::float")]
    pub nominal_min: f64,
    #[serde(with = "polebench_core::io::float")]
    pub critical_theta_dot: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub critical_x_dot: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub roa_area: f64,
    #[serde(with = "polebench_core::io::float")]
    pub roa_ratio_to_lqr: Option<f64>,
    /// Failures at each of `options.widths`, out of `options.widened_episodes`.
    pub widened_failures: Vec<u32>,
    /// Stochastic-basin critical values, for checkpoints (an imported file is greedy only).
    #[serde(with = "polebench_core::io::float")]
    pub stochastic_theta_dot: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub stochastic_x_dot: Option<f64>,
}

/// Every policy's figures by label, from a finished report (`inputs` as loaded, by label).
pub fn figures(r: &CompareReport, inputs: &BTreeMap<String, Input>) -> BTreeMap<String, Figures> {
    r.nominal
        .ppo
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let stoch = r.stochastic.ppo.iter().find(|s| s.label == n.label);
            let f = Figures {
                seed: n.seed,
                input: inputs.get(&n.label).cloned(),
                nominal_mean: n.stats.mean,
                nominal_min: n.stats.min,
                critical_theta_dot: r.critical.theta_dot.ppo[i].critical,
                critical_x_dot: r.critical.x_dot.ppo[i].critical,
                roa_area: r.roa.ppo[i].area,
                roa_ratio_to_lqr: r.roa.ppo[i].ratio_to_lqr,
                widened_failures: r.widened.iter().map(|w| w.ppo[i]).collect(),
                stochastic_theta_dot: stoch.and_then(|s| s.theta_dot.stochastic),
                stochastic_x_dot: stoch.and_then(|s| s.x_dot.stochastic),
            };
            (n.label.clone(), f)
        })
        .collect()
}
