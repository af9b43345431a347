//! The cart-pole plant of Barto, Sutton & Anderson (1983), written the way the reference
//! CartPole-v1 writes it: the same constants, the same operation order, libm `sin`/`cos`, no fused
//! multiply-add. That is what lets [`explicit_euler`] match the reference bit for bit.
//!
//! State is `[x, ẋ, θ, θ̇]` in float64, θ measured from upright, positive leaning toward +x.
//! [`plant::CartPole`] is this plant behind the [`crate::Plant`] trait; [`env::Env`] runs one
//! episode at a time; [`batch::Batch`] steps many environments in one call with gymnasium's
//! autoreset modes (what a vector environment needs).

pub mod batch;
pub mod engine;
pub mod env;
pub mod plant;
pub mod reference;
pub mod text;
pub mod throughput;

pub use crate::perturbed::Perturbation;
pub use env::{Env, InitDist, Step};
pub use plant::{index, start, CartPole};

/// One episode of the perturbed cart-pole.
pub type PerturbedPlant = crate::perturbed::PerturbedPlant<CartPole>;

/// `[x, ẋ, θ, θ̇]`.
pub type State = [f64; 4];

/// Which discretisation advances the state by one control step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// CartPole-v1's: position advanced with the old velocity.
    #[default]
    Explicit,
    /// MuJoCo's Euler: velocity first, position advanced with the new velocity.
    SemiImplicit,
}

impl std::fmt::Display for Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Integrator::Explicit => "explicit-Euler",
            Integrator::SemiImplicit => "semi-implicit-Euler",
        })
    }
}

impl std::str::FromStr for Integrator {
    type Err = polebench_core::Error;
    fn from_str(s: &str) -> polebench_core::Result<Self> {
        match s {
            "explicit" => Ok(Integrator::Explicit),
            "semi-implicit" => Ok(Integrator::SemiImplicit),
            other => Err(polebench_core::Error::invalid(
                "integrator",
                format!("'{other}' (expected explicit or semi-implicit)"),
            )),
        }
    }
}

/// Physical constants and limits. [`Params::default`] is CartPole-v1 exactly.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Params {
    pub gravity: f64,
    pub masscart: f64,
    pub masspole: f64,
    /// `masspole + masscart`, stored rather than recomputed, as the reference does.
    pub total_mass: f64,
    /// Half the pole's length (the distance from hinge to centre of mass).
    pub length: f64,
    /// `masspole * length`.
    pub polemass_length: f64,
    /// Magnitude of the force applied by either discrete action, N.
    pub force_mag: f64,
    /// Control period, s.
    pub tau: f64,
    pub x_threshold: f64,
    pub theta_threshold: f64,
}

impl Default for Params {
    fn default() -> Self {
        let masscart = 1.0;
        let masspole = 0.1;
        let length = 0.5;
        Params {
            gravity: 9.8,
            masscart,
            masspole,
            total_mass: masspole + masscart,
            length,
            polemass_length: masspole * length,
            force_mag: 10.0,
            tau: 0.02,
            x_threshold: 2.4,
            // Written as the reference writes it: `to_radians()` differs by one ulp.
            theta_threshold: 12.0 * 2.0 * std::f64::consts::PI / 360.0,
        }
    }
}

impl Params {
    /// The same plant with a different cart mass, keeping the derived constants consistent.
    pub fn with_masscart(mut self, masscart: f64) -> Self {
        self.masscart = masscart;
        self.total_mass = self.masspole + masscart;
        self
    }

    /// Force for a discrete action: 1 pushes toward +x, 0 toward −x.
    #[inline]
    pub fn action_force(&self, action: u8) -> f64 {
        if action == 1 {
            self.force_mag
        } else {
            -self.force_mag
        }
    }

    /// `|x| > 2.4 or |θ| > 12°`, strict, as the reference tests it after each step.
    #[inline]
    pub fn is_terminal(&self, s: &State) -> bool {
        s[0] < -self.x_threshold
            || s[0] > self.x_threshold
            || s[2] < -self.theta_threshold
            || s[2] > self.theta_threshold
    }
}

/// Closed-form `(ẍ, θ̈)` for force `force`, in the reference's operation order.
#[inline]
pub fn accelerations(p: &Params, s: &State, force: f64) -> (f64, f64) {
    accelerations_at(p, s, force, s[2].sin(), s[2].cos())
}

/// [`accelerations`] given `sin θ` and `cos θ` (the same operations after them): for stepping
/// many plants with the trigonometry of all of them taken first ([`PerturbedPlant::step_all`]).
#[inline]
pub fn accelerations_at(p: &Params, s: &State, force: f64, sintheta: f64, costheta: f64) -> (f64, f64) {
    let theta_dot = s[3];
    let temp = (force + p.polemass_length * (theta_dot * theta_dot) * sintheta) / p.total_mass;
    let thetaacc = (p.gravity * sintheta - costheta * temp)
        / (p.length * (4.0 / 3.0 - p.masspole * (costheta * costheta) / p.total_mass));
    let xacc = temp - p.polemass_length * thetaacc * costheta / p.total_mass;
    (xacc, thetaacc)
}

/// The time derivative `ṡ = f(s, F)` of the continuous system.
#[inline]
pub fn derivative(p: &Params, s: &State, force: f64) -> State {
    let (xacc, thetaacc) = accelerations(p, s, force);
    [s[1], xacc, s[3], thetaacc]
}

/// One CartPole-v1 step: every update uses the old state, so `s' = s + τ·f(s, F)` exactly.
#[inline]
pub fn explicit_euler(p: &Params, s: &State, force: f64) -> State {
    explicit_euler_at(p, s, force, s[2].sin(), s[2].cos())
}

#[inline]
fn explicit_euler_at(p: &Params, s: &State, force: f64, sintheta: f64, costheta: f64) -> State {
    let (xacc, thetaacc) = accelerations_at(p, s, force, sintheta, costheta);
    [s[0] + p.tau * s[1], s[1] + p.tau * xacc, s[2] + p.tau * s[3], s[3] + p.tau * thetaacc]
}

/// One semi-implicit (symplectic) Euler step, MuJoCo's ordering: velocities first, then
/// positions with the new velocities.
#[inline]
pub fn semi_implicit_euler(p: &Params, s: &State, force: f64) -> State {
    semi_implicit_euler_at(p, s, force, s[2].sin(), s[2].cos())
}

#[inline]
fn semi_implicit_euler_at(p: &Params, s: &State, force: f64, sintheta: f64, costheta: f64) -> State {
    let (xacc, thetaacc) = accelerations_at(p, s, force, sintheta, costheta);
    let x_dot = s[1] + p.tau * xacc;
    let theta_dot = s[3] + p.tau * thetaacc;
    [s[0] + p.tau * x_dot, x_dot, s[2] + p.tau * theta_dot, theta_dot]
}

/// One step of `integrator`.
#[inline]
pub fn step(p: &Params, integrator: Integrator, s: &State, force: f64) -> State {
    step_at(p, integrator, s, force, s[2].sin(), s[2].cos())
}

/// [`step`] given `sin θ` and `cos θ` of `s` (see [`accelerations_at`]).
#[inline]
pub fn step_at(
    p: &Params,
    integrator: Integrator,
    s: &State,
    force: f64,
    sintheta: f64,
    costheta: f64,
) -> State {
    match integrator {
        Integrator::Explicit => explicit_euler_at(p, s, force, sintheta, costheta),
        Integrator::SemiImplicit => semi_implicit_euler_at(p, s, force, sintheta, costheta),
    }
}

/// Total mechanical energy: cart and rod kinetic energy plus the rod's potential energy, with
/// the uniform-rod inertia `m·l²/3` about its centre (the `4/3` of the closed form).
pub fn energy(p: &Params, s: &State) -> f64 {
    let (x_dot, theta, theta_dot) = (s[1], s[2], s[3]);
    let m = p.masspole;
    let l = p.length;
    let inertia_cm = m * l * l / 3.0;
    // Pole centre of mass at (x + l sinθ, l cosθ).
    let vx = x_dot + l * theta.cos() * theta_dot;
    let vy = -l * theta.sin() * theta_dot;
    let kinetic = 0.5 * p.masscart * x_dot * x_dot
        + 0.5 * m * (vx * vx + vy * vy)
        + 0.5 * inertia_cm * theta_dot * theta_dot;
    kinetic + m * p.gravity * l * theta.cos()
}

/// Horizontal momentum of cart plus pole, conserved when no force acts.
pub fn horizontal_momentum(p: &Params, s: &State) -> f64 {
    p.total_mass * s[1] + p.polemass_length * s[2].cos() * s[3]
}

/// One step of a [`rollout`]: the state after the action and the two flags as the reference
/// would report them (the reference keeps integrating after termination).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RolloutStep {
    pub state: State,
    pub terminated: bool,
    /// The 500-step clock ran out on this step (or had run out before it).
    pub truncated: bool,
}

/// Step the plant from exactly `s0` through `actions` (0/1), not stopping at termination.
pub fn rollout(p: &Params, integrator: Integrator, s0: State, actions: &[u8]) -> Vec<RolloutStep> {
    let mut s = s0;
    actions
        .iter()
        .enumerate()
        .map(|(t, &a)| {
            s = step(p, integrator, &s, p.action_force(a));
            RolloutStep {
                state: s,
                terminated: p.is_terminal(&s),
                truncated: t + 1 >= env::MAX_EPISODE_STEPS as usize,
            }
        })
        .collect()
}
