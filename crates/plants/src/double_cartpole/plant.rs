//! The double cart-pole as a [`Plant`]. Its components are `[x, ẋ, θ₁, θ̇₁, θ₂, θ̇₂]`; it is
//! pushed by a force in [−F, F], either by two discrete actions (±F, CartPole-v1's) or by a
//! continuous input clipped to the range; it is terminated when `|x| > 2.4` or either pole's
//! `|θᵢ| > 12°` and truncated at 500 steps; every step earns 1.

use super::dynamics::{energy, rk4_step_at, Trig};
use super::{Params, State, MAX_EPISODE_STEPS};
use crate::plant::{ActionSpace, Axis, Factor, InitDist, Plant};
use crate::{Action, Perturbation};

/// Which action space the plant offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionKind {
    /// Two actions: 0 pushes with −F, 1 with +F.
    #[default]
    Discrete,
    /// One force in `Box[−F, F]`.
    Continuous,
}

/// The double cart-pole with constants `params` and action space `actions`. The default is the
/// discrete plant with [`Params::default`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DoubleCartPole {
    pub params: Params,
    pub actions: ActionKind,
}

impl DoubleCartPole {
    /// The continuous-action plant with the default constants.
    pub fn continuous() -> Self {
        DoubleCartPole { params: Params::default(), actions: ActionKind::Continuous }
    }
}

/// Where each named axis sits in `[x, ẋ, θ₁, θ̇₁, θ₂, θ̇₂]`.
pub fn index(axis: Axis) -> usize {
    match axis {
        Axis::X => 0,
        Axis::XDot => 1,
        Axis::Theta => 2,
        Axis::ThetaDot => 3,
        Axis::Theta2 => 4,
        Axis::ThetaDot2 => 5,
    }
}

/// `v` times the factor `f`, and `v` itself when `f` is exactly 1.
#[inline]
fn times(v: f64, f: f64) -> f64 {
    if f == 1.0 {
        v
    } else {
        v * f
    }
}

impl Plant for DoubleCartPole {
    type State = State;
    type Prepared = Trig;

    fn describe(&self) -> String {
        match self.actions {
            ActionKind::Discrete => "DoubleCartPole-v0 (discrete)".into(),
            ActionKind::Continuous => "DoubleCartPole-v0 (continuous)".into(),
        }
    }
    fn action_space(&self) -> ActionSpace {
        match self.actions {
            ActionKind::Discrete => ActionSpace::Discrete(2),
            ActionKind::Continuous => {
                ActionSpace::Box { low: -self.params.force_mag, high: self.params.force_mag }
            }
        }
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
    fn prepare(&self, s: &State) -> Trig {
        Trig::of(s)
    }
    /// RK4 over one period with the input held to [−F, F] (the actuator's limit, so a
    /// continuous controller cannot push harder than the discrete one).
    #[inline]
    fn step_prepared(&self, s: &State, input: f64, t: Trig) -> State {
        rk4_step_at(&self.params, s, self.params.saturate(input), t)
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
    /// Every component from U(−0.05, 0.05), as CartPole-v1's.
    fn reset_distribution(&self) -> InitDist<State> {
        InitDist::Uniform { low: [-0.05; 6], high: [0.05; 6] }
    }
    /// The larger pole angle and the cart's position.
    #[inline]
    fn peaks(&self, s: &State) -> [f64; 2] {
        [s[2].abs().max(s[4].abs()), s[0].abs()]
    }
    fn component(&self, axis: Axis) -> Option<usize> {
        Some(index(axis))
    }
    fn start_axes(&self) -> &'static [Axis] {
        &[Axis::ThetaDot, Axis::ThetaDot2, Axis::XDot, Axis::Theta]
    }
    fn roa_axes(&self) -> (Axis, Axis) {
        (Axis::ThetaDot, Axis::ThetaDot2)
    }
    fn push_axis(&self) -> Option<Axis> {
        Some(Axis::ThetaDot)
    }
    fn parameters(&self) -> Vec<(&'static str, f64)> {
        let p = &self.params;
        vec![
            ("gravity (m/s²)", p.gravity),
            ("cart mass (kg)", p.masscart),
            ("pole 1 mass (kg)", p.masspole1),
            ("pole 2 mass (kg)", p.masspole2),
            ("pole 1 half-length (m)", p.half_length1),
            ("pole 2 half-length (m)", p.half_length2),
            ("force magnitude (N)", p.force_mag),
            ("control period (s)", p.tau),
            ("track limit |x| (m)", p.x_threshold),
            ("angle limit |θ₁|, |θ₂| (rad)", p.theta_threshold),
        ]
    }
    fn factors(&self) -> &'static [(Factor, &'static str)] {
        &[
            (Factor::Length, "pole lengths (both)"),
            (Factor::MassPole, "pole masses (both)"),
            (Factor::MassCart, "cart mass"),
            (Factor::Gravity, "gravity"),
        ]
    }
    /// Each factor multiplies its parameters (the length and mass factors both poles'), the
    /// force fraction the actuator's limit F. Nothing derived is stored, so nothing else follows.
    fn scaled(&self, f: &Perturbation) -> Self {
        let p = &self.params;
        let params = Params {
            gravity: times(p.gravity, f.gravity),
            masscart: times(p.masscart, f.masscart),
            masspole1: times(p.masspole1, f.masspole),
            masspole2: times(p.masspole2, f.masspole),
            half_length1: times(p.half_length1, f.length),
            half_length2: times(p.half_length2, f.length),
            force_mag: times(p.force_mag, f.force),
            ..*p
        };
        DoubleCartPole { params, actions: self.actions }
    }
    fn energy(&self, s: &State) -> Option<f64> {
        Some(energy(&self.params, s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perturbed::PerturbedPlant;
    use crate::plant::StateVector;
    use crate::Env;
    use polebench_core::rng::{stream, Stream};

    #[test]
    fn names_spaces_and_axes() {
        let d = DoubleCartPole::default();
        let c = DoubleCartPole::continuous();
        assert_eq!(d.describe(), "DoubleCartPole-v0 (discrete)");
        assert_eq!(c.describe(), "DoubleCartPole-v0 (continuous)");
        assert_eq!(d.action_space(), ActionSpace::Discrete(2));
        assert_eq!(c.action_space(), ActionSpace::Box { low: -10.0, high: 10.0 });
        assert_eq!((d.input(Action::Discrete(0)), d.input(Action::Discrete(1))), (-10.0, 10.0));
        for a in [Axis::X, Axis::XDot, Axis::Theta, Axis::ThetaDot, Axis::Theta2, Axis::ThetaDot2] {
            let s = crate::plant::start(&d, a, 0.25).unwrap();
            assert_eq!(s.iter().filter(|v| **v == 0.25).count(), 1, "{a:?}");
        }
        assert_eq!(crate::plant::start(&d, Axis::ThetaDot2, 1.0).unwrap(), [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(d.roa_axes(), (Axis::ThetaDot, Axis::ThetaDot2));
        assert_eq!(d.start_axes(), [Axis::ThetaDot, Axis::ThetaDot2, Axis::XDot, Axis::Theta]);
        assert_eq!(d.peaks(&[-1.0, 0.0, 0.1, 0.0, -0.2, 0.0]), [0.2, 1.0]);
    }

    /// A continuous input beyond F moves the plant exactly as F does; inside the range it is
    /// applied as given.
    #[test]
    fn continuous_inputs_saturate_at_the_actuator() {
        let c = DoubleCartPole::continuous();
        let s: State = [0.0, 0.1, 0.02, -0.1, 0.01, 0.2];
        assert_eq!(c.step(&s, 40.0), c.step(&s, 10.0));
        assert_eq!(c.step(&s, -40.0), c.step(&s, -10.0));
        assert_ne!(c.step(&s, 4.0), c.step(&s, 10.0));
        assert_eq!(c.step(&s, 4.0), super::super::rk4_step(&c.params, &s, 4.0));
    }

    /// A weaker actuator in a profile is a fraction of the range, for a continuous input as for
    /// the discrete ±F: at a force fraction of ½ an input of 40 N is applied as 5 N.
    #[test]
    fn a_force_fraction_scales_the_continuous_range() {
        let plant = DoubleCartPole::continuous();
        let half = Perturbation { force: 0.5, ..Perturbation::default() };
        let s0: State = [0.0, 0.1, 0.02, -0.1, 0.01, 0.2];
        let mut weak = PerturbedPlant::new(&half, &plant, s0, 0, 0, 500);
        weak.observe();
        weak.step(Action::Force(40.0));
        assert_eq!(*weak.state(), plant.step(&s0, 5.0));
        assert_eq!(plant.scaled(&half).action_space(), ActionSpace::Box { low: -5.0, high: 5.0 });
    }

    /// Nominal factors give the plant back bit for bit (so a nominal profile episode is the
    /// plant's own); each factor reaches both poles' parameters.
    #[test]
    fn nominal_factors_are_the_plant_itself_and_factors_reach_both_poles() {
        for plant in [DoubleCartPole::default(), DoubleCartPole::continuous()] {
            assert_eq!(plant.scaled(&Perturbation::default()), plant);
            let mut env = Env::of(plant, stream(1, Stream::Checks(3100)));
            let s0 = env.reset();
            let mut pert = PerturbedPlant::new(&Perturbation::default(), &plant, s0, 1, 0, 500);
            for t in 0..200u8 {
                let a = if plant.actions == ActionKind::Discrete {
                    Action::Discrete(t % 3 % 2)
                } else {
                    Action::Force(f64::from(t % 7) * 3.0 - 9.0)
                };
                let own = env.step_action(a).unwrap();
                pert.observe();
                let ended = pert.step(a);
                assert_eq!(pert.state().map(f64::to_bits), own.obs.map(f64::to_bits), "step {t}");
                assert_eq!(ended, own.terminated);
                if own.episode_over() {
                    break;
                }
            }
        }
        let f = Perturbation {
            length: 2.0,
            masspole: 3.0,
            masscart: 0.5,
            gravity: 0.5,
            force: 0.25,
            ..Default::default()
        };
        let p = DoubleCartPole::default().scaled(&f).params;
        assert_eq!(
            (p.half_length1, p.half_length2, p.masscart, p.gravity, p.force_mag),
            (1.0, 1.0, 0.5, 4.9, 2.5)
        );
        assert_eq!(p.masspole1, p.masspole2);
        assert_eq!(p.masspole1, 0.1 * 3.0);
    }

    /// Episodes start in U(−0.05, 0.05)⁶, earn 1 a step and end at the first state past a limit.
    #[test]
    fn episodes_start_small_and_end_at_the_limits() {
        let plant = DoubleCartPole::default();
        let mut env = Env::of(plant, stream(2, Stream::Checks(3101)));
        for _ in 0..50 {
            let s = env.reset();
            assert!(s.iter().all(|v| v.abs() < 0.05) && s != State::zero());
        }
        // Always pushing one way: pole 1 falls back past 12° within a few dozen steps.
        env.reset_to([0.0; 6]);
        let mut steps = 0;
        loop {
            let st = env.step_action(Action::Discrete(1)).unwrap();
            steps += 1;
            assert_eq!(st.reward, 1.0);
            if st.terminated {
                assert!(plant.params.is_terminal(&st.obs));
                break;
            }
            assert!(steps < 500, "never terminated");
        }
        assert!(env.step_action(Action::Discrete(1)).is_err());
    }

    /// The energy is the plant's own, and at rest at the upright it is the poles' potential
    /// energy: g (m₁l₁ + m₂(2l₁ + l₂)).
    #[test]
    fn energy_at_the_upright_is_the_potential() {
        let p = Params::default();
        let e = DoubleCartPole::default().energy(&[0.0; 6]).unwrap();
        let want = p.gravity
            * (p.masspole1 * p.half_length1 + p.masspole2 * (2.0 * p.half_length1 + p.half_length2));
        assert!((e - want).abs() < 1e-15, "{e} vs {want}");
    }
}
