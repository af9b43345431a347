//! The demo stage of `reproduce`: the LQR bang-bang law and the worst and best PPO seeds of the
//! discrete baseline, each from the exact origin with θ̇₀ = 1.5 rad/s on CartPole-v1's plant,
//! drawn as animated SVGs into `RUNS/demo/` for the report to inline, and `RUNS/demo/picks.json`
//! saying which seeds were drawn and why.
//!
//! "Worst" and "best" are by each seed's critical θ̇₀ (the basin measure, not return, which is
//! 500 for all of them): from `compare.json` when there is one (its per-seed bisections), else
//! by bisecting each baseline checkpoint (seeds 0–15) here with `basin::bisect_study`, the same
//! bisection `compare` runs. The report only reads what this stage wrote.

use super::CompareReport;
use crate::render;
use polebench_core::rundir::{self, Read, RunDir, RunFile};
use polebench_core::{Error, Result};
use polebench_measure::basin::{self, Axis};
use polebench_plants::cartpole::CartPole;
use polebench_plants::cartpole::{Env, InitDist, Integrator, Params};
use polebench_study::plan::{Family, STUDY_SEEDS};
use serde::{Deserialize, Serialize};

/// The disturbance every demo starts from.
pub const THETA_DOT0: f64 = 1.5;

/// One seed's critical θ̇₀.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedCritical {
    pub seed: u64,
    #[serde(with = "polebench_core::io::float")]
    pub critical_theta_dot: f64,
}

/// What was chosen and from what (`demo/picks.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Picks {
    /// `polebench-demo-picks-1`; empty in files written before tags.
    #[serde(default)]
    pub format: String,
    /// "compare.json" or "bisection of the study's checkpoints".
    pub source: String,
    pub seeds: Vec<SeedCritical>,
    pub worst: u64,
    pub best: u64,
    #[serde(with = "polebench_core::io::float")]
    pub theta_dot0: f64,
}

impl polebench_core::rundir::Tagged for Picks {
    const SPEC: polebench_core::rundir::Spec = polebench_core::rundir::DEMO_PICKS;
    fn format_mut(&mut self) -> &mut String {
        &mut self.format
    }
}

impl Picks {
    /// The worst and best of `seeds` (ties: the lower seed), or `None` when there are none.
    pub fn choose(source: &str, seeds: Vec<SeedCritical>) -> Option<Picks> {
        let key = |s: &&SeedCritical| s.critical_theta_dot;
        let worst = seeds.iter().min_by(|a, b| key(a).total_cmp(&key(b)).then(a.seed.cmp(&b.seed)))?.seed;
        let best = seeds.iter().max_by(|a, b| key(a).total_cmp(&key(b)).then(b.seed.cmp(&a.seed)))?.seed;
        Some(Picks {
            format: rundir::DEMO_PICKS.format.into(),
            source: source.into(),
            seeds,
            worst,
            best,
            theta_dot0: THETA_DOT0,
        })
    }
}

/// Per-seed critical θ̇₀ of a comparison (an invalid bracket counts as 0, as in its medians).
pub fn from_compare(r: &CompareReport) -> Vec<SeedCritical> {
    let td = &r.critical.theta_dot.ppo;
    td.iter()
        .filter_map(|c| Some(SeedCritical { seed: c.seed?, critical_theta_dot: c.critical.unwrap_or(0.0) }))
        .collect()
}

/// Bisect every baseline checkpoint that exists (seeds 0–15).
pub fn by_bisection(runs: &RunDir) -> Result<Vec<SeedCritical>> {
    let p = Params::default();
    let mut out = Vec::new();
    for seed in STUDY_SEEDS {
        let path =
            runs.run_file(Family::Discrete.as_str(), rundir::BASELINE_CONFIG, seed, RunFile::Checkpoint);
        if !path.exists() {
            continue;
        }
        let policy = polebench_learn::ppo::load_checkpoint(&path)?;
        let b = basin::bisect_study(&policy, &CartPole::new(p, Integrator::Explicit), Axis::ThetaDot);
        // An invalid bracket (fails at 0) counts as 0: the policy cannot take any kick.
        out.push(SeedCritical { seed, critical_theta_dot: b.critical.unwrap_or(0.0) });
    }
    Ok(out)
}

/// Choose the worst and best seeds: from `compare.json` if it is readable, else by bisection.
pub fn pick(runs: &RunDir) -> Result<Picks> {
    let from_file = match rundir::read::<CompareReport>(&runs.file(&rundir::COMPARE)) {
        Read::Found(r) => Picks::choose(rundir::COMPARE.file, from_compare(&r)),
        _ => None,
    };
    if let Some(p) = from_file {
        return Ok(p);
    }
    Picks::choose("bisection of the study's checkpoints", by_bisection(runs)?).ok_or_else(|| {
        Error::invalid(
            "run directory",
            format!(
                "{}: no baseline checkpoints (seed0–15.safetensors) to choose demo seeds from; run the discrete study first",
                runs.baseline_checkpoints().display()
            ),
        )
    })
}

/// One demo episode as an SVG document, and its one-line outcome.
pub fn episode_svg(controller: &dyn polebench_control::Controller) -> Result<(String, String)> {
    let mut env = Env::seeded(0).with_init(InitDist::Fixed([0.0; 4]));
    let traj = render::record(&mut env, controller, [0.0, 0.0, 0.0, THETA_DOT0])?;
    Ok((render::svg::animation(&traj), traj.summary()))
}

/// Render the three demos into `RUNS/demo/` and write `picks.json`; returns what was written,
/// one line each. The PPO pair is skipped (and said so) when there are no baseline checkpoints.
pub fn write(runs: &RunDir) -> Result<Vec<String>> {
    let [lqr_name, worst_name, best_name] = rundir::DEMO_NAMES;
    let lqr = polebench_control::lqr::reference_bang_bang();
    let (svg, line) = episode_svg(&lqr)?;
    polebench_core::io::write_atomic(&runs.demo_svg(lqr_name), svg.as_bytes())?;
    let mut lines = vec![line];
    let picks = match pick(runs) {
        Ok(p) => p,
        Err(e) => {
            lines.push(format!("PPO demos skipped: {e}"));
            return Ok(lines);
        }
    };
    for (name, seed) in [(worst_name, picks.worst), (best_name, picks.best)] {
        let path =
            runs.run_file(Family::Discrete.as_str(), rundir::BASELINE_CONFIG, seed, RunFile::Checkpoint);
        let policy = polebench_learn::ppo::load_checkpoint(&path)?;
        let (svg, line) = episode_svg(&policy)?;
        polebench_core::io::write_atomic(&runs.demo_svg(name), svg.as_bytes())?;
        lines.push(format!("{name}: {line}"));
    }
    polebench_core::io::write_json(&runs.demo_picks(), &picks)?;
    Ok(lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worst_and_best_by_critical_value_ties_to_the_lower_seed() {
        let s = |seed, v| SeedCritical { seed, critical_theta_dot: v };
        let p = Picks::choose("x", vec![s(4, 1.2), s(1, 2.4), s(2, 1.2), s(7, 2.4)]).unwrap();
        assert_eq!((p.worst, p.best), (2, 1));
        assert!(Picks::choose("x", vec![]).is_none());
        let back: Picks = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
        let legacy = r#"{"source":"compare.json","seeds":[{"seed":0,"critical_theta_dot":1.5}],"worst":0,"best":0,"theta_dot0":1.5}"#;
        assert_eq!(serde_json::from_str::<Picks>(legacy).unwrap().format, "");
    }
}
