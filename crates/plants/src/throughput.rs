//! Any plant's raw environment steps per second on the calling thread: episodes from its reset
//! distribution under uniformly random actions, resets included. Speed is measured here, never
//! asserted in tests. (The cart-pole's own measurement, with its reference ratio, is
//! [`crate::cartpole::throughput`].)

use crate::{Action, ActionSpace, Env, Plant};
use polebench_core::rng::{stream, Stream};
use rand::Rng;
use std::time::Instant;

/// Result of [`env_throughput`].
#[derive(Clone, Debug, serde::Serialize)]
pub struct PlantThroughput {
    pub steps: u64,
    pub episodes: u64,
    pub seconds: f64,
    pub steps_per_s: f64,
}

/// The actions a throughput run cycles through, drawn beforehand so that the loop times the plant
/// and not the generator: uniform over the discrete actions, or over the input's interval.
fn actions(space: ActionSpace, n: usize) -> Vec<Action> {
    let mut rng = stream(0, Stream::Actions);
    (0..n)
        .map(|_| match space {
            ActionSpace::Discrete(k) => Action::Discrete(rng.random_range(0..k)),
            ActionSpace::Box { low, high } => Action::Force(rng.random_range(low..=high)),
        })
        .collect()
}

/// Step one environment of `plant` for at least `min_seconds`, resetting at every episode end.
pub fn env_throughput<P: Plant>(plant: P, min_seconds: f64) -> polebench_core::Result<PlantThroughput> {
    let acts = actions(plant.action_space(), 4096);
    let mut env = Env::of(plant, stream(0, Stream::EnvReset(0)));
    env.reset();
    let (mut steps, mut episodes) = (0u64, 0u64);
    let start = Instant::now();
    loop {
        for _ in 0..16 {
            for &a in &acts {
                if env.step_action(a)?.episode_over() {
                    env.reset();
                    episodes += 1;
                }
            }
        }
        steps += 16 * acts.len() as u64;
        let seconds = start.elapsed().as_secs_f64();
        if seconds >= min_seconds {
            return Ok(PlantThroughput { steps, episodes, seconds, steps_per_s: steps as f64 / seconds });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{actions, env_throughput};
    use crate::cartpole::CartPole;
    use crate::{Action, ActionSpace};

    #[test]
    fn random_actions_stay_in_the_action_space() {
        assert!(actions(ActionSpace::Discrete(3), 300).iter().all(|a| matches!(a, Action::Discrete(0..=2))));
        let forces = actions(ActionSpace::Box { low: -2.0, high: 2.0 }, 300);
        assert!(forces.iter().all(|a| matches!(a, Action::Force(f) if (-2.0..=2.0).contains(f))));
    }

    #[test]
    fn a_run_counts_its_steps_and_episodes() {
        let r = env_throughput(CartPole::default(), 1e-9).unwrap();
        assert_eq!(r.steps, 16 * 4096);
        // Random pushes end a CartPole-v1 episode within a few dozen steps.
        assert!(r.episodes > 16 * 4096 / 200, "{} episodes", r.episodes);
    }
}
