//! The reference CartPole-v1 trajectories (recorded from the Python implementation, stored in
//! `tests/fixtures/`) and the golden trajectory, parsed for bit-exact comparison.

use crate::cartpole::State;
use polebench_core::{Error, Result};
use serde::Deserialize;

/// The reference file, compiled in so that `verify` needs nothing at run time.
pub const REFERENCE_JSON: &str = include_str!("../../../../tests/fixtures/cartpole_v1_trajectories.json");

/// Our own regression fixture: 201 states generated once by [`super::env::golden_states`].
pub const GOLDEN_JSON: &str = include_str!("../../../../tests/fixtures/golden_trajectory.json");

#[derive(Deserialize)]
struct RefFloat {
    repr: String,
    hex: String,
}

#[derive(Deserialize)]
struct RefCase {
    name: String,
    init_state: Vec<RefFloat>,
    actions: Vec<u8>,
    states_after_step: Vec<Vec<RefFloat>>,
    terminated_flag: Vec<bool>,
    obs_float32_repr: Vec<Vec<String>>,
}

#[derive(Deserialize)]
struct RefFile {
    cases: Vec<RefCase>,
}

/// One recorded reference trajectory.
pub struct ReferenceCase {
    pub name: String,
    pub init: State,
    pub actions: Vec<u8>,
    /// `states[t]` is the state after `actions[t]`.
    pub states: Vec<State>,
    pub terminated: Vec<bool>,
    /// The float32 observation the reference returned after each step.
    pub obs_f32: Vec<[f32; 4]>,
}

/// Parse a C99 hexadecimal float such as `-0x1.8f9c18f9c18fap-3` exactly.
pub fn parse_hex_float(s: &str) -> Option<f64> {
    let (neg, rest) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s),
    };
    let rest = rest.strip_prefix("0x")?;
    let (mantissa, exp) = rest.split_once('p')?;
    let exp: i32 = exp.parse().ok()?;
    let (int_part, frac_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let lead = u64::from_str_radix(int_part, 16).ok()?;
    if frac_part.len() > 13 || lead > 1 {
        return None;
    }
    let frac = if frac_part.is_empty() {
        0
    } else {
        u64::from_str_radix(frac_part, 16).ok()? << (4 * (13 - frac_part.len()))
    };
    let value = if lead == 0 && frac == 0 {
        0.0
    } else if lead == 0 {
        // Subnormal, as Python prints them: 0x0.<frac>p-1022.
        (frac as f64) * 2f64.powi(exp - 52)
    } else {
        let bits = (((exp + 1023) as u64) << 52) | frac;
        if !(1..=2046).contains(&(exp + 1023)) {
            return None;
        }
        f64::from_bits(bits)
    };
    Some(if neg { -value } else { value })
}

fn exact(v: &RefFloat, case: &str) -> Result<f64> {
    let corrupt = |d: String| Error::Corrupt {
        path: "tests/fixtures/cartpole_v1_trajectories.json".into(),
        detail: format!("case {case}: {d}"),
    };
    let from_hex = parse_hex_float(&v.hex).ok_or_else(|| corrupt(format!("bad hex float {}", v.hex)))?;
    let from_repr: f64 = v.repr.parse().map_err(|_| corrupt(format!("bad float {}", v.repr)))?;
    if from_hex.to_bits() != from_repr.to_bits() {
        return Err(corrupt(format!("repr {} and hex {} disagree", v.repr, v.hex)));
    }
    Ok(from_hex)
}

fn state(v: &[RefFloat], case: &str) -> Result<State> {
    if v.len() != 4 {
        return Err(Error::Corrupt {
            path: "tests/fixtures/cartpole_v1_trajectories.json".into(),
            detail: format!("case {case}: state with {} components", v.len()),
        });
    }
    Ok([exact(&v[0], case)?, exact(&v[1], case)?, exact(&v[2], case)?, exact(&v[3], case)?])
}

/// Every reference trajectory in the compiled-in fixture.
pub fn reference_cases() -> Result<Vec<ReferenceCase>> {
    let file: RefFile = serde_json::from_str(REFERENCE_JSON).map_err(|e| Error::Corrupt {
        path: "tests/fixtures/cartpole_v1_trajectories.json".into(),
        detail: e.to_string(),
    })?;
    file.cases
        .into_iter()
        .map(|c| {
            let states = c.states_after_step.iter().map(|s| state(s, &c.name)).collect::<Result<Vec<_>>>()?;
            let obs_f32 = c
                .obs_float32_repr
                .iter()
                .map(|o| {
                    let mut out = [0f32; 4];
                    for (slot, text) in out.iter_mut().zip(o) {
                        *slot = text.parse().map_err(|_| Error::Corrupt {
                            path: "tests/fixtures/cartpole_v1_trajectories.json".into(),
                            detail: format!("case {}: bad float32 {text}", c.name),
                        })?;
                    }
                    Ok(out)
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(ReferenceCase {
                init: state(&c.init_state, &c.name)?,
                name: c.name,
                actions: c.actions,
                states,
                terminated: c.terminated_flag,
                obs_f32,
            })
        })
        .collect()
}

/// The golden trajectory's fixture file: seed, actions, and states as exact bit patterns.
#[derive(serde::Serialize, Deserialize)]
pub struct GoldenFile {
    pub description: String,
    pub seed: u64,
    pub actions: Vec<u8>,
    /// Each state component as the hexadecimal bit pattern of its f64.
    pub states_bits: Vec<[String; 4]>,
}

/// Parse the compiled-in golden trajectory.
pub fn golden_fixture() -> Result<(GoldenFile, Vec<State>)> {
    let corrupt =
        |d: String| Error::Corrupt { path: "tests/fixtures/golden_trajectory.json".into(), detail: d };
    let file: GoldenFile = serde_json::from_str(GOLDEN_JSON).map_err(|e| corrupt(e.to_string()))?;
    let states = file
        .states_bits
        .iter()
        .map(|s| {
            let mut out = [0.0; 4];
            for (slot, text) in out.iter_mut().zip(s) {
                let bits = u64::from_str_radix(text, 16).map_err(|_| corrupt(format!("bad bits {text}")))?;
                *slot = f64::from_bits(bits);
            }
            Ok(out)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((file, states))
}

#[cfg(test)]
mod tests {
    use super::parse_hex_float;

    #[test]
    fn hex_floats_parse_exactly() {
        assert_eq!(parse_hex_float("0x0.0p+0"), Some(0.0));
        assert_eq!(parse_hex_float("-0x1.8f9c18f9c18fap-3"), Some(-0.1951219512195122));
        assert_eq!(parse_hex_float("0x1.0p+0"), Some(1.0));
        assert_eq!(parse_hex_float("0x1.8p+1"), Some(3.0));
        assert_eq!(parse_hex_float("nonsense"), None);
    }
}
