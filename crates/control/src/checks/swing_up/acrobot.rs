//! Acrobot-v1's swing-up checks A-SU1 to A-SU3 (see [`super`]).

use super::{episode, Outcome};
use crate::Controller;
use polebench_core::rng::{stream, Stream};
use polebench_plants::acrobot::{is_terminal, Acrobot, State};
use polebench_plants::checks::Check;
use polebench_plants::Plant;

/// How many starts A-SU2 draws from the reset distribution.
pub const STARTS: u32 = 100;

/// gymnasium's `reward_threshold` for Acrobot-v1.
pub const REWARD_THRESHOLD: f64 = -100.0;

/// The run seed and stream of A-SU2's starts.
const SEED: u64 = 31;
const STREAM: Stream = Stream::Checks(3110);

/// One episode of `c` from `s0`; its arrival is the step that reached the goal.
pub fn run<C: Controller<State>>(plant: &Acrobot, c: &C, s0: State) -> Outcome {
    episode(plant, c, s0, is_terminal)
}

/// A-SU1 to A-SU3 for `c` on `plant`.
pub fn checks<C: Controller<State>>(plant: &Acrobot, c: &C) -> Vec<Check> {
    let mut out = vec![from_rest(plant, c)];
    out.extend(from_resets(plant, c));
    out
}

/// A-SU1: from rest at the bottom, the goal within the episode.
pub fn from_rest<C: Controller<State>>(plant: &Acrobot, c: &C) -> Check {
    let o = run(plant, c, [0.0; 4]);
    let what = format!(
        "{} from rest at the bottom ([0, 0, 0, 0]): the step the goal −cos θ₁ − cos(θ₁ + θ₂) > 1 is reached",
        c.name()
    );
    let measured = o.arrival.map_or("never in 500 steps".to_string(), |n| format!("step {n}"));
    let check = Check::new("A-SU1", &what, measured, "≤ 500", o.arrival.is_some());
    match o.arrival {
        Some(n) => check.with_value(f64::from(n)),
        None => check,
    }
}

/// The starts of A-SU2: [`STARTS`] draws from the plant's reset distribution on a fixed stream.
pub fn reset_starts(plant: &Acrobot) -> Vec<State> {
    starts_on(plant, STREAM)
}

/// [`STARTS`] draws from the plant's reset distribution on stream `which` of seed 31 (the
/// swing-up's gains were chosen on another stream than the check's, `Checks(3111)`).
pub fn starts_on(plant: &Acrobot, which: Stream) -> Vec<State> {
    let mut rng = stream(SEED, which);
    let dist = plant.reset_distribution();
    (0..STARTS).map(|_| dist.sample(&mut rng)).collect()
}

/// The median of `steps` (each start's steps to the goal, `None` for one that never reaches it
/// within the episode, which counts as later than any that does), as text: `> limit` when the
/// middle of the sorted starts is one that never reaches it.
pub fn median(steps: &[Option<u32>], limit: u32) -> String {
    let mut v: Vec<u32> = steps.iter().map(|s| s.unwrap_or(u32::MAX)).collect();
    v.sort_unstable();
    let n = v.len();
    if n == 0 {
        return "none".into();
    }
    let (lo, hi) = (v[(n - 1) / 2], v[n / 2]);
    if hi == u32::MAX {
        format!("> {limit}")
    } else {
        polebench_core::fmt::num(0.5 * (f64::from(lo) + f64::from(hi)))
    }
}

/// A-SU2 and A-SU3: the steps to the goal from [`reset_starts`], and the mean return against
/// [`REWARD_THRESHOLD`].
pub fn from_resets<C: Controller<State>>(plant: &Acrobot, c: &C) -> Vec<Check> {
    let outcomes: Vec<Outcome> = reset_starts(plant).into_iter().map(|s| run(plant, c, s)).collect();
    let arrivals: Vec<Option<u32>> = outcomes.iter().map(|o| o.arrival).collect();
    let reached = arrivals.iter().flatten().count();
    let never = outcomes.len() - reached;
    let mean_ret = outcomes.iter().map(|o| o.ret).sum::<f64>() / outcomes.len() as f64;
    let what = format!(
        "{} from {STARTS} starts of the reset distribution U(−0.1, 0.1)⁴ (polebench stream Checks(3110), seed {SEED}): steps to the goal, median and largest, and the starts that never reach it in {} (the value: how many do)",
        c.name(),
        plant.max_steps()
    );
    let largest = arrivals.iter().flatten().max().map_or("none".to_string(), |n| n.to_string());
    let a2 = Check::measurement(
        "A-SU2",
        &what,
        format!("median {}, largest {largest}, {never} never", median(&arrivals, plant.max_steps())),
        reached as f64,
    );
    let a3 = Check::new(
        "A-SU3",
        &format!("{}: the mean return of those {STARTS} episodes against gymnasium's reward_threshold for Acrobot-v1", c.name()),
        format!("{mean_ret:.2}"),
        "≥ −100",
        mean_ret >= REWARD_THRESHOLD,
    )
    .with_value(mean_ret);
    vec![a2, a3]
}

#[cfg(test)]
mod tests {
    use super::super::Constant;
    use super::*;
    use crate::swing_up::acrobot::SpongPumping;
    use polebench_plants::Action;

    /// The swing-up reaches the goal from rest and from every reset start, and beats gymnasium's
    /// threshold on the check's starts.
    #[test]
    fn the_swing_up_reaches_the_goal() {
        let plant = Acrobot::default();
        let c = SpongPumping::nominal(&plant);
        let all = checks(&plant, &c);
        assert!(all.iter().all(|c| c.pass), "{all:?}");
        assert_eq!(all[1].value, Some(f64::from(STARTS)), "{:?}", all[1]);
        let rest = run(&plant, &c, [0.0; 4]);
        let n = rest.arrival.unwrap();
        // −1 per step but the goal's, 0.
        assert_eq!(rest.ret, -f64::from(n - 1));
    }

    /// Action 1 (no torque) leaves it hanging: A-SU1 and A-SU3 fail and no start reaches the goal.
    #[test]
    fn a_controller_that_does_nothing_fails() {
        let plant = Acrobot::default();
        let all = checks(&plant, &Constant(Action::Discrete(1)));
        assert!(!all[0].pass && !all[2].pass, "{all:?}");
        assert_eq!(all[1].value, Some(0.0));
        assert!(
            all[1].measured.contains("median > 500") && all[1].measured.contains("100 never"),
            "{:?}",
            all[1]
        );
        assert_eq!(all[2].value, Some(-500.0));
    }

    /// The median counts a start that never arrives as later than any that does.
    #[test]
    fn the_median_is_censored() {
        assert_eq!(median(&[Some(3), Some(5), None], 500), "5");
        assert_eq!(median(&[Some(3), None, None], 500), "> 500");
        assert_eq!(median(&[Some(3), Some(4), Some(6), None], 500), "5");
        assert_eq!(median(&[], 500), "none");
    }

    /// The starts are the reset distribution's, reproducibly, and the tuning stream's differ.
    #[test]
    fn the_starts_are_reproducible_and_not_the_tuning_ones() {
        let plant = Acrobot::default();
        let a = reset_starts(&plant);
        assert_eq!(a, reset_starts(&plant));
        assert_eq!(a.len(), STARTS as usize);
        assert!(a.iter().flatten().all(|x| x.abs() <= 0.1));
        assert_ne!(a, starts_on(&plant, Stream::Checks(3111)));
    }
}
