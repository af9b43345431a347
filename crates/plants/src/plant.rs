//! The seam every plant implements, and everything above this crate is written against: what a
//! plant's state is, what a controller may do to it, how it steps, when an episode ends, where
//! episodes start, which of its parameters a robustness profile may scale, and its energy.
//!
//! A plant is a value (its parameters), so a perturbed plant is another value of the same type
//! ([`Plant::scaled`]). Stepping is split in two, [`Plant::prepare`] then
//! [`Plant::step_prepared`], so that a batch of plants can take every plant's transcendental
//! functions first and then the arithmetic ([`crate::PerturbedPlant::step_all`]): the same
//! operations in the same order as [`Plant::step`], only scheduled so the processor overlaps
//! many plants' chains. The cart-pole ([`crate::cartpole::CartPole`]) is the first plant.

use crate::Action;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::fmt::Debug;
use std::ops::{Index, IndexMut};

/// A plant's state: a fixed number of float64 components, in the reference's order.
pub trait StateVector:
    Copy
    + Debug
    + PartialEq
    + Send
    + Sync
    + 'static
    + AsRef<[f64]>
    + AsMut<[f64]>
    + Index<usize, Output = f64>
    + IndexMut<usize>
{
    /// The number of components.
    const DIM: usize;
    /// Every component zero (the origin the basin measurements start from).
    fn zero() -> Self;
    /// The state with exactly these components, if there are [`StateVector::DIM`] of them.
    fn from_slice(v: &[f64]) -> Option<Self>;
}

impl<const N: usize> StateVector for [f64; N] {
    const DIM: usize = N;
    fn zero() -> Self {
        [0.0; N]
    }
    fn from_slice(v: &[f64]) -> Option<Self> {
        v.try_into().ok()
    }
}

/// What a controller may do to a plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ActionSpace {
    /// `n` discrete actions, `0..n` ([`Action::Discrete`]).
    Discrete(u8),
    /// One continuous input in `[low, high]` ([`Action::Force`]).
    Box { low: f64, high: f64 },
}

impl std::fmt::Display for ActionSpace {
    /// The space in words, numbers through the one formatter: "actions 0 to 2", "an input in
    /// [-2, 2]".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ActionSpace::Discrete(n) => write!(f, "actions 0 to {}", n.saturating_sub(1)),
            ActionSpace::Box { low, high } => {
                let n = polebench_core::fmt::num;
                write!(f, "an input in [{}, {}]", n(*low), n(*high))
            }
        }
    }
}

/// A component of a start state that a bisection may perturb from the origin, by the name it has
/// in every plant that has it. Each plant says which of them it has and where they sit in its
/// state ([`Plant::component`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    ThetaDot,
    XDot,
    Theta,
    /// A position (the double integrator's).
    X,
    /// The second link's angle (Acrobot-v1's θ₂, the double cart-pole's upper pole).
    Theta2,
    /// The second link's angular speed.
    ThetaDot2,
}

impl Axis {
    /// Symbol and unit for tables.
    pub fn label(self) -> &'static str {
        match self {
            Axis::ThetaDot => "θ̇₀ (rad/s)",
            Axis::XDot => "ẋ₀ (m/s)",
            Axis::Theta => "θ₀ (rad)",
            Axis::X => "x₀ (m)",
            Axis::Theta2 => "θ₂₀ (rad)",
            Axis::ThetaDot2 => "θ̇₂₀ (rad/s)",
        }
    }
    /// The symbol alone.
    pub fn symbol(self) -> &'static str {
        match self {
            Axis::ThetaDot => "θ̇",
            Axis::XDot => "ẋ",
            Axis::Theta => "θ",
            Axis::X => "x",
            Axis::Theta2 => "θ₂",
            Axis::ThetaDot2 => "θ̇₂",
        }
    }
    /// The unit alone.
    pub fn unit(self) -> &'static str {
        match self {
            Axis::ThetaDot => "rad/s",
            Axis::XDot => "m/s",
            Axis::Theta => "rad",
            Axis::X => "m",
            Axis::Theta2 => "rad",
            Axis::ThetaDot2 => "rad/s",
        }
    }
    /// The name in JSON keys and file names (`theta_dot`).
    pub fn name(self) -> &'static str {
        match self {
            Axis::ThetaDot => "theta_dot",
            Axis::XDot => "x_dot",
            Axis::Theta => "theta",
            Axis::X => "x",
            Axis::Theta2 => "theta2",
            Axis::ThetaDot2 => "theta_dot2",
        }
    }
}

/// A physical parameter a robustness profile may scale (model mismatch).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Factor {
    /// The pole's (or link's) length.
    Length,
    /// The pole's mass.
    MassPole,
    /// The cart's mass (the double integrator's only mass).
    MassCart,
    Gravity,
}

/// Where episodes start.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitDist<S> {
    /// Each component drawn independently from `U(low[i], high[i])`.
    Uniform { low: S, high: S },
    /// Always exactly this state (the basin measurements start from the origin).
    Fixed(S),
}

impl<S: StateVector> InitDist<S> {
    /// Draw one initial state.
    pub fn sample(&self, rng: &mut ChaCha8Rng) -> S {
        match self {
            InitDist::Fixed(s) => *s,
            InitDist::Uniform { low, high } => {
                let mut s = S::zero();
                for i in 0..S::DIM {
                    let u: f64 = rng.random();
                    s[i] = low[i] + (high[i] - low[i]) * u;
                }
                s
            }
        }
    }
}

/// A plant: a discrete-time system with a float64 state, stepped in the reference's operation
/// order, whose episodes end on a termination test or a step limit.
pub trait Plant: Clone + Debug + PartialEq + Send + Sync + 'static {
    type State: StateVector;
    /// What [`Plant::prepare`] computes before a step's arithmetic (the cart-pole's sin θ and
    /// cos θ); `()` where nothing is worth taking first.
    type Prepared: Copy;

    /// The plant as tables name it ("CartPole-v1 (explicit Euler)").
    fn describe(&self) -> String;
    /// What a controller may do.
    fn action_space(&self) -> ActionSpace;
    /// The input (force, torque) an action applies. A discrete action's is the plant's own
    /// actuator (scaled with it); a continuous action is the input itself.
    fn input(&self, a: Action) -> f64;
    /// The actuator in words, for a profile's "fraction of …" ("10 N").
    fn actuator(&self) -> String;

    /// The part of a step from `s` computed first in a batch (see the module doc).
    fn prepare(&self, s: &Self::State) -> Self::Prepared;
    /// One control step from `s` under `input`, given `prepare(s)`.
    fn step_prepared(&self, s: &Self::State, input: f64, prepared: Self::Prepared) -> Self::State;
    /// One control step from `s` under `input`.
    #[inline]
    fn step(&self, s: &Self::State, input: f64) -> Self::State {
        self.step_prepared(s, input, self.prepare(s))
    }
    /// Whether `s`, reached by a step, ends the episode (the reference's test, applied after
    /// each step).
    fn terminated(&self, s: &Self::State) -> bool;
    /// The episode's step limit (truncation).
    fn max_steps(&self) -> u32;
    /// The reward of the step from `prev` that reached `next` under `input` (Pendulum-v1's cost
    /// is a function of the state a step starts from).
    fn reward(&self, prev: &Self::State, next: &Self::State, input: f64, terminated: bool) -> f64;
    /// Where the reference's episodes start.
    fn reset_distribution(&self) -> InitDist<Self::State>;

    /// The two magnitudes an episode records the largest of, as `[angle, position]` (the
    /// cart-pole's |θ| and |x|; 0 for what a plant does not have).
    fn peaks(&self, s: &Self::State) -> [f64; 2];
    /// Where `axis` sits in the state, if the plant has it.
    fn component(&self, axis: Axis) -> Option<usize>;
    /// The start axes a profile bisects from the origin, in table order.
    fn start_axes(&self) -> &'static [Axis];
    /// The axes of the region-of-attraction grid: `(columns, rows)`.
    fn roa_axes(&self) -> (Axis, Axis);
    /// The component a push adds to, if the plant can be pushed.
    fn push_axis(&self) -> Option<Axis>;

    /// The nominal parameters, by name (for documents).
    fn parameters(&self) -> Vec<(&'static str, f64)>;
    /// The parameters a profile may scale, in table order, each with its name in words.
    fn factors(&self) -> &'static [(Factor, &'static str)];
    /// This plant with each factor of `f` applied and its actuator at `f.force` of its own. A
    /// factor of exactly 1 leaves its parameter (and everything derived from it) as it is, so
    /// nominal factors give this plant back bit for bit.
    fn scaled(&self, f: &crate::Perturbation) -> Self;

    /// What a successful episode is ([`crate::Goal`]): by default, one that lasts.
    fn goal(&self) -> crate::Goal {
        crate::Goal::Survive
    }
    /// Whether `s` is at the plant's goal, for a goal other than [`crate::Goal::Survive`].
    fn at_goal(&self, s: &Self::State) -> bool {
        let _ = s;
        false
    }

    /// The mechanical energy of `s`, where the plant has one.
    fn energy(&self, s: &Self::State) -> Option<f64> {
        let _ = s;
        None
    }
    /// What a policy observes of `s` (by default the state itself, cast to f32).
    fn observe(&self, s: &Self::State, out: &mut [f32]) {
        for (o, v) in out.iter_mut().zip(s.as_ref()) {
            *o = *v as f32;
        }
    }
    /// The width of [`Plant::observe`]'s output.
    fn observation_dim(&self) -> usize {
        Self::State::DIM
    }
}

/// The state with every component zero but `axis`, at `v`: the start a bisection along `axis`
/// tests. `None` when the plant has no such component.
pub fn start<P: Plant>(plant: &P, axis: Axis, v: f64) -> Option<P::State> {
    let i = plant.component(axis)?;
    let mut s = P::State::zero();
    s[i] = v;
    Some(s)
}
