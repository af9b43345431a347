//! Pendulum-v1 as a [`Plant`]: its components are `[θ, θ̇]`, its action a torque in
//! `[−max_torque, max_torque]`, it never terminates and is truncated at 200 steps, and each step
//! earns minus the cost of the state it starts from (see [`super`] for the equations).

use super::{
    angle_normalize, clip32, clip64, energy, square, square_f32, Params, State, MAX_EPISODE_STEPS, RESET_HIGH,
};
use crate::plant::{ActionSpace, Axis, Factor, InitDist, Plant};
use crate::Goal;
use crate::{Action, Perturbation};

/// How close to the top (rad, |θ| after wrapping) a held swing-up must stay: the 0.1.
pub const GOAL_ANGLE: f64 = 0.1;

/// The pendulum with constants `params`. The default is Pendulum-v1.
///
/// The coefficients gymnasium recomputes each step from the constants are computed once here,
/// by the same operations, so each holds the bits the reference's step has.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pendulum {
    params: Params,
    /// `3 * g / (2 * l)`, float64.
    gravity_coef: f64,
    /// `3.0 / (m * l**2)` rounded to float32, as numpy rounds a Python float meeting a float32.
    torque_coef: f32,
    /// `max_torque` rounded to float32 (the clip's bounds, cast the same way).
    max_torque: f32,
}

impl Default for Pendulum {
    fn default() -> Self {
        Pendulum::new(Params::default())
    }
}

/// `0.001` as numpy rounds the Python float meeting the float32 `u**2`.
const TORQUE_COST: f32 = 0.001f64 as f32;

impl Pendulum {
    /// The pendulum with these constants.
    pub fn new(params: Params) -> Self {
        Pendulum {
            gravity_coef: 3.0 * params.g / (2.0 * params.l),
            torque_coef: (3.0 / (params.m * square(params.l))) as f32,
            max_torque: params.max_torque as f32,
            params,
        }
    }

    /// The constants.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// `3g/(2l)`, the gravity term's coefficient of `sin θ` in the step.
    pub fn gravity_coef(&self) -> f64 {
        self.gravity_coef
    }

    /// The largest magnitude of the step's torque term, `f32(3/(m·l²))·u` in float32 at the
    /// torque limit (rounding is monotone, so no admissible torque gives more).
    pub fn torque_term_bound(&self) -> f64 {
        f64::from(self.torque_coef * self.max_torque)
    }

    /// The torque gymnasium applies for `input`: rounded to float32 (its action's dtype), then
    /// clipped to `±max_torque`.
    #[inline]
    pub fn torque(&self, input: f64) -> f32 {
        clip32(input as f32, -self.max_torque, self.max_torque)
    }

    /// The step given `sin θ` of `s`, in the reference's operation order.
    #[inline]
    fn step_at(&self, s: &State, input: f64, sin: f64) -> State {
        let p = &self.params;
        let torque_term = self.torque_coef * self.torque(input);
        let thdot = s[1] + (self.gravity_coef * sin + f64::from(torque_term)) * p.dt;
        let thdot = clip64(thdot, -p.max_speed, p.max_speed);
        [s[0] + thdot * p.dt, thdot]
    }

    /// The cost of a step from `s` under `input` (the reward is its negative).
    #[inline]
    pub fn cost(&self, s: &State, input: f64) -> f64 {
        let u = self.torque(input);
        square(angle_normalize(s[0])) + 0.1 * square(s[1]) + f64::from(TORQUE_COST * square_f32(u))
    }

    /// The step's Jacobians at `s` (where the speed clip is not active), from the equations:
    /// `(A, B)` with `s' ≈ s'₀ + A·δs + B·δu` for `s = [θ, θ̇]`. Semi-implicit Euler gives
    /// `A = [[1 + dt²·a·cos θ, dt], [dt·a·cos θ, 1]]` and `B = [dt²·b, dt·b]`, with
    /// `a = 3g/(2l)` and `b = 3/(m·l²)`.
    pub fn jacobian(&self, s: &State) -> ([[f64; 2]; 2], [f64; 2]) {
        let p = &self.params;
        let a = 3.0 * p.g / (2.0 * p.l) * s[0].cos();
        let b = 3.0 / (p.m * p.l * p.l);
        let h = p.dt;
        ([[1.0 + h * h * a, h], [h * a, 1.0]], [h * h * b, h * b])
    }

    /// [`Pendulum::jacobian`] at the upright at rest (what LQR linearises about).
    pub fn upright_jacobian(&self) -> ([[f64; 2]; 2], [f64; 2]) {
        self.jacobian(&[0.0, 0.0])
    }
}

impl Plant for Pendulum {
    type State = State;
    type Prepared = f64;

    fn describe(&self) -> String {
        "Pendulum-v1".into()
    }
    fn action_space(&self) -> ActionSpace {
        ActionSpace::Box { low: -self.params.max_torque, high: self.params.max_torque }
    }
    /// A torque is the input itself; a discrete action has no torque, so it is NaN (which
    /// [`crate::Env::step_action`] never lets through: it refuses the action first).
    #[inline]
    fn input(&self, a: Action) -> f64 {
        match a {
            Action::Force(u) => u,
            Action::Discrete(_) => f64::NAN,
        }
    }
    fn actuator(&self) -> String {
        format!("{} N·m", polebench_core::fmt::num(self.params.max_torque))
    }
    #[inline]
    fn prepare(&self, s: &State) -> f64 {
        s[0].sin()
    }
    #[inline]
    fn step_prepared(&self, s: &State, input: f64, sin: f64) -> State {
        self.step_at(s, input, sin)
    }
    #[inline]
    fn terminated(&self, _s: &State) -> bool {
        false
    }
    fn max_steps(&self) -> u32 {
        MAX_EPISODE_STEPS
    }
    /// Pendulum-v1 never terminates: a swing-up succeeds by reaching the top and holding it.
    fn goal(&self) -> Goal {
        Goal::Settle
    }
    /// Within [`GOAL_ANGLE`] of the top, the angle wrapped as gymnasium wraps it.
    fn at_goal(&self, s: &State) -> bool {
        angle_normalize(s[0]).abs() < GOAL_ANGLE
    }
    #[inline]
    fn reward(&self, prev: &State, _next: &State, input: f64, _terminated: bool) -> f64 {
        -self.cost(prev, input)
    }
    fn reset_distribution(&self) -> InitDist<State> {
        InitDist::Uniform { low: [-RESET_HIGH[0], -RESET_HIGH[1]], high: RESET_HIGH }
    }
    /// The angle's peak is of the wrapped angle (θ itself grows without bound once the
    /// pendulum spins); there is no position.
    #[inline]
    fn peaks(&self, s: &State) -> [f64; 2] {
        [angle_normalize(s[0]).abs(), 0.0]
    }
    fn component(&self, axis: Axis) -> Option<usize> {
        match axis {
            Axis::Theta => Some(0),
            Axis::ThetaDot => Some(1),
            Axis::X | Axis::XDot | Axis::Theta2 | Axis::ThetaDot2 => None,
        }
    }
    fn start_axes(&self) -> &'static [Axis] {
        &[Axis::ThetaDot, Axis::Theta]
    }
    fn roa_axes(&self) -> (Axis, Axis) {
        (Axis::Theta, Axis::ThetaDot)
    }
    fn push_axis(&self) -> Option<Axis> {
        Some(Axis::ThetaDot)
    }
    fn parameters(&self) -> Vec<(&'static str, f64)> {
        let p = &self.params;
        vec![
            ("gravity (m/s²)", p.g),
            ("rod mass (kg)", p.m),
            ("rod length (m)", p.l),
            ("control period (s)", p.dt),
            ("speed limit |θ̇| (rad/s)", p.max_speed),
            ("torque limit |u| (N·m)", p.max_torque),
        ]
    }
    fn factors(&self) -> &'static [(Factor, &'static str)] {
        &[(Factor::Length, "rod length"), (Factor::MassPole, "rod mass"), (Factor::Gravity, "gravity")]
    }
    /// Length, mass and gravity scale `l`, `m` and `g`; the actuator fraction scales the torque
    /// limit (the clip), so a weaker actuator saturates lower. The cart's mass factor has
    /// nothing to act on.
    fn scaled(&self, f: &Perturbation) -> Self {
        let p = &self.params;
        Pendulum::new(Params {
            g: p.g * f.gravity,
            m: p.m * f.masspole,
            l: p.l * f.length,
            max_torque: p.max_torque * f.force,
            ..*p
        })
    }
    fn energy(&self, s: &State) -> Option<f64> {
        Some(energy(&self.params, s))
    }
    /// `[cos θ, sin θ, θ̇]` in float32, each computed in float64 and rounded, as `_get_obs`.
    #[inline]
    fn observe(&self, s: &State, out: &mut [f32]) {
        out[0] = s[0].cos() as f32;
        out[1] = s[0].sin() as f32;
        out[2] = s[1] as f32;
    }
    fn observation_dim(&self) -> usize {
        3
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Env;
    use polebench_core::rng::{stream, Stream};

    /// An episode from the plant's own reset distribution runs exactly 200 steps, never
    /// terminates and is truncated on the 200th; stepping after that is refused.
    #[test]
    fn an_episode_is_200_steps_then_truncated() {
        let mut env = Env::of(Pendulum::default(), stream(3, Stream::Checks(31)));
        let s0 = env.reset();
        assert!(s0[0].abs() <= std::f64::consts::PI && s0[1].abs() <= 1.0, "{s0:?}");
        let mut n = 0;
        loop {
            let step = env.step_action(Action::Force(1.5)).unwrap();
            n += 1;
            assert!(!step.terminated);
            assert!(step.reward <= 0.0);
            if step.episode_over() {
                assert!(step.truncated);
                break;
            }
        }
        assert_eq!(n, 200);
        assert!(env.step_action(Action::Force(0.0)).is_err());
    }

    /// A discrete action is refused by the episode runner, naming the action space; a
    /// non-finite torque as well.
    #[test]
    fn discrete_and_non_finite_actions_are_refused() {
        let mut env = Env::of(Pendulum::default(), stream(3, Stream::Checks(31)));
        env.reset();
        let e = env.step_action(Action::Discrete(1)).unwrap_err().to_string();
        assert!(e.contains("an input in [-2, 2]") && e.contains("discrete action 1"), "{e}");
        assert!(env.step_action(Action::Force(f64::NAN)).is_err());
        assert!(Pendulum::default().input(Action::Discrete(0)).is_nan());
    }

    /// Nominal factors give the plant back bit for bit; others reach the constants.
    #[test]
    fn scaled_reaches_the_constants() {
        let p = Pendulum::default();
        assert_eq!(p.scaled(&Perturbation::default()), p);
        let q = p.scaled(&Perturbation {
            length: 2.0,
            masspole: 0.5,
            gravity: 0.981,
            force: 0.25,
            masscart: 7.0,
            ..Default::default()
        });
        let c = q.params();
        assert_eq!((c.l, c.m, c.g, c.max_torque), (2.0, 0.5, 9.81, 0.5));
        assert_eq!(q.torque(3.0), 0.5);
        assert_eq!(q.action_space(), ActionSpace::Box { low: -0.5, high: 0.5 });
        assert_eq!(p.actuator(), "2 N·m");
    }

    /// The input is rounded to float32 before anything else: an f64 torque and its float32
    /// rounding step to the same state, and outside the range the limit applies.
    #[test]
    fn an_f64_input_is_its_float32_rounding() {
        let p = Pendulum::default();
        let s = [0.4, -1.2];
        let u = 1.234567890123;
        assert_eq!(p.step(&s, u), p.step(&s, f64::from(u as f32)));
        assert_eq!(p.step(&s, 1e300), p.step(&s, 2.0));
        assert_eq!(p.step(&s, -3.0), p.step(&s, -2.0));
    }
}
