//! What `polebench serve` shows, without the web around it: the controllers of a run directory
//! with their region-of-attraction maps as `compare.json` holds them, and one episode of any of
//! them from any start, with the profile's disturbances, as its whole state trace.
//!
//! The episode runs on the plant the measurements run on: a [`PerturbedPlant`] of CartPole-v1
//! (explicit Euler, 500 steps) from the otherwise exact origin, observed, acted on and stepped as
//! the batched runner of the basin and the profile steps it. With every knob at its default the
//! perturbed plant is the plant itself, so an episode from a map's cell ends as that cell says
//! (a test walks every cell of LQR's map and of a seed's).

use crate::compare::load;
use polebench_control::Controller;
use polebench_core::rundir::{self, RunDir};
use polebench_core::{Error, Result};
use polebench_plants::cartpole::{env::MAX_EPISODE_STEPS, CartPole, Integrator, State};
use polebench_plants::{Perturbation, PerturbedPlant};
use serde::Serialize;
use std::path::Path;

/// One controller the page can run, with its map.
pub struct Entry {
    /// The id requests name it by (`lqr`, `ppo-seed-3`).
    pub id: String,
    pub label: String,
    /// `Send`, so that the server's blocking threads can share the catalogue.
    pub controller: Box<dyn Controller + Send>,
    /// `survive[j][i]`: whether the episode from (θ̇₀ = xs[i], ẋ₀ = ys[j]) lasts 500 steps.
    pub survive: Vec<Vec<bool>>,
}

/// The controllers of a run directory and the grid their maps share.
pub struct Catalogue {
    pub entries: Vec<Entry>,
    /// θ̇₀ (rad/s) of each map column and ẋ₀ (m/s) of each row.
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// The file the maps came from.
    pub source: String,
}

impl Catalogue {
    /// LQR (bang-bang, Q = I, R = 1, as `compare` runs it) and every PPO seed of `runs`'s
    /// `compare.json`, read from the baseline checkpoints `compare` read.
    pub fn open(runs: &Path) -> Result<Catalogue> {
        let rd = RunDir::new(runs);
        let path = rd.file(&rundir::COMPARE);
        let report: crate::compare::CompareReport = rundir::require(&path)?;
        let roa = &report.roa;
        let lqr = polebench_control::lqr::reference_bang_bang();
        let mut entries = vec![Entry {
            id: "lqr".into(),
            label: roa.lqr.label.clone(),
            controller: Box::new(lqr),
            survive: roa.lqr.cells(),
        }];
        let seeds: Vec<u64> = roa.ppo.iter().filter_map(|m| m.seed).collect();
        if !seeds.is_empty() {
            let files = load::checkpoints(&load::baseline_dir(runs), &seeds)?;
            for ((label, file), m) in files.into_iter().zip(&roa.ppo) {
                let id = format!("ppo-seed-{}", m.seed.unwrap_or_default());
                entries.push(Entry { id, label, controller: Box::new(file), survive: m.cells() });
            }
        }
        Ok(Catalogue { entries, xs: roa.xs.clone(), ys: roa.ys.clone(), source: path.display().to_string() })
    }

    /// The entry `id`, or an error naming the ids there are.
    pub fn entry(&self, id: &str) -> Result<&Entry> {
        Ok(&self.entries[self.index(id)?])
    }

    /// Where entry `id` is in `entries`, or an error naming the ids there are.
    pub fn index(&self, id: &str) -> Result<usize> {
        self.entries.iter().position(|e| e.id == id).ok_or_else(|| {
            let ids: Vec<&str> = self.entries.iter().map(|e| e.id.as_str()).collect();
            Error::invalid("controller", format!("no controller `{id}` here (there are: {})", ids.join(", ")))
        })
    }
}

/// One knob of the page: a profile axis with the bounds a request may ask for.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Knob {
    pub id: &'static str,
    pub label: &'static str,
    pub min: f64,
    pub max: f64,
    pub default: f64,
    pub step: f64,
}

/// The knobs, over the profile's brackets (the scale factors within [0.05, 20]).
pub const KNOBS: [Knob; 6] = [
    Knob { id: "length", label: "pole length ×", min: 0.05, max: 20.0, default: 1.0, step: 0.05 },
    Knob { id: "masscart", label: "cart mass ×", min: 0.05, max: 20.0, default: 1.0, step: 0.05 },
    Knob { id: "force", label: "force fraction", min: 0.0, max: 1.0, default: 1.0, step: 0.01 },
    Knob { id: "noise", label: "sensor noise σ", min: 0.0, max: 1.0, default: 0.0, step: 0.005 },
    Knob { id: "delay", label: "action delay (steps)", min: 0.0, max: 50.0, default: 0.0, step: 1.0 },
    Knob { id: "push", label: "θ̇ push a (rad/s)", min: 0.0, max: 4.0, default: 0.0, step: 0.05 },
];

/// The bounds of each start component on the page's maps, rad/s and m/s.
pub const START_BOUND: f64 = 10.0;

/// What one episode request asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    pub theta_dot0: f64,
    pub x_dot0: f64,
    /// One value per [`KNOBS`] entry, in order.
    pub knobs: [f64; 6],
    /// The seed of the noise's and the push's stream.
    pub seed: u64,
}

impl Request {
    /// A request from the start alone, every knob at its default.
    pub fn nominal(theta_dot0: f64, x_dot0: f64) -> Request {
        Request { theta_dot0, x_dot0, knobs: KNOBS.map(|k| k.default), seed: 0 }
    }

    /// Refuse a start or a knob outside its bounds (naming them), or a fractional delay.
    pub fn check(&self) -> Result<()> {
        for (what, v) in [("theta_dot0", self.theta_dot0), ("x_dot0", self.x_dot0)] {
            if !v.is_finite() || v.abs() > START_BOUND {
                return Err(Error::invalid(what, format!("{v} is outside [−{START_BOUND}, {START_BOUND}]")));
            }
        }
        for (k, v) in KNOBS.iter().zip(self.knobs) {
            if !(v >= k.min && v <= k.max) {
                return Err(Error::invalid(
                    k.id,
                    format!("{v} is outside [{}, {}] ({})", k.min, k.max, k.label),
                ));
            }
        }
        if self.knobs[4].fract() != 0.0 {
            return Err(Error::invalid("delay", format!("{} is not a whole number of steps", self.knobs[4])));
        }
        Ok(())
    }

    /// The perturbation the knobs describe (the other scale factors nominal).
    pub fn perturbation(&self) -> Perturbation {
        let [length, masscart, force, noise_sigma, delay, push] = self.knobs;
        Perturbation {
            length,
            masscart,
            force,
            noise_sigma,
            delay: delay as u32,
            push,
            ..Perturbation::default()
        }
    }
}

/// One episode as the page draws it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trace {
    /// The true state `[x, ẋ, θ, θ̇]` before the first step and after each one.
    pub states: Vec<State>,
    /// The step whose state failed the termination test, if one did.
    pub failed_at: Option<u32>,
    /// Whether the episode lasted its 500 steps.
    pub survived: bool,
    /// Seconds per step (CartPole-v1's τ), so that the page plays it at the plant's time.
    pub tau: f64,
}

/// The episode of `c` for `r`, on CartPole-v1 (explicit Euler) with `r`'s perturbation.
pub fn episode(c: &dyn Controller, r: &Request) -> Result<Trace> {
    r.check()?;
    let plant = CartPole::with_integrator(Integrator::Explicit);
    let s0: State = [0.0, r.x_dot0, 0.0, r.theta_dot0];
    let mut p = PerturbedPlant::new(&r.perturbation(), &plant, s0, r.seed, 0, MAX_EPISODE_STEPS);
    let mut states = Vec::with_capacity(MAX_EPISODE_STEPS as usize + 1);
    states.push(s0);
    let mut failed_at = None;
    for t in 1..=MAX_EPISODE_STEPS {
        let seen = p.observe();
        let terminal = p.step(c.act(&seen));
        states.push(*p.state());
        if terminal {
            failed_at = Some(t);
            break;
        }
    }
    Ok(Trace { states, failed_at, survived: failed_at.is_none(), tau: plant.params.tau })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_knob_out_of_bounds_is_refused_naming_its_bounds() {
        let mut r = Request::nominal(1.0, 0.0);
        assert!(r.check().is_ok());
        r.knobs[2] = 1.5;
        let e = r.check().unwrap_err().to_string();
        assert!(e.contains("force") && e.contains("[0, 1]"), "{e}");
        let mut r = Request::nominal(1.0, 0.0);
        r.knobs[4] = 1.5;
        assert!(r.check().unwrap_err().to_string().contains("whole number"));
        assert!(Request::nominal(f64::NAN, 0.0).check().is_err());
        assert!(Request::nominal(0.0, 11.0).check().is_err());
    }

    #[test]
    fn lqr_from_rest_survives_and_from_a_fast_start_fails_at_a_step() {
        let lqr = polebench_control::lqr::reference_bang_bang();
        let calm = episode(&lqr, &Request::nominal(0.5, 0.0)).unwrap();
        assert!(calm.survived && calm.failed_at.is_none());
        assert_eq!(calm.states.len(), 501);
        let fast = episode(&lqr, &Request::nominal(3.0, 0.0)).unwrap();
        let at = fast.failed_at.expect("θ̇₀ = 3 is beyond LQR's 2.17");
        assert_eq!(fast.states.len() as u32, at + 1);
        assert!(fast.states[at as usize][2].abs() > 0.2094 || fast.states[at as usize][0].abs() > 2.4);
    }
}
