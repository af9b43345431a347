//! Acrobot-v1 as a [`Plant`]: its components are `[θ₁, θ₂, θ̇₁, θ̇₂]`; its three discrete actions
//! apply −1, 0 and +1 times the actuator's torque; it is terminated when the free end reaches
//! the goal height and truncated at 500 steps; every step earns −1 but the terminal one, 0.

use super::{energy, is_terminal, step, Coefficients, Params, State, AVAIL_TORQUE, MAX_EPISODE_STEPS};
use crate::plant::{ActionSpace, Axis, Factor, InitDist, Plant};
use crate::Goal;
use crate::{Action, Perturbation};

/// The acrobot with constants `params` (and their products taken once). The default is
/// Acrobot-v1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Acrobot {
    params: Params,
    coefficients: Coefficients,
}

impl Default for Acrobot {
    fn default() -> Self {
        Acrobot::new(Params::default())
    }
}

/// Where each named axis sits in `[θ₁, θ₂, θ̇₁, θ̇₂]`; `None` for a cart's.
pub fn index(axis: Axis) -> Option<usize> {
    match axis {
        Axis::Theta => Some(0),
        Axis::Theta2 => Some(1),
        Axis::ThetaDot => Some(2),
        Axis::ThetaDot2 => Some(3),
        Axis::X | Axis::XDot => None,
    }
}

impl Acrobot {
    /// The plant with these constants.
    pub fn new(params: Params) -> Self {
        Acrobot { params, coefficients: Coefficients::of(&params) }
    }

    /// Its constants.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The products of its constants the step uses.
    pub fn coefficients(&self) -> &Coefficients {
        &self.coefficients
    }
}

impl Plant for Acrobot {
    type State = State;
    type Prepared = ();

    fn describe(&self) -> String {
        "Acrobot-v1".into()
    }
    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(3)
    }
    #[inline]
    fn input(&self, a: Action) -> f64 {
        match a {
            // The action was checked against the space; an index past it applies no torque.
            Action::Discrete(a) => AVAIL_TORQUE.get(a as usize).map_or(0.0, |t| t * self.params.torque),
            Action::Force(f) => f,
        }
    }
    fn actuator(&self) -> String {
        format!("{} N·m", self.params.torque)
    }
    #[inline]
    fn prepare(&self, _s: &State) {}
    #[inline]
    fn step_prepared(&self, s: &State, input: f64, _prepared: ()) -> State {
        step(&self.params, &self.coefficients, s, input)
    }
    #[inline]
    fn terminated(&self, s: &State) -> bool {
        is_terminal(s)
    }
    fn max_steps(&self) -> u32 {
        MAX_EPISODE_STEPS
    }
    /// Acrobot-v1's termination is its goal: success is arriving.
    fn goal(&self) -> Goal {
        Goal::Reach
    }
    /// The tip above the bar, −cos θ₁ − cos(θ₁ + θ₂) > 1 (the termination test).
    fn at_goal(&self, s: &State) -> bool {
        is_terminal(s)
    }
    #[inline]
    fn reward(&self, _prev: &State, _next: &State, _input: f64, terminated: bool) -> f64 {
        if terminated {
            0.0
        } else {
            -1.0
        }
    }
    /// `U(−0.1, 0.1)` for each component. gymnasium draws the same numbers in float64 and then
    /// rounds the state to float32; a float64 draw from this distribution is not rounded.
    fn reset_distribution(&self) -> InitDist<State> {
        InitDist::Uniform { low: [-0.1; 4], high: [0.1; 4] }
    }
    #[inline]
    fn peaks(&self, s: &State) -> [f64; 2] {
        [s[0].abs(), 0.0]
    }
    fn component(&self, axis: Axis) -> Option<usize> {
        index(axis)
    }
    fn start_axes(&self) -> &'static [Axis] {
        &[Axis::Theta, Axis::Theta2, Axis::ThetaDot, Axis::ThetaDot2]
    }
    fn roa_axes(&self) -> (Axis, Axis) {
        (Axis::Theta, Axis::Theta2)
    }
    fn push_axis(&self) -> Option<Axis> {
        Some(Axis::ThetaDot)
    }
    fn parameters(&self) -> Vec<(&'static str, f64)> {
        let p = &self.params;
        vec![
            ("gravity (m/s²)", p.gravity),
            ("link 1 length (m)", p.link_length_1),
            ("link 2 length (m)", p.link_length_2),
            ("link 1 mass (kg)", p.link_mass_1),
            ("link 2 mass (kg)", p.link_mass_2),
            ("link 1 centre of mass from the pivot (m)", p.link_com_pos_1),
            ("link 2 centre of mass from the joint (m)", p.link_com_pos_2),
            ("link 1 moment of inertia (kg·m²)", p.link_moi_1),
            ("link 2 moment of inertia (kg·m²)", p.link_moi_2),
            ("speed bound |θ̇₁| (rad/s)", p.max_vel_1),
            ("speed bound |θ̇₂| (rad/s)", p.max_vel_2),
            ("torque magnitude (N·m)", p.torque),
            ("control period (s)", p.dt),
        ]
    }
    fn factors(&self) -> &'static [(Factor, &'static str)] {
        &[(Factor::Length, "link lengths"), (Factor::MassPole, "link masses"), (Factor::Gravity, "gravity")]
    }
    /// Length scales both links' lengths and centres of mass; mass scales both links' masses;
    /// each link's moment of inertia follows both, as a body's does (`I ∝ m·l²`). The speed
    /// bounds, the control period and the goal (in link lengths) stay. A factor of exactly 1 is
    /// a multiplication by 1, so nominal factors give every constant back as it was.
    fn scaled(&self, f: &Perturbation) -> Self {
        let p = &self.params;
        let inertia = f.masspole * f.length * f.length;
        Acrobot::new(Params {
            link_length_1: p.link_length_1 * f.length,
            link_length_2: p.link_length_2 * f.length,
            link_mass_1: p.link_mass_1 * f.masspole,
            link_mass_2: p.link_mass_2 * f.masspole,
            link_com_pos_1: p.link_com_pos_1 * f.length,
            link_com_pos_2: p.link_com_pos_2 * f.length,
            link_moi_1: p.link_moi_1 * inertia,
            link_moi_2: p.link_moi_2 * inertia,
            gravity: p.gravity * f.gravity,
            torque: p.torque * f.force,
            ..*p
        })
    }
    fn energy(&self, s: &State) -> Option<f64> {
        Some(energy(&self.params, s))
    }
    /// gymnasium's `_get_ob`: `[cos θ₁, sin θ₁, cos θ₂, sin θ₂, θ̇₁, θ̇₂]` of the float64 state,
    /// each rounded to float32.
    #[inline]
    fn observe(&self, s: &State, out: &mut [f32]) {
        let ((sin1, cos1), (sin2, cos2)) = (s[0].sin_cos(), s[1].sin_cos());
        let o = [cos1, sin1, cos2, sin2, s[2], s[3]];
        for (slot, v) in out.iter_mut().zip(o) {
            *slot = v as f32;
        }
    }
    fn observation_dim(&self) -> usize {
        6
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_factors_give_the_plant_back_and_others_reach_every_constant() {
        let a = Acrobot::default();
        assert_eq!(a.scaled(&Perturbation::default()), a);
        let s = a.scaled(&Perturbation {
            length: 2.0,
            masspole: 3.0,
            gravity: 0.5,
            force: 0.25,
            ..Default::default()
        });
        let p = s.params();
        assert_eq!(
            (p.link_length_1, p.link_length_2, p.link_com_pos_1, p.link_com_pos_2),
            (2.0, 2.0, 1.0, 1.0)
        );
        assert_eq!((p.link_mass_1, p.link_mass_2, p.link_moi_1, p.link_moi_2), (3.0, 3.0, 12.0, 12.0));
        assert_eq!((p.gravity, p.torque, p.dt), (4.9, 0.25, 0.2));
        assert_eq!(*s.coefficients(), Coefficients::of(p));
        assert_eq!(s.input(Action::Discrete(0)), -0.25);
        assert_eq!(s.input(Action::Discrete(2)), 0.25);
        assert_eq!(s.input(Action::Discrete(1)), 0.0);
    }

    #[test]
    fn axes_sit_where_the_state_has_them() {
        let a = Acrobot::default();
        let s = crate::plant::start(&a, Axis::Theta2, 0.3).unwrap();
        assert_eq!(s, [0.0, 0.3, 0.0, 0.0]);
        assert_eq!(a.component(Axis::ThetaDot2), Some(3));
        assert_eq!(a.component(Axis::X), None);
        let mut o = [0f32; 6];
        a.observe(&[0.0, std::f64::consts::PI, 1.5, -2.5], &mut o);
        assert_eq!(o, [1.0, 0.0, -1.0, (std::f64::consts::PI.sin()) as f32, 1.5, -2.5]);
    }
}
