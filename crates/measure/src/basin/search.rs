//! One bisection as data: what it varies ([`Knob`]), over which bracket, from which start, how
//! many episodes a test runs and how many must survive ([`Search`]), and how it ended ([`Found`],
//! [`Verdict`]). A search's test at value `v` is `episodes` episodes from one start with the knob
//! set to `v` (episode `e` on `Stream::Perturbed(e)`), survived when at least `need` last
//! `max_steps`. Brackets are `(survive end, fail end)` and may run downward (the smallest factor
//! survived). Integer knobs (the delay) bisect on integers: `mid = ⌊(lo + hi)/2⌋` until the ends
//! are adjacent.

use super::batch::EpisodeSpec;
use super::{Axis, Bisection};
use polebench_plants::cartpole::State;
use polebench_plants::{Perturbation, Plant};
use serde::{Deserialize, Serialize};

/// What one search varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Knob {
    /// A component of the start state.
    Start(Axis),
    Length,
    MassPole,
    MassCart,
    Gravity,
    Force,
    Delay,
    Noise,
    Push,
}

impl Knob {
    /// Bisected on integers.
    pub fn integer(self) -> bool {
        matches!(self, Knob::Delay)
    }

    /// Episode `stream` of `plant` from `start` with this knob at `v` (a start axis the plant
    /// does not have leaves the start as it is; [`Search::check`] refuses such a search).
    pub fn episode<P: Plant>(self, v: f64, start: P::State, stream: u32, plant: &P) -> EpisodeSpec<P::State> {
        let mut s0 = start;
        let mut p = Perturbation::default();
        match self {
            Knob::Start(axis) => {
                if let Some(i) = plant.component(axis) {
                    s0[i] = v;
                }
            }
            Knob::Length => p.length = v,
            Knob::MassPole => p.masspole = v,
            Knob::MassCart => p.masscart = v,
            Knob::Gravity => p.gravity = v,
            Knob::Force => p.force = v,
            Knob::Delay => p.delay = v as u32,
            Knob::Noise => p.noise_sigma = v,
            Knob::Push => p.push = v,
        }
        EpisodeSpec { s0, perturbation: p, stream }
    }
}

/// One bisection to run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search<S = State> {
    pub knob: Knob,
    /// `(survive end, fail end)`.
    pub bracket: (f64, f64),
    /// Halvings (integer knobs stop earlier, once the ends are adjacent).
    pub iterations: u32,
    pub start: S,
    pub episodes: u32,
    pub need: u32,
}

impl<S: Copy> Search<S> {
    /// One greedy episode per test from `start` (the study's bisections).
    pub fn single(knob: Knob, bracket: (f64, f64), iterations: u32, start: S) -> Self {
        Search { knob, bracket, iterations, start, episodes: 1, need: 1 }
    }

    /// The episodes of one test at `v` on `plant`, appended to `out`.
    pub(super) fn specs<P: Plant<State = S>>(&self, v: f64, plant: &P, out: &mut Vec<EpisodeSpec<S>>) {
        out.extend((0..self.episodes).map(|e| self.knob.episode(v, self.start, e, plant)));
    }

    /// Refuse a search `plant` cannot run: a start axis it does not have, or a push on a plant
    /// that cannot be pushed.
    pub fn check<P: Plant<State = S>>(&self, plant: &P) -> polebench_core::Result<()> {
        let missing = match self.knob {
            Knob::Start(axis) => {
                plant.component(axis).is_none().then(|| format!("start axis {}", axis.name()))
            }
            Knob::Push => plant.push_axis().is_none().then(|| "pushes".to_string()),
            _ => None,
        };
        match missing {
            Some(what) => {
                Err(polebench_core::Error::invalid("search", format!("{} has no {what}", plant.describe())))
            }
            None => Ok(()),
        }
    }

    pub(super) fn done(&self, lo: f64, hi: f64, round: u32) -> bool {
        round >= self.iterations || (self.knob.integer() && (hi - lo).abs() <= 1.0)
    }

    pub(super) fn mid(&self, lo: f64, hi: f64) -> f64 {
        if self.knob.integer() {
            (0.5 * (lo + hi)).floor()
        } else {
            0.5 * (lo + hi)
        }
    }
}

/// How a search ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The survive end survived and the fail end failed: `survived` is the answer.
    Found,
    /// The fail end survived too: the controller survives the whole bracket (a censored figure).
    SurvivesBracket,
    /// The survive end failed: not even the easy end is survived.
    FailsEasyEnd,
}

/// The result of one [`Search`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Found {
    pub verdict: Verdict,
    /// The last value found to survive (the survive end when nothing better was found).
    #[serde(with = "polebench_core::io::float")]
    pub survived: f64,
    /// The last value found to fail (the fail end when nothing was found).
    #[serde(with = "polebench_core::io::float")]
    pub failed: f64,
    /// Halvings done (0 when the bracket was not valid).
    pub iterations: u32,
    /// Survivors at the survive end and at the fail end, out of `episodes`.
    pub ends_survivors: (u32, u32),
    /// Survivors at `survived` (for `need < episodes`, how close to the line it was).
    pub survivors: u32,
}

impl Found {
    /// As the study's [`Bisection`] record of `axis` over `bracket`.
    pub fn bisection(&self, axis: Axis, bracket: (f64, f64)) -> Bisection {
        match self.verdict {
            Verdict::Found => Bisection {
                axis,
                bracket,
                iterations: self.iterations,
                critical: Some(self.survived),
                lo: self.survived,
                hi: self.failed,
            },
            _ => Bisection { axis, bracket, iterations: 0, critical: None, lo: bracket.0, hi: bracket.1 },
        }
    }
}
