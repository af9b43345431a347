//! The CartPole-v1 figure `bench env` compares against: gymnasium's own environment, stepped
//! in this run when a Python with gymnasium can be found, else a recorded figure that says
//! where and when it was measured (a ratio against a number from another machine or day must
//! not read as if it were measured here).

use std::process::Command;

/// gymnasium 1.4's raw CartPole-v1 step (the unwrapped environment, random actions, resets
/// included), recorded in one quiet session on a 2-core AVX-512 Xeon of the kind this project
/// is measured on (issue 17, December 2026). Used only when gymnasium cannot be run here.
pub const RECORDED_STEPS_PER_S: f64 = 150_000.0;

/// Where [`RECORDED_STEPS_PER_S`] comes from, as printed beside it.
pub const RECORDED_SOURCE: &str = "gymnasium 1.4 CartPole-v1 raw step, recorded in one quiet session on a \
2-core AVX-512 Xeon of this project's machine kind (issue 17, December 2026), not on this machine now";

/// The interpreter tried first (then `python3`, then `python`).
pub const PYTHON_VAR: &str = "POLEBENCH_PYTHON";

/// The figure a ratio was taken against.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Reference {
    pub steps_per_s: f64,
    /// What was measured, where and when (or why it was not measured now).
    pub source: String,
    /// Measured in this run, on this machine.
    pub measured_now: bool,
}

/// Steps gymnasium's unwrapped environment argv[2] with uniformly random actions (drawn
/// beforehand: Python ints for a discrete space, float32 arrays for a box), resetting at every
/// termination, for at least argv[1] seconds; prints version, steps, seconds.
const SCRIPT: &str = r#"
import random, sys, time
import gymnasium as gym
env = gym.make(sys.argv[2]).unwrapped
env.reset(seed=0)
rng = random.Random(0)
space = env.action_space
if hasattr(space, "n"):
    acts = [rng.randrange(int(space.n)) for _ in range(4096)]
else:
    import numpy as np
    lo, hi = float(space.low[0]), float(space.high[0])
    acts = [np.array([rng.uniform(lo, hi)], dtype=np.float32) for _ in range(4096)]
limit, steps, t0 = float(sys.argv[1]), 0, time.perf_counter()
while True:
    for a in acts:
        if env.step(a)[2]:
            env.reset()
    steps += len(acts)
    el = time.perf_counter() - t0
    if el >= limit:
        break
print(gym.__version__, steps, el)
"#;

/// gymnasium's CartPole-v1 step rate measured now for about `seconds`, or why it could not be.
pub fn measure_gymnasium(seconds: f64) -> Result<Reference, String> {
    measure_gymnasium_env("CartPole-v1", seconds)
}

/// gymnasium's step rate of environment `id` measured now for about `seconds`, or why it could
/// not be: the first of [`PYTHON_VAR`], `python3`, `python` that runs and imports gymnasium.
pub fn measure_gymnasium_env(id: &str, seconds: f64) -> Result<Reference, String> {
    let mut tried = Vec::new();
    let from_env = std::env::var(PYTHON_VAR).ok().filter(|p| !p.is_empty());
    for python in from_env.into_iter().chain(["python3".to_string(), "python".to_string()]) {
        match run(&python, id, seconds) {
            Ok((version, rate)) => {
                return Ok(Reference {
                    steps_per_s: rate,
                    source: format!(
                        "gymnasium {version} {id} raw step (unwrapped, random actions, resets included), \
                         measured now on this machine with `{python}`, one process"
                    ),
                    measured_now: true,
                })
            }
            Err(e) => tried.push(format!("{python}: {e}")),
        }
    }
    Err(tried.join("; "))
}

/// gymnasium measured now, else the recorded figure with the reason it was not measured.
pub fn reference(seconds: f64) -> Reference {
    measure_gymnasium(seconds).unwrap_or_else(|why| Reference {
        steps_per_s: RECORDED_STEPS_PER_S,
        source: format!("{RECORDED_SOURCE} (no Python with gymnasium found: {why})"),
        measured_now: false,
    })
}

fn run(python: &str, id: &str, seconds: f64) -> Result<(String, f64), String> {
    let out = Command::new(python)
        .args(["-c", SCRIPT, &seconds.to_string(), id])
        .output()
        .map_err(|e| format!("cannot run ({e})"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(err.trim().lines().last().unwrap_or("failed").to_string());
    }
    parse(&String::from_utf8_lossy(&out.stdout)).ok_or_else(|| "unexpected output".to_string())
}

/// `"<version> <steps> <seconds>"` → (version, steps/s).
fn parse(text: &str) -> Option<(String, f64)> {
    let mut it = text.split_whitespace();
    let version = it.next()?.to_string();
    let steps: f64 = it.next()?.parse().ok()?;
    let secs: f64 = it.next()?.parse().ok()?;
    (steps > 0.0 && secs > 0.0).then(|| (version, steps / secs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_is_parsed_and_a_missing_python_is_named() {
        assert_eq!(parse("1.4.0 8192 0.05\n"), Some(("1.4.0".into(), 8192.0 / 0.05)));
        assert_eq!(parse("1.4.0 0 0.05"), None);
        assert_eq!(parse("oops"), None);
        let e = run("/nonexistent/python-for-polebench", "CartPole-v1", 0.01).unwrap_err();
        assert!(e.starts_with("cannot run"), "{e}");
    }
}
