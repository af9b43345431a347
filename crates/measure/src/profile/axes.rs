//! The axes of the robustness profile: what each one varies, over which bracket, from which
//! start, how many episodes one test runs and how many must survive — and that protocol in
//! words, which the output states beside every figure.

use crate::basin::{Axis, Knob, Search, STUDY_BRACKET, STUDY_ITERATIONS};
use polebench_plants::cartpole::State;
use serde::{Deserialize, Serialize};

use super::Options;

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
pub struct AxisDef {
    /// Key in the JSON (`theta_dot0`, `length_up`, …).
    pub id: &'static str,
    /// Row name in tables.
    pub label: &'static str,
    pub unit: &'static str,
    pub direction: Direction,
    pub search: Search,
}

/// The start every single-episode parametric axis runs from, in words.
fn start_words(s: &State) -> String {
    if *s == [0.0; 4] {
        "the exact origin".into()
    } else {
        format!("the state {s:?}")
    }
}

impl AxisDef {
    /// The protocol in one sentence.
    pub fn protocol(&self) -> String {
        let s = &self.search;
        let (a, b) = s.bracket;
        let what = match self.direction {
            Direction::Up => "the largest value survived",
            Direction::Down => "the smallest value survived",
        };
        let test = if s.episodes == 1 {
            format!("one greedy episode from {}", start_words(&s.start))
        } else {
            format!(
                "{} episodes from {} (episode e draws from stream Perturbed(e) of the profile seed, the same draws at every value), survived when at least {} last",
                s.episodes,
                start_words(&s.start),
                s.need
            )
        };
        let halving = if s.knob.integer() {
            "integer bisection until the ends are adjacent".to_string()
        } else {
            format!("{} halvings", s.iterations)
        };
        format!(
            "{what}: bisection from {a} (must survive) toward {b} (must fail), {halving}; a test is {test} 500 steps on CartPole-v1 (explicit Euler) with everything else nominal"
        )
    }
}

/// Every axis, in table order. `opts.start` is the start of the parametric axes.
pub fn all(opts: &Options) -> Vec<AxisDef> {
    let st = opts.start;
    let it = opts.iterations;
    let single = |knob, bracket| Search::single(knob, bracket, it, st);
    let origin = |axis| Search::single(Knob::Start(axis), STUDY_BRACKET, STUDY_ITERATIONS, [0.0; 4]);
    let noisy = |knob, bracket| Search {
        knob,
        bracket,
        iterations: opts.noisy_iterations,
        start: st,
        episodes: opts.noisy_episodes,
        need: opts.noisy_episodes.div_ceil(2),
    };
    let def = |id, label, unit, direction, search| AxisDef { id, label, unit, direction, search };
    use Direction::{Down, Up};
    vec![
        def("theta_dot0", "initial θ̇₀", "rad/s", Up, origin(Axis::ThetaDot)),
        def("x_dot0", "initial ẋ₀", "m/s", Up, origin(Axis::XDot)),
        def("theta0", "initial θ₀", "rad", Up, origin(Axis::Theta)),
        def("length_up", "pole length ×", "", Up, single(Knob::Length, (1.0, opts.max_factor))),
        def("length_down", "pole length ×", "", Down, single(Knob::Length, (1.0, 1.0 / opts.max_factor))),
        def("masspole_up", "pole mass ×", "", Up, single(Knob::MassPole, (1.0, opts.max_factor))),
        def("masspole_down", "pole mass ×", "", Down, single(Knob::MassPole, (1.0, 1.0 / opts.max_factor))),
        def("masscart_up", "cart mass ×", "", Up, single(Knob::MassCart, (1.0, opts.max_factor))),
        def("masscart_down", "cart mass ×", "", Down, single(Knob::MassCart, (1.0, 1.0 / opts.max_factor))),
        def("gravity_up", "gravity ×", "", Up, single(Knob::Gravity, (1.0, opts.max_factor))),
        def("gravity_down", "gravity ×", "", Down, single(Knob::Gravity, (1.0, 1.0 / opts.max_factor))),
        def("force_fraction", "force, fraction of 10 N", "", Down, single(Knob::Force, (1.0, 0.0))),
        def("delay", "action delay", "steps", Up, single(Knob::Delay, (0.0, opts.max_delay as f64))),
        def(
            "noise_sigma",
            "sensor noise σ (half of episodes survive)",
            "",
            Up,
            noisy(Knob::Noise, (0.0, opts.max_noise)),
        ),
        def(
            "push",
            "θ̇ push a (half of episodes survive)",
            "rad/s",
            Up,
            noisy(Knob::Push, (0.0, opts.max_push)),
        ),
    ]
}
