//! Run one episode of a controller on the plant and keep every state and applied force: the
//! only place in `render` that steps the physics, and it does so through [`Env`] so the episode
//! ends exactly where the measured ones do (strict thresholds, 500-step cap).

use polebench_control::Controller;
use polebench_core::Result;
use polebench_plants::cartpole::{Env, Params, State};

/// A recorded episode: `states[0]` is the initial state, `states[t + 1]` the state after
/// `forces[t]` was applied.
#[derive(Clone, Debug)]
pub struct Trajectory {
    pub controller: String,
    pub params: Params,
    pub states: Vec<State>,
    pub forces: Vec<f64>,
    pub outcome: Outcome,
}

/// How the episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The clock ran out after this many steps with the pole up and the cart on the track.
    Survived(u32),
    /// The pole passed 12° or the cart left the track on this step (1-based).
    Fell(u32),
}

impl Trajectory {
    /// Number of control steps taken.
    pub fn steps(&self) -> usize {
        self.forces.len()
    }

    /// Largest |θ| over the episode, the terminal state included, as a percentage of the limit.
    pub fn peak_theta_percent(&self) -> f64 {
        let peak = self.states.iter().map(|s| s[2].abs()).fold(0.0, f64::max);
        100.0 * peak / self.params.theta_threshold
    }

    /// One line for a person: "survives 500 steps" or "falls at step N (t s)", and peak |θ|.
    pub fn summary(&self) -> String {
        let what = match self.outcome {
            Outcome::Survived(n) => format!("survives {n} steps"),
            Outcome::Fell(n) => format!("falls at step {n} ({:.2} s)", n as f64 * self.params.tau),
        };
        format!("{}: {what}, peak |θ| {:.0} % of the limit", self.controller, self.peak_theta_percent())
    }
}

/// Reset `env` to exactly `s0` and let `controller` act until the episode ends.
pub fn record(env: &mut Env, controller: &dyn Controller, s0: State) -> Result<Trajectory> {
    let mut states = vec![env.reset_to(s0)];
    let mut forces = Vec::new();
    let outcome = loop {
        let force = controller.act(&env.state()).force(&env.plant.params);
        let step = env.step_force(force)?;
        states.push(step.obs);
        forces.push(force);
        // `terminated` wins when both happen on the 500th step: the pole did fall.
        if step.terminated {
            break Outcome::Fell(env.steps());
        }
        if step.truncated {
            break Outcome::Survived(env.steps());
        }
    };
    Ok(Trajectory { controller: controller.name(), params: env.plant.params, states, forces, outcome })
}

#[cfg(test)]
mod tests {
    use super::*;
    use polebench_plants::Action;

    struct Push(u8);
    impl Controller for Push {
        fn name(&self) -> String {
            format!("push {}", self.0)
        }
        fn act(&self, _: &State) -> Action {
            Action::Discrete(self.0)
        }
    }

    #[test]
    fn records_the_env_trajectory_and_stops_where_the_env_does() {
        let mut env = Env::seeded(1);
        let traj = record(&mut env, &Push(1), [0.0, 0.0, 0.0, 0.0]).unwrap();
        // Pushing one way tips the pole the other way until it passes 12°.
        let Outcome::Fell(n) = traj.outcome else { panic!("constant push should fall") };
        assert_eq!(traj.steps(), n as usize);
        assert_eq!(traj.states.len(), traj.steps() + 1);
        assert!(traj.states.last().unwrap()[2] < -env.plant.params.theta_threshold);
        assert!(traj.states[..n as usize].iter().all(|s| !env.plant.params.is_terminal(s)));
        assert!(traj.peak_theta_percent() > 100.0);
        // Same states as stepping the plant directly.
        let mut s = [0.0; 4];
        for (t, f) in traj.forces.iter().enumerate() {
            assert_eq!(*f, 10.0);
            s = polebench_plants::cartpole::step(&env.plant.params, env.plant.integrator, &s, *f);
            assert_eq!(s, traj.states[t + 1]);
        }
        assert!(traj.summary().contains(&format!("falls at step {n}")));
    }
}
