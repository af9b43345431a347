//! A state and a list of discrete actions from the text a user types (`polebench rollout
//! --state x,xd,th,thd --actions 0,1,…`, or any other front end's), refused with a message that
//! names the flag and the offending entry, never a panic (fuzzed in `tests/fuzz.rs`).

use super::State;
use polebench_core::{Error, Result};

/// The largest magnitude of any component of a state a user gives polebench (a start, a state
/// to act on, a training run's start distribution), in SI units. Every quantity a step computes from it (θ̇² in the pole's equation,
/// the next state) and every figure written of it stays finite and far from overflow, so an
/// episode, a drawing and a table of it all parse back. CartPole-v1 ends an episode at
/// |x| > 2.4 m or |θ| > 12°, so a start this far out is over at its first step anyway.
pub const STATE_BOUND: f64 = 1000.0;

/// Refuse a state with a component outside ±[`STATE_BOUND`] (or not finite), naming `what`.
pub fn check_state(what: &str, s: &State) -> Result<()> {
    const NAMES: [&str; 4] = ["x", "x_dot", "theta", "theta_dot"];
    match s.iter().position(|v| v.is_nan() || v.abs() > STATE_BOUND) {
        None => Ok(()),
        Some(i) => Err(Error::invalid(
            what.to_string(),
            format!(
                "{} = {} is outside ±{}, the bound of every given state",
                NAMES[i],
                polebench_core::fmt::num(s[i]),
                polebench_core::fmt::num(STATE_BOUND)
            ),
        )),
    }
}

/// Four comma-separated finite numbers `x,ẋ,θ,θ̇`, each within ±[`STATE_BOUND`].
pub fn parse_state(text: &str) -> Result<State> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 4 {
        return Err(Error::invalid(
            "--state",
            format!("needs 4 comma-separated values (x,xd,th,thd), got {} in '{}'", parts.len(), clip(text)),
        ));
    }
    let mut s = [0.0; 4];
    for (slot, part) in s.iter_mut().zip(&parts) {
        let v: f64 = part
            .parse()
            .map_err(|_| Error::invalid("--state", format!("value '{}' is not a number", clip(part))))?;
        if !v.is_finite() {
            return Err(Error::invalid("--state", format!("value '{}' is not finite", clip(part))));
        }
        *slot = v;
    }
    check_state("--state", &s)?;
    Ok(s)
}

/// Comma-separated actions, each 0 (push −x) or 1 (push +x); at least one.
pub fn parse_actions(text: &str) -> Result<Vec<u8>> {
    if text.trim().is_empty() {
        return Err(Error::invalid("--actions", "is empty: give at least one action (0 or 1)"));
    }
    text.split(',')
        .map(str::trim)
        .enumerate()
        .map(|(i, a)| match a {
            "0" => Ok(0),
            "1" => Ok(1),
            other => {
                Err(Error::invalid("--actions", format!("entry {i} is '{}' (expected 0 or 1)", clip(other))))
            }
        })
        .collect()
}

/// At most 40 characters of what the user typed, for a one-line message.
fn clip(s: &str) -> String {
    match s.char_indices().nth(40) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_and_actions_parse_or_are_named() {
        assert_eq!(parse_state(" 0.1, -2,0 ,3e-1").unwrap(), [0.1, -2.0, 0.0, 0.3]);
        assert_eq!(parse_actions("0,1, 1").unwrap(), vec![0, 1, 1]);
        assert_eq!(parse_state("1000,-1000,0,0").unwrap(), [1e3, -1e3, 0.0, 0.0]);
        for bad in [
            "1,2,3",
            "1,2,3,4,5",
            "a,0,0,0",
            "nan,0,0,0",
            "1e999,0,0,0",
            "",
            "0,0,0,1.7976931348623157e308",
            "0,1000.001,0,0",
        ] {
            assert!(parse_state(bad).unwrap_err().to_string().contains("--state"), "{bad}");
        }
        for bad in ["", " ", "2", "0,,1", "0,1,x"] {
            assert!(parse_actions(bad).unwrap_err().to_string().contains("--actions"), "{bad}");
        }
        let long = "9".repeat(100_000);
        assert!(parse_actions(&long).unwrap_err().to_string().len() < 200);
    }
}
