//! A witness of the physical limit on one initial-state axis of a plant with discrete actions:
//! the largest start found from which some action sequence lasts the whole episode, that
//! sequence replayed on the plant. It bounds the limit from below only — no refutation above it
//! — and so bounds every controller's fraction of the limit from above.
//!
//! The sequences come from a beam search: each step expands every kept state by every action,
//! drops those that terminate, and keeps the `width` with the smallest LQR cost-to-go
//! `(s − s*)ᵀ P (s − s*)`; after `horizon` steps the kept states, best first, are handed to the
//! LQR (nearest action) to the end of the episode, and the first that lasts is the witness.
//! Bisection over the axis then finds the largest start the search saves.

use super::search_tree;
use polebench_control::lqr::upright::UprightLqr;
use polebench_control::Controller;
use polebench_plants::{Action, ActionSpace, Axis, Plant};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// How hard to search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BeamOptions {
    /// States kept per step.
    pub width: u32,
    /// Steps searched before the LQR takes over.
    pub horizon: u32,
    /// Bisection steps between the largest start known saved and the smallest not.
    pub bisections: u32,
}

impl Default for BeamOptions {
    fn default() -> Self {
        BeamOptions { width: 1024, horizon: 60, bisections: 14 }
    }
}

/// The witness on one axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BeamWitness {
    pub axis: Axis,
    /// The largest start saved: the witness's value on the axis.
    pub value: f64,
    /// The bisection's other end: the smallest value tried that the search did not save (not a
    /// refutation: a wider search might).
    pub not_found_at: f64,
    /// One discrete action per step, for the whole episode.
    pub actions: Vec<u32>,
    /// Steps the replay lasted (the episode's limit, or the witness is refused).
    pub replayed_steps: u32,
    pub options: BeamOptions,
    pub seconds: f64,
}

type Node<const N: usize> = search_tree::Node<[f64; N], u32>;

/// The actions of a witness from `s0`, if the search finds one.
pub fn survive<const N: usize, P, C>(
    plant: &P,
    lqr: &UprightLqr<N>,
    hold: &C,
    s0: [f64; N],
    opts: BeamOptions,
) -> Option<Vec<u32>>
where
    P: Plant<State = [f64; N]>,
    C: Controller<[f64; N]> + ?Sized,
{
    let ActionSpace::Discrete(n) = plant.action_space() else { return None };
    let mut layers = vec![vec![Node { state: s0, parent: 0, choice: 0 }]];
    let horizon = opts.horizon.min(plant.max_steps());
    for _ in 0..horizon {
        let mut next: Vec<(f64, Node<N>)> = Vec::new();
        for (k, node) in layers.last().expect("the start").iter().enumerate() {
            for a in 0..n {
                let s = plant.step(&node.state, plant.input(Action::Discrete(a)));
                if !plant.terminated(&s) {
                    next.push((
                        lqr.cost_to_go(&s),
                        Node { state: s, parent: k as u32, choice: u32::from(a) },
                    ));
                }
            }
        }
        if next.is_empty() {
            return None;
        }
        next.sort_by(|x, y| x.0.total_cmp(&y.0));
        next.truncate(opts.width as usize);
        layers.push(next.into_iter().map(|(_, node)| node).collect());
    }
    let last = layers.len() - 1;
    (0..layers[last].len()).find_map(|k| completed(plant, hold, &layers, last, k))
}

/// The actions to node `k` of layer `t`, then `hold`'s to the end, if the whole episode lasts
/// when replayed from the start.
fn completed<const N: usize, P, C>(
    plant: &P,
    hold: &C,
    layers: &[Vec<Node<N>>],
    t: usize,
    k: usize,
) -> Option<Vec<u32>>
where
    P: Plant<State = [f64; N]>,
    C: Controller<[f64; N]> + ?Sized,
{
    let mut actions = search_tree::path(layers, t, k);
    let mut s = layers[t][k].state;
    for _ in t..plant.max_steps() as usize {
        let Action::Discrete(a) = hold.act(&s) else { return None };
        actions.push(u32::from(a));
        s = plant.step(&s, plant.input(Action::Discrete(a)));
        if plant.terminated(&s) {
            return None;
        }
    }
    (replay(plant, layers[0][0].state, &actions) == plant.max_steps()).then_some(actions)
}

/// Steps the episode from `s0` under `actions` lasts (the terminal step counted).
pub fn replay<const N: usize, P: Plant<State = [f64; N]>>(plant: &P, s0: [f64; N], actions: &[u32]) -> u32 {
    let mut s = s0;
    for (t, &a) in actions.iter().enumerate() {
        let Ok(a) = u8::try_from(a) else { return t as u32 };
        s = plant.step(&s, plant.input(Action::Discrete(a)));
        if plant.terminated(&s) {
            return t as u32 + 1;
        }
    }
    actions.len() as u32
}

/// Bisect `axis` between `saved` (a value the search saves) and `lost` (one it does not), from
/// starts `start(v)`, keeping the largest value saved and its actions.
#[allow(clippy::too_many_arguments)]
pub fn bisect<const N: usize, P, C>(
    plant: &P,
    lqr: &UprightLqr<N>,
    hold: &C,
    axis: Axis,
    start: impl Fn(f64) -> Option<[f64; N]>,
    mut saved: f64,
    mut lost: f64,
    opts: BeamOptions,
) -> Option<BeamWitness>
where
    P: Plant<State = [f64; N]>,
    C: Controller<[f64; N]> + ?Sized,
{
    let t0 = Instant::now();
    let mut actions = survive(plant, lqr, hold, start(saved)?, opts)?;
    for _ in 0..opts.bisections {
        let mid = 0.5 * (saved + lost);
        match survive(plant, lqr, hold, start(mid)?, opts) {
            Some(a) => {
                saved = mid;
                actions = a;
            }
            None => lost = mid,
        }
    }
    let replayed_steps = replay(plant, start(saved)?, &actions);
    Some(BeamWitness {
        axis,
        value: saved,
        not_found_at: lost,
        actions,
        replayed_steps,
        options: opts,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use polebench_control::lqr::upright;
    use polebench_plants::double_cartpole::DoubleCartPole;

    /// From a start LQR survives, the search finds a whole episode at once; the witness found by
    /// bisection replays to the episode's end, beats LQR's own bisected figure, and the search
    /// does not save the bisection's upper end.
    #[test]
    fn the_witness_replays_and_lies_beyond_lqr() {
        let p = DoubleCartPole::default();
        let design = upright::design(&p, [0.0; 6], 0.0, [1.0; 6], 1.0).unwrap();
        let lqr = design.controller(&p);
        let opts = BeamOptions { width: 32, horizon: 30, bisections: 6 };
        let start = |v: f64| Some([0.0, 0.0, 0.0, v, 0.0, 0.0]);
        let a = survive(&p, &design, &lqr, start(0.5).unwrap(), opts).unwrap();
        assert_eq!(replay(&p, start(0.5).unwrap(), &a), 500);
        let w = bisect(&p, &design, &lqr, Axis::ThetaDot, start, 0.5, 3.0, opts).unwrap();
        assert_eq!(w.replayed_steps, 500);
        assert_eq!(replay(&p, start(w.value).unwrap(), &w.actions), 500);
        assert!(survive(&p, &design, &lqr, start(w.not_found_at).unwrap(), opts).is_none());
        // LQR alone from the witness's start fails (its own figure is about 1.25 rad/s).
        let lqr_steps = crate::basin::episode(&lqr, &p, start(w.value).unwrap(), 500).steps;
        assert!(w.value > 1.25 && lqr_steps < 500, "{} {lqr_steps}", w.value);
    }
}
