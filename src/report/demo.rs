//! The demo episodes: the LQR bang-bang law and the worst and best PPO seeds of the discrete
//! baseline, each from the exact origin with θ̇₀ = 1.5 rad/s on CartPole-v1's plant, drawn as
//! animated SVGs into `RUNS/demo/` for the report to inline.
//!
//! "Worst" and "best" are by each seed's critical θ̇₀ (the basin measure, not return, which is
//! 500 for all of them). They come from `compare.json` when it lists per-seed critical values;
//! otherwise each baseline checkpoint (seeds 0–15) is bisected here with
//! `basin::bisect_study`, the same bisection the LQR baseline uses. `demo/picks.json` records
//! which source was used and every seed's value.

use crate::basin::{self, Axis};
use crate::plant::{Env, InitDist, Integrator, Params};
use crate::render;
use crate::study::plan::{BASELINE, STUDY_SEEDS};
use crate::{Error, Result};
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The disturbance every demo starts from.
pub const THETA_DOT0: f64 = 1.5;

/// One seed's critical θ̇₀.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeedCritical {
    pub seed: u64,
    pub critical_theta_dot: f64,
}

/// What was chosen and from what.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Picks {
    /// "compare.json" or "bisection of the study's checkpoints".
    pub source: String,
    pub seeds: Vec<SeedCritical>,
    pub worst: u64,
    pub best: u64,
    pub theta_dot0: f64,
}

/// Per-seed critical θ̇₀ from `compare.json`, if it has them: any array of objects each with a
/// `seed` and a numeric `critical_theta_dot` (or `theta_dot`, or `theta_dot.critical`); the
/// compare file's own `critical.theta_dot.ppo` first.
pub fn from_compare(doc: &Value) -> Option<Vec<SeedCritical>> {
    // `polebench-compare-1`: `critical.theta_dot.ppo[]` = {seed, critical, …}.
    if let Some(rows) = doc.pointer("/critical/theta_dot/ppo").and_then(Value::as_array) {
        let seeds: Option<Vec<SeedCritical>> = rows
            .iter()
            .map(|r| {
                Some(SeedCritical {
                    seed: r.get("seed")?.as_u64()?,
                    critical_theta_dot: r.get("critical")?.as_f64()?,
                })
            })
            .collect();
        if let Some(s) = seeds.filter(|s| s.len() >= 2) {
            return Some(s);
        }
    }
    let crit = |r: &Value| {
        r.get("critical_theta_dot")
            .and_then(Value::as_f64)
            .or_else(|| r.get("theta_dot").and_then(Value::as_f64))
            .or_else(|| r.pointer("/theta_dot/critical").and_then(Value::as_f64))
    };
    let hit = crate::report::sections::shapes::find_all(doc, &|v| {
        matches!(v, Value::Array(a) if a.len() >= 2
            && a.iter().all(|r| r.get("seed").and_then(Value::as_u64).is_some() && crit(r).is_some()))
    });
    let (_, rows) = hit.first()?;
    Some(
        rows.as_array()?
            .iter()
            .filter_map(|r| {
                Some(SeedCritical { seed: r.get("seed")?.as_u64()?, critical_theta_dot: crit(r)? })
            })
            .collect(),
    )
}

/// The baseline checkpoint of `seed` under `runs`.
pub fn checkpoint(runs: &Path, seed: u64) -> PathBuf {
    runs.join("study/discrete").join(BASELINE).join(format!("seed{seed}.safetensors"))
}

/// Bisect every baseline checkpoint that exists (seeds 0–15).
pub fn by_bisection(runs: &Path) -> Result<Vec<SeedCritical>> {
    let p = Params::default();
    let mut out = Vec::new();
    for seed in STUDY_SEEDS {
        let path = checkpoint(runs, seed);
        if !path.exists() {
            continue;
        }
        let policy = crate::ppo::load_checkpoint(&path)?;
        let b = basin::bisect_study(&policy, &p, Integrator::Explicit, Axis::ThetaDot);
        // An invalid bracket (fails at 0) counts as 0: the policy cannot take any kick.
        out.push(SeedCritical { seed, critical_theta_dot: b.critical.unwrap_or(0.0) });
    }
    Ok(out)
}

/// Choose the worst and best seeds (ties: the lower seed).
pub fn pick(runs: &Path) -> Result<Picks> {
    let compare = crate::io::read_json::<Value>(&runs.join("compare.json")).ok();
    let (source, seeds) = match compare.as_ref().and_then(from_compare) {
        Some(s) if !s.is_empty() => ("compare.json".to_string(), s),
        _ => ("bisection of the study's checkpoints".to_string(), by_bisection(runs)?),
    };
    // Ties go to the lower seed either way.
    let worst = seeds
        .iter()
        .min_by(|a, b| a.critical_theta_dot.total_cmp(&b.critical_theta_dot).then(a.seed.cmp(&b.seed)))
        .map(|s| s.seed);
    let best = seeds
        .iter()
        .max_by(|a, b| a.critical_theta_dot.total_cmp(&b.critical_theta_dot).then(b.seed.cmp(&a.seed)))
        .map(|s| s.seed);
    match (worst, best) {
        (Some(worst), Some(best)) => Ok(Picks { source, seeds, worst, best, theta_dot0: THETA_DOT0 }),
        _ => Err(Error::invalid(
            "run directory",
            format!(
                "{}: no baseline checkpoints (seed0–15.safetensors) to choose demo seeds from; run the discrete study first",
                runs.join("study/discrete").join(BASELINE).display()
            ),
        )),
    }
}

/// One demo episode as an SVG document, and its one-line outcome.
pub fn episode_svg(controller: &dyn crate::control::Controller) -> Result<(String, String)> {
    let mut env = Env::seeded(0).with_init(InitDist::Fixed([0.0; 4]));
    let traj = render::record(&mut env, controller, [0.0, 0.0, 0.0, THETA_DOT0])?;
    Ok((render::svg::animation(&traj), traj.summary()))
}

/// Render the three demos into `RUNS/demo/` and return what was written, one line each. The
/// PPO pair is skipped (and said so) when there are no baseline checkpoints yet.
pub fn write(runs: &Path) -> Result<Vec<String>> {
    let dir = runs.join("demo");
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let mut lines = Vec::new();
    let lqr = crate::lqr::design(&Params::default(), &crate::lqr::Weights::identity()).bang_bang();
    let (svg, line) = episode_svg(&lqr)?;
    crate::io::write_atomic(&dir.join("lqr.svg"), svg.as_bytes())?;
    lines.push(line);
    // Without checkpoints (no study yet) the LQR episode still renders; the PPO pair waits.
    let picks = match pick(runs) {
        Ok(p) => p,
        Err(e) => {
            lines.push(format!("PPO demos skipped: {e}"));
            return Ok(lines);
        }
    };
    for (name, seed) in [("ppo_worst", picks.worst), ("ppo_best", picks.best)] {
        let policy = crate::ppo::load_checkpoint(&checkpoint(runs, seed))?;
        let (svg, line) = episode_svg(&policy)?;
        crate::io::write_atomic(&dir.join(format!("{name}.svg")), svg.as_bytes())?;
        lines.push(format!("{name}: {line}"));
    }
    crate::io::write_json(&dir.join("picks.json"), &picks)?;
    Ok(lines)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn per_seed_criticals_are_found_in_a_compare_file() {
        let doc = json!({"ppo": {"per_seed": [
            {"seed": 0, "critical_theta_dot": 1.2}, {"seed": 1, "critical_theta_dot": 2.4}, {"seed": 2, "critical_theta_dot": 1.2}
        ]}});
        let s = from_compare(&doc).unwrap();
        assert_eq!(s.len(), 3);
        assert_eq!(s[1], SeedCritical { seed: 1, critical_theta_dot: 2.4 });
        assert!(from_compare(&json!({"rows": [{"seed": 0}]})).is_none());
        // The real compare file: critical.theta_dot.ppo, not the stochastic rows beside it.
        let real = json!({"critical": {"theta_dot": {"ppo": [{"seed": 2, "critical": 0.5}, {"seed": 13, "critical": 1.85}]}},
            "stochastic": {"ppo": [{"seed": 2, "theta_dot": {"critical": 9.0}}, {"seed": 13, "theta_dot": {"critical": 9.0}}]}});
        assert_eq!(from_compare(&real).unwrap()[1], SeedCritical { seed: 13, critical_theta_dot: 1.85 });
    }
}
