//! A state and a list of discrete actions from the text a user types (`polebench rollout
//! --state x,xd,th,thd --actions 0,1,…`, or any other front end's), refused with a message that
//! names the flag and the offending entry, never a panic (fuzzed in `tests/fuzz.rs`).

use super::State;
use polebench_core::{Error, Result};

/// Four comma-separated finite numbers `x,ẋ,θ,θ̇`.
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
        for bad in ["1,2,3", "1,2,3,4,5", "a,0,0,0", "nan,0,0,0", "1e999,0,0,0", ""] {
            assert!(parse_state(bad).unwrap_err().to_string().contains("--state"), "{bad}");
        }
        for bad in ["", " ", "2", "0,,1", "0,1,x"] {
            assert!(parse_actions(bad).unwrap_err().to_string().contains("--actions"), "{bad}");
        }
        let long = "9".repeat(100_000);
        assert!(parse_actions(&long).unwrap_err().to_string().len() < 200);
    }
}
