//! The cart-pole as a [`Plant`]: CartPole-v1's constants (or scaled ones) and an integrator.
//! Its components are `[x, ẋ, θ, θ̇]`; its two discrete actions push with ±`force_mag`; it is
//! terminated when `|x| > 2.4` or `|θ| > 12°` and truncated at 500 steps; every step earns 1.

use super::env::{InitDist, MAX_EPISODE_STEPS};
use super::{energy, step_at, Integrator, Params, State};
use crate::plant::{ActionSpace, Axis, Factor, Plant};
use crate::{Action, Perturbation};

/// The cart-pole with constants `params`, stepped by `integrator`. The default is CartPole-v1.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct CartPole {
    pub params: Params,
    pub integrator: Integrator,
}

impl CartPole {
    /// The plant with these constants and this integrator.
    pub fn new(params: Params, integrator: Integrator) -> Self {
        CartPole { params, integrator }
    }

    /// CartPole-v1's constants stepped by `integrator`.
    pub fn with_integrator(integrator: Integrator) -> Self {
        CartPole { params: Params::default(), integrator }
    }
}

/// Where each named axis sits in `[x, ẋ, θ, θ̇]`; `None` for a second link's axes.
pub fn index(axis: Axis) -> Option<usize> {
    match axis {
        Axis::X => Some(0),
        Axis::XDot => Some(1),
        Axis::Theta => Some(2),
        Axis::ThetaDot => Some(3),
        Axis::Theta2 | Axis::ThetaDot2 => None,
    }
}

/// The origin with `axis` set to `v`: the start a bisection along `axis` tests. The cart-pole
/// has no second link, so its axes leave the origin as it is.
pub fn start(axis: Axis, v: f64) -> State {
    let mut s = [0.0; 4];
    if let Some(i) = index(axis) {
        s[i] = v;
    }
    s
}

impl Plant for CartPole {
    type State = State;
    type Prepared = (f64, f64);

    fn describe(&self) -> String {
        match self.integrator {
            Integrator::Explicit => "CartPole-v1 (explicit Euler)".into(),
            Integrator::SemiImplicit => "CartPole-v1 (semi-implicit Euler)".into(),
        }
    }
    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(2)
    }
    #[inline]
    fn input(&self, a: Action) -> f64 {
        match a {
            Action::Discrete(a) => self.params.action_force(a),
            Action::Force(f) => f,
        }
    }
    fn actuator(&self) -> String {
        format!("{} N", self.params.force_mag)
    }
    #[inline]
    fn prepare(&self, s: &State) -> (f64, f64) {
        (s[2].sin(), s[2].cos())
    }
    #[inline]
    fn step_prepared(&self, s: &State, input: f64, (sin, cos): (f64, f64)) -> State {
        step_at(&self.params, self.integrator, s, input, sin, cos)
    }
    #[inline]
    fn terminated(&self, s: &State) -> bool {
        self.params.is_terminal(s)
    }
    fn max_steps(&self) -> u32 {
        MAX_EPISODE_STEPS
    }
    #[inline]
    fn reward(&self, _prev: &State, _next: &State, _input: f64, _terminated: bool) -> f64 {
        1.0
    }
    fn reset_distribution(&self) -> InitDist {
        InitDist::default()
    }
    #[inline]
    fn peaks(&self, s: &State) -> [f64; 2] {
        [s[2].abs(), s[0].abs()]
    }
    fn component(&self, axis: Axis) -> Option<usize> {
        index(axis)
    }
    fn start_axes(&self) -> &'static [Axis] {
        &[Axis::ThetaDot, Axis::XDot, Axis::Theta]
    }
    fn roa_axes(&self) -> (Axis, Axis) {
        (Axis::ThetaDot, Axis::XDot)
    }
    fn push_axis(&self) -> Option<Axis> {
        Some(Axis::ThetaDot)
    }
    fn parameters(&self) -> Vec<(&'static str, f64)> {
        let p = &self.params;
        vec![
            ("gravity (m/s²)", p.gravity),
            ("cart mass (kg)", p.masscart),
            ("pole mass (kg)", p.masspole),
            ("pole half-length (m)", p.length),
            ("force magnitude (N)", p.force_mag),
            ("control period (s)", p.tau),
            ("track limit |x| (m)", p.x_threshold),
            ("angle limit |θ| (rad)", p.theta_threshold),
        ]
    }
    fn factors(&self) -> &'static [(Factor, &'static str)] {
        &[
            (Factor::Length, "pole length"),
            (Factor::MassPole, "pole mass"),
            (Factor::MassCart, "cart mass"),
            (Factor::Gravity, "gravity"),
        ]
    }
    fn scaled(&self, f: &Perturbation) -> Self {
        CartPole { params: f.params_on(&self.params), integrator: self.integrator }
    }
    fn energy(&self, s: &State) -> Option<f64> {
        Some(energy(&self.params, s))
    }
}

impl Perturbation {
    /// CartPole-v1's constants with the factors applied (derived constants recomputed).
    pub fn params(&self) -> Params {
        self.params_on(&Params::default())
    }

    /// `base` with the factors applied. A derived constant (`total_mass`, `polemass_length`) is
    /// recomputed from the scaled values, as the reference computes it, only when a factor it
    /// depends on differs from 1, so nominal factors return `base` itself whatever it holds.
    pub fn params_on(&self, base: &Params) -> Params {
        let masscart = base.masscart * self.masscart;
        let masspole = base.masspole * self.masspole;
        let length = base.length * self.length;
        let masses_nominal = self.masspole == 1.0 && self.masscart == 1.0;
        let moment_nominal = self.masspole == 1.0 && self.length == 1.0;
        Params {
            gravity: base.gravity * self.gravity,
            masscart,
            masspole,
            total_mass: if masses_nominal { base.total_mass } else { masspole + masscart },
            length,
            polemass_length: if moment_nominal { base.polemass_length } else { masspole * length },
            force_mag: base.force_mag * self.force,
            ..*base
        }
    }
}
