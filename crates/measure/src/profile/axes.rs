//! The axes of the robustness profile: what each one varies, over which bracket, from which
//! start, how many episodes one test runs and how many must survive — and that protocol in
//! words, which the output states beside every figure.

use super::Options;
use crate::basin::{Knob, Search, STUDY_BRACKET, STUDY_ITERATIONS};
use polebench_core::{Error, Result};
use polebench_plants::cartpole::State;
use polebench_plants::{Factor, Plant, StateVector};
use serde::{Deserialize, Serialize};

/// Which way a parametric axis is pushed from its nominal value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Larger than nominal: the figure is the largest value survived.
    Up,
    /// Smaller than nominal: the figure is the smallest value survived.
    Down,
}

/// One axis of the profile.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisDef<S = State> {
    /// Key in the JSON (`theta_dot0`, `length_up`, …).
    pub id: String,
    /// Row name in tables.
    pub label: String,
    pub unit: String,
    pub direction: Direction,
    pub search: Search<S>,
    /// What a test's episodes run on, in words ("500 steps on CartPole-v1 (explicit Euler)").
    pub plant: String,
}

/// The start every single-episode parametric axis runs from, in words.
fn start_words(s: &[f64]) -> String {
    if s.iter().all(|v| *v == 0.0) {
        "the exact origin".into()
    } else {
        format!("the state {s:?}")
    }
}

impl<S: StateVector> AxisDef<S> {
    /// The protocol in one sentence.
    pub fn protocol(&self) -> String {
        let s = &self.search;
        let (a, b) = s.bracket;
        let what = match self.direction {
            Direction::Up => "the largest value survived",
            Direction::Down => "the smallest value survived",
        };
        let test = if s.episodes == 1 {
            format!("one greedy episode from {}", start_words(s.start.as_ref()))
        } else {
            format!(
                "{} episodes from {} (episode e draws from stream Perturbed(e) of the profile seed, the same draws at every value), survived when at least {} last",
                s.episodes,
                start_words(s.start.as_ref()),
                s.need
            )
        };
        let halving = if s.knob.integer() {
            "integer bisection until the ends are adjacent".to_string()
        } else {
            format!("{} halvings", s.iterations)
        };
        format!(
            "{what}: bisection from {a} (must survive) toward {b} (must fail), {halving}; a test is {test} {} with everything else nominal",
            self.plant
        )
    }
}

/// A factor's key in axis ids (`length_up`) and its knob.
fn factor_knob(f: Factor) -> (&'static str, Knob) {
    match f {
        Factor::Length => ("length", Knob::Length),
        Factor::MassPole => ("masspole", Knob::MassPole),
        Factor::MassCart => ("masscart", Knob::MassCart),
        Factor::Gravity => ("gravity", Knob::Gravity),
    }
}

/// Every axis `plant` supports, in table order: its start axes from the origin, its scale
/// factors up and down, the force fraction, the delay, the noise and (if it can be pushed) the
/// push. `opts.start` is the start of the parametric axes, and must have the plant's dimension.
pub fn all<P: Plant>(plant: &P, opts: &Options) -> Result<Vec<AxisDef<P::State>>> {
    let st = P::State::from_slice(&opts.start).ok_or_else(|| {
        Error::invalid(
            "profile start",
            format!("{} components, but {} has {}", opts.start.len(), plant.describe(), P::State::DIM),
        )
    })?;
    let it = opts.iterations;
    let single = |knob, bracket| Search::single(knob, bracket, it, st);
    let origin = |axis| Search::single(Knob::Start(axis), STUDY_BRACKET, STUDY_ITERATIONS, P::State::zero());
    let noisy = |knob, bracket| Search {
        knob,
        bracket,
        iterations: opts.noisy_iterations,
        start: st,
        episodes: opts.noisy_episodes,
        need: opts.noisy_episodes.div_ceil(2),
    };
    let on = format!("{} steps on {}", plant.max_steps(), plant.describe());
    let def = |id: String, label: String, unit: &str, direction, search| AxisDef {
        id,
        label,
        unit: unit.into(),
        direction,
        search,
        plant: on.clone(),
    };
    use Direction::{Down, Up};
    let mut v = Vec::new();
    for &a in plant.start_axes() {
        v.push(def(format!("{}0", a.name()), format!("initial {}₀", a.symbol()), a.unit(), Up, origin(a)));
    }
    for &(f, name) in plant.factors() {
        let (key, knob) = factor_knob(f);
        let label = format!("{name} ×");
        v.push(def(format!("{key}_up"), label.clone(), "", Up, single(knob, (1.0, opts.max_factor))));
        v.push(def(format!("{key}_down"), label, "", Down, single(knob, (1.0, 1.0 / opts.max_factor))));
    }
    let force = format!("force, fraction of {}", plant.actuator());
    v.push(def("force_fraction".into(), force, "", Down, single(Knob::Force, (1.0, 0.0))));
    v.push(def(
        "delay".into(),
        "action delay".into(),
        "steps",
        Up,
        single(Knob::Delay, (0.0, opts.max_delay as f64)),
    ));
    let noise = "sensor noise σ (half of episodes survive)".to_string();
    v.push(def("noise_sigma".into(), noise, "", Up, noisy(Knob::Noise, (0.0, opts.max_noise))));
    if let Some(a) = plant.push_axis() {
        let label = format!("{} push a (half of episodes survive)", a.symbol());
        v.push(def("push".into(), label, a.unit(), Up, noisy(Knob::Push, (0.0, opts.max_push))));
    }
    Ok(v)
}

/// The axes of [`all`] that `opts.axes` names, in table order (every one when it names none);
/// an id `plant` has no axis for is refused, naming the plant and the ids it has.
pub fn selected<P: Plant>(plant: &P, opts: &Options) -> Result<Vec<AxisDef<P::State>>> {
    let every = all(plant, opts)?;
    if opts.axes.is_empty() {
        return Ok(every);
    }
    let ids: Vec<&str> = every.iter().map(|d| d.id.as_str()).collect();
    if let Some(detail) = missing(&opts.axes, &ids, &plant.describe()) {
        return Err(Error::invalid("profile axis", detail));
    }
    Ok(every.into_iter().filter(|d| opts.axes.contains(&d.id)).collect())
}

/// The first id of `asked` that is not among `ids` (a plant's axes), in words naming the plant
/// as `name` and the ids it has: `"'x': {name} has no such axis (its axes: a, b, …)"`.
pub fn missing(asked: &[String], ids: &[&str], name: &str) -> Option<String> {
    let unknown = asked.iter().find(|a| !ids.contains(&a.as_str()))?;
    Some(format!("'{unknown}': {name} has no such axis (its axes: {})", ids.join(", ")))
}
