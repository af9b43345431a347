//! Witnesses: a full 500-step action sequence that never terminates, found by search and
//! accepted only after replaying it on the exact plant.
//!
//! [`beam`] searches forward from the start: at each step every kept state tries both actions,
//! terminated and provably doomed children are dropped (the pole bound, and the track bound
//! when given — both sound, so nothing survivable is lost to them), children that fall in the
//! same cell of a fine quantisation are merged (a heuristic that can only *lose* witnesses, never
//! invent one), and the `width` children with the lowest LQR cost-to-go `sᵀPs` are kept. Every
//! tenth step the best few kept states are handed to a continuation controller (LQR, or the
//! receding-horizon controller); if it carries one to step 500, the prefix plus its actions is
//! the candidate. [`Witness::new`] replays the candidate from the
//! exact start state and refuses it unless all 500 steps stay alive.

use super::{pole, track::TrackBound};
use crate::basin::Axis;
use polebench_control::lqr::{self, mat::Mat4, BangBang};
use polebench_control::Controller;
use polebench_core::{Error, Result};
use polebench_plants::cartpole::env::MAX_EPISODE_STEPS;
use polebench_plants::cartpole::{explicit_euler, rollout, Integrator, Params, State};
use polebench_plants::Action;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;

/// The witness file's `format` value.
pub const FORMAT: &str = "polebench-limit-witness-1";

/// How wide and how fine the beam is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BeamOptions {
    /// States kept per step.
    pub width: usize,
    /// Quantisation of θ and θ̇ for merging (x and ẋ use ten times this).
    pub quantum: f64,
    /// Rank by the track bound's distance still needed (given a [`TrackBound`]) before the
    /// LQR cost-to-go: for starts where the track's end is what binds.
    pub rank_by_track: bool,
    /// Every tenth step, the this many best kept states are handed to the continuation.
    pub handoffs: usize,
}

impl Default for BeamOptions {
    fn default() -> Self {
        BeamOptions { width: 2000, quantum: 1e-3, rank_by_track: false, handoffs: 1 }
    }
}

/// The study's LQR (Q = I, R = 1): its bang-bang law and its cost-to-go matrix, designed once
/// per process (every beam search asks for them, and designing again, Riccati sweeps and
/// eigenvalues, was a tenth of the limit's time; the design is deterministic).
pub fn lqr_law() -> (BangBang, Mat4) {
    static LAW: std::sync::OnceLock<(BangBang, Mat4)> = std::sync::OnceLock::new();
    *LAW.get_or_init(|| {
        let d = lqr::design(&Params::default(), &lqr::Weights::identity());
        (d.bang_bang(), d.p)
    })
}

/// `sᵀPs`.
pub fn cost_to_go(p: &Mat4, s: &State) -> f64 {
    (0..4).map(|i| (0..4).map(|j| s[i] * p[i][j] * s[j]).sum::<f64>()).sum()
}

fn discrete(a: Action) -> u8 {
    match a {
        Action::Discrete(a) => a,
        // Every controller this module builds acts discretely; a force means "push its way".
        Action::Force(f) => u8::from(f > 0.0),
    }
}

/// `controller`'s actions from `s` for `steps` steps, if it never terminates.
pub fn controller_actions<C: Controller + ?Sized>(c: &C, s: State, steps: u32) -> Option<Vec<u8>> {
    let p = Params::default();
    let mut s = s;
    let mut out = Vec::with_capacity(steps as usize);
    for _ in 0..steps {
        let a = discrete(c.act(&s));
        s = explicit_euler(&p, &s, p.action_force(a));
        if p.is_terminal(&s) {
            return None;
        }
        out.push(a);
    }
    Some(out)
}

/// A beam search for 500 surviving steps from `s0`, handing the best states over to
/// `continuation` every tenth step; the candidate actions, unverified.
pub fn beam<C: Controller + ?Sized>(
    s0: State,
    opts: &BeamOptions,
    track: Option<&TrackBound>,
    continuation: &C,
) -> Option<Vec<u8>> {
    let p = Params::default();
    let pm = lqr_law().1;
    let total = MAX_EPISODE_STEPS;
    let q = opts.quantum;
    let track_rank = track.filter(|_| opts.rank_by_track);
    let rank = |n: &State| match track_rank {
        // The nearer edge's bound on the window mean |x|; below 1.5 m every state is as good.
        Some(tb) => {
            let edge = |s: &State| tb.lower_mean_x(s).map_or(f64::INFINITY, |b| b.mean_x);
            edge(n).max(edge(&pole::mirror(n))).max(1.5) + 1e-6 * cost_to_go(&pm, n)
        }
        None => cost_to_go(&pm, n),
    };
    let mut states = vec![s0];
    // For each step: (index of the parent in the previous step, action).
    let mut links: Vec<Vec<(u32, u8)>> = Vec::new();
    for t in 0..total {
        if t % 10 == 0 {
            let handoff = states
                .iter()
                .take(opts.handoffs.max(1))
                .enumerate()
                .find_map(|(i, s)| controller_actions(continuation, *s, total - t).map(|tail| (i, tail)));
            if let Some((i, tail)) = handoff {
                return Some(backtrack(&links, i as u32, tail));
            }
        }
        let mut children: Vec<(f64, u32, u8, State)> = states
            .par_iter()
            .enumerate()
            .flat_map_iter(|(i, s)| {
                [0u8, 1].into_iter().filter_map(move |a| {
                    let n = explicit_euler(&p, s, p.action_force(a));
                    let hopeless = p.is_terminal(&n)
                        || pole::doomed(&p, &n).is_some()
                        || track.is_some_and(|tb| tb.doomed(&n).is_some());
                    (!hopeless).then(|| (rank(&n), i as u32, a, n))
                })
            })
            .collect();
        if children.is_empty() {
            return None;
        }
        // Lowest cost first; ties keep the enumeration order, so the beam is deterministic. The
        // order is total ((parent, action) is unique per child), so an unstable sort on both
        // cores gives the one order a stable sort would.
        children.par_sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut seen = HashSet::new();
        let mut kept_states = Vec::with_capacity(opts.width);
        let mut kept_links = Vec::with_capacity(opts.width);
        for (_, parent, a, n) in children {
            let key = [n[0] / (10.0 * q), n[1] / (10.0 * q), n[2] / q, n[3] / q].map(|v| v.round() as i64);
            if seen.insert(key) {
                kept_states.push(n);
                kept_links.push((parent, a));
                if kept_states.len() == opts.width {
                    break;
                }
            }
        }
        states = kept_states;
        links.push(kept_links);
    }
    Some(backtrack(&links, 0, vec![]))
}

/// The actions leading to state `idx` of the last step, followed by `tail`.
fn backtrack(links: &[Vec<(u32, u8)>], mut idx: u32, tail: Vec<u8>) -> Vec<u8> {
    let mut prefix = Vec::with_capacity(links.len() + tail.len());
    for step in links.iter().rev() {
        let (parent, a) = step[idx as usize];
        prefix.push(a);
        idx = parent;
    }
    prefix.reverse();
    prefix.extend(tail);
    prefix
}

/// A survivable start, with the proof: written to `RUNS/limit/<axis>_witness.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Witness {
    pub format: String,
    /// `theta_dot`, `x_dot`, `theta`, or `grid` for a region-of-attraction cell.
    pub axis: String,
    /// The perturbed component's value.
    pub value: f64,
    /// `[x, ẋ, θ, θ̇]` before the first action.
    pub start: State,
    /// 500 actions, 0 (push −x) or 1 (push +x).
    pub actions: Vec<u8>,
    /// The state after each action, as `polebench rollout` prints them.
    pub states: Vec<State>,
    /// How the actions were found.
    pub found_by: String,
    pub max_abs_x: f64,
    pub max_abs_theta: f64,
    /// The same check with the CLI: `polebench rollout --state … --actions …`.
    pub replay: String,
}

/// The axis's name as the files and the CLI spell it.
pub fn axis_name(axis: Axis) -> &'static str {
    axis.name()
}

fn replay_steps(start: State, actions: &[u8]) -> Result<Vec<State>> {
    if actions.len() != MAX_EPISODE_STEPS as usize || actions.iter().any(|&a| a > 1) {
        return Err(Error::invalid(
            "witness",
            format!("needs {MAX_EPISODE_STEPS} actions of 0 or 1, got {}", actions.len()),
        ));
    }
    let steps = rollout(&Params::default(), Integrator::Explicit, start, actions);
    if let Some(t) = steps.iter().position(|s| s.terminated) {
        return Err(Error::invalid("witness", format!("terminates at step {} on replay", t + 1)));
    }
    Ok(steps.into_iter().map(|s| s.state).collect())
}

impl Witness {
    /// Replay `actions` from `start` on the exact plant and keep them only if all 500 steps
    /// stay alive.
    pub fn new(axis: &str, value: f64, start: State, actions: Vec<u8>, found_by: String) -> Result<Self> {
        let states = replay_steps(start, &actions)?;
        let max_abs_x = states.iter().map(|s| s[0].abs()).fold(start[0].abs(), f64::max);
        let max_abs_theta = states.iter().map(|s| s[2].abs()).fold(start[2].abs(), f64::max);
        let csv = |v: &[String]| v.join(",");
        let replay = format!(
            "polebench rollout --state {} --actions {}",
            csv(&start.map(|v| v.to_string())),
            csv(&actions.iter().map(|a| a.to_string()).collect::<Vec<_>>())
        );
        Ok(Witness {
            format: FORMAT.into(),
            axis: axis.into(),
            value,
            start,
            actions,
            states,
            found_by,
            max_abs_x,
            max_abs_theta,
            replay,
        })
    }

    /// Check a witness read from a file: right format, and its actions replay to its states,
    /// bit for bit, without termination.
    pub fn verify(&self) -> Result<()> {
        if self.format != FORMAT {
            return Err(Error::invalid("witness", format!("format '{}' (expected '{FORMAT}')", self.format)));
        }
        let states = replay_steps(self.start, &self.actions)?;
        match states.iter().zip(&self.states).position(|(a, b)| a.map(f64::to_bits) != b.map(f64::to_bits)) {
            Some(t) => Err(Error::invalid("witness", format!("state {} differs from its replay", t + 1))),
            None if states.len() != self.states.len() => {
                Err(Error::invalid("witness", format!("{} states for 500 actions", self.states.len())))
            }
            None => Ok(()),
        }
    }
}
