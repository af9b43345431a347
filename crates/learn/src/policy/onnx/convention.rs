//! The metadata half of the ONNX convention (the module doc of [`super`] states all of it):
//! which [`Readout`] the file declares, and the SB3 `VecNormalize` statistics, parsed from the
//! model's `metadata_props` strings and checked. Pure functions of the strings; every problem is
//! a one-line message saying which property and what was expected.

use crate::policy::{Readout, Squash};
use polebench_core::fmt::num;
use std::collections::BTreeMap;

/// `polebench.output`: what the single output is.
pub const OUTPUT_KEY: &str = "polebench.output";
/// `polebench.action_squash`: `clip` or `tanh`, for a `[batch, 1]` output (the zoo's spelling).
pub const SQUASH_KEY: &str = "polebench.action_squash";
/// The four `VecNormalize` properties, each a JSON value.
pub const NORM_KEYS: [&str; 4] = ["obs_mean", "obs_var", "clip_obs", "epsilon"];

/// SB3 `VecNormalize` observation statistics: `obs' = clip((obs − mean)/√(var + ε), −c, c)`,
/// evaluated in f64 on the f32 observation and cast back to f32, as SB3 does (its running mean
/// and variance are float64 arrays, so numpy promotes the float32 observation).
#[derive(Clone, Debug, PartialEq)]
pub struct ObsNorm {
    pub mean: [f64; 4],
    pub var: [f64; 4],
    pub clip_obs: f64,
    pub epsilon: f64,
}

impl ObsNorm {
    /// The normalised observation.
    pub fn apply(&self, obs: &mut [f32]) {
        for (i, o) in obs.iter_mut().enumerate() {
            let z = (*o as f64 - self.mean[i]) / (self.var[i] + self.epsilon).sqrt();
            *o = z.clamp(-self.clip_obs, self.clip_obs) as f32;
        }
    }
}

/// What the metadata declares, before the graph's output width is known.
#[derive(Clone, Debug, PartialEq)]
pub struct Declared {
    /// From `polebench.output` (and `polebench.action_squash`), if present.
    pub readout: Option<Readout>,
    pub norm: Option<ObsNorm>,
}

/// Parse the declared readout and normalisation from `props`.
pub fn declared(props: &BTreeMap<String, String>) -> Result<Declared, String> {
    Ok(Declared { readout: declared_readout(props)?, norm: obs_norm(props)? })
}

fn declared_readout(props: &BTreeMap<String, String>) -> Result<Option<Readout>, String> {
    let squash = match props.get(SQUASH_KEY).map(|s| s.trim()) {
        None => None,
        Some("clip") => Some(Squash::Clip),
        Some("tanh") => Some(Squash::Tanh),
        Some(other) => return Err(format!("metadata {SQUASH_KEY} = '{other}', expected clip or tanh")),
    };
    let readout = match props.get(OUTPUT_KEY).map(|s| s.trim()) {
        None => return Ok(squash.map(Readout::Action)),
        Some("logits") => Readout::Logits,
        Some("q_values") => Readout::QValues,
        Some("action") => Readout::Action(squash.unwrap_or(Squash::Clip)),
        Some("tanh_mean") => Readout::Action(Squash::Tanh),
        Some(other) => {
            return Err(format!(
                "metadata {OUTPUT_KEY} = '{other}', expected logits, q_values, action or tanh_mean"
            ))
        }
    };
    match (readout, squash) {
        (Readout::Logits | Readout::QValues, Some(_)) => {
            Err(format!("metadata {SQUASH_KEY} is set but {OUTPUT_KEY} = {} is discrete", readout.as_str()))
        }
        (Readout::Action(Squash::Tanh), Some(Squash::Clip)) => {
            Err(format!("metadata {OUTPUT_KEY} = tanh_mean contradicts {SQUASH_KEY} = clip"))
        }
        _ => Ok(Some(readout)),
    }
}

fn obs_norm(props: &BTreeMap<String, String>) -> Result<Option<ObsNorm>, String> {
    let present: Vec<&str> = NORM_KEYS.iter().copied().filter(|k| props.contains_key(*k)).collect();
    if present.is_empty() {
        return Ok(None);
    }
    if let Some(missing) = NORM_KEYS.iter().find(|k| !props.contains_key(**k)) {
        return Err(format!(
            "VecNormalize metadata needs all of {}; {missing} is missing",
            NORM_KEYS.join(", ")
        ));
    }
    let mean = vector(props, "obs_mean")?;
    let var = vector(props, "obs_var")?;
    let clip_obs = number(props, "clip_obs")?;
    let epsilon = number(props, "epsilon")?;
    if let Some(v) = var.iter().find(|v| **v < 0.0) {
        return Err(format!("metadata obs_var has {}, expected variances ≥ 0", num(*v)));
    }
    if clip_obs <= 0.0 || epsilon < 0.0 {
        return Err(format!(
            "metadata clip_obs = {}, epsilon = {}: expected clip_obs > 0, epsilon ≥ 0",
            num(clip_obs),
            num(epsilon)
        ));
    }
    if let Some(i) = (0..4).find(|&i| var[i] + epsilon <= 0.0) {
        return Err(format!("metadata obs_var[{i}] + epsilon = 0: the normalisation divides by zero"));
    }
    Ok(Some(ObsNorm { mean, var, clip_obs, epsilon }))
}

fn parse(props: &BTreeMap<String, String>, key: &str, expected: &str) -> Result<serde_json::Value, String> {
    let text = &props[key];
    serde_json::from_str(text).map_err(|_| {
        let shown: String = text.chars().take(40).collect();
        format!("metadata {key} = '{shown}', expected {expected}")
    })
}

fn finite(v: &serde_json::Value) -> Option<f64> {
    v.as_f64().filter(|x| x.is_finite())
}

fn vector(props: &BTreeMap<String, String>, key: &str) -> Result<[f64; 4], String> {
    const WHAT: &str = "a JSON array of 4 finite numbers";
    let bad =
        || format!("metadata {key} = '{}', expected {WHAT}", props[key].chars().take(40).collect::<String>());
    let v = parse(props, key, WHAT)?;
    let items = v.as_array().filter(|a| a.len() == 4).ok_or_else(bad)?;
    let mut out = [0.0; 4];
    for (slot, item) in out.iter_mut().zip(items) {
        *slot = finite(item).ok_or_else(bad)?;
    }
    Ok(out)
}

fn number(props: &BTreeMap<String, String>, key: &str) -> Result<f64, String> {
    const WHAT: &str = "a finite JSON number";
    finite(&parse(props, key, WHAT)?)
        .ok_or_else(|| format!("metadata {key} = '{}', expected {WHAT}", props[key]))
}

/// The readout for an output of `width` columns given what the metadata declared: a declared
/// readout must agree with the width; without one, 2 columns are read as logits (argmax, the
/// same action as Q-values) and 1 column as a raw action clipped to [−1, 1].
pub fn readout(width: usize, declared: Option<Readout>) -> Result<Readout, String> {
    let shape_says = match width {
        2 => Readout::Logits,
        1 => Readout::Action(Squash::Clip),
        w => {
            return Err(format!(
                "output has {w} columns, expected [batch, 2] (logits or Q-values) or [batch, 1] (a continuous action)"
            ))
        }
    };
    match declared {
        None => Ok(shape_says),
        Some(r) if r.width() == width => Ok(r),
        Some(r) => Err(format!(
            "metadata {OUTPUT_KEY} = {} needs an output [batch, {}], the graph's is [batch, {width}]",
            r.as_str(),
            r.width()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn props(pairs: &[(&str, &str)]) -> BTreeMap<String, String> {
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
    }

    #[test]
    fn declared_outputs_and_squash() {
        let r = |p: &[(&str, &str)]| declared(&props(p)).map(|d| d.readout);
        assert_eq!(r(&[]), Ok(None));
        assert_eq!(r(&[(OUTPUT_KEY, "q_values")]), Ok(Some(Readout::QValues)));
        assert_eq!(r(&[(OUTPUT_KEY, "action")]), Ok(Some(Readout::Action(Squash::Clip))));
        assert_eq!(
            r(&[(OUTPUT_KEY, "action"), (SQUASH_KEY, "tanh")]),
            Ok(Some(Readout::Action(Squash::Tanh)))
        );
        assert_eq!(r(&[(OUTPUT_KEY, "tanh_mean")]), Ok(Some(Readout::Action(Squash::Tanh))));
        assert!(r(&[(OUTPUT_KEY, "probs")]).unwrap_err().contains("expected logits, q_values"));
        assert!(r(&[(OUTPUT_KEY, "logits"), (SQUASH_KEY, "tanh")]).unwrap_err().contains("discrete"));
        assert!(r(&[(OUTPUT_KEY, "tanh_mean"), (SQUASH_KEY, "clip")]).unwrap_err().contains("contradicts"));
        assert!(r(&[(SQUASH_KEY, "sigmoid")]).unwrap_err().contains("clip or tanh"));
    }

    #[test]
    fn width_decides_when_nothing_is_declared_and_must_agree_otherwise() {
        assert_eq!(readout(2, None), Ok(Readout::Logits));
        assert_eq!(readout(1, None), Ok(Readout::Action(Squash::Clip)));
        assert_eq!(readout(2, Some(Readout::QValues)), Ok(Readout::QValues));
        assert!(readout(3, None).unwrap_err().contains("3 columns"));
        assert!(readout(1, Some(Readout::Logits)).unwrap_err().contains("[batch, 2]"));
    }

    #[test]
    fn vecnormalize_follows_sb3_and_refuses_bad_numbers() {
        let good = [
            ("obs_mean", "[0.1, -0.2, 0.01, 0.3]"),
            ("obs_var", "[1.5, 2.0, 0.01, 4.0]"),
            ("clip_obs", "10.0"),
            ("epsilon", "1e-08"),
        ];
        let n = declared(&props(&good)).unwrap().norm.unwrap();
        let mut obs = [1.0f32, 50.0, -2.0, 0.3];
        n.apply(&mut obs);
        let want0 = ((1.0f64 - 0.1) / (1.5f64 + 1e-8).sqrt()) as f32;
        assert_eq!(obs[0], want0);
        assert_eq!(obs[1], 10.0, "clipped at clip_obs");
        assert_eq!(obs[2], -10.0, "clipped at -clip_obs");
        // The f32 observation is promoted, not the f64 state: 0.3f32 − 0.3 is 1.2e−8, not 0.
        assert_eq!(obs[3], ((0.3f32 as f64 - 0.3) / (4.0f64 + 1e-8).sqrt()) as f32);
        assert_ne!(obs[3], 0.0);
        for (key, value, needle) in [
            ("obs_mean", "[0.1, 0.2, 0.3]", "4 finite numbers"),
            ("obs_mean", "[NaN, 0, 0, 0]", "4 finite numbers"),
            ("obs_var", "[1, 1, -1, 1]", "≥ 0"),
            ("clip_obs", "Infinity", "finite JSON number"),
            ("clip_obs", "\"ten\"", "finite JSON number"),
            ("epsilon", "-1", "epsilon ≥ 0"),
        ] {
            let mut p = props(&good);
            p.insert(key.into(), value.into());
            let e = declared(&p).unwrap_err();
            assert!(e.contains(needle) && e.contains(key), "{key} = {value}: {e}");
        }
        let mut p = props(&good);
        p.remove("epsilon");
        assert!(declared(&p).unwrap_err().contains("epsilon is missing"));
        let mut p = props(&good);
        p.insert("obs_var".into(), "[0, 1, 1, 1]".into());
        p.insert("epsilon".into(), "0".into());
        assert!(declared(&p).unwrap_err().contains("divides by zero"));
    }
}
